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
canopy file's ``toggle_rate_limit_per_s`` (full travel per second). An actuator also lags:
with ``toggle_lag_s`` T > 0 the toggle approaches its command as a first-order lag, the step's
move (command - position)(1 - exp(-dt/T)), itself held to the rate limit (set C's brakes,
Montalvo & Costello 2015: T 2.0 s, 16 cm/s of 68 cm travel).
"""
import math
from dataclasses import dataclass

from ..compiled import compiled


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


# The brake mappings, by number for the compiled stepper.
MIN, MEAN = 0, 1
BRAKE_MAPPINGS = {"min": MIN, "mean": MEAN}


@compiled
def deflection_values(left, right, mapping):
    """(delta_s, delta_a) of toggle positions under a brake mapping's number."""
    return (min(left, right) if mapping == MIN else 0.5 * (left + right)), right - left


def deflections(positions, brake_mapping):
    """(delta_s, delta_a) of toggle positions under a canopy's brake mapping."""
    return deflection_values(positions.left, positions.right, BRAKE_MAPPINGS[brake_mapping])


@compiled
def _follow(position, command, lag_fraction, max_change):
    return position + max(-max_change, min(max_change, lag_fraction * (command - position)))


@compiled
def follow_commands(left, right, left_command, right_command, rate_limit_per_s, dt_s, lag_s):
    """(left, right) positions after dt_s, each moving toward its command through a first-order
    lag of lag_s (none at 0) at most rate_limit_per_s."""
    max_change = rate_limit_per_s * dt_s
    lag_fraction = 1.0 - math.exp(-dt_s / lag_s) if lag_s > 0.0 else 1.0
    return (_follow(left, left_command, lag_fraction, max_change),
            _follow(right, right_command, lag_fraction, max_change))


def rate_limited(positions, left_command, right_command, rate_limit_per_s, dt_s, lag_s=0.0):
    """TogglePositions after dt_s (follow_commands)."""
    return TogglePositions(*follow_commands(positions.left, positions.right, left_command, right_command,
                                            rate_limit_per_s, dt_s, lag_s))
