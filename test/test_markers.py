"""The scene markers over DDS: every part present and placed where the state says or the scenario puts it
(msg_adapters/markers.py), at 10 Hz of sim time; and a replayed bag draws them again."""
import json
import math

import numpy as np
import pytest
from geometry_msgs.msg import Vector3Stamped
from std_msgs.msg import String
from nav_msgs.msg import Odometry
from visualization_msgs.msg import MarkerArray

import ros_harness as rh
from msg_adapters.state import rotate, stamp_ns
from parafoil_sim_ros.model import build_simulator
from parafoil_sim_ros.model.files.canopy import mass_parameters
from parafoil_sim_ros.model.physics.mass_properties import system_mass_properties

PARTS = {"canopy", "lines", "payload", "trail", "ground", "wind", "target", "pattern"}


def xyz(p):
    return np.array([p.x, p.y, p.z])


def quaternion(q):
    return np.array([q.w, q.x, q.y, q.z])


def test_markers_show_the_canopy_lines_payload_trail_ground_and_wind_where_the_state_is(visualiser, ra1):
    for msg_type, topic in ((MarkerArray, "/markers"), (Odometry, "/odom"), (Vector3Stamped, "/air_data/wind")):
        visualiser.subscribe(msg_type, topic)
    visualiser.subscribe(String, "/pattern", rh.LATCHED)
    with rh.running_node():
        arrays = visualiser.wait_for("/markers", 25)
        plan = json.loads(visualiser.wait_for("/pattern", 1)[0].data)
    odom = {stamp_ns(m.header.stamp): m for _, m in visualiser.get("/odom")}
    wind = {stamp_ns(m.header.stamp): m for _, m in visualiser.get("/air_data/wind")}
    stamps = [stamp_ns(a.markers[0].header.stamp) for a in arrays]
    assert set(np.diff(stamps[1:])) == {100_000_000}  # 10 Hz of sim time
    props = system_mass_properties(mass_parameters(ra1), 80.0)
    # odom's pose is the jumper's (the payload's c.g.): the canopy is above it along the lines
    r_canopy_flu = (props.r_canopy_from_cg_m - props.r_payload_from_cg_m) * [1, -1, -1]
    checked = 0
    for array in arrays[1:]:
        t = stamp_ns(array.markers[0].header.stamp)
        if t not in odom or t not in wind:
            continue
        parts = {m.ns: m for m in array.markers}
        assert set(parts) == PARTS
        # what moves with the jumper is in base_link, placed by a viewer through /tf when it draws
        body = {"canopy", "lines", "payload", "wind"}
        assert all((m.header.frame_id, m.frame_locked) == (("base_link", True) if m.ns in body else ("map", False))
                   for m in array.markers)
        pose = odom[t].pose.pose  # /tf's map -> base_link at the markers' stamp is odom's pose
        position, q = xyz(pose.position), quaternion(pose.orientation)

        def in_map(p, position=position, q=q):
            return position + rotate(q, xyz(p))
        canopy_at = position + rotate(q, r_canopy_flu)
        np.testing.assert_allclose(in_map(parts["canopy"].pose.position), canopy_at, atol=1e-9)
        np.testing.assert_allclose(quaternion(parts["canopy"].pose.orientation), [1, 0, 0, 0], atol=1e-12)
        np.testing.assert_allclose(in_map(parts["payload"].pose.position), position, atol=1e-9)
        assert canopy_at[2] - position[2] > 5.0  # canopy above
        wing_y = [p.y for p in parts["canopy"].points]
        assert max(wing_y) - min(wing_y) == pytest.approx(ra1.geometry.span_m, rel=1e-9)  # sized from the file
        lines = [in_map(p) for p in parts["lines"].points]  # the jumper's FLU axes
        assert len(lines) == 28  # two risers; twelve lines, from them to both edges at six stations
        payload_top = position[2] + 0.5 * parts["payload"].scale.z
        riser_tops = lines[1], lines[3]
        assert all(top[2] > payload_top for top in riser_tops)  # the lines meet the risers above the head
        assert all(any(np.allclose(start, top) for top in riser_tops) for start in lines[4::2])
        np.testing.assert_allclose(xyz(parts["trail"].points[-1]), position, atol=1e-9)
        arrow = [in_map(p) for p in parts["wind"].points]
        np.testing.assert_allclose(arrow[0], canopy_at, atol=1e-9)
        np.testing.assert_allclose(arrow[1] - arrow[0], xyz(wind[t].vector), atol=1e-9)
        # the ground under the jumper, reaching 4.5 km or more from it on every side
        ground = parts["ground"]
        assert ground.pose.position.z < 0.0 < position[2]
        reach = 0.5 * xyz(ground.scale)[:2] - abs(position[:2] - xyz(ground.pose.position)[:2])
        assert min(reach) >= 4500.0, reach
        # the default scenario's target (500, 500) with radius 5, in the map frame below the exit
        np.testing.assert_allclose(xyz(parts["target"].pose.position)[:2], [500.0, 500.0], atol=1e-9)
        assert parts["target"].scale.x == parts["target"].scale.y == pytest.approx(10.0)
        # the planned pattern (the pattern topic's, world ENU; the map's origin is the start, 0, 0):
        # downwind, base and final checkpoints at their heights, then the target on the ground
        drawn = [xyz(p) for p in parts["pattern"].points]
        planned = [(c["east_m"], c["north_m"], c["height_m"]) for c in plan["checkpoints"]]
        np.testing.assert_allclose(drawn, [*planned, (500.0, 500.0, 0.0)], atol=1e-9)
        checked += 1
    assert checked >= 10
    trail = [xyz(p) for p in arrays[-1].markers[3].points]
    assert len(trail) > 3 and trail[0][2] > trail[-1][2]  # the path so far, descending
    assert math.isfinite(sum(p.sum() for p in trail))


def test_an_opening_canopy_is_drawn_at_the_root_of_its_inflated_share_with_its_lines_meeting_it():
    # area grows as size squared: a canopy a quarter inflated is drawn at half its size about its
    # centre, and each line ends on the drawn canopy's edge
    from msg_adapters.markers import SceneMarkers
    from parafoil_sim_ros.common.paths import resolve_config_path
    from parafoil_sim_ros.core.frames import canopy_offset_flu, enu_state
    from parafoil_sim_ros.model.files.scenario import load_scenario
    scenario = load_scenario(resolve_config_path("scenarios/default.yaml"))
    simulator = build_simulator(scenario)
    scene = SceneMarkers({"main": (scenario.canopy, canopy_offset_flu(simulator.mass_props))})
    enu = enu_state(simulator.observation)
    full, quarter = (scene.markers(enu, 0, inflated_share=share) for share in (1.0, 0.25))
    parts = {m.ns: m for m in full.markers}
    opening = {m.ns: m for m in quarter.markers}
    # the points themselves scaled (Foxglove draws a triangle list without its marker's scale)
    assert (parts["canopy"].scale.x, opening["canopy"].scale.x) == (1.0, 1.0)
    np.testing.assert_allclose([xyz(p) for p in opening["canopy"].points],
                               [0.5 * xyz(p) for p in parts["canopy"].points], atol=1e-12)
    assert opening["canopy"].pose == parts["canopy"].pose
    shape = scene.shapes["main"]
    for full_end, opening_end in zip(parts["lines"].points[5::2], opening["lines"].points[5::2]):
        full_xyz = np.array([full_end.x, full_end.y, full_end.z]) - shape.r_canopy_flu
        opening_xyz = np.array([opening_end.x, opening_end.y, opening_end.z]) - shape.r_canopy_flu
        assert np.allclose(opening_xyz, 0.5 * full_xyz)
    assert opening["lines"].points[:4] == parts["lines"].points[:4]  # the risers as they were
    assert opening["lines"].points[4::2] == parts["lines"].points[4::2]  # the lines still from their tops
