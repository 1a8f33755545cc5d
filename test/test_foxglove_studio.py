"""A real viewer in a real browser: the open-source Foxglove Studio web app (@foxglove/studio-base
1.48.0's prebuilt bundle from the npm registry, installed by `./dev test` into test/viewer/) in
headless Chromium, driven over the DevTools protocol (test/studio_browser.py; docs/ros.md, "Foxglove").
It opens the shipped sample bag with the shipped layout, as a newcomer following the README does, and
the node's live view of a whole jump, then the bag the node recorded of it.

The page is Studio's own App with its own data sources (`remote-file` for a bag, `foxglove-websocket`
for the live view), reached through the app's deep link (`ds`, `ds.url`, `layoutId`, `time`); the test
only serves the files and reads what Studio shows. Studio 1.48 offers the subprotocol
`foxglove.websocket.v1`, which the node's view accepts beside its successor `foxglove.sdk.v1`, so the
bundle is used as published. Chromium resolves no host name but 127.0.0.1, so nothing leaves the
machine. Screenshots are kept in build/test-artifacts/.
"""
import asyncio
import io
import json
import time

import numpy as np
import pytest
from mcap.reader import make_reader
from nav_msgs.msg import Odometry
from PIL import Image
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from std_msgs.msg import String
from std_srvs.srv import SetBool
from visualization_msgs.msg import MarkerArray

import ros_harness as rh
from conftest import CONFIG, REPO, free_port
from parafoil_sim_ros.bags.bag_reading import messages_of
from parafoil_sim_ros.model.files.canopy import load_canopy

import studio_browser

LAYOUT = REPO / "config" / "foxglove" / "parafoil_sim.json"
SAMPLE_BAG = REPO / "bags" / "sample_toggles" / "sample_toggles.mcap"
ARTIFACTS = REPO / "build" / "test-artifacts"
CANVASES = """[...document.querySelectorAll('canvas')].map(c => {
  const r = c.getBoundingClientRect(); return [r.x, r.y, r.width, r.height]; })"""
# the time Studio shows: its data source's start time plus the duration it has played so far
STUDIO_TIME_S = """(() => { const text = document.body.innerText;
  const start = text.match(/START TIME\\n([0-9.]+)/), played = text.match(/DURATION\\n(\\d+):(\\d+):([0-9.]+)/);
  return start && played ? parseFloat(start[1]) + 3600 * +played[1] + 60 * +played[2] + parseFloat(played[3]) : null;
})()"""
# the time a bag's playback shows, in seconds (its time field, as "SEC" or as the time of day, GMT)
STUDIO_SHOWN_S = """(() => { const text = document.querySelector('[data-testid=PlaybackTime-text] input').value;
  const clock = text.match(/(\\d+):(\\d+):([0-9.]+) (AM|PM)/);
  return clock ? (+clock[1] % 12 + (clock[4] == 'PM' ? 12 : 0)) * 3600 + 60 * +clock[2] + parseFloat(clock[3])
               : parseFloat(text); })()"""
# the diagnostics panel lists the node's status (not "Waiting for /diagnostics messages")
DIAGNOSTICS_SHOWN = """document.body.innerText.includes('/parafoil_sim: simulator')
  && !document.body.innerText.includes('Waiting for /diagnostics messages')"""
PROBLEMS = """(() => { [...document.querySelectorAll('[role=tab]')].find(t => t.innerText.trim() == 'Problems').click();
  return true; })()"""


def pixels(png, box):
    """The RGB pixels of a screenshot inside box (x, y, width, height in CSS pixels at scale 1)."""
    x, y, w, h = (int(round(v)) for v in box)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)[y:y + h, x:x + w]


def where(mask):
    """The centroid (x, y) of a mask's true pixels and their count."""
    ys, xs = np.nonzero(mask)
    return (xs.mean(), ys.mean(), len(xs)) if len(xs) else (None, None, 0)


def canopy_mask(rgb):  # the markers' canopy colour (markers.CANOPY_RGBA 0.95, 0.35, 0.1) under any shading
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (r > 120) & (r > 1.6 * g) & (g > 1.5 * b + 10)


def payload_mask(rgb):  # markers.PAYLOAD_RGBA 0.2, 0.3, 0.8
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (b > 90) & (b > 2.0 * r) & (b > 1.6 * g)


def ground_mask(rgb):  # markers.GROUND_RGBA 0.35, 0.55, 0.3
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (g > 80) & (g > r + 20) & (g > b + 25)


def scene_of(png, box):
    """What the 3D panel in box draws: the canopy's and the payload's centroids and pixel counts, the
    canopy's width across the screen, the share of the panel that is ground, and the panel's size, in
    the panel's pixels."""
    scene = pixels(png, box)
    canopy = canopy_mask(scene)
    canopy_x, canopy_y, canopy_n = where(canopy)
    payload_x, payload_y, payload_n = where(payload_mask(scene))
    columns = np.nonzero(canopy.any(axis=0))[0]
    return dict(canopy_x=canopy_x, canopy_y=canopy_y, canopy_n=canopy_n, payload_x=payload_x, payload_y=payload_y,
                payload_n=payload_n, ground=ground_mask(scene).mean(), width=scene.shape[1], height=scene.shape[0],
                canopy_span=int(columns[-1] - columns[0] + 1) if len(columns) else 0)  # across the screen


def body_at_base_link(scene):
    """The layout's 3D panel follows base_link, the jumper: the payload is drawn at the panel's centre."""
    return (scene["payload_n"] > 50 and abs(scene["payload_x"] - scene["width"] / 2) < 0.05 * scene["width"]
            and abs(scene["payload_y"] - scene["height"] / 2) < 0.05 * scene["height"])


def altitude_line(png, plot_boxes):
    """The altitude plot's line (the first plot from the top, its first series' blue): each drawn
    column's mean row, left to right, and the plot's height."""
    altitude = pixels(png, sorted(plot_boxes, key=lambda box: box[1])[0])
    r, g, b = altitude[..., 0], altitude[..., 1], altitude[..., 2]
    line = (b > 100) & (b > r + 60) & (b > g + 30)
    return [np.nonzero(line[:, c])[0].mean() for c in np.nonzero(line.any(axis=0))[0]], altitude.shape


@pytest.fixture(scope="module")
def studio_installed():
    assert studio_browser.STUDIO_BUNDLE.exists(), "Foxglove Studio's bundle is missing: run ./dev test (it runs npm ci)"


@pytest.mark.browser
@pytest.mark.slow
def test_foxglove_studio_opens_the_sample_bag_with_the_shipped_layout_lists_every_topic_without_problems_and_follows_the_canopy(  # noqa: E501
        studio_installed):
    with open(SAMPLE_BAG, "rb") as stream:
        summary = make_reader(stream).get_summary()
    recorded = {channel.topic: summary.schemas[channel.schema_id].name for channel in summary.channels.values()}
    layout_panels = json.loads(LAYOUT.read_text())["configById"]

    async def look(base):
        async with studio_browser.Browser() as browser:
            # six seconds in: the canopy flies, diagnostics (1 Hz) have arrived
            await browser.open(f"{base}/index.html?ds=remote-file&ds.url={base}/bag.mcap"
                               f"&layoutId=parafoil_sim&time=1970-01-01T00:00:06.000Z")
            assert await browser.wait_for("document.body && document.body.innerText.includes('/tf')", 90)
            assert await browser.wait_for("document.querySelectorAll('canvas').length >= 4", 60)
            assert await browser.wait_for(
                "!document.body.innerText.includes('Waiting for /diagnostics messages')", 30)
            await asyncio.sleep(2.0)  # let the 3D panel and the plots draw what they were given
            text = await browser.evaluate("document.body.innerText")
            canvases = await browser.evaluate(CANVASES)
            shot = await browser.screenshot(str(ARTIFACTS / "foxglove_studio_sample_bag.png"))
            await browser.evaluate(PROBLEMS)
            problems = await browser.wait_for(
                "document.body.innerText.includes('No problems found') ? 'none' : ''", 10)
            return text, canvases, shot, problems, list(browser.errors)

    with studio_browser.serve_viewer(LAYOUT, SAMPLE_BAG) as base:
        text, canvases, shot, problems, errors = asyncio.run(look(base))

    assert errors == []                        # no console error, no uncaught exception
    assert problems == "none"                  # Studio's Problems tab: every channel parsed
    for topic, schema in recorded.items():     # every recorded topic listed with its type
        assert topic in text and schema in text, topic
    # one 3D panel and one canvas per plot, laid out as the layout says
    plots = [panel for panel in layout_panels if panel.startswith("Plot!")]
    scene_box, *plot_boxes = sorted(canvases, key=lambda box: -box[2] * box[3])
    assert len(plot_boxes) >= len(plots)

    scene = scene_of(shot, scene_box)
    assert scene["canopy_n"] > 2000 and body_at_base_link(scene), scene
    assert scene["canopy_y"] < scene["payload_y"] - 0.05 * scene["height"]  # the canopy flies above the jumper

    # the altitude plot draws the descent: its line is lower on the right
    rows, (height, width, _) = altitude_line(shot, plot_boxes)
    assert len(rows) > 0.5 * width
    assert np.mean(rows[-len(rows) // 4:]) > np.mean(rows[: len(rows) // 4]) + 0.2 * height


def short_jump(tmp_path):
    """jump.yaml's jump from 800 m with the pull at 450 m: freefall, the opening and the canopy ride down
    in about three minutes of sim time."""
    path = tmp_path / "short_jump.yaml"
    path.write_text(f"""canopy: {CONFIG}/canopies/ra1.yaml
payload_mass_kg: 80
initial: {{altitude_m: 800, east_m: 0, north_m: 0, heading_deg: 0}}
wind_enu_mps: [0, 0, 0]
atmosphere: isa
jump: {{exit_airspeed_mps: 40, deploy_altitude_m: 450, reserve_canopy: {CONFIG}/canopies/ra1_reserve.yaml}}
duration_s: 600
toggles: [[0, 0, 0]]
""")
    return path


def phase_at(phases, t_s, margin_s=0.25):
    """The run's phase at sim time t_s from the recorded (time, phase) changes; None within margin_s of a
    change, where a frame Studio drew and the time it showed may fall on either side."""
    for (start, phase), (end, _) in zip(phases, phases[1:] + [(float("inf"), None)]):
        if start + margin_s <= t_s <= end - margin_s:
            return phase
    return None


def set_real_time_factor(visualiser, factor):
    request = SetParameters.Request(parameters=[Parameter("real_time_factor", value=float(factor)).to_parameter_msg()])
    assert visualiser.call(SetParameters, "/parafoil_sim/set_parameters", request).results[0].successful


def pause(visualiser, paused):
    assert visualiser.call(SetBool, "/pause", SetBool.Request(data=paused)).success


STILLS = {  # the instants the run is paused at for a still of the live view: phase, canopy scale, height
    "freefall": ("freefall", (0.0, 0.0), (0.0, 650.0)),     # near terminal speed
    "inflating": ("deploying", (0.3, 0.6), (0.0, 1e4)),     # drawn at the root of its inflated share
    "flying": ("flying", (0.99, 1.01), (0.0, 1e4)),
}


@pytest.mark.ros
@pytest.mark.browser
@pytest.mark.slow
def test_foxglove_studio_draws_the_live_view_of_a_whole_jump_with_the_body_at_base_link_and_its_bag_the_same(
        studio_installed, tmp_path, visualiser):
    """The node's live view of a whole jump in Studio 1.48 with the shipped layout: every panel, every
    topic listed and none with a problem, the 3D panel following base_link with the jumper at its centre
    in every phase, the canopy in its bag in freefall and above the jumper through the opening and the
    flight, the ground drawn to the touchdown, the altitude plot falling without a spike. The run is
    paused at three instants (freefall, the canopy inflating, the flight) for a still of the live view;
    the bag the node recorded of the run, opened at each still's time, draws the same scene."""
    port = free_port()
    visualiser.subscribe(String, "/phase", rh.LATCHED)
    visualiser.subscribe(MarkerArray, "/markers")
    visualiser.subscribe(Odometry, "/odom")
    layout = json.loads(LAYOUT.read_text())
    titles = [panel["foxglovePanelTitle"] for panel in layout["configById"].values()]
    # slow until Studio is up, so the view starts at the door; freefall and the opening at 1x, the ride at 8x
    params = {"foxglove_port": port, "record": "true", "bag_dir": tmp_path / "bags", "scenario": short_jump(tmp_path),
              "real_time_factor": 0.01}

    span_m = load_canopy(CONFIG / "canopies" / "ra1.yaml").geometry.span_m

    def canopy_scale():  # the size the markers draw the canopy at: its points' span over the file's
        canopy = next(m for m in visualiser.get("/markers")[-1][1].markers if m.ns == "canopy")
        return (max(p.y for p in canopy.points) - min(p.y for p in canopy.points)) / span_m if canopy.points else 0.0

    async def watch(base):
        shots, stills = [], {}
        async with studio_browser.Browser() as browser:
            await browser.open(f"{base}/index.html?ds=foxglove-websocket&ds.url=ws://127.0.0.1:{port}"
                               "&layoutId=parafoil_sim")
            assert await browser.wait_for("document.body.innerText.includes('/markers')", 90)
            assert await browser.wait_for("document.querySelectorAll('canvas').length >= 4", 60)
            set_real_time_factor(visualiser, 1)
            deadline, landed_shots = time.monotonic() + 240, 0
            while time.monotonic() < deadline and landed_shots < 2:
                if not all(visualiser.get(topic) for topic in ("/phase", "/markers", "/odom")):
                    await asyncio.sleep(0.05)  # the subscriptions matched after the run's first messages
                    continue
                phase = visualiser.get("/phase")[-1][1].data
                if phase == "landed" and set(stills) != set(STILLS):
                    break  # an instant missed: said below
                scale, height_m = canopy_scale(), visualiser.get("/odom")[-1][1].pose.pose.position.z
                due = [name for name, (in_phase, (low, high), (bottom_m, top_m)) in STILLS.items()
                       if name not in stills and phase == in_phase and low <= scale <= high
                       and bottom_m <= height_m <= top_m]
                if due:
                    pause(visualiser, True)
                    await asyncio.sleep(0.5)  # the paused run's last step over DDS
                    stamp = visualiser.get("/odom")[-1][1].header.stamp
                    t_s = stamp.sec + stamp.nanosec * 1e-9
                    # Studio has drawn the run where it stands once its time shows it (under load its
                    # side bar can show a time a second old while the 3D panel draws the newest frame)
                    assert await browser.wait_for(f"Math.abs(({STUDIO_TIME_S}) - {t_s}) < 0.002", 30), t_s
                    await asyncio.sleep(1.0)
                    png = await browser.screenshot(str(ARTIFACTS / f"foxglove_studio_live_{due[0]}.png"))
                    stills[due[0]] = (t_s, png, canopy_scale())
                    pause(visualiser, False)
                    if due[0] == "flying":
                        set_real_time_factor(visualiser, 8)
                    continue
                if "inflating" not in stills:
                    await asyncio.sleep(0.05)  # a screenshot may take longer than a still's window
                    continue
                before_s = await browser.evaluate(STUDIO_TIME_S)
                png = await browser.screenshot()
                shots.append((before_s, await browser.evaluate(STUDIO_TIME_S), png))  # drawn between the two
                landed_shots += phase == "landed"
                await asyncio.sleep(0.5 if phase == "landed" else 0.0)
            (ARTIFACTS / "foxglove_studio_live_landed.png").write_bytes(shots[-1][2])
            text = await browser.evaluate("document.body.innerText")
            assert await browser.evaluate(DIAGNOSTICS_SHOWN)
            canvases = await browser.evaluate(CANVASES)
            await browser.evaluate(PROBLEMS)
            problems = await browser.wait_for("document.body.innerText.includes('No problems found') ? 'none' : ''", 10)
            return shots, stills, text, canvases, problems, list(browser.errors)

    with rh.running_node(params=params):
        with studio_browser.serve_viewer(LAYOUT) as base:
            shots, stills, text, canvases, problems, errors = asyncio.run(watch(base))
    bag = next((tmp_path / "bags").rglob("*.mcap"))
    recorded = messages_of(bag)
    phases = [(m.log_time_ns / 1e9, m.decode(String).data) for m in recorded if m.topic == "/phase"]
    assert [phase for _, phase in phases] == ["freefall", "deploying", "flying", "landed"]
    with open(bag, "rb") as stream:
        summary = make_reader(stream).get_summary()
    topics = {channel.topic: summary.schemas[channel.schema_id].name for channel in summary.channels.values()}

    assert errors == []
    assert problems == "none"                  # every topic the view offers decoded
    # every recorded topic listed live with its type, but rcl's own /parameter_events (the bag keeps the
    # parameter changes for re-simulation; the view offers the node's topics)
    missing = [topic for topic, schema in topics.items() if not (topic in text and schema in text)]
    assert missing == ["/parameter_events"], missing
    assert all(title in text for title in titles), titles
    scene_box, *plot_boxes = sorted(canvases, key=lambda box: -box[2] * box[3])
    assert len(plot_boxes) >= sum(panel.startswith("Plot!") for panel in layout["configById"])

    assert set(stills) == set(STILLS), sorted(stills)
    live = {name: scene_of(png, scene_box) for name, (_, png, _) in stills.items()}
    for before_s, after_s, png in shots:
        phase = phase_at(phases, before_s)
        phase = phase if phase == phase_at(phases, after_s) else None
        scene = scene_of(png, scene_box)
        live.setdefault(phase, scene)
        assert body_at_base_link(scene), (before_s, phase, scene)
        assert scene["ground"] > 0.05, (before_s, phase, scene)  # the ground drawn from the door to the touchdown
        if phase == "freefall":
            assert scene["canopy_n"] == 0, (before_s, scene)  # still in its bag
        elif phase in ("deploying", "flying") and scene["canopy_n"] > 200:
            assert scene["canopy_y"] < scene["payload_y"] - 0.05 * scene["height"], (before_s, phase, scene)
    live.setdefault("deploying", live["inflating"])
    assert {"freefall", "deploying", "flying", "landed"} <= set(live), sorted(live)
    for name, scene in ((name, live[name]) for name in STILLS):
        assert body_at_base_link(scene) and scene["ground"] > 0.05, (name, scene)
    assert live["freefall"]["canopy_n"] == 0
    # inflating: drawn at the size the node sent, its span (which the canopy's pitch does not shorten) over
    # the flying canopy's
    drawn_scale = live["inflating"]["canopy_span"] / live["flying"]["canopy_span"]
    assert drawn_scale == pytest.approx(stills["inflating"][2], rel=0.25), (drawn_scale, stills["inflating"][2])
    for name in ("inflating", "flying"):
        assert live[name]["canopy_y"] < live[name]["payload_y"] - 0.05 * live[name]["height"], (name, live[name])
    # the altitude plot of the whole run: from the door to the ground, falling all the way
    rows, (height, width, _) = altitude_line(shots[-1][2], plot_boxes)
    assert len(rows) > 0.5 * width
    assert min(np.diff(rows)) > -0.02 * height  # rows count down the screen: the line never climbs
    assert rows[-1] - rows[0] > 0.5 * height

    async def replay(base):
        """The bag from its start, as the live view was watched from the door (Studio's 3D panel takes its
        camera's orientation, in follow-position, from base_link's pose when it first draws), then each
        still's time typed into Studio's playback time field, as a user seeks to a time."""
        drawn = {}
        async with studio_browser.Browser() as browser:
            await browser.open(f"{base}/index.html?ds=remote-file&ds.url={base}/bag.mcap&layoutId=parafoil_sim")
            assert await browser.wait_for("document.querySelectorAll('canvas').length >= 4", 90)
            assert await browser.wait_for("!!document.querySelector('[data-testid=PlaybackTime-text] input')", 60)
            await asyncio.sleep(3.0)  # the first frame drawn: the camera's orientation set
            for name, (t_s, _, _) in stills.items():
                await browser.evaluate("(() => { const field = document.querySelector("
                                       "'[data-testid=PlaybackTime-text] input'); field.focus(); field.select(); })()")
                await browser.send("Input.insertText", text=f"{t_s:.3f}")
                for kind in ("keyDown", "keyUp"):
                    await browser.send("Input.dispatchKeyEvent", type=kind, key="Enter", code="Enter",
                                       windowsVirtualKeyCode=13, text="\r" if kind == "keyDown" else "")
                assert await browser.wait_for(f"Math.abs(({STUDIO_SHOWN_S}) - {t_s}) < 0.002", 20), t_s
                await asyncio.sleep(3.0)  # the seeked frame drawn
                shot = await browser.screenshot(str(ARTIFACTS / f"foxglove_studio_bag_{name}.png"))
                box = max(await browser.evaluate(CANVASES), key=lambda box: box[2] * box[3])
                drawn[name] = scene_of(shot, box)
                drawn[name]["diagnostics"] = await browser.evaluate(DIAGNOSTICS_SHOWN)
            return drawn, list(browser.errors)

    with studio_browser.serve_viewer(LAYOUT, bag) as base:
        drawn, errors = asyncio.run(replay(base))
    assert errors == []
    for name, replayed in drawn.items():  # the same scene, the same camera: the bag's panel is shorter by its
        seen = live[name]                 # playback bar, and the view's vertical field is fixed
        assert body_at_base_link(replayed) and replayed["ground"] > 0.05, (name, replayed)
        assert replayed["diagnostics"], name  # the diagnostics panel shows the node's status
        assert (replayed["canopy_n"] == 0) == (seen["canopy_n"] == 0), (name, seen, replayed)
        if seen["canopy_n"]:
            for size, power in (("canopy_n", 2), ("canopy_span", 1)):
                ratio = (replayed[size] / replayed["height"] ** power) / (seen[size] / seen["height"] ** power)
                assert ratio == pytest.approx(1.0, abs=0.12), (name, size, seen, replayed)
            rise = [(scene["payload_y"] - scene["canopy_y"]) / scene["height"] for scene in (seen, replayed)]
            assert rise[1] == pytest.approx(rise[0], abs=0.02), (name, seen, replayed)
