"""The node and its stations under abuse: a hostile peer on the DDS domain, allowed parameter values
at their limits, damaged and foreign files in bag_dir. Each test is one way of abuse, against the real
node in its own process where ROS is involved."""
import asyncio
import collections
import contextlib
import io
import json
import math
import os
import re
import statistics
import subprocess
import sys
import time

import numpy as np
import pytest
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import Writer
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Joy
from std_msgs.msg import String

import ros_harness as rh
from conftest import CONFIG, REPO, free_port
from msg_adapters.state import stamp_ns
from parafoil_sim_ros.bags.bag_files import mcap_file
from parafoil_sim_ros.bags.bag_reading import messages_of
from parafoil_sim_ros.bags.recovery import recover
from parafoil_sim_ros.bags.recorder import BAG_MARKER, BAG_MARKER_TEXT
from parafoil_sim_ros.bags.resim import resimulate
from parafoil_sim_ros.core.commands import MAX_TOGGLE_AXES, MAX_TOGGLE_BUTTONS, MAX_TOGGLE_FRAME_ID_CHARS
from parafoil_sim_ros.core.inputs import StepInputCap, Toggles
from parafoil_sim_ros.core.session import Session
from parafoil_sim_ros.model import load_scenario
from parafoil_sim_ros.node.live_view import MAX_TOGGLE_CDR_BYTES
from parafoil_sim_ros.node.log_limits import CauseLog
from terminal import Terminal

sys.path.insert(0, str(REPO / "test" / "helpers"))
from unfinished_bags import sample_copies_unfinished  # noqa: E402

SAMPLE = REPO / "bags" / "sample_toggles"
FLOOD = REPO / "test" / "helpers" / "flood_toggles.py"
FLOOD_VIEW = REPO / "test" / "helpers" / "flood_view.py"
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


# -- refused input costs little and logs little (finding 3) ---------------------------------------
def test_cause_log_writes_one_line_a_period_per_cause_and_says_how_many_it_held_back():
    lines, now = [], [0.0]
    log = CauseLog(lines.append, period_s=1.0, clock=lambda: now[0])
    made = []
    for i in range(1000):  # a thousand refused messages in half a second, two causes
        now[0] = i * 0.0005
        log("rejected", lambda: made.append(1) or "rejected toggle message")
        log("clamped", "clamped")
    assert lines == ["rejected toggle message", "clamped"] and len(made) == 1  # text made only when written
    now[0] = 1.0
    log("rejected", "rejected toggle message")
    assert lines[-1] == "rejected toggle message (999 more like it in the last 1 s)"


def test_step_input_cap_records_a_few_a_step_and_always_the_steps_last_one():
    cap = StepInputCap(per_step=4)
    recorded = []
    for i in range(100):  # one 10 ms step of a 10,000 message/s flood
        recorded += cap.offer(10, i)
    recorded += cap.offer(20, "next step")
    assert recorded == [(10, 0), (10, 1), (10, 2), (10, 3), (10, 99), (20, "next step")]
    assert cap.not_recorded == 100 - 5
    assert cap.due() == [] and cap.offer(20, "second") == [(20, "second")]


# -- a flood of toggles (findings 3 and 4) -------------------------------------------------------
@pytest.mark.timed
@pytest.mark.slow
def test_a_flood_of_refused_and_valid_toggles_keeps_the_node_stepping_steering_and_its_bag_bounded_and_exact(
        tmp_path, visualiser):
    """2,000 messages a second for 6 s, three refused or clamped for each valid one: the node keeps
    stepping (sim time at least half of wall time; it fell to a few Hz before), the valid toggles
    steer, the bag records at most four toggles a step plus the step's last valid one, diagnostics
    count the rest, and the bag re-simulates bit for bit."""
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    visualiser.subscribe(Joy, "/toggles/applied")
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    with rh.running_node(params={"record": "true", "bag_dir": tmp_path}):
        visualiser.wait_for("/clock", 10)
        flood = subprocess.run([sys.executable, str(FLOOD), "/toggles", "2000", "6", "0.8"], cwd=REPO,
                               env={**os.environ, **rh.ROS_ENV}, capture_output=True, text=True, timeout=120)
        assert flood.returncode == 0, flood.stderr
        time.sleep(1.5)  # a diagnostics message after the flood
    sent = int(flood.stdout.split()[-1])
    assert sent > 10_000
    clock = [(t, m.clock.sec + m.clock.nanosec * 1e-9) for t, m in visualiser.get("/clock")]
    assert (clock[-1][1] - clock[0][1]) > 0.5 * (clock[-1][0] - clock[0][0])
    assert max(m.axes[1] for _, m in visualiser.get("/toggles/applied")) > 0.75  # the valid ones steer
    values = {kv.key: kv.value for kv in visualiser.get("/diagnostics")[-1][1].status[0].values}
    assert int(values["toggles_not_recorded"]) > 0
    (bag,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    toggles = [m.log_time_ns for m in messages_of(bag, topics=["/toggles"])]
    per_step = {t: toggles.count(t) for t in set(toggles)}
    assert max(per_step.values()) <= 5 and len(toggles) + int(values["toggles_not_recorded"]) <= sent
    steps, diverged_at, detail = resimulate(bag)
    assert diverged_at is None and steps > 300, detail


def flood_toggles(*args):
    """Run test/helpers/flood_toggles.py with args; how many messages it sent."""
    flood = subprocess.run([sys.executable, str(FLOOD), "/toggles", *map(str, args)], cwd=REPO,
                           env={**os.environ, **rh.ROS_ENV}, capture_output=True, text=True, timeout=120)
    assert flood.returncode == 0, flood.stderr
    return int(flood.stdout.split()[-1])


@pytest.mark.timed
@pytest.mark.slow
def test_padded_toggles_are_refused_unrecorded_and_a_devices_largest_recorded_within_the_bound_over_dds(
        tmp_path, visualiser):
    """A peer pads its toggle messages with 100,000 axes (400 kB each, 100 a second for 4 s): every one
    is refused and none reaches the bag (they grew it by about 70 MB a second before). Then the largest
    message a device could send (64 axes, 128 buttons, a 64-character frame id) at 2,000 a second for 3 s:
    it steers, and the bag holds at most five a step, each within MAX_TOGGLE_CDR_BYTES, which bounds
    what toggles can add to 5 x 100 x that a sim second; the bag re-simulates bit for bit."""
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    visualiser.subscribe(Joy, "/toggles/applied")
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    with rh.running_node(params={"record": "true", "bag_dir": tmp_path}):
        visualiser.wait_for("/clock", 10)
        padded = flood_toggles(100, 4, 0.8, 100_000, 0, 0)
        time.sleep(1.2)  # a diagnostics message after the padded flood
        rejected = {kv.key: kv.value for kv in visualiser.get("/diagnostics")[-1][1].status[0].values}
        largest = flood_toggles(2000, 3, 0.8, MAX_TOGGLE_AXES - 2, MAX_TOGGLE_BUTTONS, MAX_TOGGLE_FRAME_ID_CHARS)
    assert padded > 200 and largest > 3000
    # DDS drops samples this large on the way (best effort), more on a loaded machine; those that reach
    # the node are each refused
    assert int(rejected["commands_rejected"]) >= 20 and rejected["commands_rejected"] == rejected["commands_received"]
    assert max(m.axes[1] for _, m in visualiser.get("/toggles/applied")) > 0.75  # the largest valid ones steer
    clock = [(t, m.clock.sec + m.clock.nanosec * 1e-9) for t, m in visualiser.get("/clock")]
    assert (clock[-1][1] - clock[0][1]) > 0.5 * (clock[-1][0] - clock[0][0])
    (bag,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    with open(mcap_file(bag), "rb") as stream:  # the mcap library's reader, not ours
        toggles = [(message.log_time, len(message.data))
                   for _, _, message in make_reader(stream).iter_messages(topics=["/toggles"])]
    per_step = collections.Counter(t for t, _ in toggles)
    assert toggles and max(size for _, size in toggles) <= MAX_TOGGLE_CDR_BYTES and max(per_step.values()) <= 5
    assert mcap_file(bag).stat().st_size < 30e6
    steps, diverged_at, detail = resimulate(bag)
    assert diverged_at is None and steps > 300, detail


def test_a_devices_largest_toggle_message_is_max_toggle_cdr_bytes_in_rclpys_encoding():
    from rclpy.serialization import serialize_message
    largest = Joy(axes=[0.0] * MAX_TOGGLE_AXES, buttons=[0] * MAX_TOGGLE_BUTTONS)
    largest.header.frame_id = "j" * MAX_TOGGLE_FRAME_ID_CHARS
    assert len(serialize_message(largest)) == MAX_TOGGLE_CDR_BYTES
    session = Session(load_scenario(CONFIG / "scenarios" / "default.yaml"))
    session.start()
    assert session.take(Toggles.of_message(largest)).taken
    for more in (dict(axes=[0.0] * (MAX_TOGGLE_AXES + 1)), dict(buttons=[0] * (MAX_TOGGLE_BUTTONS + 1))):
        taken = session.take(Toggles.of_message(Joy(**more)))
        assert not taken.taken and "a device reports" in taken.detail and taken.to_record == ()
    long_frame = Joy(axes=[0.0, 0.0])
    long_frame.header.frame_id = "j" * (MAX_TOGGLE_FRAME_ID_CHARS + 1)
    assert "frame_id" in session.take(Toggles.of_message(long_frame)).detail


@pytest.mark.slow
def test_the_trainers_page_server_holds_few_threads_under_half_sent_requests_and_is_never_framed():
    """200 connections each sending half a request (the attack held 2,002 threads before): the server
    keeps at most MAX_CONNECTIONS threads, closes every one of them within REQUEST_TIMEOUT_S, and then
    serves the page with headers that forbid drawing it inside another site's page."""
    import socket
    import urllib.request
    from parafoil_sim_ros.stations.trainer_server import MAX_CONNECTIONS, REQUEST_TIMEOUT_S
    server = subprocess.Popen([rh.command("parafoil-trainer"), "--port", "0"], cwd=REPO, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True)
    try:
        url = re.search(r"open (http://\S+?)/\?", server.stdout.readline())[1]
        host, port = url.removeprefix("http://").split(":")
        held = []
        for _ in range(200):
            connection = socket.create_connection((host, int(port)), timeout=5)
            connection.sendall(b"GET / HTTP/1.1\r\nHost: trainer\r\n")  # and never the blank line
            held.append(connection)
        time.sleep(0.5)
        assert len(os.listdir(f"/proc/{server.pid}/task")) <= MAX_CONNECTIONS + 3  # main, serving, spare
        time.sleep(REQUEST_TIMEOUT_S + 1.0)
        for connection in held:
            connection.settimeout(1.0)
            assert connection.recv(1) == b""  # closed by the server: refused at once, or timed out
            connection.close()
        with urllib.request.urlopen(url + "/", timeout=10) as page:
            assert page.status == 200
            assert page.headers["X-Frame-Options"] == "DENY"
            assert "frame-ancestors 'none'" in page.headers["Content-Security-Policy"]
    finally:
        server.terminate()
        server.wait(10)


# -- allowed values that locked the node (finding 2) ---------------------------------------------
@pytest.mark.timed
def test_at_real_time_factor_1000_with_max_catch_up_1000_the_node_answers_within_a_second_and_ends_on_ctrl_c(
        visualiser):
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    node = rh.start_node(params={"real_time_factor": 1000.0, "max_catch_up_steps": 1000})
    try:
        visualiser.wait_for("/clock", 30)
        time.sleep(1.0)
        answers_s = []
        for _ in range(5):
            start = time.monotonic()
            visualiser.call(GetParameters, "/parafoil_sim/get_parameters", GetParameters.Request(names=["rate_hz"]))
            answers_s.append(time.monotonic() - start)
        assert max(answers_s) < 1.0, answers_s  # not the minutes a million owed steps take
        clock = visualiser.get("/clock")
        assert clock[-1][1].clock.sec > 10  # and it runs far faster than real time
        # but not at 1000x, and it says so (a factor the CPU cannot give)
        status = visualiser.wait_for("/diagnostics", predicate=lambda m: m.status[0].message.startswith("behind"))[-1]
        assert status.status[0].level == DiagnosticStatus.WARN and "of 1000 asked" in status.status[0].message
    finally:
        start = time.monotonic()
        code, output = rh.stop(node)
    assert code == 0 and time.monotonic() - start < 5.0, output[-2000:]


def parameter_limits(visualiser):
    """{name: (low, high, type)} of every ranged parameter, as the node describes them."""
    names = visualiser.call(ListParameters, "/parafoil_sim/list_parameters", ListParameters.Request()).result.names
    described = visualiser.call(DescribeParameters, "/parafoil_sim/describe_parameters",
                                DescribeParameters.Request(names=names)).descriptors
    return {d.name: (r.from_value, r.to_value, d.type)
            for d in described for r in list(d.floating_point_range) + list(d.integer_range)}


def test_every_ranged_parameter_at_its_limits_and_beyond_is_applied_or_refused_and_the_node_keeps_answering(
        visualiser):
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    with rh.running_node():
        visualiser.wait_for("/clock", 30)
        limits = parameter_limits(visualiser)
        assert {"rate_hz", "real_time_factor", "max_catch_up_steps", "command_timeout_s"} <= limits.keys()
        for name, (low, high, kind) in sorted(limits.items()):
            integer = kind == ParameterType.PARAMETER_INTEGER
            beyond = [low - 1, high + 1] + ([] if integer else [math.nan, math.inf])
            for value, allowed in [(low, True), (high, True)] + [(v, False) for v in beyond]:
                value = int(value) if integer else float(value)
                start = time.monotonic()
                result = visualiser.call(SetParameters, "/parafoil_sim/set_parameters", SetParameters.Request(
                    parameters=[Parameter(name, value=value).to_parameter_msg()])).results[0]
                assert time.monotonic() - start < 2.0, (name, value)
                if not allowed:
                    assert not result.successful and result.reason, (name, value)
                elif not result.successful:  # a fixed parameter, or a rule beyond the range: says why
                    assert result.reason, (name, value)
            visualiser.clear()
            assert visualiser.wait_for("/clock", 5, timeout_s=10), name  # still stepping


# -- bag_dir: foreign and damaged files, recovery (findings 5 and 6) -----------------------------
def chunk_message_counts(path):
    """[(offset, length, messages)] of each chunk of an intact MCAP file: its chunk index, and each
    chunk opened with the mcap package's own reader."""
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    data = path.read_bytes()
    counts = []
    for index in summary.chunk_indexes:
        raw = data[index.chunk_start_offset:index.chunk_start_offset + index.chunk_length]
        chunk = next(StreamReader(io.BytesIO(raw), skip_magic=True, emit_chunks=True).records)
        counts.append((index.chunk_start_offset, index.chunk_length,
                       sum(isinstance(r, Message) for r in breakup_chunk(chunk, validate_crc=True))))
    return counts


def test_recovery_keeps_every_intact_chunk_after_a_damaged_one_keeps_the_original_and_says_what_it_lost(tmp_path):
    original = mcap_file(SAMPLE)
    chunks = chunk_message_counts(original)
    total = sum(n for _, _, n in chunks)
    assert len(chunks) >= 2  # damage to the first must not lose the second
    for k, (offset, length, lost) in enumerate(chunks):
        bag = tmp_path / f"flip{k}"
        bag.mkdir()
        data = bytearray(original.read_bytes())
        data[offset + length // 2] ^= 0x01  # one bit inside chunk k's compressed records
        (bag / f"flip{k}.mcap").write_bytes(data)
        recovery = recover(bag)
        assert recovery.kept == total - lost and recovery.lost_chunks == 1, (k, recovery)
        assert recovery.original.read_bytes() == bytes(data)  # never overwritten without a copy
        assert "1 damaged chunk" in recovery.summary()
        assert sum(1 for _ in messages_of(bag)) == total - lost  # the rewritten bag reads


@pytest.mark.parametrize("seed", range(4))
def test_fuzz_recovery_keeps_every_intact_chunk_whatever_length_opcode_or_crc_is_damaged(tmp_path, seed):
    """Chunk by chunk, one of its framing fields damaged at random (its length enlarged or shrunk, its
    opcode changed, its CRC flipped): recovery keeps every message of every other chunk, never one
    that was not recorded, and a false length that still parses keeps the chunk itself too."""
    rng = np.random.default_rng(seed)
    original = mcap_file(SAMPLE)
    pristine = original.read_bytes()
    chunks = chunk_message_counts(original)
    by_chunk = [{(m.channel_id, m.log_time, m.data) for m in breakup_chunk(next(
        StreamReader(io.BytesIO(pristine[offset:offset + length]), skip_magic=True, emit_chunks=True).records))
        if isinstance(m, Message)} for offset, length, _ in chunks]
    with open(original, "rb") as stream:
        topics = {c.id: c.topic for c in make_reader(stream).get_summary().channels.values()}
    recorded = {(topics[c], t, d) for messages in by_chunk for c, t, d in messages}
    for k, (offset, length, _) in enumerate(chunks):
        damage = rng.choice(["longer", "shorter", "opcode", "crc"])
        data = bytearray(pristine)
        if damage == "longer":  # still inside the file
            data[offset + 1:offset + 9] = (length - 9 + int(rng.integers(1, len(data) - offset - length))
                                           ).to_bytes(8, "little")
        elif damage == "shorter":
            data[offset + 1:offset + 9] = int(rng.integers(0, length - 9)).to_bytes(8, "little")
        elif damage == "opcode":
            data[offset] = int(rng.choice([b for b in range(256) if b != 0x06]))
        else:  # the uncompressed CRC, after the opcode, the length and three 8-byte fields
            data[offset + 33] ^= 1 << int(rng.integers(0, 8))
        bag = tmp_path / f"chunk{k}"
        bag.mkdir()
        (bag / f"chunk{k}.mcap").write_bytes(data)
        recover(bag)
        kept = {(m.topic, m.log_time_ns, m.data) for m in messages_of(bag)}
        others = {(topics[c], t, d) for j, messages in enumerate(by_chunk) if j != k for c, t, d in messages}
        assert others <= kept <= recorded, (k, damage, len(others - kept))
        if damage == "longer":
            assert kept == recorded, (k, damage)  # its own fields still say where it ends


def message_index_records(data, index):
    """[(offset, MessageIndex)] of one chunk index's Message Index records in data, by the mcap package."""
    found = []
    for offset in index.message_index_offsets.values():
        records = StreamReader(io.BytesIO(data[offset:offset + index.message_index_length]), skip_magic=True).records
        found.append((offset, next(records)))
    return found


def indexed_as_held(path, original=None):
    """Check an MCAP file's chunks against its indexes with the mcap package's reader (CRCs checked):
    each Message Index points at its channel's messages at their log times and lists them all, and
    the summary's statistics count what the chunks hold; with original, each chunk is found there
    byte for byte. Returns the messages the chunks hold."""
    data = path.read_bytes()
    with open(path, "rb") as stream:
        reader = make_reader(stream, validate_crcs=True)
        summary = reader.get_summary()
        read = collections.Counter(channel.id for _, channel, _ in reader.iter_messages())
    in_chunks = 0
    for index in summary.chunk_indexes:
        raw = data[index.chunk_start_offset:index.chunk_start_offset + index.chunk_length]
        assert original is None or original.find(raw) != -1  # copied whole
        records = breakup_chunk(next(StreamReader(io.BytesIO(raw), skip_magic=True, emit_chunks=True).records),
                                validate_crc=True)
        messages, offset = {}, 0  # offset in the chunk's records -> message
        for record in records:
            if isinstance(record, Message):
                messages[offset] = record
            offset += len(_record_bytes(record))
        indexes = [mi for _, mi in message_index_records(data, index)]
        assert all(messages[at].channel_id == mi.channel_id and messages[at].log_time == log_time
                   for mi in indexes for log_time, at in mi.records)
        assert sum(len(mi.records) for mi in indexes) == len(messages)
        in_chunks += len(messages)
    assert in_chunks == summary.statistics.message_count == sum(read.values())
    assert dict(summary.statistics.channel_message_counts) == dict(read)
    return in_chunks


def test_recovery_copies_each_intact_chunk_byte_for_byte_with_indexes_and_counts_the_mcap_reader_confirms(tmp_path):
    """An unfinished flight: every chunk the recorder finished is in the recovered file as the same
    bytes, with indexes and statistics that describe them (indexed_as_held)."""
    written = sample_copies_unfinished(tmp_path / "flight", SAMPLE, 8)
    original = mcap_file(tmp_path / "flight").read_bytes()
    recovery = recover(tmp_path / "flight")
    assert recovery.kept == indexed_as_held(mcap_file(tmp_path / "flight"), original)
    assert written - 2000 < recovery.kept < written  # all but the last chunk, never finished
    metadata = yaml.safe_load((tmp_path / "flight" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert metadata["message_count"] == recovery.kept


def _record_bytes(record):
    """A chunk's record as the mcap package writes it (opcode and length first)."""
    from mcap.data_stream import RecordBuilder
    builder = RecordBuilder()
    record.write(builder)
    return builder.end()


@pytest.mark.parametrize("damage", ["offset", "time", "channel", "dropped"])
def test_fuzz_a_lying_message_index_loses_no_message_of_its_intact_chunk(tmp_path, damage):
    """Message Index records carry no CRC: one of each chunk's, chosen at random, damaged (an entry's
    offset moved, its time changed, the record's channel changed, its entries' length short of the
    record's): recovery reads that chunk itself, keeps every message the bag holds, each once, and
    writes indexes and counts that describe them."""
    rng = np.random.default_rng(sum(map(ord, damage)))
    original = mcap_file(SAMPLE)
    pristine = original.read_bytes()
    with open(original, "rb") as stream:
        summary = make_reader(stream).get_summary()
    recorded = collections.Counter((m.topic, m.log_time_ns, m.data) for m in messages_of(SAMPLE))
    data = bytearray(pristine)
    for index in summary.chunk_indexes:
        indexes = message_index_records(pristine, index)
        offset, message_index = indexes[int(rng.integers(len(indexes)))]
        entries_at = offset + 9 + 2 + 4
        entry = entries_at + 16 * int(rng.integers(len(message_index.records)))
        if damage == "offset":
            moved = int.from_bytes(data[entry + 8:entry + 16], "little") + 1
            data[entry + 8:entry + 16] = moved.to_bytes(8, "little")
        elif damage == "time":
            data[entry] ^= 1
        elif damage == "channel":  # to one the chunk does not have
            data[offset + 9:offset + 11] = int(rng.integers(60_000, 65_536)).to_bytes(2, "little")
        else:  # one entry fewer than its record holds
            data[offset + 9 + 2:entries_at] = (len(message_index.records) * 16 - 16).to_bytes(4, "little")
    bag = tmp_path / "lying"
    bag.mkdir()
    (bag / "lying.mcap").write_bytes(bytes(data))
    recovery = recover(bag)
    kept = collections.Counter((m.topic, m.log_time_ns, m.data) for m in messages_of(bag))
    assert kept == recorded and recovery.lost_chunks == 0, (recovery, sum((recorded - kept).values()))
    assert indexed_as_held(mcap_file(bag)) == recovery.kept == sum(recorded.values())  # indexes made anew


def foreign_unfinished_bag(path):
    """An MCAP from another program, never finished: a schemaless channel and no metadata.yaml."""
    path.mkdir()
    with open(path / "other.mcap", "wb") as stream:
        writer = Writer(stream, use_chunking=False)
        writer.start()
        channel = writer.register_channel("/raw", "json", 0)
        writer.add_message(channel, 1, b"{}", 1)  # the file closes here: the writer never finished
    return path


def test_the_node_starts_beside_foreign_damaged_and_half_written_bags_and_leaves_them_as_they_are(tmp_path, visualiser):
    foreign = foreign_unfinished_bag(tmp_path / "other_program")
    garbage = tmp_path / "garbage"
    garbage.mkdir()
    (garbage / BAG_MARKER).write_text(BAG_MARKER_TEXT)
    (garbage / "garbage.mcap").write_bytes(b"not an mcap file at all" * 100)
    bad_qos = tmp_path / "bad_qos"  # ours, unfinished, with a QoS string that is not YAML
    bad_qos.mkdir()
    (bad_qos / BAG_MARKER).write_text(BAG_MARKER_TEXT)
    with open(bad_qos / "bad_qos.mcap", "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2")
        schema = writer.register_schema("std_msgs/msg/String", "ros2msg", b"string data")
        channel = writer.register_channel("/phase", "cdr", schema, {"offered_qos_profiles": "- [unclosed"})
        writer.add_message(channel, 5, b"\x00\x01\x00\x00\x03\x00\x00\x00ok\x00", 5)
        writer.finish()
    before = {p: p.read_bytes() for p in (foreign / "other.mcap", garbage / "garbage.mcap")}
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    with rh.running_node(params={"record": "true", "bag_dir": tmp_path}) as node:
        assert visualiser.wait_for("/clock", 5, timeout_s=30)  # started and stepping
        visualiser.wait_for("/diagnostics", timeout_s=30, predicate=lambda m: diagnostic(m, "recovery").startswith(
            "done: 3"))  # recovery runs beside the stepping: the three unfinished ones, ours or not
    code, output = rh.stop(node)
    assert code == 0 and "Traceback" not in output
    assert all(p.read_bytes() == data for p, data in before.items())  # left exactly as they were
    assert not list(tmp_path.rglob("*.recovering"))
    assert "did not write; left as it is" in output and "cannot recover" in output
    assert [m.topic for m in messages_of(bad_qos)] == ["/phase"]  # ours, recovered despite its QoS string


def diagnostic(array, key):
    return {kv.key: kv.value for kv in array.status[0].values}.get(key, "")


@pytest.mark.slow
def test_the_node_steps_while_it_recovers_a_large_unfinished_bag_of_its_own_in_the_background(tmp_path, visualiser):
    """A 22 MB unfinished bag of this recorder in bag_dir, its chunks without message indexes (so
    recovery reads each record by record, several seconds, not the second an indexed one takes): the
    node's first steps do not wait for its recovery (it took a minute for 86 MB in 0.12), a diagnostic
    says it is under way, and it ends with the bag finished and every message of its written chunks
    kept."""
    written = sample_copies_unfinished(tmp_path / "crashed", SAMPLE, 60, message_indexes=False)
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    with rh.running_node(params={"record": "true", "bag_dir": tmp_path}):
        # stepping all along: a diagnostic half a sim second in still says it is recovering (the first
        # one comes after a second of wall time, which a loaded machine fills with fewer steps)
        visualiser.wait_for("/diagnostics", timeout_s=60, predicate=lambda m: diagnostic(
            m, "recovery").startswith("recovering") and stamp_ns(m.header.stamp) > 500_000_000)
        assert not (tmp_path / "crashed" / "metadata.yaml").exists()
        visualiser.wait_for("/diagnostics", timeout_s=120, predicate=lambda m: diagnostic(m, "recovery") ==
                            "done: 1 unfinished bag(s) at start-up")
    kept = sum(1 for _ in messages_of(tmp_path / "crashed"))
    assert 0.9 * written < kept <= written  # all but the last chunk's, which the cut file never held


# -- record and reset (findings 7 and 8) ---------------------------------------------------------
def test_record_off_and_on_twice_within_a_second_gives_distinct_finished_bags_and_goes_on_recording(
        tmp_path, visualiser):
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    with rh.running_node(params={"record": "true", "bag_dir": tmp_path}):
        visualiser.wait_for("/diagnostics", 1, timeout_s=30)
        for value in (False, True, False, True):
            assert visualiser.call(SetParameters, "/parafoil_sim/set_parameters", SetParameters.Request(
                parameters=[Parameter("record", value=value).to_parameter_msg()])).results[0].successful
        visualiser.clear()
        time.sleep(2.5)
        values = {kv.key: kv.value for kv in visualiser.get("/diagnostics")[-1][1].status[0].values}
        assert values["recorder"] == "recording" and int(values["recorded_messages"]) > 100
    bags = sorted(p for p in tmp_path.iterdir() if p.is_dir())
    assert len(bags) == 3 and len({b.name for b in bags}) == 3
    assert all((b / "metadata.yaml").exists() for b in bags)


# -- stations (finding 9) ------------------------------------------------------------------------
def test_the_console_shows_bad_applied_toggles_and_odometry_as_such_and_keeps_running(ros):
    node = rclpy.create_node("hostile_sim")
    applied = node.create_publisher(Joy, "/toggles/applied", 10)
    odom = node.create_publisher(Odometry, "/odom", 10)
    with station("parafoil-console") as terminal:
        terminal.wait_for_text("toggles", timeout_s=30)
        deadline = time.monotonic() + 30  # the console's subscriptions matched: volatile messages reach it
        while time.monotonic() < deadline and not (applied.get_subscription_count() and odom.get_subscription_count()):
            time.sleep(0.05)
        bad = Odometry()
        bad.pose.pose.position.z = math.nan
        bad.pose.pose.orientation.w = math.nan
        for axes in ([], [math.nan], [math.nan, math.inf], [-5.0, 7.0]):
            for _ in range(10):
                applied.publish(Joy(axes=axes))
                odom.publish(bad)
                time.sleep(0.02)
        terminal.wait_for_text("??????????", timeout_s=10)
        time.sleep(0.5)
    node.destroy_node()


@contextlib.contextmanager
def station(name):
    """A station in a pseudo-terminal; at the end it must still be running and quit cleanly on q."""
    with Terminal(rh.command(name), "--ros-args", "-r", "__node:=station") as terminal:
        yield terminal
        assert terminal.process.poll() is None  # still running
        terminal.type("q")
        assert terminal.process.wait(10) == 0


def test_the_instructor_shows_a_bad_landing_report_and_bad_diagnostics_as_such_and_keeps_running(ros):
    """A peer posing as a simulator (a node named parafoil_sim) with a latched landing message that
    is not a report and text where the diagnostics carry numbers."""
    impostor = rclpy.create_node("parafoil_sim", namespace="/mallory")
    landing = impostor.create_publisher(String, "/mallory/landing", LATCHED)
    diagnostics = impostor.create_publisher(DiagnosticArray, "/diagnostics", 10)
    landing.publish(String(data='{"run": "one", "score": [1, 2'))
    status = DiagnosticStatus(name="/mallory/parafoil_sim: simulator", values=[
        KeyValue(key="altitude_m", value="high"), KeyValue(key="toggle_left", value="nan?"),
        KeyValue(key="toggle_right", value=""), KeyValue(key="phase", value="x" * 500)])
    with station("parafoil-instructor") as terminal:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and b"/mallory" not in terminal.screen:
            diagnostics.publish(DiagnosticArray(status=[status]))
            time.sleep(0.2)
        for _ in range(10):
            diagnostics.publish(DiagnosticArray(status=[status]))
            time.sleep(0.1)
        terminal.wait_for_text("(unreadable)", timeout_s=15)
    impostor.destroy_node()


@pytest.mark.timed
@pytest.mark.slow
def test_a_flood_of_toggles_through_the_live_view_keeps_the_node_stepping_and_the_valid_ones_steer(visualiser):
    """A viewer allowed to publish sends 2,000 Joy messages a second for 5 s, most of them refused
    (test/helpers/flood_view.py, the benchmark's hostile viewer)."""
    port = free_port()
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    visualiser.subscribe(Joy, "/toggles/applied")
    with rh.running_node(params={"foxglove_port": port, "foxglove_client_publish": "true"}):
        visualiser.wait_for("/clock", 10)
        time.sleep(1.0)
        flood = subprocess.run([sys.executable, str(FLOOD_VIEW), str(port), "2000", "5", "0.8"], cwd=REPO,
                               capture_output=True, text=True, timeout=60)
    assert flood.returncode == 0, flood.stderr
    sent = int(flood.stdout.split()[-1])
    assert sent > 9_000
    clock = [(t, m.clock.sec + m.clock.nanosec * 1e-9) for t, m in visualiser.get("/clock")]
    assert (clock[-1][1] - clock[0][1]) > 0.5 * (clock[-1][0] - clock[0][0])
    assert max(m.axes[1] for _, m in visualiser.get("/toggles/applied")) > 0.75


def test_a_viewer_sending_invalid_frames_costs_the_log_a_line_a_second(visualiser):
    """2,000 frames the live view cannot parse, as fast as a socket takes them: the SDK's own line for
    each (8,319 lines in 10 s before) goes through the node's rate-limited log."""
    port = free_port()
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    with rh.running_node(params={"foxglove_port": port}) as node:
        visualiser.wait_for("/clock", 10, timeout_s=30)

        async def garbage():
            from websockets.asyncio.client import connect
            async with connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"]) as websocket:
                for _ in range(2):  # two bursts, more than the log's second apart
                    for _ in range(500):
                        await websocket.send(b"\x07not a frame")
                        await websocket.send("{not json")
                    await asyncio.sleep(1.2)

        asyncio.run(garbage())
        visualiser.clear()
        assert visualiser.wait_for("/clock", 20, timeout_s=10)  # stepping all along
    _, output = rh.stop(node)
    lines = [line for line in output.splitlines() if "Invalid message" in line]
    assert 2 <= len(lines) <= 8 and any("more like it" in line for line in lines), len(lines)


@pytest.mark.slow
def test_a_reset_storm_then_a_kill_loses_no_run_and_at_most_the_last_second(tmp_path, visualiser):
    """Resets as fast as a client can ask for 3 s (a writer 263 bags behind lost 263 runs before): a
    reset is refused while the run's bag is not yet on disk (and beyond the service's rate), so after
    2 s of flight and a SIGKILL every accepted run has its bag, and the live run's holds all but at
    most its last second."""
    from std_srvs.srv import Trigger
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    node = rh.start_node(params={"record": "true", "bag_dir": tmp_path})
    try:
        visualiser.wait_for("/clock", 10, timeout_s=60)
        answers, deadline = [], time.monotonic() + 3.0
        while time.monotonic() < deadline:
            answers.append(visualiser.call(Trigger, "/reset", Trigger.Request()))
        accepted = sum(a.success for a in answers)
        assert accepted >= 5 and all(a.success or "not yet opened this run's bag" in a.message
                                     or a.message.startswith("refused: more than 20 calls a second") for a in answers)
        visualiser.clear()
        clock = visualiser.wait_for("/clock", 200, timeout_s=30)  # two seconds of the live run
        flown_s = stamp_ns(clock[-1].clock) / 1e9
        node.kill()  # SIGKILL: nothing is finished
        node.wait(10)
    finally:
        rh.stop(node)
    bags = sorted((p for p in tmp_path.iterdir() if p.is_dir()), key=lambda p: int(p.name.rsplit("run", 1)[1]))
    assert len(bags) == accepted + 1  # every run that started has its bag
    live = [m.log_time_ns for m in messages_of(bags[-1], topics=["/pose"])]
    assert live and (live[-1] - live[0]) / 1e9 >= (flown_s - bags_start_s(bags[-1])) - 1.5


def bags_start_s(bag):
    """The sim time of a bag's first pose [s]."""
    return min(m.log_time_ns for m in messages_of(bag, topics=["/pose"])) / 1e9


STORM_S = 2.5  # wall seconds: more than twice the refusals' log period (node/log_limits.py, 1 s)


def test_a_storm_of_service_calls_keeps_the_node_stepping_and_every_runs_bag_finished(tmp_path, visualiser):
    """Resets, refused jump actions (the default scenario has no jump) and pauses, back to back, until
    ten resets were accepted (a reset is refused while its run's bag is not yet open, for as long as a
    loaded machine's writer takes) and for STORM_S at least, so that the refusals' rate-limited log
    has a second line to write, with the count of those it held back, however fast the resets went."""
    from std_srvs.srv import SetBool, Trigger
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    with rh.running_node(params={"record": "true", "bag_dir": tmp_path}) as node:
        visualiser.wait_for("/clock", 10, timeout_s=30)
        accepted, started_s = 0, time.monotonic()
        for i in range(3000):
            if accepted == 10 and time.monotonic() - started_s >= STORM_S:
                break
            if accepted < 10:
                reset = visualiser.call(Trigger, "/reset", Trigger.Request())
                accepted += reset.success
                assert reset.success or "not yet opened this run's bag" in reset.message \
                    or reset.message.startswith("refused: more than 20 calls a second"), reset.message  # only so
            assert not visualiser.call(Trigger, "/deploy", Trigger.Request()).success
            visualiser.call(SetBool, "/pause", SetBool.Request(data=i % 3 == 0))
        storm_s = time.monotonic() - started_s
        # the storm may have spent this second's calls to /pause: the node refuses more, so ask again
        assert rh.wait_until(lambda: visualiser.call(SetBool, "/pause", SetBool.Request(data=False)).success,
                             timeout_s=5.0)
        visualiser.clear()
        assert visualiser.wait_for("/clock", 20, timeout_s=10)  # stepping again
    code, output = rh.stop(node)
    assert code == 0 and "Traceback" not in output and accepted == 10
    bags = [p for p in tmp_path.iterdir() if p.is_dir()]
    assert len(bags) == accepted + 1 and all((b / "metadata.yaml").exists() for b in bags)  # each run's, finished
    refusals = output.count("it has no jump section")  # every deploy refused, logged at most once a second
    assert 1 <= refusals <= storm_s + 2 and "more like it" in output, (refusals, storm_s)


FLOOD_SERVICES = REPO / "test" / "helpers" / "flood_services.py"


def flood_services(kind, rate, seconds, settle_s=3.0):
    """A flood_services.py process (its Popen): calls of kind at rate a second for seconds, then
    settle_s for the last answers."""
    return subprocess.Popen([sys.executable, str(FLOOD_SERVICES), kind, str(rate), str(seconds), str(settle_s)],
                            cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env={**os.environ, **rh.ROS_ENV})


def flood_outcome(process):
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 0, stderr
    return json.loads(stdout)


@pytest.mark.timed
@pytest.mark.slow
def test_a_flood_of_reset_calls_from_two_peers_is_answered_call_for_call_and_the_node_keeps_stepping(tmp_path,
                                                                                                       visualiser):
    """/reset and reset_simulation at 500 calls a second each, from two processes, for 3 s (0.12.0:
    7,051 of 7,998 calls never answered, 1,343 runs started): every call gets an answer, those above
    the services' rate are refused with the reason, the runs started stay within that rate, and the
    clock advances through the flood."""
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    with rh.running_node(params={"record": "true", "bag_dir": tmp_path}) as node:
        visualiser.wait_for("/clock", 10, timeout_s=30)
        floods = [flood_services(kind, 500, 3.0) for kind in ("reset", "reset_simulation")]
        outcomes = [flood_outcome(flood) for flood in floods]
        clock = [(t, m.clock.sec + m.clock.nanosec * 1e-9) for t, m in visualiser.get("/clock")]
    code, output = rh.stop(node)
    assert code == 0 and "Traceback" not in output
    for outcome in outcomes:
        assert outcome["sent"] > 1000 and outcome["answered"] == outcome["sent"], outcome
        assert any(message.startswith("refused: more than 20 calls a second") for message in outcome["messages"])
    runs = len([p for p in tmp_path.iterdir() if p.is_dir()])
    assert runs <= 2 * (20 * 3 + 20) + 1  # each service's rate and its burst, and the first run
    # stepping throughout: sim time over each second of the flood at least half of real time
    flood_clock = [(t, s) for t, s in clock if t >= clock[-1][0] - 4.0]
    for (t0, s0), (t1, s1) in zip(flood_clock[::50], flood_clock[50::50]):
        assert s1 - s0 > 0.5 * (t1 - t0), (t1 - t0, s1 - s0)


@pytest.mark.timed
@pytest.mark.slow
def test_step_simulation_calls_from_two_peers_hold_no_other_call_beyond_a_tick(visualiser):
    """Two peers call step_simulation(1000) back to back while paused (0.12.0 took the 1,000 steps
    inside the call: 0.3-0.7 s a call in which the node answered nothing): a third peer's
    get_simulation_state takes as long as before the flood (its median within 50 ms of the median
    before, none over 0.5 s; this process's own polling is most of it), and every step call is
    answered."""
    from simulation_interfaces.msg import SimulationState
    from simulation_interfaces.srv import GetSimulationState, SetSimulationState

    def waits(count):
        taken = []
        for _ in range(count):
            start = time.monotonic()
            visualiser.call(GetSimulationState, "/get_simulation_state", GetSimulationState.Request())
            taken.append(time.monotonic() - start)
            time.sleep(0.05)
        return taken

    with rh.running_node():
        pause = SetSimulationState.Request(state=SimulationState(state=SimulationState.STATE_PAUSED))
        assert visualiser.call(SetSimulationState, "/set_simulation_state", pause, timeout_s=30).result.result == 1
        before = waits(20)
        # four calls may wait, 1,000 steps each, about a second a call: the last answers come 4-5 s after
        floods = [flood_services("step_simulation", 20, 4.0, settle_s=20.0) for _ in range(2)]
        time.sleep(1.0)  # both calling
        during = waits(40)
        outcomes = [flood_outcome(flood) for flood in floods]
    for outcome in outcomes:
        assert outcome["answered"] == outcome["sent"], outcome
    assert sum(outcome["succeeded"] for outcome in outcomes) > 0, outcomes  # not fair between peers: first come
    assert statistics.median(during) < statistics.median(before) + 0.05, (sorted(before), sorted(during))
    assert max(during) < 0.5, sorted(during)[-5:]
