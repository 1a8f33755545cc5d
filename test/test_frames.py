"""parafoil_sim_ros.core.frames: NED/FRD model state to REP-103 ENU/FLU."""
import math

import numpy as np
import pytest

from parafoil_sim_ros.core.frames import enu_state, ned_to_enu, q_flu_to_enu
from parafoil_sim_ros.model.physics.rotation import dcm_body_to_ned, quaternion_from_euler
from parafoil_sim_ros.model.executive.simulator import ParafoilSimulator


def rotate(q, v):
    """Rotate v by the unit quaternion q (w, x, y, z): the same DCM formula, any frame pair."""
    return dcm_body_to_ned(q) @ v


@pytest.mark.parametrize("heading_deg, yaw_enu_deg", [(0, 90), (90, 0), (180, -90), (270, 180), (45, 45)])
def test_compass_heading_maps_to_rep103_yaw(ra1, heading_deg, yaw_enu_deg):
    sim = ParafoilSimulator(ra1, 80.0, altitude_m=300.0, heading_rad=math.radians(heading_deg))
    s = enu_state(sim.observation)
    assert math.remainder(s.yaw_rad - math.radians(yaw_enu_deg), 2 * math.pi) == pytest.approx(0.0, abs=1e-9)


def test_enu_velocity_is_the_flu_velocity_rotated_by_the_published_orientation(ra1):
    sim = ParafoilSimulator(ra1, 80.0, altitude_m=300.0, heading_rad=0.7)
    for _ in range(300):
        o = sim.step(0.1, 0.6)
    s = enu_state(o)
    np.testing.assert_allclose(rotate(s.q_flu2enu, s.velocity_flu_mps), s.velocity_enu_mps, atol=1e-12)
    # a canopy flying: body x forward is along the ground track, up is up; the point is the jumper's,
    # below the system's c.g. along the lines, moving with it plus omega x r (frames.EnuState)
    c_b2n = dcm_body_to_ned(o.x[3:7])
    r = sim.mass_props.r_payload_from_cg_m
    np.testing.assert_allclose(s.position_enu_m, ned_to_enu(o.x[0:3] + c_b2n @ r), atol=1e-9)
    assert s.position_enu_m[2] < -o.x[2] - 0.9 * np.linalg.norm(r)
    np.testing.assert_allclose(s.velocity_enu_mps, ned_to_enu(c_b2n @ (o.x[7:10] + np.cross(o.x[10:13], r))),
                               atol=1e-12)


def test_level_attitudes_map_as_rep103_says():
    # nose north, level: FLU x points north = ENU y; FLU y (left) points west = -ENU x
    q = q_flu_to_enu(quaternion_from_euler(0.0, 0.0, 0.0))
    np.testing.assert_allclose(rotate(q, [1, 0, 0]), [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(rotate(q, [0, 1, 0]), [-1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(rotate(q, [0, 0, 1]), [0, 0, 1], atol=1e-12)
    # nose-up pitch in FRD (positive) is negative pitch about FLU's left axis
    q = q_flu_to_enu(quaternion_from_euler(0.0, 0.2, math.pi / 2))
    assert rotate(q, [1, 0, 0])[2] == pytest.approx(math.sin(0.2))
