"""Malfunctions, the cutaway, the reserve and the AAD (model/physics/malfunctions.py, model/executive/jump.py): each
malfunction's signature against a normal opening, the emergency procedures flown headless and
through the node's services over DDS, and their recording re-simulated exactly."""
import math

import numpy as np
import pytest
from std_msgs.msg import String
from std_srvs.srv import Trigger

import ros_harness as rh
from conftest import CONFIG, REPO
from parafoil_sim_ros.bags.resim import resimulate
from parafoil_sim_ros.core.flight_log import columns
from parafoil_sim_ros.core.inputs import JumpAction
from parafoil_sim_ros.core.session import Session
from parafoil_sim_ros.model.physics.atmosphere import UNIFORM_SEA_LEVEL, AirState, air_values
from parafoil_sim_ros.model.executive.jump import AAD_DESCENT_MPS
from parafoil_sim_ros.model.physics.malfunctions import (END_CELL_REINFLATION_S, LINE_OVER_HELD_EDGE,
                                                         LINE_OVER_TIGHT_EDGE, LINE_TWISTS_AREA_FRACTION,
                                                         LINE_TWISTS_KICK_OUT_S, LINE_TWISTS_SPINNING_SHARE,
                                                         LINE_TWISTS_TIGHT_EDGE, PILOT_CHUTE_IN_TOW_DRAG_AREA_M2,
                                                         SLIDER_HANG_UP_AREA_FRACTION, SPIN_TIGHTENS_S, Malfunction)
from parafoil_sim_ros.model.executive.observation import Flight
from parafoil_sim_ros.model.physics.rotation import dcm_body_to_ned
from parafoil_sim_ros.model.files.scenario import parse_scenario

SEA_LEVEL = AirState(*air_values(UNIFORM_SEA_LEVEL, 0.0))
HANDS_UP_SINK_MPS = 1.93   # the RA-1's trimmed glide at 80 kg near sea level (docs/model.md section 7)
STOWED_BRAKE = 0.3         # ra1.yaml's controls.stowed_brake


def jump_scenario(jump="deploy_altitude_m: 1000", events="", toggles="[[0, 0, 0]]", altitude_m=1500):
    return parse_scenario(f"""canopy: ../canopies/ra1.yaml
payload_mass_kg: 80
initial: {{altitude_m: {altitude_m}, heading_deg: 0}}
jump: {{exit_airspeed_mps: 40, reserve_canopy: ../canopies/ra1_reserve.yaml, {jump}}}
duration_s: 600
toggles: {toggles}
{events}
""", "emergency.yaml", CONFIG / "scenarios")


def observe(scenario, until_s=None):
    """([Observation], [(kind, t_s, detail)] of the events) of a headless flight to touchdown or until_s."""
    session = Session(scenario, schedule=scenario.toggles)
    observations, events = [session.start().observation], []
    while not observations[-1].landed and (until_s is None or observations[-1].t_s < until_s):
        frame = session.step()
        observations.append(frame.observation)
        events += [(e.kind, frame.observation.t_s, e.detail) for e in frame.events]
    return observations, events


def fly(scenario, until_s=None):
    """(CSV columns, events) of observe(scenario, until_s)."""
    observations, events = observe(scenario, until_s)
    return columns(Flight.of(observations, scenario.dt_s)), events


def after_line_stretch(cols, start_s, end_s):
    """The rows start_s to end_s after the main's line stretch."""
    t = cols["t_s"]
    stretch = t[np.argmax(cols["canopy"] != "none")]
    return (t >= stretch + start_s) & (t < stretch + end_s)


def after_hand_over(cols, start_s, end_s):
    """The rows start_s to end_s after the main's opening handed over to the flying wing."""
    t = cols["t_s"]
    flying = t[np.argmax(cols["phase"] == "flying")]
    return (t >= flying + start_s) & (t < flying + end_s)


def heading_change_rad(cols, rows):
    return float(np.unwrap(cols["yaw_rad"][rows])[-1] - np.unwrap(cols["yaw_rad"][rows])[0])


@pytest.fixture(scope="module")
def normal():
    return fly(jump_scenario(), until_s=60.0)[0]


def malfunction(kind, side="right", seed=0):
    return jump_scenario(f"deploy_altitude_m: 1000, malfunction: {{kind: {kind}, side: {side}, seed: {seed}}}")


KICKED_OUT_S = Malfunction.begin("line_twists", "right", 0).model.clears_after_s   # seed 0's draw
SPINNING_TWISTS_SEED = 3                                                         # a draw that spins


def test_line_twists_turn_the_canopy_and_sink_faster_than_in_brakes_until_kicked_out_and_the_toggles_do_nothing(normal):
    twisted, events = fly(malfunction("line_twists"), until_s=60.0)
    during = after_hand_over(twisted, 2.0, KICKED_OUT_S)
    in_brakes = after_hand_over(normal, 2.0, 10.0)
    assert -twisted["vel_up_mps"][during].mean() > -1.3 * normal["vel_up_mps"][in_brakes].mean()
    assert heading_change_rad(twisted, during) < -1.0            # spinning to the right (FLU yaw falls)
    assert set(twisted["malfunction"][during]) == {"line_twists"}
    assert ("malfunction", pytest.approx(twisted["t_s"][np.argmax(twisted["canopy"] != "none")], abs=0.02),
            "line_twists (right) at line stretch") in events
    pulled, _ = fly(jump_scenario("deploy_altitude_m: 1000, malfunction: {kind: line_twists, side: right}",
                                  toggles="[[0, 0, 0], [10, 0, 0], [11, 1, 0]]"), until_s=60.0)
    np.testing.assert_array_equal(pulled["up_m"][during], twisted["up_m"][during])  # toggles inert in the twists
    later = after_hand_over(twisted, KICKED_OUT_S + 20.0, KICKED_OUT_S + 30.0)
    assert set(twisted["malfunction"][later]) == {"none"}
    assert -twisted["vel_up_mps"][later].mean() == pytest.approx(-normal["vel_up_mps"][later].mean(), abs=0.3)


def test_behaviour_line_twists_clear_or_spin_tighter_as_their_seed_draws_and_the_draw_repeats():
    """USPA Safety Check, "Spinning line twists" (Parachutist, April 2019): line twists are a nuisance
    a student kicks out of when the canopy flies level, not when it spins, where the spin winds them
    tighter. Each seed draws one course, the same every time: a kick-out within LINE_TWISTS_KICK_OUT_S,
    or spinning twists that tighten and never clear; over 200 seeds both occur, the spinning ones in
    about their share (binomial: within 4 standard deviations)."""
    courses = [Malfunction.begin("line_twists", "right", seed).model for seed in range(200)]
    assert courses == [Malfunction.begin("line_twists", "right", seed).model for seed in range(200)]
    spinning = [c for c in courses if c.clears_after_s is None]
    assert all(c.tight_edge == LINE_TWISTS_TIGHT_EDGE for c in spinning)
    kick_outs = [c.clears_after_s for c in courses if c.clears_after_s is not None]
    assert all(LINE_TWISTS_KICK_OUT_S[0] <= t <= LINE_TWISTS_KICK_OUT_S[1] for t in kick_outs)
    share, n = LINE_TWISTS_SPINNING_SHARE, len(courses)
    assert abs(len(spinning) - share * n) < 4.0 * math.sqrt(n * share * (1.0 - share))
    assert Malfunction.begin("line_twists", "right", SPINNING_TWISTS_SEED).model.clears_after_s is None


def test_behaviour_spinning_malfunctions_get_worse_until_cut_away_spinning_twists_and_a_line_over():
    """SIM 5-1.E: spinning malfunctions lose altitude ever faster and need a rapid response. Spinning
    line twists (a seed that draws them) and a line-over tighten over SPIN_TIGHTENS_S: 30-40 s after the
    hand-over both turn and sink faster than in their first 5 s, the twists never clear, and the lines
    stay taut throughout (the flight is not stopped)."""
    for kind, seed, first_edge, tight_edge in (("line_twists", SPINNING_TWISTS_SEED, 0.8, LINE_TWISTS_TIGHT_EDGE),
                                               ("line_over", 0, LINE_OVER_HELD_EDGE, LINE_OVER_TIGHT_EDGE)):
        cols, _ = fly(malfunction(kind, seed=seed), until_s=80.0)
        early, late = after_hand_over(cols, 0.0, 5.0), after_hand_over(cols, 30.0, 40.0)
        assert set(cols["malfunction"][after_hand_over(cols, 0.0, 40.0)]) == {kind}
        early_rate, late_rate = (abs(heading_change_rad(cols, rows)) / span
                                 for rows, span in ((early, 5.0), (late, 10.0)))
        assert late_rate > 1.3 * early_rate, kind
        assert -cols["vel_up_mps"][late].mean() > 1.2 * -cols["vel_up_mps"][early].mean(), kind
        edge_at = Malfunction("line_twists", "right", 4 * SPIN_TIGHTENS_S,
                              Malfunction.begin(kind, "right", seed).model).held_edge
        assert edge_at == pytest.approx(tight_edge + (first_edge - tight_edge) * math.exp(-4.0), rel=1e-12)


def test_a_malfunctioning_canopy_is_observed_and_drawn_at_the_share_of_its_area_that_flies_until_it_clears():
    # what a viewer draws (markers.py: the canopy at the root of its inflated share) is the model's
    # own area: the twisted canopy flies 0.7 of it until kicked out, a hung slider holds it at 0.4
    twisted, _ = observe(malfunction("line_twists"), until_s=40.0)
    under_twists = [o.inflated_share for o in twisted if o.malfunction == "line_twists" and o.phase == "flying"]
    assert under_twists and set(under_twists) == {LINE_TWISTS_AREA_FRACTION}
    kicked_out = [o for o in twisted if o.phase == "flying" and o.malfunction == "none"]
    assert kicked_out and all(o.inflated_share == 1.0 for o in kicked_out)
    hung, _ = observe(malfunction("slider_hang_up"), until_s=40.0)
    assert hung[-1].phase == "deploying" and hung[-1].inflated_share == SLIDER_HANG_UP_AREA_FRACTION


def test_a_line_over_spins_the_canopy_for_good_faster_and_lower_than_the_hardest_toggle_turn():
    # A cutaway malfunction must be clearly worse than anything the toggles can do; the USPA's
    # account of spinning malfunctions gives losses of up to 300 ft (91 m) a revolution (the line-over's
    # lobe drag and area are a calibration to these, malfunctions.py).
    # (In its first seconds, before it tightens: the test above.)
    cols, _ = fly(malfunction("line_over", side="left"), until_s=70.0)
    rows = after_hand_over(cols, 2.0, 6.0)
    sink, turn_rate = -cols["vel_up_mps"][rows].mean(), heading_change_rad(cols, rows) / 4.0
    assert set(cols["malfunction"][rows]) == {"line_over"} and turn_rate > 0.0   # spinning to the left
    hardest, _ = fly(jump_scenario(toggles="[[0, 0, 0], [45, 0, 0], [45.5, 1, 0]]"), until_s=100.0)
    turning = after_hand_over(hardest, 40.0, 60.0)
    toggle_sink, toggle_rate = -hardest["vel_up_mps"][turning].mean(), heading_change_rad(hardest, turning) / 20.0
    assert toggle_rate > 0.2                                      # the full left toggle turn
    assert sink > 1.5 * toggle_sink and turn_rate > 1.5 * toggle_rate
    assert 30.0 < sink * 2 * math.pi / turn_rate < 91.0          # metres lost a revolution


def test_an_end_cell_closure_turns_the_canopy_toward_it_until_the_cell_reinflates(normal):
    cols, _ = fly(malfunction("end_cell_closure", side="left"), until_s=60.0)
    closed = after_hand_over(cols, 0.0, END_CELL_REINFLATION_S)
    assert heading_change_rad(cols, closed) > 0.3 and abs(heading_change_rad(normal, closed)) < 1e-6
    reopened = after_hand_over(cols, END_CELL_REINFLATION_S + 15.0, END_CELL_REINFLATION_S + 25.0)
    assert abs(heading_change_rad(cols, reopened)) < 0.05        # straight flight again
    assert set(cols["malfunction"][reopened]) == {"none"}


def test_a_brake_fire_turns_toward_the_stowed_brake_until_that_toggle_is_pulled_to_it():
    held, _ = fly(malfunction("brake_fire"), until_s=60.0)
    rows = after_hand_over(held, 5.0, 25.0)
    assert heading_change_rad(held, rows) < -1.0 and set(held["malfunction"][rows]) == {"brake_fire"}
    pull_s = held["t_s"][np.argmax(held["phase"] == "flying")] + 5.0
    fixed, _ = fly(jump_scenario("deploy_altitude_m: 1000, malfunction: {kind: brake_fire, side: right}",
                                 toggles=f"[[0, 0, 0], [{pull_s:.2f}, 0, 0],"
                                         f" [{pull_s + 0.5:.2f}, 0, {STOWED_BRAKE + 0.05}],"
                                         f" [{pull_s + 1:.2f}, 0, 0]]"), until_s=60.0)
    straight = after_hand_over(fixed, 20.0, 30.0)
    assert set(fixed["malfunction"][straight]) == {"none"} and abs(heading_change_rad(fixed, straight)) < 0.05


@pytest.mark.parametrize("kind, seed", [("line_over", 0), ("line_twists", 0), ("line_twists", SPINNING_TWISTS_SEED),
                                        ("end_cell_closure", 0), ("brake_fire", 0)])
def test_behaviour_a_malfunctioning_opening_hands_over_to_its_wing_with_no_load_step(kind, seed):
    # The opening blends into the wing the malfunction leaves (the share of its area that inflates,
    # the brakes it leaves stowed), so the wing model takes over from the load the opening ended on:
    # nothing in the physics steps there, and row to row the load factor moves by under 0.05 g (with
    # the blend into the whole canopy in symmetric brakes it stepped 0.135 g under a line-over and
    # 0.115 g under a brake fire).
    cols, _ = fly(malfunction(kind, seed=seed), until_s=40.0)
    rows = after_hand_over(cols, -1.0, 2.0)
    assert set(cols["phase"][rows]) == {"deploying", "flying"}
    assert np.abs(np.diff(cols["load_factor"][rows])).max() < 0.05


def test_a_slider_hang_up_falls_as_a_drag_body_at_several_times_the_hands_up_sink():
    cols, _ = fly(malfunction("slider_hang_up"), until_s=60.0)
    rows = after_line_stretch(cols, 5.0, 40.0)
    assert -cols["vel_up_mps"][rows].mean() > 3.0 * HANDS_UP_SINK_MPS
    assert cols["stall_fraction"][rows].min() == 1.0 and set(cols["malfunction"][rows]) == {"slider_hang_up"}


def test_a_pilot_chute_in_tow_slows_the_fall_to_the_closed_form_terminal_speed_and_the_aad_fires():
    # W = 1/2 rho V^2 (CdA_body + CdA_pilot_chute): the towed pilot chute only adds drag area.
    cols, events = fly(malfunction("pilot_chute_in_tow"))
    towing = cols["malfunction"] == "pilot_chute_in_tow"
    assert set(cols["canopy"][towing]) == {"none"} and set(cols["phase"][towing]) == {"deploying"}
    last = np.flatnonzero(towing)[-1]
    rho, mass = cols["rho_kgpm3"][last], 87.0  # jumper and the packed RA-1
    terminal = math.sqrt(2 * mass * 9.80665 / (rho * (0.45 + PILOT_CHUTE_IN_TOW_DRAG_AREA_M2)))
    assert -cols["vel_up_mps"][last] == pytest.approx(terminal, rel=0.01)
    assert -cols["vel_up_mps"][last] > AAD_DESCENT_MPS
    assert [kind for kind, *_ in events][:3] == ["jump_action", "malfunction", "aad_fired"]
    assert cols["canopy"][-1] == "reserve" and -cols["vel_up_mps"][-2] < 7.0


def test_cutaway_from_a_line_over_then_the_reserve_lands_below_7_mps():
    cols, events = fly(jump_scenario("deploy_altitude_m: 1000, malfunction: {kind: line_over, side: left}",
                                     events="events: [[30, cutaway], [32, deploy_reserve]]"))
    kinds = [kind for kind, *_ in events]
    assert kinds == ["jump_action", "malfunction", "jump_action", "jump_action", "touchdown"]
    released = np.argmax(cols["t_s"] > 30.0)
    assert cols["canopy"][released] == "none" and cols["phase"][released] == "freefall"
    phases = [p for i, p in enumerate(cols["phase"]) if i == 0 or p != cols["phase"][i - 1]]
    assert phases == ["freefall", "deploying", "flying", "freefall", "deploying", "flying", "landed"]
    assert cols["canopy"][-1] == "reserve" and set(cols["malfunction"][cols["canopy"] == "reserve"]) == {"none"}
    assert -cols["vel_up_mps"][-2] < 7.0


def test_the_cutaway_hands_the_payloads_own_velocity_back_to_freefall():
    # The jumper leaves with the payload's velocity v_cg + omega x r, not the c.g.'s.
    scenario = jump_scenario("deploy_altitude_m: 1000, malfunction: {kind: line_over, side: left}")
    session = Session(scenario, schedule=scenario.toggles)
    session.start()
    while session.frame.observation.t_s < 30.0:
        session.step()
    simulator = session.simulator
    x, r = simulator.main.x, simulator.mass_props.r_payload_from_cg_m
    c_b2n = dcm_body_to_ned(x[3:7])
    expected = c_b2n @ (x[7:10] + np.cross(x[10:13], r))
    assert np.linalg.norm(np.cross(x[10:13], r)) > 0.05  # the spin makes a difference (r is 0.45 m)
    assert session.take(JumpAction("cutaway")).taken
    np.testing.assert_allclose(simulator.velocity_ned_mps, expected, rtol=1e-12)
    np.testing.assert_allclose(simulator.position_ned_m, x[:3] + c_b2n @ r, rtol=1e-12)


def test_the_aad_fires_below_its_altitude_when_nobody_pulls_and_the_reserve_flies_well_above_the_ground():
    cols, events = fly(jump_scenario("aad_altitude_m: 225", altitude_m=1500))
    (fired,) = [(t, detail) for kind, t, detail in events if kind == "aad_fired"]
    i = int(np.searchsorted(cols["t_s"], fired[0]))
    assert 200.0 < cols["up_m"][i] < 225.0
    flying = np.flatnonzero((cols["canopy"] == "reserve") & (-cols["vel_up_mps"] < 10.0))[0]
    assert cols["up_m"][flying] > 100.0
    assert -cols["vel_up_mps"][-2] < 7.0


def test_no_aad_means_the_jumper_falls_to_the_ground():
    cols, events = fly(jump_scenario("aad_altitude_m: null", altitude_m=600))
    assert "aad_fired" not in [kind for kind, *_ in events] and set(cols["canopy"]) == {"none"}
    assert -cols["vel_up_mps"][-2] > 40.0


@pytest.mark.parametrize("events, refusal", [
    ("events: [[1, cutaway]]", "cutaway: the main is packed"),
    ("events: [[1, deploy], [3, deploy_reserve]]", "deploy reserve: the main is out"),
    ("events: [[1, deploy], [1.5, deploy]]", "deploy main: the main is already deploying"),
])
def test_actions_that_cannot_be_taken_are_refused_with_the_reason(events, refusal):
    _, taken = fly(jump_scenario("aad_altitude_m: null", events=events), until_s=5.0)
    refused = [detail for kind, _, detail in taken if kind == "jump_action_refused"]
    assert len(refused) == 1 and refused[0].startswith(refusal)


@pytest.mark.usefixtures("ros")
@pytest.mark.slow
def test_over_dds_the_services_fly_the_emergency_procedure_and_the_bag_resimulates_exactly(visualiser, tmp_path):
    visualiser.subscribe(String, "/phase", rh.LATCHED)

    def phases():
        return [m.data for _, m in visualiser.get("/phase")]
    with rh.running_node(params={"scenario": REPO / "test" / "data" / "emergency_jump.yaml", "real_time_factor": 2.0,
                                 "record": "true", "bag_dir": tmp_path}):
        visualiser.wait_for("/phase", predicate=lambda m: m.data == "freefall", timeout_s=60)
        refused = visualiser.call(Trigger, "/cutaway", Trigger.Request())
        assert not refused.success and "packed" in refused.message
        assert visualiser.call(Trigger, "/deploy", Trigger.Request()).success
        visualiser.wait_for("/phase", predicate=lambda m: m.data == "flying", timeout_s=30)
        refused = visualiser.call(Trigger, "/deploy_reserve", Trigger.Request())
        assert not refused.success and "cut it away first" in refused.message
        assert visualiser.call(Trigger, "/cutaway", Trigger.Request()).success
        visualiser.wait_for("/phase", count=2, predicate=lambda m: m.data == "freefall", timeout_s=30)
        assert visualiser.call(Trigger, "/deploy_reserve", Trigger.Request()).success
        visualiser.wait_for("/phase", count=2, predicate=lambda m: m.data == "flying", timeout_s=30)
    assert phases()[:6] == ["freefall", "deploying", "flying", "freefall", "deploying", "flying"]
    (bag,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    steps, diverged_at, detail = resimulate(bag)
    assert diverged_at is None, detail


def test_after_a_cutaway_the_jumper_falls_at_the_closed_form_terminal_speed_of_payload_and_packed_reserve():
    # The released main has gone: W = (m_payload + m_reserve) g = 1/2 rho V^2 CdA in air of one density
    # (60 s after the cutaway the approach to V_t, as exp(-2 g t / V_t), is below 1e-9).
    scenario = jump_scenario("deploy_altitude_m: 8000, aad_altitude_m: null, malfunction: {kind: line_over}",
                             events="events: [[40, cutaway]]", altitude_m=9000)
    session = Session(scenario, schedule=scenario.toggles)
    simulator = session.simulator
    simulator.environment.atmosphere_law = UNIFORM_SEA_LEVEL
    session.start()
    while session.frame.observation.t_s < 100.0:
        session.step()
    mass = scenario.payload_mass_kg + scenario.reserve_canopy.mass.canopy_mass_kg
    terminal = math.sqrt(2 * mass * 9.80665 / (SEA_LEVEL.rho_kgpm3 * scenario.jump.freefall_drag_area_m2))
    with_main = terminal * math.sqrt(simulator.main.mass_props.mass_kg / mass)
    vertical = session.frame.observation.velocity_ned_mps[2]
    assert session.frame.observation.phase == "freefall" and vertical == pytest.approx(terminal, rel=1e-7)
    assert with_main - vertical > 0.5  # not the speed of a jumper still carrying the main


def test_the_reserve_opens_with_its_own_payload_where_the_jumper_was():
    scenario = jump_scenario("malfunction: {kind: line_over}", events="events: [[22, cutaway], [23, deploy_reserve]]")
    session = Session(scenario, schedule=scenario.toggles)
    session.start()
    while session.frame.observation.canopy != "reserve":
        session.step()
    x, simulator = session.frame.observation.x, session.simulator
    payload = x[0:3] + dcm_body_to_ned(x[3:7]) @ simulator.reserve.mass_props.r_payload_from_cg_m
    np.testing.assert_allclose(payload, simulator.position_ned_m, atol=1e-9)
    assert not np.allclose(simulator.reserve.mass_props.r_payload_from_cg_m,
                           simulator.main.mass_props.r_payload_from_cg_m)
