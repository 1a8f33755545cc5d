"""A frame's messages (node/frame_outputs.py), formed without a node: what goes out every frame, what
only on change, at a run's start, at touchdown and at the markers' period, over a whole short jump."""
import json

import pytest

from conftest import REPO
from msg_adapters.markers import MARKER_PERIOD_S, SceneMarkers
from parafoil_sim_ros.core.frames import canopy_offset_flu
from parafoil_sim_ros.core.session import Session
from parafoil_sim_ros.model.files.scenario import load_scenario
from parafoil_sim_ros.node.frame_outputs import LATCHED_WORDS, FrameOutputs

EVERY_FRAME = ["pose", "twist", "odom", "air_data/velocity", "air_data/wind", "air_data/static_pressure",
               "air_data/temperature", "toggles/applied", "/tf"]


@pytest.fixture(scope="module")
def jump_out(tmp_path_factory):
    """[(frame, [(topic, message)])] of every frame of a short jump (test/data/short_jump.yaml from 500 m,
    the pull at 350 m), start to one second after touchdown."""
    text = (REPO / "test" / "data" / "short_jump.yaml").read_text()
    for old, new in (("altitude_m: 1200", "altitude_m: 500"), ("deploy_altitude_m: 1000", "deploy_altitude_m: 350"),
                     ("../../config/", f"{REPO / 'config'}/")):
        text = text.replace(old, new)
    low = tmp_path_factory.mktemp("scenarios") / "low_jump.yaml"
    low.write_text(text)
    scenario = load_scenario(low)
    session = Session(scenario, schedule=scenario.toggles)
    canopies = {"main": (scenario.canopy, canopy_offset_flu(session.simulator.mass_props)),
                "reserve": (scenario.reserve_canopy, canopy_offset_flu(session.simulator.reserve.mass_props))}
    outputs = FrameOutputs(SceneMarkers(canopies), publish_clock=True, target_in_map=None)
    frames = [session.start()]
    while not session.run_complete:
        frames.append(session.step())
    return session, [(frame, outputs.messages(frame, session.origin_enu_m, session.landing)) for frame in frames]


def topics(messages):
    return [topic for topic, _ in messages]


def test_every_frame_carries_the_clock_first_then_the_state_and_tf(jump_out):
    _, out = jump_out
    for frame, messages in out:
        assert topics(messages)[:10] == ["/clock", *EVERY_FRAME]
        clock = messages[0][1].clock
        assert clock.sec * 10**9 + clock.nanosec == frame.clock_ns


def test_the_latched_words_go_out_at_the_start_and_on_each_change_only(jump_out):
    _, out = jump_out
    assert {"phase", "canopy", "malfunction"} <= set(topics(out[0][1]))
    phases = [frame.phase for frame, _ in out]
    sent = [message.data for frame, messages in out for topic, message in messages if topic == "phase"]
    changes = [p for i, p in enumerate(phases) if i == 0 or p != phases[i - 1]]
    assert sent == changes == ["freefall", "deploying", "flying", "landed"]
    for word in LATCHED_WORDS:
        assert sum(topic == word for _, messages in out for topic in topics(messages)) <= len(changes)


def test_the_landing_report_goes_out_once_at_touchdown_as_the_sessions_report(jump_out):
    session, out = jump_out
    landings = [(frame, message) for frame, messages in out for topic, message in messages if topic == "landing"]
    assert len(landings) == 1
    frame, message = landings[0]
    assert any(event.kind == "touchdown" for event in frame.events)
    assert json.loads(message.data) == json.loads(session.landing.to_json())


def test_markers_go_out_at_the_start_and_every_marker_period_of_sim_time(jump_out):
    _, out = jump_out
    stamps = [frame.clock_ns for frame, messages in out if "markers" in topics(messages)]
    assert stamps[0] == out[0][0].clock_ns
    gaps_s = {round((b - a) * 1e-9, 6) for a, b in zip(stamps, stamps[1:])}
    assert gaps_s == {MARKER_PERIOD_S}
