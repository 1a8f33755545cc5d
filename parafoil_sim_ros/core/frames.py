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

from ..model import (OMEGA, POSITION, QUATERNION, ROW_JUMPER_FROM_CG, ROW_VELOCITY_NED, ROW_V_AIR, ROW_WIND, VELOCITY,
                     Field, Layout, compiled)
from ..model import (add, cross, dcm_rows, euler_angles, euler_from_quaternion, matvec, quaternion_multiply,
                     quaternion_product)

__all__ = ["EnuState", "enu_state", "enu_states", "euler_from_quaternion", "frd_to_flu", "ned_to_enu",
           "canopy_offset_flu", "q_flu_to_enu"]

SQRT_HALF = math.sqrt(0.5)
Q_NED_TO_ENU = np.array([0.0, SQRT_HALF, SQRT_HALF, 0.0])
Q_FLU_TO_FRD = np.array([0.0, 1.0, 0.0, 0.0])


@compiled
def _ned_to_enu(v_ned):
    return np.array([v_ned[1], v_ned[0], -v_ned[2]])


@compiled
def _frd_to_flu(v_frd):
    return np.array([v_frd[0], -v_frd[1], -v_frd[2]])


@compiled
def _q_flu_to_enu(q_b2n):
    q = quaternion_product(quaternion_product(Q_NED_TO_ENU, q_b2n), Q_FLU_TO_FRD)
    return q if q[0] >= 0.0 else -q  # one sign for the same rotation, so outputs compare


def ned_to_enu(v_ned):
    """A world vector, shape (3,), from NED to ENU."""
    return _ned_to_enu(np.asarray(v_ned, dtype=float))


def frd_to_flu(v_frd):
    """A body vector, shape (3,), from FRD to FLU."""
    return _frd_to_flu(np.asarray(v_frd, dtype=float))


def q_flu_to_enu(q_b2n):
    """Attitude of the FLU body in the ENU world (w, x, y, z), from the model's q_b2n."""
    return _q_flu_to_enu(np.asarray(q_b2n, dtype=float))


def canopy_offset_flu(mass_props):
    """The canopy centre's offset from the jumper (the payload's c.g., the point every output reports)
    in the body's FLU axes [m], of a model MassProperties (whose offsets are FRD, from the system's c.g.)."""
    return frd_to_flu(mass_props.r_canopy_from_cg_m - mass_props.r_payload_from_cg_m)


def q_b2n_from_flu_enu(q_flu2enu):
    """The model's q_b2n (FRD body -> NED) of an FLU-in-ENU attitude (w, x, y, z): q_flu_to_enu undone."""
    conjugate = np.array([1.0, -1.0, -1.0, -1.0])
    return quaternion_multiply(quaternion_multiply(conjugate * Q_NED_TO_ENU, q_flu2enu), conjugate * Q_FLU_TO_FRD)


@dataclass(frozen=True)
class EnuState:
    """Observations in REP-103 frames, as every ROS topic and the CSV carry them: one (vectors
    (3,), angles floats) or many (enu_states: a leading axis on each).

    Position and velocity are the jumper's (the payload's c.g.: base_link), the one point that exists
    in every phase and is continuous across them; under a canopy the system's c.g. is above it
    (model/physics/mass_properties.py). position_enu_m is relative to ``origin_enu_m`` (the map frame origin).
    """

    t_s: float
    position_enu_m: np.ndarray
    q_flu2enu: np.ndarray
    roll_rad: float
    pitch_rad: float
    yaw_rad: float
    velocity_enu_mps: np.ndarray      # the jumper's, ground-relative, world frame
    velocity_flu_mps: np.ndarray      # the jumper's, ground-relative, body frame
    omega_flu_radps: np.ndarray
    v_air_flu_mps: np.ndarray         # air-relative velocity of the c.g., body frame
    wind_enu_mps: np.ndarray


# Columns of enu_table, named as EnuState's fields after t_s.
ENU = Layout(
    Field("position_enu_m", 3, "m", "ENU", "the jumper's, from the map origin"),
    Field("q_flu2enu", 4, "-", "FLU->ENU"),
    Field("roll_rad", 1, "rad", "FLU->ENU"), Field("pitch_rad", 1, "rad", "FLU->ENU"),
    Field("yaw_rad", 1, "rad", "FLU->ENU"),
    Field("velocity_enu_mps", 3, "m/s", "ENU", "the jumper's over the ground"),
    Field("velocity_flu_mps", 3, "m/s", "FLU", "the jumper's over the ground"),
    Field("omega_flu_radps", 3, "rad/s", "FLU"),
    Field("v_air_flu_mps", 3, "m/s", "FLU", "the c.g.'s relative to the air"),
    Field("wind_enu_mps", 3, "m/s", "ENU"),
)
ENU_POSITION, ENU_Q, ENU_ROLL, ENU_PITCH = ENU["position_enu_m"], ENU["q_flu2enu"], ENU["roll_rad"], ENU["pitch_rad"]
ENU_YAW, ENU_VELOCITY, ENU_VELOCITY_FLU = ENU["yaw_rad"], ENU["velocity_enu_mps"], ENU["velocity_flu_mps"]
ENU_OMEGA, ENU_V_AIR, ENU_WIND = ENU["omega_flu_radps"], ENU["v_air_flu_mps"], ENU["wind_enu_mps"]
ENU_WIDTH = ENU.width
ENU_FIELDS = tuple(ENU[name] for name in ENU.names())  # in EnuState's order after t_s


@compiled
def enu_table(rows, origin_enu_m):
    """Steps' rows (model/executive/observation.py ROW_*, shape (n, ROW_WIDTH)) in REP-103 frames, (n, ENU_WIDTH):
    the jumper's position and velocity (EnuState), r = ROW_JUMPER_FROM_CG from the c.g.: p + C r and
    v + omega x r."""
    table = np.empty((rows.shape[0], ENU_WIDTH))
    for i in range(rows.shape[0]):
        row, out = rows[i], table[i]
        c_b2n = dcm_rows(row[QUATERNION])
        r = row[ROW_JUMPER_FROM_CG]
        swing_frd = cross(row[OMEGA], r)             # omega x r, body FRD
        q_enu = _q_flu_to_enu(row[QUATERNION])
        out[ENU_POSITION] = _ned_to_enu(np.array(add(row[POSITION], matvec(c_b2n, r)))) - origin_enu_m
        out[ENU_Q] = q_enu
        # REP-103 Euler angles: roll about x-forward, pitch about y-left, yaw about z-up, from the
        # same 3-2-1 extraction applied to the ENU/FLU quaternion.
        out[ENU_ROLL], out[ENU_PITCH], out[ENU_YAW] = euler_angles(q_enu)
        out[ENU_VELOCITY] = _ned_to_enu(np.array(add(row[ROW_VELOCITY_NED], matvec(c_b2n, swing_frd))))
        out[ENU_VELOCITY_FLU] = _frd_to_flu(np.array(add(row[VELOCITY], swing_frd)))
        out[ENU_OMEGA] = _frd_to_flu(row[OMEGA])
        out[ENU_V_AIR] = _frd_to_flu(row[ROW_V_AIR])
        out[ENU_WIND] = _ned_to_enu(row[ROW_WIND])
    return table


def enu_states(t_s, rows, origin_enu_m=(0.0, 0.0, 0.0)):
    """EnuState of steps' rows (model/executive/observation.py ROW_*), shape (n, ROW_WIDTH), at run times t_s
    (each field with a leading axis of n)."""
    table = enu_table(rows, np.asarray(origin_enu_m, dtype=float))
    return EnuState(t_s, *[table[:, at] for at in ENU_FIELDS])


def enu_state(observation, origin_enu_m=(0.0, 0.0, 0.0)):
    """EnuState of one model Observation (model/executive/observation.py)."""
    out = enu_table(observation.row()[None, :], np.asarray(origin_enu_m, dtype=float))[0]
    values = out.tolist()  # a float of each scalar at once; the vectors as arrays
    return EnuState(observation.t_s, *[out[at] if isinstance(at, slice) else values[at] for at in ENU_FIELDS])
