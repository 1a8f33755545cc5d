"""Brake toggles: the trainee's two hands, rate-limited, mapped to symmetric and asymmetric deflection.

Toggle positions are in [0, 1]: 0 hands up, 1 full brake. Conventions (documented in the README):
    delta_s = min(left, right)        symmetric deflection (braking, flare)
    delta_a = right - left            asymmetric deflection; > 0 turns right
as in Slegers & Costello 2003 (JGCD 26(6)): the part both hands pull together brakes, the
difference steers, so one toggle alone steers without braking the whole canopy.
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

    @property
    def delta_s(self):
        return min(self.left, self.right)

    @property
    def delta_a(self):
        return self.right - self.left


def _follow(position, command, max_change):
    return position + max(-max_change, min(max_change, command - position))


def rate_limited(positions, left_command, right_command, rate_limit_per_s, dt_s):
    """Toggle positions after dt_s, each moving toward its command at most rate_limit_per_s."""
    max_change = rate_limit_per_s * dt_s
    return TogglePositions(_follow(positions.left, left_command, max_change),
                           _follow(positions.right, right_command, max_change))
