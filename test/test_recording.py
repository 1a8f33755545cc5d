"""Recording to MCAP, crash recovery, replay, re-simulation and the debrief plot, over real DDS."""
import os
import resource
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from mcap.reader import make_reader
from mcap.records import Metadata
from mcap.writer import Writer
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

import ros_harness as rh
from conftest import REPO
from msg_adapters.state import stamp_ns
from parafoil_sim_ros.bags.bag_files import SETUP_METADATA, mcap_file, sealed_setup
from parafoil_sim_ros.bags.mcap_records import read_records
from parafoil_sim_ros.bags.recorder import BAG_MARKER, BAG_MARKER_TEXT
from parafoil_sim_ros.bags.resim import resimulate

pytestmark = pytest.mark.usefixtures("ros")
SAMPLE = REPO / "bags" / "sample_toggles"
DT_NS = 10_000_000
STATE_TOPICS = {"/pose": "geometry_msgs/msg/PoseStamped", "/twist": "geometry_msgs/msg/TwistStamped",
                "/odom": "nav_msgs/msg/Odometry", "/air_data/velocity": "geometry_msgs/msg/Vector3Stamped",
                "/air_data/wind": "geometry_msgs/msg/Vector3Stamped", "/clock": "rosgraph_msgs/msg/Clock",
                "/air_data/static_pressure": "sensor_msgs/msg/FluidPressure",
                "/air_data/temperature": "sensor_msgs/msg/Temperature", "/toggles/applied": "sensor_msgs/msg/Joy"}


TOOLS = {"recover": "parafoil-bag-recover", "replay": "parafoil-replay", "resim": "parafoil-resim",
         "plot": "parafoil-plot"}


def tool(name, *args, timeout=120):
    """One of the bag tools as its own process, the installed command a user runs."""
    return subprocess.run([rh.command(TOOLS[name]), *map(str, args)], cwd=REPO,
                          env={**os.environ, **rh.ROS_ENV}, capture_output=True, text=True, timeout=timeout)


def bag_dirs(root):
    return sorted(p for p in Path(root).iterdir() if p.is_dir())


def rosbags_read(target):
    """{topic: [(log_time, message)]} read by rosbags (pure Python, no ROS)."""
    out = {}
    with AnyReader([Path(target)], default_typestore=get_typestore(Stores.ROS2_KILTED)) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for connection, log_time, raw in reader.messages():
            out.setdefault(connection.topic, []).append((log_time, reader.deserialize(raw, connection.msgtype)))
    return out, types


@pytest.mark.timed
def test_a_live_run_records_a_bag_that_rosbags_and_mcap_read(tmp_path, visualiser):
    visualiser.subscribe(PoseStamped, "/pose")
    with rh.running_node(params={"record": "true", "bag_dir": tmp_path}):
        visualiser.wait_for("/pose", 10)
        trainee = rh.console("/toggles", "reliable", "1.5:0,0.4", "1.0:0.2,0.2")
        assert trainee.wait(30) == 0
        start = time.monotonic()
        time.sleep(0.5)
    wall_s = time.monotonic() - start + 2.5
    (bag,) = bag_dirs(tmp_path)
    metadata = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    for target in (bag, mcap_file(bag)):  # the directory and the bare file
        messages, types = rosbags_read(target)
        for topic, msg_type in STATE_TOPICS.items():
            assert types[topic] == msg_type
        poses = messages["/pose"]
        stamps = np.array([stamp_ns(m.header.stamp) for _, m in poses])
        assert np.all(np.diff(stamps) == DT_NS), "every step recorded, none twice"
        assert all(log_time == stamp_ns(m.header.stamp) for log_time, m in poses)  # log_time is sim time
        assert len(poses) > 0.9 * 100 * wall_s
        assert len(messages["/toggles"]) >= 40  # what the node received, at 20 Hz for 2.5 s
        assert all(len(m.axes) == 2 for _, m in messages["/toggles"])
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in metadata["topics_with_message_count"]}
    offered = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"][0]
               for t in metadata["topics_with_message_count"]}
    # what the node's publishers offer (sim_node.STATUS_QOS), as rosbag2 records it: sim_status a
    # deadline and a liveliness lease, the state topics neither (infinite, automatic)
    assert offered["/sim_status"]["deadline"] == {"sec": 0, "nsec": 250_000_000}
    assert offered["/sim_status"]["liveliness"] == "manual_by_topic"
    assert offered["/sim_status"]["liveliness_lease_duration"] == {"sec": 0, "nsec": 500_000_000}
    assert offered["/odom"]["deadline"] == {"sec": 9223372036, "nsec": 854775807}
    assert offered["/odom"]["liveliness"] == "automatic"
    with open(mcap_file(bag), "rb") as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
        assert header.profile == "ros2"
        stats = summary.statistics.channel_message_counts
        for channel_id, channel in summary.channels.items():
            assert stats[channel_id] == counts[channel.topic]
            assert channel.message_encoding == "cdr"
            assert yaml.safe_load(channel.metadata["offered_qos_profiles"]) == [offered[channel.topic]]
            assert summary.schemas[channel.schema_id].encoding == "ros2msg"
        odom_schema = next(summary.schemas[c.schema_id] for c in summary.channels.values() if c.topic == "/odom")
        assert b"MSG: geometry_msgs/PoseWithCovariance" in odom_schema.data
        setup = next(m for m in reader.iter_metadata() if m.name == SETUP_METADATA).metadata
        assert "payload_mass_kg" in setup["scenario_yaml"] and "CL_alpha" in setup["canopy_yaml"]
        assert {a.name for a in reader.iter_attachments()} == {"scenario.yaml", "canopy.yaml"}
    assert metadata["message_count"] == sum(counts.values())
    assert tool("resim", bag).returncode == 0  # and the bag alone reproduces the run


def record_then_signal(tmp_path, visualiser, signum, poses):
    """Record until the visualiser has seen `poses` poses, then send signum; (exit code, last pose
    stamp the visualiser saw, the bag directory)."""
    visualiser.subscribe(PoseStamped, "/pose")
    process = rh.start_node(params={"record": "true", "bag_dir": tmp_path})
    try:
        visualiser.wait_for("/pose", poses, timeout_s=30)
        process.send_signal(signum)
        code = process.wait(15)
    finally:
        rh.stop(process)
    (bag,) = bag_dirs(tmp_path)
    return code, stamp_ns(visualiser.get("/pose")[-1][1].header.stamp), bag


@pytest.mark.timed
@pytest.mark.slow
def test_kill_9_loses_at_most_a_second_and_the_bag_is_recovered(tmp_path, visualiser):
    _, last_seen_ns, bag = record_then_signal(tmp_path, visualiser, signal.SIGKILL, 450)
    assert not (bag / "metadata.yaml").exists()
    spare = tmp_path.parent / f"{tmp_path.name}_spare"
    shutil.copytree(tmp_path, spare)
    result = tool("recover", bag)
    assert result.returncode == 0, result.stderr
    with open(mcap_file(bag), "rb") as stream:
        summary = make_reader(stream).get_summary()  # a seeking reader needs the index: it is there
        assert summary is not None and summary.chunk_indexes
    messages, _ = rosbags_read(bag)
    last_recorded_ns = max(stamp_ns(m.header.stamp) for _, m in messages["/pose"])
    assert last_seen_ns - last_recorded_ns <= 1_000_000_000 + 150_000_000  # <= 1 s (+ delivery slack)
    # the node itself recovers an unfinished bag it finds at start-up, in the background as it steps
    visualiser.clear()
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    with rh.running_node(params={"record": "true", "bag_dir": spare}):
        visualiser.wait_for("/pose", 20)
        visualiser.wait_for("/diagnostics", timeout_s=60, predicate=lambda m: {
            kv.key: kv.value for kv in m.status[0].values}.get("recovery") == "done: 1 unfinished bag(s) at start-up")
    assert (spare / bag.name / "metadata.yaml").exists()


@pytest.mark.timed
@pytest.mark.slow
def test_replay_delivers_the_recorded_messages_in_order_with_the_recorded_spacing(ros):
    visualiser = rh.Visualiser("replay_timing", source_times=True)
    try:
        visualiser.subscribe(PoseStamped, "/pose")
        visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
        recorded, _ = rosbags_read(SAMPLE)
        result = tool("replay", SAMPLE, "--rate", "1", "--wait", "10", "--wait-for", "/pose", "/clock")
        assert result.returncode == 0, result.stderr
        received = visualiser.get("/pose")
        clock_count = len(visualiser.get("/clock"))
    finally:
        visualiser.close()
    stamps_ns = np.array([stamp_ns(m.header.stamp) for _, m in received])
    assert list(stamps_ns) == sorted(stamps_ns) and len(stamps_ns) == len(recorded["/pose"])
    # Messages were written on the recorded schedule (the replayer's own write times against the
    # recorded log times) and kept to it: a replayer that slept each gap after the last write would
    # fall behind by its wake-up latency at every message (about 0.1 ms, 90 ms over this bag), so its
    # error over the last second would stand well above that over the first. A constant latency (the
    # first write goes out at once, the others after a sleep) moves both alike. How closely each
    # message keeps the schedule on a busy machine is the replay benchmark's figure (its spacing
    # percentiles), not this test's.
    written_s = np.array([t for t, _ in received])
    logged_s = np.array([t for t, _ in recorded["/pose"]]) * 1e-9
    schedule_error_ms = ((written_s - written_s[0]) - (logged_s - logged_s[0])) * 1e3
    first_second = logged_s - logged_s[0] < 1.0
    last_second = logged_s[-1] - logged_s < 1.0
    assert np.median(np.diff(written_s)) * 1e3 == pytest.approx(10.0, abs=0.5)
    drift_ms = np.median(schedule_error_ms[last_second]) - np.median(schedule_error_ms[first_second])
    assert abs(drift_ms) < 5.0, f"the replay drifted {drift_ms:.1f} ms from its schedule over the bag"
    assert written_s[-1] - written_s[0] == pytest.approx(logged_s[-1] - logged_s[0], rel=0.02)
    assert clock_count > 0.9 * len(recorded["/clock"])


@pytest.mark.timed
def test_a_replayed_bag_draws_the_recorded_markers_again(visualiser):
    visualiser.subscribe(MarkerArray, "/markers")
    recorded, _ = rosbags_read(SAMPLE)
    assert len(recorded["/markers"]) >= 70  # 10 Hz of a run over 7 s
    result = tool("replay", SAMPLE, "--rate", "4", "--topics", "/markers", "--wait", "10", "--wait-for", "/markers")
    assert result.returncode == 0, result.stderr
    received = [m for _, m in visualiser.get("/markers")]
    assert len(received) == len(recorded["/markers"])
    assert [m.ns for m in received[-1].markers] == [m.ns for m in recorded["/markers"][-1][1].markers]
    assert received[-1].markers[0].pose.position.z == recorded["/markers"][-1][1].markers[0].pose.position.z


@pytest.mark.timed
def test_replay_filters_topics_and_scales_time(visualiser):
    visualiser.subscribe(PoseStamped, "/pose")
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    start = time.monotonic()
    result = tool("replay", SAMPLE, "--rate", "4", "--start-offset", "2", "--topics", "/pose",
                  "--wait", "10", "--wait-for", "/pose")
    elapsed = time.monotonic() - start
    assert result.returncode == 0, result.stderr
    received = visualiser.get("/pose")
    assert visualiser.get("/diagnostics") == []
    sim_s = (stamp_ns(received[-1][1].header.stamp) - stamp_ns(received[0][1].header.stamp)) / 1e9
    recorded = [stamp_ns(m.header.stamp) for _, m in rosbags_read(SAMPLE)[0]["/pose"]]
    assert sim_s == pytest.approx((recorded[-1] - recorded[0]) / 1e9 - 2.0, abs=0.1)
    assert (received[-1][0] - received[0][0]) == pytest.approx(sim_s / 4, rel=0.15)
    assert len(visualiser.get("/clock")) > 0  # /clock published as it goes
    assert elapsed < 20


def test_resimulation_of_a_recorded_run_with_toggle_changes_matches_exactly():
    steps, diverged_at, detail = resimulate(SAMPLE)
    assert diverged_at is None, detail
    assert steps > 700
    result = tool("resim", SAMPLE)
    assert result.returncode == 0 and "identical" in result.stdout


def test_resimulation_reports_the_first_diverging_step(tmp_path):
    # The same bag with one coefficient of the stored canopy changed must not match.
    records = read_records(mcap_file(SAMPLE)).records
    copy = tmp_path / "changed.mcap"
    with open(copy, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2", library="test")
        ids = {}
        for record in records:
            kind = type(record).__name__
            if kind == "Schema":
                ids[("s", record.id)] = writer.register_schema(record.name, record.encoding, record.data)
            elif kind == "Channel":
                ids[("c", record.id)] = writer.register_channel(record.topic, record.message_encoding,
                                                                ids[("s", record.schema_id)], record.metadata)
            elif kind == "Message":
                writer.add_message(ids[("c", record.channel_id)], record.log_time, record.data, record.publish_time)
            elif isinstance(record, Metadata) and record.name == SETUP_METADATA:
                metadata = dict(record.metadata)
                metadata["canopy_yaml"] = metadata["canopy_yaml"].replace("CD0: 0.125", "CD0: 0.126")
                writer.add_metadata(record.name, sealed_setup(metadata))  # changed on purpose, not damaged
        writer.finish()
    steps, diverged_at, detail = resimulate(copy)
    assert diverged_at == 0, detail  # the trimmed initial glide already differs


def test_a_bag_dir_that_cannot_hold_recordings_is_refused_at_start_and_when_record_is_switched_on(
        tmp_path, visualiser):
    """Refused with the reason, never accepted and then failing: a path below a file, and one in /proc."""
    blocked = tmp_path / "a_file"
    blocked.write_text("")
    for bag_dir in (blocked / "bags", Path("/proc/parafoil_sim_bags")):
        result = subprocess.run([rh.command("parafoil-sim"), "--ros-args", "-p", "record:=true", "-p",
                                 f"bag_dir:={bag_dir}", "-p", "foxglove_port:=0"], cwd=REPO,
                                env={**os.environ, **rh.ROS_ENV}, capture_output=True, text=True, timeout=120)
        assert result.returncode == 2 and "Traceback" not in result.stderr + result.stdout
        assert "cannot start" in result.stderr and f"bag_dir {bag_dir} cannot hold recordings" in result.stderr
    visualiser.subscribe(PoseStamped, "/pose")
    with rh.running_node(params={"record": "false", "bag_dir": blocked / "bags"}):
        visualiser.wait_for("/pose", 10)
        switched = visualiser.call(SetParameters, "/parafoil_sim/set_parameters", SetParameters.Request(
            parameters=[Parameter("record", value=True).to_parameter_msg()])).results[0]
        assert not switched.successful and "cannot hold recordings" in switched.reason
    assert blocked.read_text() == ""


def test_a_full_disk_stops_recording_with_a_diagnostic_while_the_node_keeps_stepping(tmp_path, visualiser):
    visualiser.subscribe(PoseStamped, "/pose")
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    limit = lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (120_000, 120_000))  # noqa: E731
    log = open(tmp_path / "node.log", "w")
    with rh.running_node(params={"record": "true", "bag_dir": tmp_path / "bags"}, log=log, preexec_fn=limit):
        stopped = visualiser.wait_for(
            "/diagnostics", timeout_s=30,
            predicate=lambda m: {kv.key: kv.value for kv in m.status[0].values}["recorder"].startswith("stopped"))
        status = stopped[-1].status[0]
        assert status.level == status.WARN and "too large" in status.message.lower()
        visualiser.clear()
        # Stepping, not its rate (the timed tests hold that): a sim second of poses after the stop.
        poses = visualiser.wait_for("/pose", count=100, timeout_s=15)
        stamps_s = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in poses]
        assert all(later > earlier for earlier, later in zip(stamps_s, stamps_s[1:]))
        assert stamps_s[-1] - stamps_s[0] >= 0.98
    log.close()


def test_debrief_plot_of_a_bag(tmp_path):
    out = tmp_path / "debrief.png"
    result = tool("plot", SAMPLE, "-o", out)
    assert result.returncode == 0, result.stderr
    assert out.stat().st_size > 20_000


def test_sigterm_loses_nothing_and_leaves_an_indexed_bag(tmp_path, visualiser):
    code, last_seen_ns, bag = record_then_signal(tmp_path, visualiser, signal.SIGTERM, 150)
    assert code == 0
    assert (bag / "metadata.yaml").exists()
    with open(mcap_file(bag), "rb") as stream:
        assert make_reader(stream).get_summary().chunk_indexes
    messages, _ = rosbags_read(bag)
    assert max(stamp_ns(m.header.stamp) for _, m in messages["/pose"]) >= last_seen_ns


def test_replay_stops_cleanly_on_ctrl_c():
    replay = subprocess.Popen([rh.command("parafoil-replay"), str(SAMPLE), "--loop", "--wait", "0"], cwd=REPO,
                              env={**os.environ, **rh.ROS_ENV}, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True)
    time.sleep(2.5)
    replay.send_signal(signal.SIGINT)
    output, _ = replay.communicate(timeout=15)
    assert replay.returncode == 0, output
    assert "Traceback" not in output


def test_a_recorder_that_falls_behind_stops_taking_messages_but_finishes_the_bag(tmp_path, monkeypatch):
    # A full queue is not a broken disk: what was accepted is written and the file is indexed.
    from std_msgs.msg import String
    from parafoil_sim_ros.bags import recorder as recorder_module
    monkeypatch.setattr(recorder_module, "MAX_QUEUED", 10)
    from msg_adapters.cdr import to_cdr
    recorder = recorder_module.BagRecorder(tmp_path / "run", {"k": "v"}, {}, "test")
    for i in range(2000):
        recorder.record("/chatter", String, to_cdr(String(data=str(i))), 1_000 + i, ("reliable", "volatile", 10))
    recorder.close()
    assert recorder.state.startswith("stopped: disk too slow") and recorder.dropped > 0
    assert (tmp_path / "run" / "metadata.yaml").exists()
    messages, _ = rosbags_read(tmp_path / "run")
    assert len(messages["/chatter"]) == recorder.written == 2000 - recorder.dropped
    assert [m.data for _, m in messages["/chatter"]] == [str(i) for i in range(recorder.written)]


def test_every_bags_disk_work_is_on_the_one_writer_thread_so_a_reset_opens_no_file_on_the_nodes(tmp_path,
                                                                                                monkeypatch):
    # two runs' bags one after the other through one BagWriter, as a reset does;
    # every directory made, file opened and fsync is the writer thread's, and both bags are finished
    import threading
    from std_msgs.msg import String
    from msg_adapters.cdr import to_cdr
    from parafoil_sim_ros.bags import recorder as recorder_module
    threads = []
    real_fsync, real_mkdir, real_open = os.fsync, Path.mkdir, recorder_module.open_writer

    def noted(real):
        def call(*args, **kwargs):
            threads.append(threading.current_thread().name)
            return real(*args, **kwargs)
        return call
    monkeypatch.setattr(recorder_module.os, "fsync", noted(real_fsync))
    monkeypatch.setattr(Path, "mkdir", noted(real_mkdir))
    monkeypatch.setattr(recorder_module, "open_writer", noted(real_open))
    writer = recorder_module.BagWriter()
    recorders = []
    for run in range(2):
        if recorders:
            recorders[-1].finish_later()  # the reset: the last run's bag finished, the next one opened
        recorders.append(recorder_module.BagRecorder(tmp_path / f"run_{run}", {"run": run}, {}, "test",
                                                     writer=writer))
        for i in range(50):
            recorders[-1].record("/chatter", String, to_cdr(String(data=str(i))), 1_000 + i,
                                 ("reliable", "volatile", 10))
    recorders[-1].finish_later()
    writer.close()
    assert threads and set(threads) == {"bag-writer"}, threads
    for run in range(2):
        messages, _ = rosbags_read(tmp_path / f"run_{run}")
        assert [m.data for _, m in messages["/chatter"]] == [str(i) for i in range(50)]


def own_copy_of_sample(path, age_s=0.0):
    """The sample bag as if this node's recorder had written it (its marker file), finished age_s ago."""
    shutil.copytree(SAMPLE, path)
    (path / f"{SAMPLE.name}.mcap").rename(path / f"{path.name}.mcap")
    (path / BAG_MARKER).write_text(BAG_MARKER_TEXT)
    os.utime(path / "metadata.yaml", (time.time() - age_s,) * 2)


def test_bag_dir_max_mb_removes_only_this_nodes_oldest_finished_runs_in_its_own_root_and_no_peer_can_widen_that(
        tmp_path, visualiser):
    bags, elsewhere = tmp_path / "bags", tmp_path / "elsewhere"
    bags.mkdir()
    elsewhere.mkdir()
    for age_s, name in ((300, "oldest"), (200, "older"), (100, "newest")):  # a day's earlier finished runs
        own_copy_of_sample(bags / name, age_s)
    shutil.copytree(SAMPLE, bags / "foreign")            # a bag no recorder of this node wrote
    own_copy_of_sample(bags / "annotated", 400)          # one of ours, with the instructor's notes added
    (bags / "annotated" / "notes.txt").write_text("debrief notes")
    own_copy_of_sample(elsewhere / "other_root", 500)    # another directory's runs
    untouchable = {"foreign", "annotated"}
    sample_mb = sum(f.stat().st_size for f in SAMPLE.rglob("*") if f.is_file()) / 1e6
    visualiser.subscribe(PoseStamped, "/pose")
    set_parameter = lambda name, value: visualiser.call(  # noqa: E731
        SetParameters, "/parafoil_sim/set_parameters",
        SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])).results[0]
    with rh.running_node(params={"record": "true", "bag_dir": bags, "bag_dir_max_mb": 2.05 * sample_mb}):
        visualiser.wait_for("/pose", 10)
        assert rh.wait_until(lambda: not (bags / "oldest").exists())  # retention at start-up, after recovery
        (running,) = [p for p in bags.iterdir() if p.name not in {"older", "newest"} | untouchable]
        assert {p.name for p in bags.iterdir()} == {"older", "newest", running.name} | untouchable  # oldest went
        refused = set_parameter("bag_dir_max_mb", 0.001)  # a peer lowering the limit: refused, nothing goes
        assert not refused.successful and "only be raised" in refused.reason
        moved = set_parameter("bag_dir", str(elsewhere))  # a peer moving the recordings: refused
        assert not moved.successful and "cannot change while running" in moved.reason
        time.sleep(2.0)  # run 0's bag grows past the limit's slack
        visualiser.call(Trigger, "/reset", Trigger.Request())  # run 0's bag finishes; the oldest of ours goes
        assert rh.wait_until(lambda: not (bags / "older").exists())
        # run 1's bag opens once the writer has finished run 0's, which may come after the retention
        assert rh.wait_until(lambda: len({p.name for p in bags.iterdir()} - untouchable) == 3)
        ours = {p.name for p in bags.iterdir()} - untouchable
        assert {"newest", running.name} < ours and len(ours) == 3  # and run 1's bag, here
        assert [p.name for p in elsewhere.iterdir()] == ["other_root"]
        assert set_parameter("bag_dir_max_mb", 100.0 * sample_mb).successful  # raising applies live
    assert (bags / "foreign" / f"{SAMPLE.name}.mcap").exists() and (bags / "annotated" / "notes.txt").exists()
