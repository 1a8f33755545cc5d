"""msg_adapters: the ROS 2 messages of plain data, without the model (imports nothing of parafoil_sim_ros).

Each check runs in a fresh interpreter that imports msg_adapters alone, so a stray import of the
model (or of anything that imports it) shows in its sys.modules.
"""
import ast
import json
import subprocess
import sys

import pytest

from conftest import REPO

ADAPTERS = REPO / "msg_adapters"

# Plain data only: a state of a jumper facing north (FLU -> ENU a quarter turn about up), moving
# forward at 10 m/s and sinking at 2 m/s, under a canopy 7 m above the c.g.; no model objects.
SCRIPT = r'''
import json, math, sys
from types import SimpleNamespace
import numpy as np
from geometry_msgs.msg import PoseStamped
from rclpy.serialization import deserialize_message
from msg_adapters.cdr import to_cdr
from msg_adapters.markers import SceneMarkers
from msg_adapters.state import StateMessages, compass_heading_deg, ground_velocity_enu, rotate, stamp, stamp_ns

half = math.sqrt(0.5)
enu = SimpleNamespace(position_enu_m=np.array([5.0, -3.0, 1200.0]), q_flu2enu=np.array([half, 0.0, 0.0, half]),
                      velocity_flu_mps=np.array([10.0, 0.0, -2.0]), omega_flu_radps=np.array([0.0, 0.0, 0.1]),
                      v_air_flu_mps=np.array([11.0, 0.5, -2.0]), wind_enu_mps=np.array([1.0, 0.0, 0.0]))
air = SimpleNamespace(pressure_pa=87000.0, temperature_k=280.0, toggles=SimpleNamespace(left=0.25, right=0.5))
m = StateMessages(enu, air, 1_500_000_001)
canopy = SimpleNamespace(canopy_type="ram_air", payload=None,
                         geometry=SimpleNamespace(span_m=6.0, chord_m=2.5, arc_height_m=1.0))
scene = SceneMarkers({"main": (canopy, (0.0, 0.0, 7.0))})
parts = {p.ns: p for p in scene.markers(enu, 1_500_000_001).markers}
pose_back = deserialize_message(to_cdr(m.pose), PoseStamped)
print(json.dumps({
    "loaded": sorted(name for name in sys.modules if name.split(".")[0] in ("parafoil_sim_ros", "numba")),
    "stamp": [m.pose.header.stamp.sec, m.pose.header.stamp.nanosec, stamp_ns(stamp(1_500_000_001))],
    "frames": [m.pose.header.frame_id, m.twist.header.frame_id, m.odom.child_frame_id, m.wind.header.frame_id,
               m.transform.child_frame_id, parts["canopy"].header.frame_id, parts["ground"].header.frame_id],
    "frame_locked": {ns: p.frame_locked for ns, p in parts.items()},
    "ground_velocity_enu": list(ground_velocity_enu(m.odom)),
    "heading_deg": compass_heading_deg(math.pi / 2),
    "temperature_c": m.temperature.temperature, "toggles": list(m.toggles.axes),
    "canopy_at": [parts["canopy"].pose.position.x, parts["canopy"].pose.position.y, parts["canopy"].pose.position.z],
    "line_points": len(parts["lines"].points), "rotate_x": list(rotate(enu.q_flu2enu, np.array([1.0, 0.0, 0.0]))),
    "cdr_pose": [pose_back.pose.position.z, pose_back.header.frame_id],
}))
'''


@pytest.fixture(scope="module")
def adapters_run():
    """SCRIPT's figures, from one interpreter shared by this module's tests."""
    result = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=60, cwd=REPO)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def test_no_msg_adapters_module_imports_parafoil_sim_ros():
    imported = {}
    for path in sorted(ADAPTERS.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([node.module or ""] if isinstance(node, ast.ImportFrom) and node.level == 0 else
                     [a.name for a in node.names] if isinstance(node, ast.Import) else [])
            imported[path.name] = imported.get(path.name, set()) | {n.split(".")[0] for n in names}
            assert not (isinstance(node, ast.ImportFrom) and node.level > 1), f"{path.name} imports above its package"
    assert len(imported) >= 4  # __init__, state, markers, cdr
    assert not [name for name, roots in imported.items() if "parafoil_sim_ros" in roots]


def test_the_adapters_build_every_message_without_the_model_loaded(adapters_run):
    out = adapters_run
    assert out["loaded"] == []  # neither the package nor numba (which only the model compiles with)
    assert out["stamp"] == [1, 500_000_001, 1_500_000_001]
    assert out["frames"] == ["map", "base_link", "base_link", "map", "base_link", "base_link", "map"]
    # what moves with the jumper is placed through /tf when drawn; the rest stays in the map
    assert out["frame_locked"] == {"canopy": True, "lines": True, "payload": True, "wind": True,
                                   "trail": False, "ground": False}
    assert out["cdr_pose"] == [1200.0, "map"]  # the one-time CDR bytes read back by rclpy's deserializer


def test_the_adapters_rotate_by_the_closed_form_of_a_quarter_turn_about_up(adapters_run):
    # FLU -> ENU a quarter turn about z: forward is north, left is west; a compass reads 0 for north
    out = adapters_run
    assert all(abs(a - b) < 1e-12 for a, b in zip(out["rotate_x"], [0.0, 1.0, 0.0]))
    assert all(abs(a - b) < 1e-12 for a, b in zip(out["ground_velocity_enu"], [0.0, 10.0, -2.0]))
    assert out["heading_deg"] == 0.0
    assert out["canopy_at"] == [0.0, 0.0, 7.0]  # in base_link: the offset the canopy's shape was given
    assert out["temperature_c"] == 280.0 - 273.15 and out["toggles"] == [0.25, 0.5]
    assert out["line_points"] == 28  # 4 riser points and 24 line points, as for a model canopy
