"""The shipped default jump in light turbulence, over several seeds, against calm air: a parachute
descending through boundary-layer turbulence, not a thermal flight (docs/model.md section 6)."""
import dataclasses

import numpy as np
import pytest

from parafoil_sim_ros.common.paths import resolve_config_path
from parafoil_sim_ros.model.scenario import load_scenario

SEEDS = (1, 2, 3, 4, 5)


def flight(scenario):
    """(flight time [s], greatest height above the exit [m]) of a hands-up flight to the ground."""
    sim = scenario.build_simulator()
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
