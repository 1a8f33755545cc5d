"""How the model's functions are compiled, once for all of them: numba, cached (model/__init__.py
keys the cache to the model's sources), with numpy's error model.

Under Python's error model, which numba follows by default, a float division by zero inside a
compiled step raises ZeroDivisionError out of the whole block of steps, losing which step it was
(a canopy file with extreme but valid coefficients can do that). Under numpy's it gives inf
or nan as numpy does; the stepper's finiteness check then names the step (SimulationDiverged) and
keeps the last finite state. Finite arithmetic is the same either way.
"""
from numba import njit

compiled = njit(cache=True, error_model="numpy")
