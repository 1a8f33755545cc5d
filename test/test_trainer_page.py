"""The trainee's page (parafoil-trainer, docs/trainer.md) in a real browser against a running node:
headless Chromium (test/studio_browser.py) opens the page that parafoil-trainer serves and names;
the page talks to the node's live view over WebSocket, as on a trainee's machine without ROS.

What the page draws is measured from the screenshot's pixels; what it does to the node is
measured over DDS by a separate visualiser process's subscriptions (the node's applied toggles, its
odometry and phase), never by trusting the page's own state. Screenshots go to build/test-artifacts/.
"""
import asyncio
import contextlib
import io
import json
import math
import re
import signal
import subprocess

import numpy as np
import pytest
from PIL import Image
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Joy
from std_msgs.msg import String

import ros_harness as rh
import studio_browser
from conftest import REPO, free_port
from test_foxglove_studio import canopy_mask

ARTIFACTS = REPO / "build" / "test-artifacts"
WIDTH, HEIGHT = 960, 600
KEY_CODES = {"g": 71, "l": 76, "p": 80, "r": 82, "ArrowUp": 38}


@contextlib.contextmanager
def trainer_server(view_port, view_address="127.0.0.1"):
    """parafoil-trainer on a free port for the node's view at view_address:view_port; yields the URL
    it says to open."""
    process = subprocess.Popen([rh.command("parafoil-trainer"), "--port", "0", "--view", f"ws://{view_address}:{view_port}"],
                               cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        line = process.stdout.readline()
        url = re.search(r"open (http://\S+)", line)
        assert url, f"parafoil-trainer said {line!r}"
        yield url[1]
    finally:
        process.terminate()
        process.wait(10)


def against_node(visualiser, params, ready, script):
    """script(url) run to its end (asyncio) with a node of params up, once the visualiser has ready
    (topic, count), and parafoil-trainer serving the page for the node's view."""
    with rh.running_node(params=params):
        visualiser.wait_for(*ready, timeout_s=60)
        with trainer_server(params["foxglove_port"]) as url:
            return asyncio.run(script(url))


async def hold(browser, key, seconds=None, until=None, timeout_s=60):
    """A key held down, as a trainee holds it (one keydown, one keyup): for seconds, or until the
    expression until is true on the page (its value, or None at timeout_s)."""
    fields = {"key": key, "code": key if len(key) > 1 else f"Key{key.upper()}",
              "windowsVirtualKeyCode": KEY_CODES[key]}
    await browser.send("Input.dispatchKeyEvent", type="keyDown", **fields)
    if until is None:
        await asyncio.sleep(seconds)
        reached = None
    else:
        reached = await browser.wait_for(until, timeout_s)
    await browser.send("Input.dispatchKeyEvent", type="keyUp", **fields)
    return reached


async def drawing(browser, frames=20, timeout_s=60):
    """Wait until the page is connected and has drawn frames more frames."""
    assert await browser.wait_for("document.body.dataset.link === 'connected'", timeout_s), \
        await browser.evaluate("document.getElementById('status').textContent")
    start = int(await browser.evaluate("Number(document.body.dataset.frames || 0)"))
    assert await browser.wait_for(f"Number(document.body.dataset.frames) > {start + frames}", timeout_s)


def colour_shares(png):
    """Shares of sky, ground and canopy colour in the top, middle and bottom thirds of a screenshot."""
    rgb = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    sky = (b > r + 40) & (b > g + 15)
    ground = (g > r + 15) & (g > b + 15)
    canopy = canopy_mask(rgb)
    thirds = np.array_split(np.arange(rgb.shape[0]), 3)
    return {name: [float(mask[rows].mean()) for rows in thirds] for name, mask in
            (("sky", sky), ("ground", ground), ("canopy", canopy))}


def applied_past(hud, side, share):
    """A page expression: the HUD's bar of the node's applied side toggle shows more than share of
    its travel (each # a tenth)."""
    return f"({hud}.match(/{side} +\\S+ applied \\[(#*)/) || [0, ''])[1].length > {round(share * 10)}"


async def hands_up(browser):
    """space: both toggles up at once."""
    for kind in ("keyDown", "keyUp"):
        await browser.send("Input.dispatchKeyEvent", type=kind, key=" ", code="Space", windowsVirtualKeyCode=32)


def line_pixels(png):
    """Pixels of the lines' light grey, outside the HUD (top left) and the VR button (bottom right)."""
    rgb = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)
    low, high = rgb.min(axis=2), rgb.max(axis=2)
    grey = (low > 170) & (high - low < 40)
    grey[:140, :640] = grey[400:, 780:] = False
    return int(grey.sum())


def yaw_deg(odom):
    q = odom.pose.pose.orientation
    return math.degrees(math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z)))


@pytest.mark.browser
def test_the_page_draws_sky_ground_and_overhead_the_canopy_and_its_right_key_turns_the_node_right(visualiser):
    visualiser.subscribe(Joy, "/toggles/applied")
    visualiser.subscribe(Odometry, "/odom")
    port = free_port()
    params = {"foxglove_port": port, "foxglove_client_publish": "true"}

    async def script(url):
        async with studio_browser.Browser(WIDTH, HEIGHT) as browser:
            await browser.open(url)
            await drawing(browser)
            # the planned landing pattern (the markers' pattern line): three turn points and the target
            # drawn, and the HUD names the next turn below the jumper, at its checkpoint's height
            pattern = (await browser.evaluate("document.body.dataset.patternPoints"),
                       await browser.evaluate("document.getElementById('hud').textContent"))
            ahead = await browser.screenshot(ARTIFACTS / "trainer_eye_view.png")
            drawn = await browser.evaluate("""new Promise((done) => { const frames = [];
                const listen = (event) => frames.push(event.detail);
                addEventListener("trainer-frame", listen);
                setTimeout(() => { removeEventListener("trainer-frame", listen); done(frames); }, 3000); })""")
            await hold(browser, "ArrowUp", 3.0)  # the head turns up as far as it goes: the canopy overhead
            await drawing(browser, frames=5)
            overhead = await browser.screenshot(ARTIFACTS / "trainer_looking_up.png")
            visualiser.clear()
            await browser.evaluate("""window.pull = {sent: [], frames: []};
                addEventListener("trainer-sent", (event) => pull.sent.push(event.detail));
                addEventListener("trainer-frame", (event) => pull.frames.push(event.detail.timeS)); true""")
            await hold(browser, "l", 0.8)  # the right toggle, pulled for 0.8 s at a full travel a second
            await asyncio.sleep(4.0)
            return ahead, overhead, pattern, drawn, await browser.evaluate("pull"), browser.errors

    ahead, overhead, (pattern_points, hud), drawn, pull, errors = against_node(visualiser, params, ("/odom", 10),
                                                                              script)
    # the pull goes out as the hands are read, between the frames as well as in them (trainer.js:
    # INPUT_PERIOD_S): a moved toggle does not wait for a software renderer's next frame
    moving = [s for s in pull["sent"] if 0.0 < s["toggles"]["right"] < 0.79]
    assert [s["toggles"]["right"] for s in moving] == sorted(s["toggles"]["right"] for s in moving)
    assert any(s["timeS"] not in pull["frames"] for s in moving), (moving, pull["frames"])
    # the body is drawn behind the newest state by the link's own jitter (the 95th percentile of the
    # states' arrival gaps): within its bounds, and so the drawn time seldom passes the newest state
    # (a held, stuttering frame), which a fixed delay shorter than a loaded link's gaps does often
    delays = [f["delayS"] for f in drawn]
    assert len(drawn) > 10 and all(0.02 <= d <= 0.5 for d in delays), delays
    assert sum(f["held"] for f in drawn) / len(drawn) < 0.2, [(f["held"], f["newestAgeS"], f["delayS"]) for f in drawn]
    assert pattern_points == "4" and "pattern: downwind at 305 m" in hud, (pattern_points, hud)
    applied = visualiser.get("/toggles/applied")
    odoms = visualiser.get("/odom")
    assert not errors, errors
    looking_ahead, looking_up = colour_shares(ahead), colour_shares(overhead)
    # eyes level at 1000 m: sky above the horizon, the ground below it
    assert looking_ahead["sky"][0] > 0.8 and looking_ahead["ground"][2] > 0.5, looking_ahead
    # looking up: the canopy fills part of the view, with sky around it, and no ground
    assert sum(looking_up["canopy"]) / 3 > 0.03 and looking_up["sky"][0] > 0.2, looking_up
    assert max(looking_up["ground"]) < 0.05, looking_up
    assert line_pixels(overhead) > 300  # and the lines, from the risers above the head to the canopy
    rights = [m.axes[1] for _, m in applied]
    lefts = [m.axes[0] for _, m in applied]
    assert max(rights) > 0.6 and max(lefts) < 0.05, (max(rights), max(lefts))
    # the node turns right: its heading (ENU yaw, counter-clockwise) falls
    start = next(t for t, m in applied if m.axes[1] > 0.3)
    yaws = np.unwrap(np.radians([yaw_deg(m) for t, m in odoms if t >= start]))
    assert math.degrees(yaws[-1] - yaws[0]) < -20.0, math.degrees(yaws[-1] - yaws[0])


# iwer (Meta's WebXR emulation runtime, npm, test/viewer/package.json): a synthetic Quest 3 headset and
# its two controllers installed as the page's navigator.xr before the page's own script runs; the
# headless browser's own WebXR has no device, so it is replaced (forceInstall).
IWER_BUILD = REPO / "test" / "viewer" / "node_modules" / "iwer" / "build" / "iwer.min.js"
IWER_INSTALL = """
window.xrDevice = new IWER.XRDevice(IWER.metaQuest3);
window.xrDevice.installRuntime({ forceInstall: true });
window.xrFrames = [];
addEventListener("trainer-frame", (event) => window.xrFrames.push(event.detail));
"""


LAST_FRAME = "window.xrFrames[window.xrFrames.length - 1]"  # the newest trainer-frame under IWER_INSTALL


async def open_under_iwer(browser, url):
    """The page at url opened with iwer's headset installed before its script, drawing."""
    await browser.send("Page.addScriptToEvaluateOnNewDocument", source=IWER_BUILD.read_text() + IWER_INSTALL)
    await browser.open(url)
    await drawing(browser)


async def enter_vr(browser):
    """"Enter VR" clicked as a person clicks it once the page offers it: (whether it offered VR, whether
    the page then drew in VR), each within 20 s."""
    button = "document.getElementById('vr')"
    offered = await browser.wait_for(f"{button}.textContent === 'Enter VR' && !{button}.disabled", 20)
    await click(browser, "#vr")
    return offered, await browser.wait_for(f"{LAST_FRAME}.xr", 20)


async def click(browser, selector):
    """A mouse click at the middle of the element selector names, as a person clicks (a user gesture)."""
    box = await browser.evaluate(f"(() => {{ const r = document.querySelector('{selector}').getBoundingClientRect();"
                                 " return [r.x + r.width / 2, r.y + r.height / 2]; })()")
    for kind in ("mousePressed", "mouseReleased"):
        await browser.send("Input.dispatchMouseEvent", type=kind, x=box[0], y=box[1], button="left", clickCount=1)


@pytest.mark.browser
def test_in_vr_under_iwer_the_xr_loop_draws_the_head_turns_the_view_and_the_triggers_fly_the_node(visualiser):
    """An immersive session (docs/trainer.md, WebXR): "Enter VR" offered by a runtime, the page drawn by
    the session's animation frames, the synthetic head's yaw turning the drawn view by as much, and the
    right controller's trigger, read from the session's input sources (xr-standard button 0), the right
    toggle: the node applies it and turns right (over DDS, in the visualiser's process)."""
    visualiser.subscribe(Joy, "/toggles/applied")
    visualiser.subscribe(Odometry, "/odom")
    port = free_port()
    params = {"foxglove_port": port, "foxglove_client_publish": "true"}
    last = LAST_FRAME

    async def script(url):
        async with studio_browser.Browser(WIDTH, HEIGHT) as browser:
            await open_under_iwer(browser, url)
            seen = dict(zip(("button", "presenting"), await enter_vr(browser)))
            # the session's own frames draw the page: 20 more, however slowly a loaded machine draws
            start = await browser.evaluate("window.xrFrames.length")
            seen["xr_frames"] = await browser.wait_for(
                f"window.xrFrames.slice({start}).filter((f) => f.xr).length >= 20", 30)
            seen["yaw_before"] = await browser.evaluate(f"{last}.viewYawDeg")
            # the head turned 90 deg to the left, about WebXR's vertical (+y up)
            await browser.evaluate("window.xrDevice.quaternion.set(0, Math.SQRT1_2, 0, Math.SQRT1_2)")
            await asyncio.sleep(0.5)
            seen["yaw_after"] = await browser.evaluate(f"{last}.viewYawDeg")
            await browser.evaluate("window.xrDevice.quaternion.set(0, 0, 0, 1)")
            await browser.screenshot(ARTIFACTS / "trainer_in_vr.png")
            visualiser.clear()
            await browser.evaluate("window.xrDevice.controllers.right.updateButtonValue('trigger', 0.8)")
            seen["page_right"] = await browser.wait_for(
                f"{last}.toggles.right > 0.75 && {last}.toggles.left < 0.05", 10)
            await asyncio.sleep(4.0)
            seen["still_presenting"] = await browser.evaluate(f"{last}.xr")
            return seen, browser.errors

    seen, errors = against_node(visualiser, params, ("/odom", 10), script)
    assert not errors, errors
    assert seen["button"] and seen["presenting"] and seen["still_presenting"], seen
    assert seen["xr_frames"], seen
    turned = (seen["yaw_after"] - seen["yaw_before"] + 180.0) % 360.0 - 180.0
    assert turned == pytest.approx(90.0, abs=5.0), seen
    assert seen["page_right"], seen
    applied = visualiser.get("/toggles/applied")
    assert max(m.axes[1] for _, m in applied) > 0.75 and max(m.axes[0] for _, m in applied) < 0.05
    start = next(t for t, m in applied if m.axes[1] > 0.3)
    yaws = np.unwrap(np.radians([yaw_deg(m) for t, m in visualiser.get("/odom") if t >= start]))
    assert math.degrees(yaws[-1] - yaws[0]) < -20.0, math.degrees(yaws[-1] - yaws[0])


@pytest.mark.browser
def test_deploy_from_the_page_moves_the_jumps_phase(visualiser):
    visualiser.subscribe(String, "/phase", rh.LATCHED)
    port = free_port()
    params = {"foxglove_port": port, "foxglove_client_publish": "true", "scenario": "scenarios/jump.yaml"}

    async def script(url):
        async with studio_browser.Browser(WIDTH, HEIGHT) as browser:
            await browser.open(url)
            await drawing(browser)
            falling = await browser.screenshot(ARTIFACTS / "trainer_freefall.png")
            await hold(browser, "p", 0.1)
            answer = await browser.wait_for("document.getElementById('hud').textContent.match(/deploy: .*/)?.[0]", 10)
            await asyncio.sleep(1.0)
            await browser.screenshot(ARTIFACTS / "trainer_deploy.png")
            return answer, falling, browser.errors

    answer, falling, errors = against_node(visualiser, params, ("/phase", 1), script)
    phases = [m.data for _, m in visualiser.get("/phase")]
    assert not errors, errors
    assert phases[0] == "freefall" and "deploying" in phases, phases
    assert answer and "refused" not in answer, answer
    assert colour_shares(falling)["ground"][2] > 0.5  # falling from 4000 m, the ground shows through the haze


@pytest.mark.browser
@pytest.mark.slow
def test_a_whole_jump_is_flown_from_the_page_exit_pull_turn_flare_and_landing(visualiser):
    # the newcomer's jump (docs/trainer.md): out of the door with no pull altitude, so only the
    # page's deploy opens the canopy; the brakes released, a right turn, both toggles down near the
    # ground; the node's landing report shown on the page. The node runs at 3x to keep the canopy
    # ride (the RA-1 sinks 1.9 m/s) near half a minute; the flare begins at 20 m, over 3 s of wall
    # time before contact, so the keys (a full travel a wall second) have the toggles down in time,
    # and is held to touchdown.
    for topic in ("/phase", "/landing"):
        visualiser.subscribe(String, topic, rh.LATCHED)
    visualiser.subscribe(Joy, "/toggles/applied")
    visualiser.subscribe(Odometry, "/odom")
    port = free_port()
    params = {"foxglove_port": port, "foxglove_client_publish": "true", "real_time_factor": 3.0,
              "scenario": REPO / "test" / "data" / "page_jump.yaml"}
    hud = "document.getElementById('hud').textContent"

    async def script(url):
        async with studio_browser.Browser(WIDTH, HEIGHT) as browser:
            await browser.open(url)
            await drawing(browser)
            await hold(browser, "r", 0.1)  # back at the door: the set-up's seconds of freefall undone
            assert await browser.wait_for(f"{hud}.match(/reset: .*/)?.[0]", 10), await browser.evaluate(hud)
            await hold(browser, "p", 0.1)
            assert await browser.wait_for(f"{hud}.includes('phase flying')", 60), await browser.evaluate(hud)
            # each pull held until the node has applied it (a loaded software renderer may draw, and so
            # send, a few frames a second), then the hands up
            await hold(browser, "g", 0.8)  # both toggles well past the stows (0.3): the brakes released
            assert await browser.wait_for(applied_past(hud, "left", 0.5), 60), await browser.evaluate(hud)
            assert await browser.wait_for(applied_past(hud, "right", 0.5), 60), await browser.evaluate(hud)
            await hands_up(browser)
            assert await browser.wait_for(f"!({applied_past(hud, 'left', 0.0)})", 60), await browser.evaluate(hud)
            await hold(browser, "l", 0.8)
            assert await browser.wait_for(applied_past(hud, "right", 0.5), 60), await browser.evaluate(hud)
            await hands_up(browser)
            # the ride down at whatever rate the node manages: the wait is for the altitude, not a time
            low = f"Number(({hud}.match(/altitude (-?\\d+) m/) || [])[1]) < 20"
            assert await browser.wait_for(low, 600), await browser.evaluate(hud)
            # the flare: both toggles down and held to touchdown, as a trainee holds it, however fast
            # the node runs on a loaded machine
            landed = await hold(browser, "g", until=f"{hud}.match(/landed: .*/)?.[0]", timeout_s=300)
            await drawing(browser, frames=5)
            on_ground = await browser.screenshot(ARTIFACTS / "trainer_landed.png")
            return landed, on_ground, browser.errors

    landed, on_ground, errors = against_node(visualiser, params, ("/phase", 1), script)
    phases = [m.data for _, m in visualiser.get("/phase")]
    landings = visualiser.get("/landing")
    applied = visualiser.get("/toggles/applied")
    odoms = visualiser.get("/odom")
    assert not errors, errors
    assert phases[-4:] == ["freefall", "deploying", "flying", "landed"], phases
    assert landings and landed, (landings, landed)
    report = json.loads(landings[-1][1].data)
    assert report["run"] == 1 and report["canopy"] == "main" and report["flare_depth"] > 0.3, report  # after the reset
    # the brakes released, then the turn under canopy reached the node (the right toggle alone),
    # then the flare (both)
    turn_s = next(t for t, m in applied if m.axes[1] > 0.3 and m.axes[0] < 0.05)
    assert any(min(m.axes[0], m.axes[1]) > 0.3 for t, m in applied if t < turn_s)
    assert any(min(m.axes[0], m.axes[1]) > 0.5 for t, m in applied if t > turn_s)
    assert odoms[-1][1].pose.pose.position.z < 2.0  # on the ground
    assert colour_shares(on_ground)["ground"][2] > 0.8  # and the trainee, standing, sees it below the horizon


@pytest.mark.ros
@pytest.mark.browser
def test_the_page_says_not_connected_and_reconnects_when_the_node_comes_back():
    port = free_port()

    async def link(browser):
        return await browser.evaluate("[document.body.dataset.link, getComputedStyle("
                                      "document.getElementById('status')).display]")

    async def script(url):
        async with studio_browser.Browser(WIDTH, HEIGHT) as browser:
            await browser.open(url)
            await asyncio.sleep(3.0)
            states = [await link(browser)]
            await browser.screenshot(ARTIFACTS / "trainer_not_connected.png")
            for _ in range(2):  # the node starts, stops, starts again
                with rh.running_node(params={"foxglove_port": port}):
                    await drawing(browser, timeout_s=90)
                    states.append(await link(browser))
                assert await browser.wait_for("document.body.dataset.link === 'not connected'", 20)
                states.append(await link(browser))
            return states, browser.errors

    with trainer_server(port) as url:
        states, errors = asyncio.run(script(url))
    assert states == [["not connected", "block"], ["connected", "none"], ["not connected", "block"],
                      ["connected", "none"], ["not connected", "block"]], states
    assert all("WebSocket" in e for e in errors), errors  # only the refused connections, as the browser logs them


@pytest.mark.browser
def test_the_page_says_within_a_second_that_its_picture_is_frozen_and_shows_pause_and_the_watchdog(visualiser):
    """The node stopped (SIGSTOP: its socket open and silent, as a hung node or a link that stops
    carrying anything): the page says its picture is frozen within a second of silence, by its own
    clock, and is live again when the node goes on; paused, it stays live and says PAUSED (sim_status
    goes on while nothing steps); a console that stops sending shows as the toggles released."""
    from std_srvs.srv import SetBool
    port = free_port()
    hud = "document.getElementById('hud').textContent"
    data = "document.body.dataset.data"
    visualiser.subscribe(String, "/sim_status")
    with rh.running_node(params={"foxglove_port": port}) as node, trainer_server(port) as url:
        console = visualiser.node.create_publisher(Joy, "/toggles", 10)
        visualiser.wait_for("/sim_status", timeout_s=60)  # up, its view listening

        async def script():
            async with studio_browser.Browser(WIDTH, HEIGHT) as browser:
                await browser.open(url)
                await drawing(browser)
                seen = {"live": await browser.evaluate(data), "hud": await browser.evaluate(hud)}
                console.publish(Joy(axes=[0.5, 0.5]))  # one command, then silence: the watchdog's
                seen["released"] = await browser.wait_for(f"{hud}.includes('toggles RELEASED')", 20)
                visualiser.call(SetBool, "/pause", SetBool.Request(data=True))
                seen["paused"] = await browser.wait_for(f"{hud}.includes('PAUSED')", 10)
                await asyncio.sleep(1.5)
                seen["paused_data"] = await browser.evaluate(data)
                visualiser.call(SetBool, "/pause", SetBool.Request(data=False))
                await asyncio.sleep(0.5)
                node.send_signal(signal.SIGSTOP)
                try:
                    seen["stale"] = await browser.wait_for(f"{data} === 'stale'", 10)
                    seen["silent_s"] = float(await browser.evaluate("document.body.dataset.staleAfterS"))
                    seen["banner"] = await browser.evaluate("document.getElementById('status').textContent")
                    await browser.screenshot(ARTIFACTS / "trainer_frozen.png")
                finally:
                    node.send_signal(signal.SIGCONT)
                seen["live_again"] = await browser.wait_for(f"{data} === 'live'", 10)
                return seen, browser.errors

        seen, errors = asyncio.run(script())
    assert not errors, errors
    assert seen["live"] == "live", seen
    age_ms = int(re.search(r"data (\d+) ms old", seen["hud"]).group(1))
    assert age_ms < 500, seen["hud"]
    assert seen["released"] and seen["paused"] and seen["paused_data"] == "live", seen
    assert seen["stale"] and seen["silent_s"] <= 1.0 and seen["banner"].startswith("NO DATA"), seen
    assert seen["live_again"], seen


@pytest.mark.browser
def test_with_client_publish_off_nothing_the_page_sends_reaches_the_node(visualiser):
    visualiser.subscribe(Joy, "/toggles/applied")
    visualiser.subscribe(String, "/phase", rh.LATCHED)
    port = free_port()

    async def script(url):
        async with studio_browser.Browser(WIDTH, HEIGHT) as browser:
            await browser.open(url)
            await drawing(browser)
            visualiser.clear()
            await hold(browser, "l", 0.8)
            await hold(browser, "r", 0.1)  # reset, refused
            answer = await browser.wait_for("document.getElementById('hud').textContent.match(/reset: .*/)?.[0]", 10)
            await asyncio.sleep(2.0)
            return answer, browser.errors

    answer, errors = against_node(visualiser, {"foxglove_port": port, "foxglove_client_publish": "false"},
                                  ("/toggles/applied", 10), script)
    applied = visualiser.get("/toggles/applied")
    assert not errors, errors
    assert len(applied) > 100 and max(max(m.axes) for _, m in applied) == 0.0
    assert answer and "refused" in answer, answer


def test_the_trainer_server_serves_only_the_page_and_says_what_is_wrong():
    with trainer_server(8765) as url:
        import urllib.error
        import urllib.request
        base = url.split("?")[0]
        page = urllib.request.urlopen(base, timeout=5).read().decode()
        assert 'src="trainer.js"' in page
        three = urllib.request.urlopen(base + "three.module.js", timeout=5).read()
        assert b"REVISION" in three
        for path in ("../setup.py", "trainer_server.py", "%2e%2e/setup.py", "node_modules/three/package.json"):
            with pytest.raises(urllib.error.HTTPError) as refused:
                urllib.request.urlopen(base + path, timeout=5)
            assert refused.value.code == 404
    taken = subprocess.run([rh.command("parafoil-trainer"), "--port", "99999"], capture_output=True, text=True,
                           timeout=30)
    assert taken.returncode == 2 and "cannot serve on 127.0.0.1:99999" in taken.stderr
    assert "Traceback" not in taken.stderr
    # it takes --ros-args as every executable does, and Ctrl-C ends it cleanly
    process = subprocess.Popen([rh.command("parafoil-trainer"), "--port", "0", "--ros-args", "-p", "x:=1"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert "open http://127.0.0.1:" in process.stdout.readline()
    process.send_signal(signal.SIGINT)
    assert process.wait(10) == 0 and "Traceback" not in process.stdout.read()
