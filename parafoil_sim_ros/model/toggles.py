"""Brake toggles: the trainee's two hands, rate-limited, mapped to symmetric and asymmetric deflection.

Toggle positions are in [0, 1]: 0 hands up, 1 full brake. The asymmetric deflection is always
    delta_a = right - left            > 0 turns right
and the symmetric one follows the canopy file's ``controls.brake_mapping``, matched to the source
of its coefficients (a coefficient set is only valid with the mapping it was derived with):
    min:  delta_s = min(left, right)        the part both hands pull together brakes, so one
                                            toggle alone steers without braking (Slegers &
                                            Costello 2003, JGCD 26(6))
    mean: delta_s = (left + right) / 2      one toggle also brakes half the canopy (the source
                                            simulation of coefficient set A, AeroFM)
A real arm cannot move a toggle instantly: each toggle follows its command at no more than the
canopy file's ``toggle_rate_limit_per_s`` (full travel per second).
"""
import math
from dataclasses import dataclass


def check_toggle(name, value):
    """A toggle command as a float in [0, 1], or ValueError naming the toggle."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{name} toggle must be a finite number in [0, 1], got {value!r}")
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} toggle must be in [0, 1], got {value!r}")
    return float(value)


@dataclass(frozen=True)
class TogglePositions:
    left: float
    right: float


BRAKE_MAPPINGS = {"min": lambda left, right: min(left, right),
                  "mean": lambda left, right: 0.5 * (left + right)}


def deflections(positions, brake_mapping):
    """(delta_s, delta_a) of toggle positions under a canopy's brake mapping."""
    return BRAKE_MAPPINGS[brake_mapping](positions.left, positions.right), positions.right - positions.left


def _follow(position, command, max_change):
    return position + max(-max_change, min(max_change, command - position))


def rate_limited(positions, left_command, right_command, rate_limit_per_s, dt_s):
    """Toggle positions after dt_s, each moving toward its command at most rate_limit_per_s."""
    max_change = rate_limit_per_s * dt_s
    return TogglePositions(_follow(positions.left, left_command, max_change),
                           _follow(positions.right, right_command, max_change))
