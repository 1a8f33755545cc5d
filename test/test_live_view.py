"""The Foxglove live view, with a real WebSocket client (the `websockets` package) speaking the
Foxglove protocol to the node's server, next to a DDS visualiser (docs/ros.md, "Foxglove")."""
import asyncio
import json
import os
import runpy
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Joy
from std_msgs.msg import String
from std_srvs.srv import Trigger
from tf2_msgs.msg import TFMessage

import ros_harness as rh
from conftest import CONFIG, free_port
from parafoil_sim_ros.bags.bag_reading import messages_of
from parafoil_sim_ros.bags.resim import resimulate
from parafoil_sim_ros.bags.schema import message_class, schema_text
from parafoil_sim_ros.model.executive.observation import FLYING

SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA, TIME, SERVICE_RESPONSE = 0x01, 0x02, 0x03   # server binary opcodes
CLIENT_MESSAGE_DATA, SERVICE_CALL = 0x01, 0x02             # client binary opcodes


class FoxgloveClient:
    """A minimal viewer: server info, advertisements, subscriptions, binary messages and time."""

    def __init__(self, websocket):
        self.ws = websocket
        self.info = None
        self.channels = {}        # topic -> advertised channel
        self.messages = {}        # subscription id -> [(log time, payload)]
        self.times = []
        self.services = {}        # name -> advertised service
        self.answers = {}         # call id -> (encoding, payload) or the failure's message

    async def read(self, seconds, until=None):
        loop = asyncio.get_running_loop()
        end = loop.time() + seconds
        while loop.time() < end and not (until and until()):
            try:
                frame = await asyncio.wait_for(self.ws.recv(), timeout=max(0.01, end - loop.time()))
            except asyncio.TimeoutError:
                break
            if isinstance(frame, str):
                message = json.loads(frame)
                if message["op"] == "serverInfo":
                    self.info = message
                elif message["op"] == "advertise":
                    self.channels.update({c["topic"]: c for c in message["channels"]})
                elif message["op"] == "advertiseServices":
                    self.services.update({s["name"]: s for s in message["services"]})
                elif message["op"] == "serviceCallFailure":
                    self.answers[message["callId"]] = message["message"]
            elif frame[0] == MESSAGE_DATA:
                subscription, log_time = struct.unpack_from("<IQ", frame, 1)
                self.messages.setdefault(subscription, []).append((log_time, bytes(frame[13:])))
            elif frame[0] == TIME:
                self.times.append(struct.unpack_from("<Q", frame, 1)[0])
            elif frame[0] == SERVICE_RESPONSE:
                _, call_id, length = struct.unpack_from("<III", frame, 1)
                self.answers[call_id] = (bytes(frame[13:13 + length]).decode(), bytes(frame[13 + length:]))

    async def call(self, name, call_id, seconds=5.0):
        """Call a Trigger service with an empty request: its answer, a Trigger.Response or the failure's text."""
        request = serialize_message(Trigger.Request())
        await self.ws.send(struct.pack("<BIII", SERVICE_CALL, self.services[name]["id"], call_id, 3) + b"cdr" + request)
        await self.read(seconds, until=lambda: call_id in self.answers)
        answer = self.answers[call_id]
        return answer if isinstance(answer, str) else deserialize_message(answer[1], Trigger.Response)

    async def subscribe(self, subscription_id, topic, wait_s=5.0):
        """Subscribe to topic once it is advertised: a server may advertise its channels over
        several messages, the last ones after a viewer connected."""
        if topic not in self.channels:
            await self.read(wait_s, until=lambda: topic in self.channels)
        await self.ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": subscription_id, "channelId": self.channels[topic]["id"]}]}))


async def view(port, script, wait_s=20.0, channels=("/odom", "/phase")):
    """Connect (the node may still be starting: retry until wait_s), wait until channels are
    advertised (a server may advertise its channels over several messages), run script, return
    the client."""
    from websockets.asyncio.client import connect
    loop = asyncio.get_running_loop()
    deadline = loop.time() + wait_s
    while True:
        try:
            websocket = await connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL])
            break
        except OSError:
            if loop.time() > deadline:
                raise
            await asyncio.sleep(0.2)
    async with websocket:
        client = FoxgloveClient(websocket)
        await client.read(10.0, until=lambda: client.info and all(topic in client.channels for topic in channels))
        await script(client)
        return client


def test_a_foxglove_viewer_gets_every_topic_as_in_the_bags_and_the_same_odom_as_dds(visualiser):
    visualiser.subscribe(Odometry, "/odom")
    port = free_port()

    async def script(client):
        await client.subscribe(1, "/odom")
        await client.subscribe(3, "/tf")
        await client.read(2.0)
        await client.subscribe(2, "/phase")  # latched, subscribed late: its last message comes at once
        await client.read(1.0)

    with rh.running_node(params={"foxglove_port": port, "foxglove_max_rate_hz": 0.0}):  # every step
        visualiser.wait_for("/odom", 10)
        client = asyncio.run(view(port, script))
        dds = {(m.header.stamp.sec, m.header.stamp.nanosec): m for _, m in visualiser.get("/odom")}

    assert "time" in client.info["capabilities"]  # steering is announced but refused by default (the tests below)
    for topic in ("/odom", "/pose", "/twist", "/clock", "/diagnostics", "/air_data/wind", "/toggles/applied",
                  "/phase", "/tf"):
        channel = client.channels[topic]
        assert channel["encoding"] == "cdr" and channel["schemaEncoding"] == "ros2msg"
        assert channel["schema"] == schema_text(channel["schemaName"])  # the bags' schema text
    odometry = [(t, deserialize_message(data, Odometry)) for t, data in client.messages[1]]
    assert len(odometry) > 100
    matched = 0
    for log_time, message in odometry:
        assert log_time == message.header.stamp.sec * 10**9 + message.header.stamp.nanosec  # sim time
        twin = dds.get((message.header.stamp.sec, message.header.stamp.nanosec))
        if twin is not None:
            assert serialize_message(twin) == serialize_message(message)
            matched += 1
    assert matched > 100
    assert [deserialize_message(d, String).data for _, d in client.messages[2]][:1] == [FLYING]
    # the late subscriber's copy is stamped with the frame it went out with, not the run's start
    latched_at_ns = client.messages[2][0][0]
    assert latched_at_ns > odometry[0][0] + 1_500_000_000 and latched_at_ns <= client.times[-1]
    assert client.times == sorted(client.times) and len(client.times) > 100
    # map -> base_link for the 3D panel, the odometry's pose
    assert client.channels["/tf"]["schemaName"] == "tf2_msgs/msg/TFMessage"
    by_stamp = {t: m for t, m in odometry}
    transforms = [(t, deserialize_message(data, TFMessage).transforms) for t, data in client.messages[3]]
    assert len(transforms) > 100
    for log_time, (transform,) in transforms:
        assert (transform.header.frame_id, transform.child_frame_id) == ("map", "base_link")
        if log_time in by_stamp:
            pose = by_stamp[log_time].pose.pose
            translation = transform.transform.translation
            assert (translation.x, translation.z) == (pose.position.x, pose.position.z)
            assert transform.transform.rotation == pose.orientation
    assert abs(client.times[-1] - odometry[-1][0]) < 200_000_000  # the server's time is sim time


def test_a_viewer_steers_only_when_foxglove_client_publish_is_on(visualiser):
    visualiser.subscribe(Joy, "/toggles/applied")
    port = free_port()
    joy_schema = schema_text("sensor_msgs/msg/Joy")

    async def steer(client):
        await client.ws.send(json.dumps({"op": "advertise", "channels": [
            {"id": 7, "topic": "/toggles", "encoding": "cdr", "schemaName": "sensor_msgs/msg/Joy",
             "schema": joy_schema, "schemaEncoding": "ros2msg"}]}))
        for _ in range(30):
            await client.ws.send(struct.pack("<BI", CLIENT_MESSAGE_DATA, 7) + serialize_message(Joy(axes=[0.0, 1.0])))
            await client.read(0.05)

    for allowed in (False, True):
        visualiser.clear()
        with rh.running_node(params={"foxglove_port": port, "foxglove_client_publish": str(allowed).lower()}):
            visualiser.wait_for("/toggles/applied", 10)
            client = asyncio.run(view(port, steer))
            right = max(m.axes[1] for _, m in visualiser.get("/toggles/applied"))
        assert {"clientPublish", "services"} <= set(client.info["capabilities"])  # announced: the opt-in is live
        if allowed:
            assert right > 0.9
        else:
            assert right == 0.0


def test_a_viewer_resets_and_acts_through_the_protocols_services_only_while_allowed_and_it_is_recorded(tmp_path,
                                                                                                      visualiser):
    """reset and deploy as services of the view: refused with the reason while foxglove_client_publish is
    false, answered as the DDS services answer once it is set true live; the viewer's reset starts a new
    bag and its deploy is recorded on jump_actions, as a console's would be."""
    port = free_port()
    outcome = {}

    async def script(client):
        await client.read(2.0, until=lambda: {"/reset", "/deploy"} <= client.services.keys())
        outcome["services"] = dict(client.services)
        outcome["refused"] = await client.call("/reset", 1)
        allowed = Parameter("foxglove_client_publish", value=True).to_parameter_msg()
        request = SetParameters.Request(parameters=[allowed])
        assert visualiser.call(SetParameters, "/parafoil_sim/set_parameters", request).results[0].successful
        outcome["deploy"] = await client.call("/deploy", 2)
        outcome["reset"] = await client.call("/reset", 3)

    params = {"foxglove_port": port, "record": "true", "bag_dir": tmp_path,
              "scenario": CONFIG / "scenarios" / "jump.yaml"}
    with rh.running_node(params=params):
        asyncio.run(view(port, script))
        time.sleep(1.0)
    services = outcome["services"]
    assert {"/deploy", "/cutaway", "/deploy_reserve", "/reset"} <= services.keys()
    assert services["/reset"]["type"] == "std_srvs/srv/Trigger"
    assert services["/reset"]["request"]["schema"] == ""  # Trigger's request has no fields
    assert services["/reset"]["response"]["schema"].startswith("bool success")
    assert isinstance(outcome["refused"], str) and "foxglove_client_publish is false" in outcome["refused"]
    assert outcome["deploy"].success, outcome["deploy"]
    assert outcome["reset"].success and "run 1 started" in outcome["reset"].message
    bags = sorted(p.parent for p in tmp_path.rglob("metadata.yaml"))
    assert len(bags) == 2  # the viewer's reset finished the first run's bag and opened a second
    actions = [m.decode(String).data for m in messages_of(bags[0]) if m.topic == "/jump_actions"]
    assert actions == ["deploy"]
    steps, diverged_at, detail = resimulate(bags[0])  # the viewer's deploy re-flies as recorded
    assert diverged_at is None and steps > 0, detail


def test_a_catch_up_burst_sends_no_frame_closer_than_the_cap_in_the_viewers_time(monkeypatch):
    # The node steps at 100 Hz of sim time; after a late tick it takes the steps it owes at once. The
    # frames that go out stay 1 / max_rate_hz apart in wall time and (within a step) in sim stamps.
    from parafoil_sim_ros.node import live_view
    wall = [0.0]
    monkeypatch.setattr(live_view.time, "monotonic", lambda: wall[0])
    # port 0: the kernel's own choice at bind; a port found free beforehand can be taken in between
    # (a full run once found 37923 in use at the bind)
    view = live_view.LiveView("127.0.0.1", 0, "/toggles", max_rate_hz=30.0)
    try:
        sent, step_ns = [], 10_000_000
        for k in range(1, 400):
            # on time at 100 Hz, except that steps 50m + 1 .. 50m + 5 come late, all taken at the
            # instant of the last (a catch-up burst after a 40 ms stall)
            wall[0] = 0.01 * (k + 4 - (k - 1) % 50 if (k - 1) % 50 < 5 else k)
            view.begin_frame(k * step_ns)
            if view._frame_time_ns is not None:
                sent.append((wall[0], k * step_ns))
    finally:
        view.close()
    gaps_wall = [b[0] - a[0] for a, b in zip(sent, sent[1:])]
    gaps_stamp = [(b[1] - a[1]) / 1e9 for a, b in zip(sent, sent[1:])]
    assert min(gaps_wall) >= 1.0 / 30.0 - 1e-12 and min(gaps_stamp) >= 0.03 - 1e-9
    assert 20.0 < len(sent) / (sent[-1][1] / 1e9) <= 31.0


@pytest.mark.timed
@pytest.mark.ros
def test_the_live_view_sends_each_channel_at_no_more_than_foxglove_max_rate_hz_all_from_the_same_steps():
    port = free_port()

    async def script(client):
        await client.subscribe(1, "/odom")
        await client.subscribe(2, "/markers")
        await client.subscribe(3, "/pose")
        await client.read(3.0)

    with rh.running_node(params={"foxglove_port": port}):  # the default cap, 30 Hz
        client = asyncio.run(view(port, script, channels=("/odom", "/markers", "/pose")))
    odom_s = [t / 1e9 for t, _ in client.messages[1]]
    rate_hz = (len(odom_s) - 1) / (odom_s[-1] - odom_s[0])  # sim time runs at wall time here
    assert 20.0 <= rate_hz <= 31.0  # 100 Hz on DDS, capped for the viewer
    assert min(odom_s[i + 1] - odom_s[i] for i in range(len(odom_s) - 1)) >= 0.03 - 1e-9
    # one schedule for a whole frame: the viewer's odom and pose come from the same steps
    pose_s = [t / 1e9 for t, _ in client.messages[3]]
    both = max(odom_s[0], pose_s[0]), min(odom_s[-1], pose_s[-1])
    assert {t for t in odom_s if both[0] <= t <= both[1]} == {t for t in pose_s if both[0] <= t <= both[1]}
    markers_s = [t / 1e9 for t, _ in client.messages[2]]
    assert (len(markers_s) - 1) / (markers_s[-1] - markers_s[0]) == pytest.approx(10.0, rel=0.15)  # under the cap


@pytest.mark.ros
def test_a_paused_run_shows_in_the_view_where_it_stands_not_the_last_frame_the_cap_let_through(visualiser):
    """At 5 Hz a frame goes out every 20th step, so the step the run pauses after is almost never one
    of them: the view sends the held-back newest step once the run pauses (what Studio draws, and the
    time it shows, are then the node's)."""
    from std_srvs.srv import SetBool
    visualiser.subscribe(Odometry, "/odom")
    port = free_port()
    outcome = {}

    async def script(client):
        await client.subscribe(1, "/odom")
        await client.subscribe(2, "/tf")
        await client.read(2.0)
        for attempt in range(3):  # each pause: the view's newest state against the node's over DDS
            assert visualiser.call(SetBool, "/pause", SetBool.Request(data=True)).success
            await client.read(1.0)
            newest = visualiser.get("/odom")[-1][1].header.stamp
            outcome[attempt] = (newest.sec * 10**9 + newest.nanosec, client.messages[1][-1][0],
                                client.messages[2][-1][0], client.times[-1])
            assert visualiser.call(SetBool, "/pause", SetBool.Request(data=False)).success
            await client.read(1.0)

    with rh.running_node(params={"foxglove_port": port, "foxglove_max_rate_hz": 5.0}):
        asyncio.run(view(port, script, channels=("/odom", "/tf")))
    for node_ns, odom_ns, tf_ns, time_ns in outcome.values():
        assert odom_ns == tf_ns == time_ns == node_ns, outcome


LAYOUT = rh.REPO / "config" / "foxglove" / "parafoil_sim.json"
foxglove_viewer = runpy.run_path(str(rh.REPO / "test" / "helpers" / "foxglove_viewer.py"))  # the benchmark's viewer
STUDIO_PANEL_TYPES = {"3D", "Plot", "DiagnosticSummary"}  # as Foxglove Studio 1.48's panel list names them


def mosaic_leaves(node):
    """The panel ids of a react-mosaic split tree (a leaf is an id, a split has first and second)."""
    if isinstance(node, str):
        return [node]
    assert set(node) >= {"first", "second", "direction"} and node["direction"] in ("row", "column")
    return mosaic_leaves(node["first"]) + mosaic_leaves(node["second"])


def plotted_value(message, path):
    """The number a plot series' message path names in a decoded message: fields and [index], the
    subset the layout uses (a trailing .@derivative is taken over the series, not here)."""
    value = message
    for part in path.split(".")[1:]:
        if part == "@derivative":
            break
        name, _, index = part.partition("[")
        value = getattr(value, name)
        if index:
            value = value[int(index.rstrip("]"))]
    return float(value)


@pytest.mark.ros
def test_the_shipped_layout_is_the_classic_format_and_every_series_plots_by_header_stamp_from_the_live_view():
    """The layout the README imports, read as Foxglove Studio 1.48 and Lichtblick read one (the classic
    format: configById, a mosaic tree of its ids, globalVariables, userNodes, playbackConfig), against
    the live view: every topic it draws is offered, every plot series resolves to a number in the
    decoded message and is stamped by a header equal to the frame's time, the vertical-speed
    derivative taken over header stamps is a steady canopy sink within half of its median (by arrival
    time it spikes), and
    the 3D panel's followed frame comes on /tf from map."""
    layout = json.loads(LAYOUT.read_text())
    assert set(layout) == {"configById", "layout", "globalVariables", "userNodes", "playbackConfig"}
    panels = layout["configById"]
    assert sorted(mosaic_leaves(layout["layout"])) == sorted(panels)
    assert {panel_id.split("!")[0] for panel_id in panels} == STUDIO_PANEL_TYPES
    series = [path for config in panels.values() for path in config.get("paths", [])]
    assert series and all(path["timestampMethod"] == "headerStamp" for path in series)
    topics = sorted(foxglove_viewer["layout_topics"](LAYOUT))
    port = free_port()

    async def script(client):
        for subscription, topic in enumerate(topics):
            await client.subscribe(subscription, topic)
        await client.read(4.0)

    with rh.running_node(params={"foxglove_port": port}):
        client = asyncio.run(view(port, script))
    decoded = {}
    for subscription, topic in enumerate(topics):
        channel = client.channels[topic]  # every topic the layout draws is offered
        message_type = message_class(channel["schemaName"])
        decoded[topic] = [(t, deserialize_message(data, message_type)) for t, data in client.messages[subscription]]
        assert decoded[topic], topic
    for path in series:
        topic = path["value"].split(".")[0]
        points = []
        for log_time, message in decoded[topic]:
            stamp = message.header.stamp
            assert stamp.sec * 10**9 + stamp.nanosec == log_time  # the header stamp is the frame's sim time
            points.append((stamp.sec + stamp.nanosec * 1e-9, plotted_value(message, path["value"])))
        assert len(points) > 50 and all(abs(value) < 1e5 for _, value in points), path
        if path["value"].endswith(".@derivative"):
            rates = [(b[1] - a[1]) / (b[0] - a[0]) for a, b in zip(points, points[1:])]
            sink = sorted(rates)[len(rates) // 2]
            assert sink < 0 and all(abs(rate - sink) < 0.5 * abs(sink) for rate in rates), (min(rates), max(rates))
    scene = next(config for panel_id, config in panels.items() if panel_id.startswith("3D!"))
    frames = {(t.header.frame_id, t.child_frame_id) for _, m in decoded["/tf"] for t in m.transforms}
    assert ("map", scene["followTf"]) in frames
    # every marker in a frame the 3D panel can place: map, or base_link through /tf
    assert {marker.header.frame_id for _, m in decoded["/markers"] for marker in m.markers} == {"map", "base_link"}


PROBE_PAGE = """<!doctype html><script>
const ws = new WebSocket("ws://127.0.0.1:%d", ["foxglove.sdk.v1"]);
ws.onmessage = (e) => {
  if (typeof e.data === "string" && e.data.includes("serverInfo")) window.result = "serverInfo";
};
ws.onerror = () => { window.result = window.result || "refused"; };
</script>"""


@pytest.mark.ros
@pytest.mark.browser
def test_only_pages_from_allowed_origins_reach_the_live_view_in_a_real_browser(tmp_path):
    """A page this machine serves (http://127.0.0.1) gets the server's info; the same page served
    as another site (http://evil.test, resolved to this machine by Chromium's host rules) is refused,
    and a client sending that Origin gets HTTP 403; a client that sends none is not a page, and connects."""
    import http.server
    import threading
    import studio_browser
    from websockets.asyncio.client import connect
    from websockets.exceptions import InvalidStatus
    port = free_port()
    (tmp_path / "probe.html").write_text(PROBE_PAGE % port)
    handler = lambda *a, **k: http.server.SimpleHTTPRequestHandler(*a, directory=str(tmp_path), **k)  # noqa: E731
    pages = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=pages.serve_forever, daemon=True).start()
    page_port = pages.server_address[1]

    async def probe(site):
        async with studio_browser.Browser(host_map=["evil.test"]) as browser:
            await browser.open(f"http://{site}:{page_port}/probe.html")
            return await browser.wait_for("window.result", 15)

    async def client(origin):
        try:
            async with connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], origin=origin) as websocket:
                return json.loads(await asyncio.wait_for(websocket.recv(), 10))["op"]
        except InvalidStatus as error:
            return error.response.status_code

    try:
        with rh.running_node(params={"foxglove_port": port}):
            asyncio.run(view(port, lambda client: asyncio.sleep(0)))  # the view is up
            assert asyncio.run(probe("127.0.0.1")) == "serverInfo"
            assert asyncio.run(probe("evil.test")) == "refused"
            assert asyncio.run(client("http://evil.test")) == 403
            assert asyncio.run(client("null")) == 403
            assert asyncio.run(client("http://localhost:5173")) == "serverInfo"
            assert asyncio.run(client(None)) == "serverInfo"
    finally:
        pages.shutdown()


def listening_tcp_ports(pid):
    """The TCP ports a process listens on, from /proc: its socket inodes matched in net/tcp and tcp6."""
    inodes = set()
    for fd in (Path("/proc") / str(pid) / "fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    ports = set()
    for table in ("tcp", "tcp6"):
        for line in (Path("/proc") / str(pid) / "net" / table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A" and fields[9] in inodes:  # state LISTEN
                ports.add(int(fields[1].rsplit(":", 1)[1], 16))
    return ports


@pytest.mark.ros
def test_the_node_listens_on_the_views_port_alone_and_every_listener_refuses_a_foreign_origin():
    """Every TCP socket the node listens on (read from /proc) is tried with a foreign page's Origin,
    with viewers allowed to steer: each answers 403; the view's port speaks both the protocol's
    names (Foxglove Studio 1.x offers foxglove.websocket.v1)."""
    from websockets.asyncio.client import connect
    from websockets.exceptions import InvalidStatus
    port = free_port()

    async def attempt(listener, origin, subprotocol=SUBPROTOCOL):
        try:
            async with connect(f"ws://127.0.0.1:{listener}", subprotocols=[subprotocol], origin=origin) as websocket:
                return json.loads(await asyncio.wait_for(websocket.recv(), 10))["op"]
        except InvalidStatus as error:
            return error.response.status_code

    with rh.running_node(params={"foxglove_port": port, "foxglove_client_publish": "true"}) as node:
        asyncio.run(view(port, lambda client: asyncio.sleep(0)))  # the view is up
        listeners = listening_tcp_ports(node.pid)
        answers = {listener: asyncio.run(attempt(listener, "https://evil.example")) for listener in listeners}
        studio = asyncio.run(attempt(port, None, "foxglove.websocket.v1"))
    assert listeners == {port}
    assert answers == {port: 403}
    assert studio == "serverInfo"


def diagnostic_values(visualiser):
    return [(t, {kv.key: kv.value for kv in m.status[0].values}) for t, m in visualiser.get("/diagnostics")]


@pytest.mark.timed
@pytest.mark.ros
@pytest.mark.slow
def test_a_viewer_that_stops_answering_is_closed_within_5_s_and_the_nodes_memory_stays_bounded(visualiser):
    """A viewer subscribed to every channel at every step is stopped (SIGSTOP: its kernel still takes
    data, but nothing answers the server's pings): /diagnostics counts it gone within the ping's
    interval and timeout and the closing handshake's timeout (5 s) and its own second, and the
    node's resident memory grows by less than 20 MB over 12 s."""
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    port = free_port()
    with rh.running_node(params={"foxglove_port": port, "foxglove_max_rate_hz": 0.0}) as node:
        asyncio.run(view(port, lambda client: asyncio.sleep(0)))
        viewer = subprocess.Popen([sys.executable, str(rh.REPO / "test" / "helpers" / "foxglove_viewer.py"),
                                   str(port)], cwd=rh.REPO, stdout=subprocess.PIPE, text=True)
        try:
            viewers_counted(visualiser, "1", after_s=0.0, timeout_s=20)
            rss_before_kb = rh.resident_kb(node.pid)
            viewer.send_signal(signal.SIGSTOP)
            stopped_at = time.monotonic()
            closed_after_s = viewers_counted(visualiser, "0", after_s=stopped_at, timeout_s=15) - stopped_at
            time.sleep(12.0 - closed_after_s)
            rss_after_kb = rh.resident_kb(node.pid)
        finally:
            viewer.send_signal(signal.SIGCONT)
            viewer.kill()
            viewer.wait()
    assert closed_after_s < 5.0 + 1.0 + 0.5  # ping interval, timeout, closing; the diagnostics' second
    assert rss_after_kb - rss_before_kb < 20_000


def viewers_counted(visualiser, count, after_s, timeout_s):
    """When /diagnostics, received after after_s (monotonic), first says count viewers are connected."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for received_s, values in diagnostic_values(visualiser):
            if received_s > after_s and values.get("view_viewers") == count:
                return received_s
        time.sleep(0.05)
    raise AssertionError(f"/diagnostics never said {count} viewers within {timeout_s} s")


@pytest.mark.timed
@pytest.mark.ros
@pytest.mark.slow
def test_a_viewer_whose_link_stalls_for_1_2_s_is_sent_the_newest_state_and_never_a_backlog(visualiser):
    """A viewer reading every step's messages stops reading for 1.2 s (test/helpers/stalled_viewer.py,
    a 16 kB receive buffer; within the ping's timeout): the server's queue for it holds one message a
    channel and the kernel's buffers a fraction of a second, so what arrives late after the stall
    spans under 0.6 s of sim time (a queue kept in full would deliver all 1.2 s of it, in order),
    then the stream skips to now, and the diagnostics count the skipped messages."""
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    port = free_port()
    with rh.running_node(params={"foxglove_port": port, "foxglove_max_rate_hz": 0.0}):
        asyncio.run(view(port, lambda client: asyncio.sleep(0)))
        stalled = subprocess.run([sys.executable, str(rh.REPO / "test" / "helpers" / "stalled_viewer.py"),
                                  str(port), "2.0", "1.2"], cwd=rh.REPO, capture_output=True, text=True, timeout=60)
        time.sleep(1.2)  # a diagnostics message after it
    assert stalled.returncode == 0, stalled.stderr
    seen = json.loads(stalled.stdout)
    assert seen["closed"] is None, seen["closed"]
    odom = seen["odom"]
    before = [(t, stamp / 1e9) for t, stamp, phase in odom if phase == 0]
    after = [(t, stamp / 1e9) for t, stamp, phase in odom if phase == 1]
    assert len(before) > 100 and len(after) > 100
    # sim time runs at wall time (timed: the node alone on the machine keeps it): the lag is the
    # receive time less the stamp, less its median before
    offset = sorted(t - stamp for t, stamp in before)[len(before) // 2]
    lags = [t - stamp - offset for t, stamp in after]
    stale = [stamp for (_, stamp), lag in zip(after, lags) if lag > 0.1]
    assert stale and max(stale) - min(stale) < 0.6  # what the buffers held when it stalled, not 1.2 s
    assert max(b[1] - a[1] for a, b in zip(after, after[1:])) > 0.3  # then skipped to now
    assert max(lags[len(lags) // 2:]) < 0.05  # and live
    assert int(diagnostic_values(visualiser)[-1][1]["view_messages_skipped"]) > 0
