"""The trainee's page (parafoil-trainer) against a live node, as a trainee uses it: a key pressed in
headless Chromium, to (1) the node's applied toggle over DDS (a visualiser process's receive time),
(2) the first frame the page draws with that applied toggle (the node's answer shown), and (3) the
first frame whose drawn heading has turned 1 degree right (the view turning, which includes the
canopy's own response to the toggle, about a second: a flight figure, not a delay of the software).

(2) is split into its parts on one clock, the machine's wall clock (the page's performance.now
put on it by Date.now at each trial, the node's by the DDS source time of its applied toggle): the
key to the page's sending the moved toggle (it reads the hands every 10 ms and in each frame), that
send to the node's publishing the toggle applied (the WebSocket, the wait for the node's tick, the
step), and that to the first frame showing it (the live view's rate cap, the WebSocket, the wait
for a frame). The page's frame interval is reported beside them: the last part waits for a frame.

Each trial: hands up (space) and 2 s to settle, then `l` held 0.3 s. The key's time is when the
benchmark sent it to the browser (1) or the page's keydown event (2, 3: the page's own clock).

Run: ./dev bench trainer [--trials 30]     (figures to test/benchmarks/results/trainer.json; the same
number of trials again with a controller's trigger in VR, under iwer, as the VR test of test_trainer_page.py)
"""
import argparse
import asyncio
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))
from common import write_results  # noqa: E402
import ros_harness as rh  # noqa: E402
import studio_browser  # noqa: E402
from conftest import free_port  # noqa: E402
from test_trainer_page import (HEIGHT, WIDTH, drawing, enter_vr, hands_up, hold, open_under_iwer,  # noqa: E402
                               trainer_server)

import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from sensor_msgs.msg import Joy  # noqa: E402

PROBE = """window.__probe = {keys: [], frames: [], sent: []};
addEventListener('keydown', e => { if (e.key === 'l') __probe.keys.push(e.timeStamp / 1000); }, true);
addEventListener('trainer-frame', e => __probe.frames.push(e.detail));
addEventListener('trainer-sent', e => __probe.sent.push(e.detail));
true"""


PREVIOUS_FIXED_DELAY_S = 0.05  # the page's interpolation delay before it was chosen from the arrivals' gaps


def percentiles_ms(samples_s):
    a = 1e3 * np.asarray(samples_s, dtype=float)
    return {"p50": float(np.percentile(a, 50)), "p95": float(np.percentile(a, 95)),
            "p99": float(np.percentile(a, 99)), "max": float(a.max()), "n": int(a.size)} if a.size else {"n": 0}


def first(times, condition=lambda _: True):
    return next((t for t in times if condition(t)), None)


async def trials(url, visualiser, count):
    figures = new_figures()
    async with studio_browser.Browser(WIDTH, HEIGHT) as browser:
        await browser.open(url)
        await drawing(browser)
        await browser.evaluate(PROBE)
        for _ in range(count):
            await hands_up(browser)
            await asyncio.sleep(2.0)
            await browser.evaluate("__probe.frames = []; __probe.sent = []; true")
            visualiser.clear()
            pressed = time.time()
            await hold(browser, "l", 0.3)
            await asyncio.sleep(2.5)
            page_now_s, page_epoch_ms = await browser.evaluate("[performance.now() / 1000, Date.now()]")
            page_to_epoch_s = page_epoch_ms / 1000 - page_now_s
            # the node's DDS source time of each applied toggle: when it published it, on the wall clock
            applied = [t for t, m in visualiser.get("/toggles/applied") if m.axes[1] > 1e-3]
            key_s = (await browser.evaluate("__probe.keys"))[-1]
            frames, sent = await probed_since(browser, key_s)
            add_trial(figures, key_s, pressed, frames, sent, applied, page_to_epoch_s)
        errors = browser.errors
    return figures, errors


def new_figures():
    return {name: [] for name in ("to_node", "to_shown", "to_turned", "key_to_sent", "sent_to_node_applied",
                                  "node_applied_to_shown", "frame_interval", "delay", "held", "held_at_fixed")}


async def probed_since(browser, key_s):
    """The page's frames and its sends of the toggles (trainer-frame, trainer-sent) from key_s on."""
    frames, sent = await browser.evaluate("[__probe.frames, __probe.sent]")
    return [f for f in frames if f["timeS"] >= key_s], [s for s in sent if s["timeS"] >= key_s]


def add_trial(figures, key_s, pressed, frames, sent, applied, page_to_epoch_s):
    """One press's figures: key_s on the page's clock, pressed on the wall clock, the page's frames
    and sends from key_s on, the node's applied-toggle source times (wall clock)."""
    figures["frame_interval"] += list(np.diff([f["timeS"] for f in frames]))
    figures["delay"] += [f["delayS"] for f in frames]
    figures["held"] += [bool(f["held"]) for f in frames]
    # what the previous release's fixed 50 ms would have held, from the same frames: the newest state
    # older than the delay
    figures["held_at_fixed"] += [f["newestAgeS"] is not None and f["newestAgeS"] > PREVIOUS_FIXED_DELAY_S
                                 for f in frames]
    sent_s = first(s["timeS"] for s in sent if s["toggles"]["right"] > 0)
    shown_s = first(f["timeS"] for f in frames if f["applied"][1] is not None and f["applied"][1] > 1e-3)
    if applied:
        figures["to_node"].append(applied[0] - pressed)
    if shown_s is not None:
        figures["to_shown"].append(shown_s - key_s)
    if sent_s is not None and shown_s is not None and applied:
        figures["key_to_sent"].append(sent_s - key_s)
        figures["sent_to_node_applied"].append(applied[0] - (sent_s + page_to_epoch_s))
        figures["node_applied_to_shown"].append(shown_s + page_to_epoch_s - applied[0])
    if frames:
        yaw0 = frames[0]["yawDeg"]
        turned = first(f["timeS"] for f in frames if (yaw0 - f["yawDeg"] + 540) % 360 - 180 > 1.0)
        if turned is not None:
            figures["to_turned"].append(turned - key_s)


async def vr_trials(url, visualiser, count):
    """The same in an immersive session under iwer (test_trainer_page.py's synthetic Quest 3): the right
    controller's trigger set to 0.8 instead of a key (its time: the page's clock as the benchmark set
    it; iwer applies it at the next XR frame), and the page's frame interval in and out of VR."""
    figures = new_figures()
    async with studio_browser.Browser(WIDTH, HEIGHT) as browser:
        await open_under_iwer(browser, url)
        await browser.evaluate(PROBE)
        await asyncio.sleep(10.0)
        outside = await browser.evaluate("__probe.frames.map((f) => f.timeS)")
        assert all(await enter_vr(browser))
        for _ in range(count):
            await browser.evaluate("window.xrDevice.controllers.right.updateButtonValue('trigger', 0); true")
            await asyncio.sleep(2.0)
            await browser.evaluate("__probe.frames = []; __probe.sent = []; true")
            visualiser.clear()
            pressed = time.time()
            key_s = await browser.evaluate("(() => { xrDevice.controllers.right.updateButtonValue('trigger', 0.8);"
                                           " return performance.now() / 1000; })()")
            await asyncio.sleep(2.5)
            page_now_s, page_epoch_ms = await browser.evaluate("[performance.now() / 1000, Date.now()]")
            applied = [t for t, m in visualiser.get("/toggles/applied") if m.axes[1] > 1e-3]
            frames, sent = await probed_since(browser, key_s)
            add_trial(figures, key_s, pressed, frames, sent, applied, page_epoch_ms / 1000 - page_now_s)
        errors = browser.errors
    return figures, list(np.diff(outside)), errors


def summary(figures, control):
    """The figures of one control's trials (key or trigger) as written."""
    return {
        f"{control}_to_node_applied_toggle_ms": percentiles_ms(figures["to_node"]),
        f"{control}_to_page_showing_applied_toggle_ms": percentiles_ms(figures["to_shown"]),
        "parts_ms": {f"{control}_to_page_sending_toggle": percentiles_ms(figures["key_to_sent"]),
                     "page_sending_to_node_publishing_applied": percentiles_ms(figures["sent_to_node_applied"]),
                     "node_publishing_applied_to_frame_showing_it": percentiles_ms(figures["node_applied_to_shown"])},
        "page_frame_interval_ms": percentiles_ms(figures["frame_interval"]),
        "interpolation_delay_ms": percentiles_ms(figures["delay"]),
        "frames_held_at_the_newest_state_share": float(np.mean(figures["held"])) if figures["held"] else None,
        "frames_held_share_had_the_delay_been_a_fixed_50ms": (float(np.mean(figures["held_at_fixed"]))
                                                              if figures["held_at_fixed"] else None),
        f"{control}_to_view_turned_1deg_ms": percentiles_ms(figures["to_turned"])}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--trials", type=int, default=30)
    args = parser.parse_args()
    rclpy.init()
    visualiser = rh.Visualiser("bench_trainer", source_times=True)
    visualiser.subscribe(Joy, "/toggles/applied")
    port = free_port()
    with rh.running_node(params={"foxglove_port": port, "foxglove_client_publish": "true"}):
        visualiser.wait_for("/toggles/applied", 10, timeout_s=120)
        with trainer_server(port) as url:
            figures, errors = asyncio.run(trials(url, visualiser, args.trials))
            vr_figures, outside_vr, vr_errors = asyncio.run(vr_trials(url, visualiser, args.trials))
    visualiser.close()
    rclpy.shutdown()
    write_results("trainer", {
        "trials": args.trials,
        **summary(figures, "key"),
        "vr_under_iwer": {**summary(vr_figures, "trigger"),
                          "page_frame_interval_before_entering_vr_ms": percentiles_ms(outside_vr)},
        "page_errors": errors + vr_errors,
        "setup": "default scenario at 100 Hz, foxglove_max_rate_hz 30 (the view's frames at most 33 ms apart), "
                 "the page drawing at the headless browser's rate (software WebGL) and sending a change when it "
                 "reads the hands, every 10 ms and in each frame; (1) from when the benchmark sent the key to "
                 "the browser to the node's DDS source time"})


if __name__ == "__main__":
    main()
