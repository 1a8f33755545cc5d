"""Explicit Runge-Kutta stepping of the equations of motion: one compiled kernel, methods
declared as Butcher tables.

The seed (Gunasinghe et al. 2017) integrates with classic fourth-order Runge-Kutta at a fixed
h = 0.01 s; that is the default here. Tables follow Hairer, Norsett & Wanner, *Solving ODEs I*,
section II.1 (classic RK4: Table 1.2, left).
"""
from typing import NamedTuple

import numpy as np

from ..compiled import compiled
from .equations_of_motion import state_derivative_into


class ButcherTable(NamedTuple):
    """Coefficients of an explicit Runge-Kutta method: a (s, s) strictly lower-triangular, b (s,), c (s,)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    order: int


CLASSIC_RK4 = ButcherTable(
    a=np.array([[0.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]),
    b=np.array([1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0]),
    c=np.array([0.0, 0.5, 0.5, 1.0]),
    order=4,
)


@compiled
def stage_input(x_stage, x, h, table, stages, i):
    """x_stage = x + sum_j (h a_ij) k_j, the state at which stage i is evaluated (k_j = stages[j]),
    element by element: an array expression would allocate its result."""
    x_stage[:] = x
    for j in range(i):
        if table.a[i, j] != 0.0:
            weight = h * table.a[i, j]
            for m in range(x.shape[0]):
                x_stage[m] += weight * stages[j, m]


@compiled
def combined_stages_into(x_next, x, h, table, stages):
    """x_next = x + sum_i (h b_i) k_i, the state a step later."""
    x_next[:] = x
    for i in range(table.b.shape[0]):
        weight = h * table.b[i]
        for m in range(x.shape[0]):
            x_next[m] += weight * stages[i, m]


@compiled
def propagate(x, h, table, mass_props, aero, inputs):
    """x advanced by one step h [s] (propagate_into, into a new array)."""
    x_next = np.empty(x.shape[0])
    propagate_into(x_next, np.empty((table.b.shape[0], x.shape[0])), np.empty(x.shape[0]), x, h, table, mass_props,
                   aero, inputs)
    return x_next


@compiled
def propagate_into(x_next, stages, x_stage, x, h, table, mass_props, aero, inputs):
    """x_next = the state x, shape (13,), advanced by one step h [s] of the explicit Runge-Kutta
    method of a ButcherTable, the quaternion renormalised after the step; stages (s, 13) and
    x_stage (13,) are its work arrays, which a block of steps allocates once.

    Stage i is evaluated c_i h into the step, where the wind's gusts are interpolated. The
    derivative is called directly, not passed in, so the whole step compiles (and caches) as
    one unit with no Python dispatch between the stages.
    """
    for i in range(table.b.shape[0]):
        stage_input(x_stage, x, h, table, stages, i)
        state_derivative_into(stages[i], x_stage, table.c[i] * h, mass_props, aero, inputs)
    combined_stages_into(x_next, x, h, table, stages)
    norm_squared = 0.0
    for m in range(3, 7):
        norm_squared += x_next[m] ** 2
    norm = np.sqrt(norm_squared)
    for m in range(3, 7):
        x_next[m] /= norm
