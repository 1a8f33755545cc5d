"""Flight-model speed: cost of one 0.01 s step (p50/p99) and headless real-time factors.

Run: ./dev bench model     (figures to test/benchmarks/results/model.json)
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import percentiles_us, write_results  # noqa: E402

from parafoil_sim_ros.model import build_simulator  # noqa: E402
from parafoil_sim_ros.core.session import run_scenario  # noqa: E402
from parafoil_sim_ros.model.files.scenario import load_scenario  # noqa: E402

CONFIG = Path(__file__).resolve().parents[2] / "config"
REPEATS = 5


BLOCKS = 5


def step_costs(scenario, n_steps):
    """Per-step cost over n_steps in BLOCKS blocks: the percentiles of all of them, and the lowest
    block p50 (this machine's load comes and goes over seconds and only ever slows a block down)."""
    simulator = build_simulator(scenario)
    simulator.step(0.0, 0.0)  # compiled code loaded
    blocks = []
    for block in range(BLOCKS):
        samples = []
        for k in range(block * n_steps // BLOCKS, (block + 1) * n_steps // BLOCKS):
            left, right = scenario.toggles.at(k * scenario.dt_s)
            start = time.perf_counter_ns()
            simulator.step(left, right)
            samples.append(time.perf_counter_ns() - start)
        blocks.append(samples)
    figures = percentiles_us([s for samples in blocks for s in samples])
    figures["p50_best_block"] = min(percentiles_us(samples)["p50"] for samples in blocks)
    return figures


def jump_step_costs_by_phase(scenario, n_steps):
    """Per-step cost one a call (the node's way) of a jump's first n_steps, by the phase the step
    ended in: freefall, deploying (the opening), flying."""
    simulator = build_simulator(scenario)
    by_phase = {}
    for _ in range(n_steps):
        start = time.perf_counter_ns()
        observation = simulator.step(0.0, 0.0)
        by_phase.setdefault(observation.phase, []).append(time.perf_counter_ns() - start)
    return {phase: percentiles_us(samples) for phase, samples in by_phase.items()}


def block_step_cost_us(scenario, n_steps, block_steps=4096):
    """Per-step cost [us] when the compiled frame takes block_steps a call (the headless runner's
    way), hands up: best and median of BLOCKS passes over n_steps."""
    costs = []
    for _ in range(BLOCKS):
        simulator = build_simulator(scenario)
        simulator.step(0.0, 0.0)  # compiled code loaded
        taken, start = 0, time.perf_counter_ns()
        while taken < n_steps and simulator.touchdown is None:
            taken += len(simulator.advance(np.zeros((min(block_steps, n_steps - taken), 2))))
        costs.append((time.perf_counter_ns() - start) / 1e3 / taken)
    return {"best": min(costs), "median": sorted(costs)[len(costs) // 2]}


def real_time_factor(scenario):
    """Best of REPEATS headless runs (the machine's noise only ever slows a run down)."""
    factors = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        flight = run_scenario(scenario)
        factors.append(flight.t_s[-1] / (time.perf_counter() - start))
    return {"best": max(factors), "median": sorted(factors)[len(factors) // 2], "simulated_s": float(flight.t_s[-1])}


def main():
    asymmetric = load_scenario(CONFIG / "scenarios" / "asymmetric.yaml")
    default = load_scenario(CONFIG / "scenarios" / "default.yaml")
    per_step = step_costs(asymmetric, 20_000)
    figures = {
        "step_cost_us": per_step,
        "step_cost_turbulent_us": step_costs(default, 20_000),
        "step_cost_by_canopy_type_us": {
            "round (g12_riser_glide)": step_costs(load_scenario(CONFIG / "scenarios" / "g12_riser_glide.yaml"), 5_000),
            "stability derivatives (open_inlet_turn)": step_costs(
                load_scenario(CONFIG / "scenarios" / "open_inlet_turn.yaml"), 5_000)},
        "step_cost_jump_by_phase_us (jump.yaml, first 80 s)": jump_step_costs_by_phase(
            load_scenario(CONFIG / "scenarios" / "jump.yaml"), 8_000),
        "step_cost_in_blocks_of_4096_us": {"asymmetric": block_step_cost_us(asymmetric, 20_000),
                                           "default, turbulence + shear": block_step_cost_us(default, 20_000)},
        "real_time_factor_at_p50_step": 1e4 / per_step["p50_best_block"],
        "headless_real_time_factor": {"asymmetric (120 s)": real_time_factor(asymmetric),
                                      "default, turbulence + shear (to touchdown)": real_time_factor(default),
                                      "jump (4000 m exit, freefall, opening, canopy)": real_time_factor(
                                          load_scenario(CONFIG / "scenarios" / "jump.yaml"))},
        "goal": ">= 200x real time, <= 50 us per step (one step a call, the node's way)",
    }
    write_results("model", figures)


if __name__ == "__main__":
    main()
