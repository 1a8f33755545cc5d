"""NED/FRD (model) to ENU/FLU (REP-103) conversions.

World: ENU = (east, north, up) from NED = (north, east, down).
Body:  FLU = (forward, left, up) from FRD = (forward, right, down).
Attitude: q_flu2enu = q_ned2enu (x) q_frd2ned (x) q_flu2frd, the composition MAVROS and PX4
use (REP-147 notes), with q_ned2enu a half turn about (1, 1, 0)/sqrt(2) and q_flu2frd a half
turn about x. Yaw in ENU is 0 facing east and grows counter-clockwise: yaw_enu = pi/2 - heading.
"""
import math
from dataclasses import dataclass

import numpy as np

from .model.observation import ROW_V_AIR, ROW_VELOCITY_NED, ROW_WIND, ROW_X
from .model.rotation import euler_from_quaternion, quaternion_multiply
from .model.state import OMEGA, POSITION, QUATERNION, VELOCITY

__all__ = ["EnuState", "enu_state", "enu_states", "euler_from_quaternion", "frd_to_flu", "ned_to_enu", "q_flu_to_enu"]

SQRT_HALF = math.sqrt(0.5)
Q_NED_TO_ENU = np.array([0.0, SQRT_HALF, SQRT_HALF, 0.0])
Q_FLU_TO_FRD = np.array([0.0, 1.0, 0.0, 0.0])


def ned_to_enu(v_ned):
    """World vectors (..., 3) from NED to ENU."""
    v = np.asarray(v_ned, dtype=float)
    return np.stack((v[..., 1], v[..., 0], -v[..., 2]), axis=-1)


def frd_to_flu(v_frd):
    """Body vectors (..., 3) from FRD to FLU."""
    v = np.asarray(v_frd, dtype=float)
    return np.stack((v[..., 0], -v[..., 1], -v[..., 2]), axis=-1)


def q_flu_to_enu(q_b2n):
    """Attitudes (..., 4) of the FLU body in the ENU world (w, x, y, z), from the model's q_b2n."""
    q = quaternion_multiply(quaternion_multiply(Q_NED_TO_ENU, q_b2n), Q_FLU_TO_FRD)
    return np.where(q[..., :1] >= 0.0, q, -q)  # one sign for the same rotation, so outputs compare


def q_b2n_from_flu_enu(q_flu2enu):
    """The model's q_b2n (FRD body -> NED) of an FLU-in-ENU attitude (w, x, y, z): q_flu_to_enu undone."""
    conjugate = np.array([1.0, -1.0, -1.0, -1.0])
    return quaternion_multiply(quaternion_multiply(conjugate * Q_NED_TO_ENU, q_flu2enu), conjugate * Q_FLU_TO_FRD)


@dataclass(frozen=True)
class EnuState:
    """Observations in REP-103 frames, as every ROS topic and the CSV carry them: one (vectors
    (3,), angles floats) or many (a leading axis on each).

    position_enu_m is relative to ``origin_enu_m`` (the map frame origin).
    """

    t_s: float
    position_enu_m: np.ndarray
    q_flu2enu: np.ndarray
    roll_rad: float
    pitch_rad: float
    yaw_rad: float
    velocity_enu_mps: np.ndarray      # ground-relative, world frame
    velocity_flu_mps: np.ndarray      # ground-relative, body frame
    omega_flu_radps: np.ndarray
    v_air_flu_mps: np.ndarray         # air-relative velocity of the c.g., body frame
    wind_enu_mps: np.ndarray


def enu_states(t_s, rows, origin_enu_m=(0.0, 0.0, 0.0)):
    """EnuState of steps' rows (model.observation ROW_*), shape (..., ROW_WIDTH), at run times t_s."""
    x = rows[..., ROW_X]
    q_enu = q_flu_to_enu(x[..., QUATERNION])
    # REP-103 Euler angles: roll about x-forward, pitch about y-left, yaw about z-up, from the
    # same 3-2-1 extraction applied to the ENU/FLU quaternion.
    roll, pitch, yaw = euler_from_quaternion(q_enu)
    return EnuState(
        t_s=t_s,
        position_enu_m=ned_to_enu(x[..., POSITION]) - np.asarray(origin_enu_m, float),
        q_flu2enu=q_enu,
        roll_rad=roll, pitch_rad=pitch, yaw_rad=yaw,
        velocity_enu_mps=ned_to_enu(rows[..., ROW_VELOCITY_NED]),
        velocity_flu_mps=frd_to_flu(x[..., VELOCITY]),
        omega_flu_radps=frd_to_flu(x[..., OMEGA]),
        v_air_flu_mps=frd_to_flu(rows[..., ROW_V_AIR]),
        wind_enu_mps=ned_to_enu(rows[..., ROW_WIND]),
    )


def enu_state(observation, origin_enu_m=(0.0, 0.0, 0.0)):
    """EnuState of one model Observation (parafoil_sim_ros.model.observation.Observation)."""
    return enu_states(observation.t_s, observation.row(), origin_enu_m)
