"""Where a model step's time goes, counted: the heap allocations (numba's NRT statistics) of one
derivative, of a step in a block of 4096 and of a step one a call, and what that many three-element
arrays cost to allocate and free in a compiled loop on this machine in the same minute.

Run: ./dev bench allocations   (figures to test/benchmarks/results/allocations.json). The counting
runs in an interpreter of its own, since numba reads NUMBA_NRT_STATS when it starts.
"""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

CONFIG = Path(__file__).resolve().parents[2] / "config"



def allocate_vectors(steps, per_step):
    """per_step three-element arrays allocated and freed, steps times (compiled by counted())."""
    total = 0.0
    for _ in range(steps):
        for j in range(per_step):
            vector = np.empty(3)
            vector[0] = j
            total += vector[0]
    return total


def counted():
    """The figures, in an interpreter started with NUMBA_NRT_STATS=1."""
    from numba import njit
    from numba.core.runtime import rtsys

    from parafoil_sim_ros.model import build_simulator, load_scenario, state_derivative, step_inputs

    def allocations(run, repeats):
        before = rtsys.get_allocation_stats().alloc
        run()
        return (rtsys.get_allocation_stats().alloc - before) / repeats

    allocate = njit(error_model="numpy")(allocate_vectors)
    scenario = load_scenario(CONFIG / "scenarios" / "asymmetric.yaml")
    simulator = build_simulator(scenario)
    simulator.step(0.1, 0.1)
    inputs = step_inputs(simulator.mass_props, 1.2, np.zeros(3), 0.1, 0.05)
    x = simulator.x.copy()
    per_derivative = allocations(lambda: [state_derivative(x, 0.0, simulator.mass_props, simulator.aero, inputs)
                                          for _ in range(1000)], 1000)
    per_block_step = allocations(lambda: simulator.advance(np.full((4096, 2), 0.1)), 4096)
    start = time.perf_counter()
    simulator.advance(np.full((4096, 2), 0.1))
    block_step_us = (time.perf_counter() - start) / 4096 * 1e6
    per_call_step = allocations(lambda: [simulator.step(0.1, 0.1) for _ in range(1000)], 1000)
    allocate(1, 1)
    count = int(round(per_block_step))
    start = time.perf_counter()
    allocate(20_000, count)
    allocation_us = (time.perf_counter() - start) / 20_000 * 1e6
    return {"per_derivative": per_derivative, "per_step_in_a_block": per_block_step,
            "per_step_one_a_call": per_call_step, "block_step_us_same_minute": block_step_us,
            "that_many_3_vectors_allocated_us": allocation_us,
            "allocation_share_of_a_block_step": allocation_us / block_step_us}


def main():
    if os.environ.get("NUMBA_NRT_STATS") == "1":
        print(json.dumps(counted()))
        return
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from common import write_results
    run = subprocess.run([sys.executable, __file__], env={**os.environ, "NUMBA_NRT_STATS": "1"}, capture_output=True,
                         text=True, check=True)
    write_results("allocations", {"scenario": "asymmetric.yaml (ra1, no turbulence)", **json.loads(run.stdout)})


if __name__ == "__main__":
    main()
