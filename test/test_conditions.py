"""The instructor's live conditions (conditions.py): the mean wind, turbulence and the next
opening's malfunction, set while flying, in the run core and over DDS, recorded and re-simulated."""
import time

import numpy as np
import pytest
from nav_msgs.msg import Odometry
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter

import ros_harness as rh
from conftest import CONFIG, REPO
from msg_adapters.state import ground_velocity_enu
from parafoil_sim_ros.bags.resim import resimulate
from parafoil_sim_ros.core.conditions import Conditions, scenario_conditions
from parafoil_sim_ros.core.inputs import ParameterChange
from parafoil_sim_ros.core.session import Session
from parafoil_sim_ros.model.files.scenario import load_scenario, parse_scenario
from parafoil_sim_ros.model.physics.wind import MEAN_CHANGE_S, WindField, wind_at

CALM = REPO / "test" / "data" / "calm_glide.yaml"
DT_S = 0.01


def conditions(scenario, **changes):
    return Conditions.from_parameters({**scenario_conditions(scenario), **changes})


def fly(session, seconds):
    frames = [session.step() for _ in range(int(round(seconds / DT_S)))]
    return frames[-1].observation


def test_a_new_mean_wind_is_reached_linearly_over_the_change_time_and_its_rate_rides_with_the_gusts():
    field = WindField([0.0, 0.0, 0.0])
    field.change_mean([1.0, 3.0, 0.0])
    steps = int(round(MEAN_CHANGE_S / DT_S))
    for k in range(steps + 50):
        step = field.step(100.0, 8.0, 0.0, 8.0, DT_S)
        air, _ = wind_at(step, 100.0, 0.0, 0.5 * DT_S)  # half-way through the step
        expected = np.array([1.0, 3.0, 0.0]) * min(1.0, (k + 0.5) / steps)
        np.testing.assert_allclose(air, expected, atol=1e-12)
        rate = np.array([1.0, 3.0, 0.0]) / MEAN_CHANGE_S if k < steps else np.zeros(3)
        np.testing.assert_allclose(step.gust_rate_ned_mps2, rate, atol=1e-9)


def test_in_a_uniform_wind_the_glide_over_the_ground_differs_by_the_wind_galilean():
    # Galilean invariance: with no shear or turbulence a uniform wind leaves the air-relative flight
    # unchanged once the change is over: the same trimmed air-relative speed and sink, and a ground
    # velocity that differs by the wind. (The change's transient leaves the neutrally stable heading a
    # few milliradians off and the canopy a metre or so lower, hence 0.01 m/s over the ground and
    # 1e-3 m/s in the air: the trim speed moves 4e-4 m/s per metre of height.)
    scenario = load_scenario(CALM)
    calm, windy = Session(scenario), Session(scenario)
    calm.start(), windy.start()
    fly(calm, 5.0), fly(windy, 5.0)
    windy.take(ParameterChange({"wind_enu_mps": [3.0, -1.0, 0.0]}))
    a, b = fly(calm, 40.0), fly(windy, 40.0)
    np.testing.assert_allclose(b.velocity_ned_mps - a.velocity_ned_mps, [-1.0, 3.0, 0.0], atol=0.01)
    assert np.linalg.norm(b.v_air_frd_mps) == pytest.approx(np.linalg.norm(a.v_air_frd_mps), abs=1e-3)
    assert abs(b.height_m - a.height_m) < 3.0


def test_starting_conditions_fly_exactly_as_a_scenario_file_that_says_the_same():
    scenario = load_scenario(CALM)
    text = CALM.read_text().replace("toggles:",
                                    "wind_enu_mps: [2.0, 1.0, 0.0]\nturbulence: {intensity: light}\ntoggles:")
    written = parse_scenario(text, "calm_windy.yaml", CALM.parent)
    by_parameters = Session(scenario, {"wind_enu_mps": [2.0, 1.0, 0.0], "turbulence": "light"})
    by_file = Session(written)
    by_parameters.start(), by_file.start()
    np.testing.assert_array_equal(fly(by_parameters, 20.0).x, fly(by_file, 20.0).x)


def test_turbulence_switched_on_while_flying_starts_stationary_and_repeats_with_the_seed():
    scenario = load_scenario(CALM)
    runs = []
    for _ in range(2):
        session = Session(scenario)
        session.start()
        fly(session, 2.0)
        session.take(ParameterChange({"turbulence": "moderate"}))
        runs.append(np.array([session.step().observation.wind_ned_mps for _ in range(500)]))
    np.testing.assert_array_equal(runs[0], runs[1])
    assert np.abs(runs[0][0]).max() > 0.05   # gusting at once: stationary, not grown from calm
    session.take(ParameterChange({"turbulence": "none"}))
    np.testing.assert_array_equal(session.step().observation.wind_ned_mps, np.zeros(3))


def test_a_malfunction_set_for_the_next_opening_comes_with_it_and_needs_a_jump():
    jump = load_scenario(CONFIG / "scenarios" / "jump.yaml")
    session = Session(jump)
    session.start()
    session.take(ParameterChange({"malfunction": "line_over:left"}))
    while session.frame.observation.canopy == "none":
        session.step()
    assert session.frame.observation.malfunction == "line_over"
    # line twists' course is drawn from the seed: seed 3 spins and never clears (test_emergencies.py)
    session.reset()
    session.take(ParameterChange({"malfunction": "line_twists:right:3"}))
    while session.frame.observation.phase != "flying":
        session.step()
    assert session.simulator.malfunction.model.clears_after_s is None
    calm = load_scenario(CALM)
    reason = Session(calm).conditions_refusal(conditions(calm, malfunction="line_over"))
    assert reason is not None and "jump" in reason


@pytest.mark.parametrize("changes, name", [
    ({"wind_enu_mps": [3.0, 0.0]}, "wind_enu_mps"),
    ({"wind_enu_mps": [300.0, 0.0, 0.0]}, "wind_enu_mps"),
    ({"turbulence": "gale"}, "turbulence"),
    ({"malfunction": "streamer"}, "malfunction"),
    ({"malfunction": "line_over:up"}, "malfunction"),
    ({"malfunction": "line_twists:left:-1"}, "malfunction"),
    ({"malfunction": "line_twists:left:4294967296"}, "malfunction"),
    ({"malfunction": "line_twists:left:३"}, "malfunction"),   # a digit, but not an ASCII one
])
def test_bad_conditions_are_refused_naming_the_parameter(changes, name):
    with pytest.raises(ValueError, match=name):
        conditions(load_scenario(CALM), **changes)


def set_parameters(visualiser, **values):
    request = SetParameters.Request(parameters=[Parameter(k, value=v).to_parameter_msg() for k, v in values.items()])
    return visualiser.call(SetParameters, "/parafoil_sim/set_parameters", request).results


@pytest.mark.usefixtures("ros")
@pytest.mark.slow
def test_over_dds_a_live_wind_change_moves_the_drift_by_the_wind_and_the_bag_resimulates_it(visualiser, tmp_path):
    visualiser.subscribe(Odometry, "/odom")
    with rh.running_node(params={"scenario": CALM, "real_time_factor": 2.0, "record": "true", "bag_dir": tmp_path}):
        visualiser.wait_for("/odom", 100, timeout_s=60)
        before = np.mean([ground_velocity_enu(m) for m in visualiser.wait_for("/odom", 100)[-100:]], axis=0)
        assert set_parameters(visualiser, wind_enu_mps=[3.0, 0.0, 0.0])[0].successful
        refused = set_parameters(visualiser, malfunction="line_over")[0]
        assert not refused.successful and "jump" in refused.reason
        refused = set_parameters(visualiser, turbulence="gale")[0]
        assert not refused.successful and "turbulence" in refused.reason
        time.sleep(10.0)  # 20 sim s: the 2 s change and the canopy's settling
        after = np.mean([ground_velocity_enu(m) for _, m in visualiser.get("/odom")[-100:]], axis=0)
        assert set_parameters(visualiser, turbulence="moderate")[0].successful
        time.sleep(1.0)
    np.testing.assert_allclose(after - before, [3.0, 0.0, 0.0], atol=0.05)
    (bag,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    steps, diverged_at, detail = resimulate(bag)
    assert diverged_at is None and steps > 1000, detail
