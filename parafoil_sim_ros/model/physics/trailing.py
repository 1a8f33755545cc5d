"""The attitude of the phases flown as a point mass: freefall and a canopy's opening (jump.py,
opening.py).

Those phases have no rotational dynamics: their forces act at the c.g. and their path does not
depend on how the body is turned. Their attitude is what the outputs show (the jumper in a view,
the canopy above it, the pitch and roll columns) and what orients an opening canopy's carried air,
and it is made here: pitch and roll at the phase's heading follow a target, each off it by an offset
that decays with the time constant ATTITUDE_SETTLE_S,

    theta = theta_target + e,   de/dt = -e / tau,

taken exactly over a step. The targets are the phases' own: level in freefall (the jumper stable,
its body axes as under a canopy, z from the head to the feet), the lines along the relative wind
while a pilot chute pulls them out and while the canopy inflates (the canopy trailing above the
jumper), the wing's trim as its flow attaches. Where a phase starts with another target (the pull,
line stretch, a cutaway from a turning canopy, which leaves the jumper at the canopy's attitude) the
offset is formed from the attitude reached, so the attitude is continuous; within a phase it follows
its target with no lag, so an opening hands the wing model its trim as the flow attaches.

An attitude is carried as ATTITUDE_* (pitch, roll, their rates over the last step, their offsets and
the kind of target the offsets are from); its body rates (Euler rates at a fixed heading) are
reported with it, so a view that extrapolates the attitude turns it the way it goes.
"""
import math

import numpy as np

from ..compiled import compiled
from .layout import Field, Layout
from .rotation import dot

# A choice: about the time a stable jumper takes to turn to a new relative wind, and short beside
# a line stretch's 0.5-1 s, so a pull's attitude has reached the lines' before the canopy opens.
ATTITUDE_SETTLE_S = 0.25
ATTITUDE = Layout(
    Field("pitch", 1, "rad", "FRD->NED"), Field("roll", 1, "rad", "FRD->NED"),
    Field("pitch_rate", 1, "rad/s", "", "over the last step"), Field("roll_rate", 1, "rad/s"),
    Field("pitch_offset", 1, "rad", "", "from the target, decaying"), Field("roll_offset", 1, "rad"),
    Field("target", 1, "-", "", "the kind of target the offsets are from (TARGET_*)"),
)
ATTITUDE_PITCH, ATTITUDE_ROLL = ATTITUDE["pitch"], ATTITUDE["roll"]
ATTITUDE_PITCH_RATE, ATTITUDE_ROLL_RATE = ATTITUDE["pitch_rate"], ATTITUDE["roll_rate"]
ATTITUDE_PITCH_OFFSET, ATTITUDE_ROLL_OFFSET = ATTITUDE["pitch_offset"], ATTITUDE["roll_offset"]
ATTITUDE_TARGET = ATTITUDE["target"]
ATTITUDE_WIDTH = ATTITUDE.width
# Kinds of target (ATTITUDE_TARGET): none yet (the offsets are formed on the next step), level, the
# lines along the relative wind (a pilot chute pulling), an opening's.
TARGET_NONE, TARGET_LEVEL, TARGET_LINES, TARGET_OPENING = -1.0, 0.0, 1.0, 2.0


def attitude_at(pitch_rad, roll_rad):
    """An attitude (ATTITUDE_*) at these angles, not turning, its offsets to be formed from its next
    target."""
    attitude = np.zeros(ATTITUDE_WIDTH)
    attitude[ATTITUDE_PITCH], attitude[ATTITUDE_ROLL], attitude[ATTITUDE_TARGET] = pitch_rad, roll_rad, TARGET_NONE
    return attitude


@compiled
def path_angle_rad(v_air_ned, heading_rad):
    """Flight-path angle of the relative wind in the vertical plane of the heading (-pi/2: falling)."""
    along = v_air_ned[0] * math.cos(heading_rad) + v_air_ned[1] * math.sin(heading_rad)
    return math.atan2(-v_air_ned[2], along)


@compiled
def trailing_angles(v_air_ned, heading_rad, alpha_rad, roll_share):
    """(pitch, roll) [rad] at the heading of a body whose x axis is alpha_rad above the relative wind's
    path in the heading's vertical plane, rolled by roll_share of the relative wind's share across the
    heading (1: body z along the relative wind in 3-D, with alpha_rad pi/2; body z's share across the
    heading is -sin(roll) in 3-2-1 angles)."""
    speed = math.sqrt(dot(v_air_ned, v_air_ned))
    side = 0.0
    if speed > 1e-9:
        side = (-v_air_ned[0] * math.sin(heading_rad) + v_air_ned[1] * math.cos(heading_rad)) / speed
    return path_angle_rad(v_air_ned, heading_rad) + alpha_rad, -roll_share * math.asin(side)


@compiled
def lines_along_relative_wind(v_air_ned, heading_rad):
    """(pitch, roll) [rad] with body z, the lines from canopy to jumper, along the relative wind."""
    return trailing_angles(v_air_ned, heading_rad, 0.5 * math.pi, 1.0)


@compiled
def wrapped(angle_rad):
    """An angle in [-pi, pi): a difference of angles taken the shorter way round."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


@compiled
def settle(attitude, target_kind, target_pitch_rad, target_roll_rad, dt_s):
    """An attitude (ATTITUDE_*) dt_s on, in place, toward the target of this kind that the step ended
    at (module docstring): the offsets are formed first if they are from another kind; the rates are
    the step's mean."""
    new_kind = attitude[ATTITUDE_TARGET] != target_kind
    attitude[ATTITUDE_TARGET] = target_kind
    decay = math.exp(-dt_s / ATTITUDE_SETTLE_S)
    for angle, rate, offset, target in ((ATTITUDE_PITCH, ATTITUDE_PITCH_RATE, ATTITUDE_PITCH_OFFSET, target_pitch_rad),
                                        (ATTITUDE_ROLL, ATTITUDE_ROLL_RATE, ATTITUDE_ROLL_OFFSET, target_roll_rad)):
        if new_kind:
            attitude[offset] = wrapped(attitude[angle] - target)
        attitude[offset] *= decay
        change = wrapped(target + attitude[offset] - attitude[angle])
        attitude[angle] += change
        attitude[rate] = change / dt_s


@compiled
def body_rates_frd(attitude):
    """(p, q, r) [rad/s] of an attitude's pitch and roll rates at a fixed heading (the 3-2-1 kinematics:
    p = roll rate - yaw rate sin(pitch), q = pitch rate cos(roll) + ..., r = -pitch rate sin(roll) + ...)."""
    roll = attitude[ATTITUDE_ROLL]
    pitch_rate = attitude[ATTITUDE_PITCH_RATE]
    return (attitude[ATTITUDE_ROLL_RATE], pitch_rate * math.cos(roll), -pitch_rate * math.sin(roll))
