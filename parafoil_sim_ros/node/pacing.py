"""Wall-clock pacing of fixed model steps (no ROS): how many steps a timer tick owes.

The model always advances in whole steps of dt; the wall clock only decides how many steps are
due. At real_time_factor r, after wall time w (excluding pauses) r*w/dt steps are due; a tick
that finds more due than it may catch up on runs that many, counts an overrun and re-anchors, so a
stall never turns into a burst that starves the executor. ``max_catch_up_steps`` is counted at real
time and scales with r above 1: a tick may make up max_catch_up_steps * dt of wall time (0.1 s by
default) at any speed, so at r = 10 and 100 Hz, where every tick already owes 10 steps, a late tick
still catches up. real_time_factor 0 means as fast
as possible: each tick runs steps for up to ``unpaced_budget_s`` of wall time. A paced tick stops
at ``paced_budget_share`` of the tick period (at least MIN_PACED_BUDGET_S) whatever it owes
(real_time_factor 1000 with max_catch_up_steps 1000 owes a million steps, some 40 minutes of work:
a node that ran them all would answer nothing and ignore Ctrl-C); a tick cut short counts an overrun and
re-anchors, so the simulation runs as fast as the machine allows and the executor is free between
ticks.
Jitter changes when steps run, never what they compute (CARLA's fixed-step synchronous mode).
"""
from dataclasses import dataclass, field

import numpy as np

TICK_HISTORY = 6000  # 60 s at 100 Hz
# A paced tick may always step this long: an ordinary catch-up after a late tick (a few steps of
# 1-3 ms each) must not be cut short, only one that owes far more than a tick can do.
MIN_PACED_BUDGET_S = 0.05


@dataclass
class TickStats:
    """Wall-clock figures for diagnostics and benchmarks."""

    periods_s: list = field(default_factory=list)
    durations_s: list = field(default_factory=list)
    overruns: int = 0
    steps: int = 0

    def clear_periods(self):
        self.periods_s.clear()
        self.durations_s.clear()

    def record(self, period_s, duration_s):
        for series, value in ((self.periods_s, period_s), (self.durations_s, duration_s)):
            series.append(value)
            if len(series) > TICK_HISTORY:
                del series[: len(series) - TICK_HISTORY]

    def summary(self):
        def pct(series, q):
            return float(np.percentile(series, q)) if series else 0.0
        return {"period_p50_ms": 1e3 * pct(self.periods_s, 50), "period_p99_ms": 1e3 * pct(self.periods_s, 99),
                "period_max_ms": 1e3 * (max(self.periods_s) if self.periods_s else 0.0),
                "tick_cost_p99_ms": 1e3 * pct(self.durations_s, 99)}


class Pacer:
    """Decides how many model steps each tick runs."""

    def __init__(self, dt_s, real_time_factor, max_catch_up_steps=10, unpaced_budget_s=0.02,
                 tick_period_s=0.01, paced_budget_share=0.8):
        if real_time_factor < 0:
            raise ValueError(f"real_time_factor must be >= 0, got {real_time_factor}")
        self.dt_s = dt_s
        self.real_time_factor = real_time_factor
        self.max_catch_up_steps = max_catch_up_steps
        self.unpaced_budget_s = unpaced_budget_s
        self.tick_period_s = tick_period_s
        self.paced_budget_share = paced_budget_share
        self.stats = TickStats()
        self.restart(None)

    def restart(self, wall_s):
        """Re-anchor (start, resume after pause, after a reset)."""
        self._anchor_wall_s = wall_s
        self._steps_since_anchor = 0
        self._last_tick_wall_s = None
        self._period_s = None

    def steps_due(self, wall_s):
        """Steps to run now; for real_time_factor 0 the caller instead checks ``budget_left``."""
        if self._anchor_wall_s is None:
            self.restart(wall_s)
        if self._last_tick_wall_s is not None:
            self._period_s = wall_s - self._last_tick_wall_s
        self._last_tick_wall_s = wall_s
        if self.real_time_factor == 0:
            return None
        owed = int((wall_s - self._anchor_wall_s) * self.real_time_factor / self.dt_s + 1e-9) - self._steps_since_anchor
        cap = int(round(self.max_catch_up_steps * max(1.0, self.real_time_factor)))
        if owed > cap:
            self.stats.overruns += 1
            self._anchor_wall_s = wall_s - cap * self.dt_s / self.real_time_factor
            self._steps_since_anchor = 0
            owed = cap
        return max(owed, 0)

    def budget_left(self, tick_start_wall_s, now_wall_s):
        """Whether a tick that started at tick_start_wall_s may run another step now."""
        budget_s = (self.unpaced_budget_s if self.real_time_factor == 0
                    else max(self.paced_budget_share * self.tick_period_s, MIN_PACED_BUDGET_S))
        return now_wall_s - tick_start_wall_s < budget_s

    def done(self, steps, tick_start_wall_s, tick_end_wall_s, owed=None):
        """Account for a finished tick (owed: the steps it was due, if the budget cut it short)."""
        self.stats.steps += steps
        if owed is not None and steps < owed:
            self.stats.overruns += 1
            self._anchor_wall_s = tick_end_wall_s
            self._steps_since_anchor = 0
        else:
            self._steps_since_anchor += steps
        if self._period_s is not None:
            self.stats.record(self._period_s, tick_end_wall_s - tick_start_wall_s)
