"""Pacing (no ROS): the wall clock decides how many fixed steps are due, never their size."""
import pytest

from parafoil_sim_ros.node.pacing import Pacer


def run_ticks(pacer, tick_times):
    steps = []
    for t in tick_times:
        due = pacer.steps_due(t)
        pacer.done(due, t, t)
        steps.append(due)
    return steps


def test_real_time_runs_one_step_per_10ms_tick():
    pacer = Pacer(0.01, 1.0)
    steps = run_ticks(pacer, [0.01 * k for k in range(101)])
    assert sum(steps) == 100 and pacer.stats.overruns == 0


def test_real_time_factor_10_runs_ten_steps_per_tick():
    pacer = Pacer(0.01, 10.0, max_catch_up_steps=20)
    steps = run_ticks(pacer, [0.01 * k for k in range(101)])
    assert sum(steps) == 1000 and max(steps) == 10


def test_at_real_time_factor_10_a_late_tick_still_catches_up_without_an_overrun():
    # every 100 Hz tick owes 10 steps at r = 10: the catch-up allowance must scale with r
    pacer = Pacer(0.01, 10.0, max_catch_up_steps=10)
    steps = run_ticks(pacer, [0.0, 0.01, 0.035, 0.04, 0.05])  # one tick 15 ms late
    assert steps == [0, 10, 25, 5, 10] and pacer.stats.overruns == 0
    assert pacer.steps_due(0.05 + 0.2) == 100 and pacer.stats.overruns == 1  # a 0.2 s stall: 0.1 s made up


def test_a_late_tick_catches_up_and_a_stall_counts_one_overrun():
    pacer = Pacer(0.01, 1.0, max_catch_up_steps=10)
    steps = run_ticks(pacer, [0.0, 0.01, 0.035, 0.04])  # one tick 15 ms late
    assert steps == [0, 1, 2, 1]
    steps = run_ticks(pacer, [0.5])  # 460 ms stall: catch up 10 steps, not 46
    assert steps == [10] and pacer.stats.overruns == 1
    assert run_ticks(pacer, [0.51]) == [1]  # re-anchored: back to one step per tick


def test_unpaced_mode_spends_its_budget():
    pacer = Pacer(0.01, 0.0, unpaced_budget_s=0.02)
    assert pacer.steps_due(0.0) is None
    assert pacer.budget_left(0.0, 0.019) and not pacer.budget_left(0.0, 0.021)


def test_negative_real_time_factor_is_refused():
    with pytest.raises(ValueError, match="real_time_factor"):
        Pacer(0.01, -1.0)


def test_a_paced_tick_stops_at_its_wall_budget_counts_an_overrun_and_does_not_carry_the_debt():
    # real_time_factor 1000 with max_catch_up_steps 1000: a tick owes up to a million steps
    pacer = Pacer(0.01, 1000.0, max_catch_up_steps=1000, tick_period_s=0.01, paced_budget_share=0.8)
    assert pacer.steps_due(0.0) == 0
    pacer.done(0, 0.0, 0.0)
    owed = pacer.steps_due(0.01)
    assert owed == 1000  # 0.01 s at r = 1000
    # at least MIN_PACED_BUDGET_S (0.05 s) at 100 Hz, 0.8 of the period at 1 Hz
    assert pacer.budget_left(0.01, 0.0599) and not pacer.budget_left(0.01, 0.0601)
    pacer.done(237, 0.01, 0.06, owed=owed)  # what fitted in the budget
    assert pacer.stats.overruns == 1 and pacer.stats.steps == 237
    assert pacer.steps_due(0.07) == 1000  # owed from the tick's end only: 10 ms at r = 1000, no backlog
    pacer.done(1000, 0.07, 0.075, owed=1000)
    assert pacer.stats.overruns == 1
    pacer.tick_period_s = 1.0
    assert pacer.budget_left(0.0, 0.79) and not pacer.budget_left(0.0, 0.81)


def test_diagnostics_say_behind_below_nine_tenths_of_the_asked_factor_unless_paused_or_unpaced():
    from parafoil_sim_ros.node.diagnostics import OK, WARN, simulator_status
    running = {"paused": False}
    level, message, _ = simulator_status(running, {}, {"real_time_factor": "3.100", "real_time_factor_asked": 10.0})
    assert level == WARN and message.startswith("behind: real-time factor 3.10 of 10 asked")
    assert simulator_status(running, {}, {"real_time_factor": "9.500", "real_time_factor_asked": 10.0})[0] == OK
    assert simulator_status({"paused": True}, {}, {"real_time_factor": "0.000", "real_time_factor_asked": 1.0})[0] == OK
    # as fast as it can
    assert simulator_status(running, {}, {"real_time_factor": "23.0", "real_time_factor_asked": 0.0})[0] == OK
