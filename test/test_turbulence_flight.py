"""The shipped default jump in light turbulence, over several seeds, against calm air: a parachute
descending through boundary-layer turbulence, not a thermal flight (docs/model.md section 6)."""
import dataclasses

import numpy as np
import pytest

from parafoil_sim_ros.model import build_simulator
from parafoil_sim_ros.common.paths import resolve_config_path
from parafoil_sim_ros.model.files.scenario import load_scenario

SEEDS = (1, 2, 3, 4, 5)


def flight(scenario):
    """(flight time [s], greatest height above the exit [m]) of a hands-up flight to the ground."""
    sim = build_simulator(scenario)
    exit_height = sim.observation.height_m
    highest = exit_height
    while not sim.observation.landed:
        highest = max(highest, sim.step(0.0, 0.0).height_m)
    return sim.observation.touchdown.t_s, highest - exit_height


@pytest.fixture(scope="module")
def flights():
    default = load_scenario(resolve_config_path("scenarios/default.yaml"))
    assert default.turbulence["intensity"] == "light"
    calm = flight(dataclasses.replace(default, turbulence=None))
    turbulent = [flight(dataclasses.replace(default, turbulence={"intensity": "light", "seed": seed}))
                 for seed in SEEDS]
    return calm, turbulent


def test_default_jump_in_light_turbulence_never_climbs_more_than_10_m_above_the_exit(flights):
    _, turbulent = flights
    assert max(climb for _, climb in turbulent) <= 10.0


def test_default_jump_in_light_turbulence_lasts_on_average_within_20_percent_of_calm_air(flights):
    (calm_s, _), turbulent = flights
    times = np.array([t for t, _ in turbulent])
    assert abs(times.mean() / calm_s - 1.0) <= 0.20
    assert times.std() > 0.0  # the seeds really differ


def test_default_jump_in_light_turbulence_longest_flight_within_1_5_times_the_shortest(flights):
    _, turbulent = flights
    times = [t for t, _ in turbulent]
    assert max(times) <= 1.5 * min(times)


def load_factors(dt_s, seed):
    from parafoil_sim_ros.model.executive.observation import ROW_LOAD_FACTOR
    from parafoil_sim_ros.model.executive.environment import Environment
    from parafoil_sim_ros.model.executive.simulator import ParafoilSimulator
    from parafoil_sim_ros.model.physics.wind import DrydenTurbulence, WindField
    scenario = load_scenario(resolve_config_path("scenarios/default.yaml"))
    sim = ParafoilSimulator(scenario.canopy, 80.0, altitude_m=1500.0, environment=Environment(
        wind=WindField(np.zeros(3), None, DrydenTurbulence("moderate", seed)), dt_s=dt_s))
    commands, rows, taken = np.zeros((int(round(200.0 / dt_s)), 2)), [], 0
    while taken < len(commands):
        block = sim.advance(commands[taken:])
        rows.append(block.rows[:, ROW_LOAD_FACTOR])
        taken += len(block)
    return np.concatenate(rows)


def test_convergence_the_load_factor_in_moderate_turbulence_converges_as_the_step_shrinks():
    # A g-meter or a motion platform fed by the load factor must be fed the physics, not the step: its
    # spread over 200 s of hands-up flight is the same at dt 0.01, 0.005 and 0.0025 (where a white
    # gust rate made it grow as 1/sqrt(dt), 0.15 -> 0.29 g), and no row steps from the one before by
    # more than the step's share of a smooth signal.
    spreads = {}
    for dt in (0.01, 0.005, 0.0025):
        loads = load_factors(dt, seed=1)
        spreads[dt] = loads.std()
        assert np.abs(np.diff(loads)).max() < 2.0 * dt, dt
    assert spreads[0.005] == pytest.approx(spreads[0.01], rel=0.1)
    assert spreads[0.0025] == pytest.approx(spreads[0.01], rel=0.1)
    assert spreads[0.01] > 0.005  # the turbulence is felt
