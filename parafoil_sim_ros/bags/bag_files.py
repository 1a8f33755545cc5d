"""Bag directories: the rosbag2 ``metadata.yaml``, QoS profiles, reading records, and recovery.

Pure file handling with the ``mcap`` package; no rclpy, so the tools run anywhere. What rosbag2
(Jazzy and later, metadata version 9) expects is written down in docs/recording.md.
"""
import io
import os
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.reader import make_reader
from mcap.records import Attachment, Channel, Chunk, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import CompressionType, IndexType, Writer

from ..common.input_limits import load_yaml
from .schema import type_hash

METADATA_FILE = "metadata.yaml"
METADATA_VERSION = 9
ROS_DISTRO = "kilted"
SETUP_METADATA = "parafoil_sim_setup"
ROSBAG2_METADATA = "rosbag2"  # the record rosbag2's MCAP plugin reads a bag's metadata from
# Live parameter changes are recorded as rclpy publishes them; re-simulation reads them back.
PARAMETER_EVENTS_TOPIC = "/parameter_events"
PROFILE = "ros2"
# rmw's RMW_DURATION_INFINITE as rosbag2 writes it ({sec, nsec} of INT64_MAX nanoseconds).
INFINITE_DURATION = {"sec": 9223372036, "nsec": 854775807}


def qos_profiles(reliability, durability, depth):
    """offered_qos_profiles of one publisher as rosbag2 (metadata version 9) encodes it: a list
    of mappings with policy names, for metadata.yaml."""
    return [{
        "history": "keep_last", "depth": depth, "reliability": reliability, "durability": durability,
        "deadline": dict(INFINITE_DURATION), "lifespan": dict(INFINITE_DURATION), "liveliness": "automatic",
        "liveliness_lease_duration": dict(INFINITE_DURATION), "avoid_ros_namespace_conventions": False}]


def qos_yaml(profiles):
    """The same profiles as the YAML string that MCAP channel metadata carries."""
    return yaml.safe_dump(profiles, sort_keys=False)


def open_writer(path, library):
    """An MCAP writer: zstd chunks and every index (metadata and attachments findable by seeking readers)."""
    stream = open(path, "wb")
    writer = Writer(stream, compression=CompressionType.ZSTD, index_types=IndexType.ALL)
    writer.start(profile=PROFILE, library=library)
    return stream, writer


@dataclass
class TopicCount:
    type_name: str
    qos_profiles: list
    type_hash: str
    count: int = 0

    @classmethod
    def of_channel(cls, schema_name, channel_metadata):
        """From a recorded channel (its QoS string parsed; the type hash looked up if absent)."""
        try:
            profiles = load_yaml(channel_metadata.get("offered_qos_profiles") or "[]") or []
        except (yaml.YAMLError, ValueError):
            profiles = []  # a damaged QoS string: rosbag2 then uses its defaults
        if not isinstance(profiles, list):
            profiles = []
        return cls(schema_name, profiles, channel_metadata.get("topic_type_hash") or type_hash(schema_name))


@dataclass
class BagSummary:
    """What metadata.yaml says of one bag file."""

    topics: dict = field(default_factory=dict)  # name -> TopicCount
    start_ns: int = None
    end_ns: int = None

    def add(self, topic, log_time_ns):
        self.topics[topic].count += 1
        self.start_ns = log_time_ns if self.start_ns is None else min(self.start_ns, log_time_ns)
        self.end_ns = log_time_ns if self.end_ns is None else max(self.end_ns, log_time_ns)


def bag_metadata(mcap_name, summary):
    """rosbag2's BagMetadata (version 9) of one bag file, as a mapping."""
    start, end = summary.start_ns or 0, summary.end_ns or 0
    total = sum(t.count for t in summary.topics.values())
    return {
        "version": METADATA_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": total,
        "topics_with_message_count": [
            {"topic_metadata": {"name": name, "type": t.type_name, "serialization_format": "cdr",
                                "offered_qos_profiles": t.qos_profiles, "type_description_hash": t.type_hash},
             "message_count": t.count}
            for name, t in sorted(summary.topics.items())],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [mcap_name],
        "files": [{"path": mcap_name, "starting_time": {"nanoseconds_since_epoch": start},
                   "duration": {"nanoseconds": end - start}, "message_count": total}],
        "custom_data": {},
        "ros_distro": ROS_DISTRO,
    }


def add_rosbag2_metadata(writer, metadata):
    """The MCAP metadata record rosbag2 writes at close, so a bare .mcap carries its metadata too."""
    writer.add_metadata(ROSBAG2_METADATA, {"serialized_metadata": yaml.safe_dump(metadata, sort_keys=False),
                                           "ROS_DISTRO": ROS_DISTRO})


def write_metadata_yaml(bag_dir, metadata):
    """metadata.yaml beside the file, so `ros2 bag info/play` and rosbags open the directory."""
    tmp = Path(bag_dir) / (METADATA_FILE + ".tmp")
    tmp.write_text(yaml.safe_dump({"rosbag2_bagfile_information": metadata}, sort_keys=False))
    os.replace(tmp, Path(bag_dir) / METADATA_FILE)


def mcap_file(bag):
    """The .mcap file of a bag directory, or the path itself if it is a file."""
    bag = Path(bag)
    if bag.is_file():
        return bag
    files = sorted(bag.glob("*.mcap"))
    if not files:
        raise FileNotFoundError(f"{bag}: no .mcap file")
    return files[0]


# Beside a bag's NAME.mcap while recovery rewrites it, and the original it keeps afterwards.
RECOVERING_SUFFIX, DAMAGED_SUFFIX = ".mcap.recovering", ".mcap.damaged"
MAGIC = b"\x89MCAP0\r\n"
OPCODES = range(0x01, 0x10)  # Header .. DataEnd (the MCAP specification's record types)
CHUNK_OPCODE = 0x06


@dataclass
class RecordScan:
    """What a record-by-record read of an MCAP file found."""

    records: list
    complete: bool = True        # the file ended with its footer and magic
    lost_chunks: int = 0         # chunks whose compression or CRC failed, or whose framing was broken
    lost_bytes: int = 0
    lost_inside: int = 0         # damaged records with intact ones after them (not only a cut end)


def _parse_record(data):
    """The records of one top-level record's bytes: a chunk opened and its CRC checked."""
    records = StreamReader(io.BytesIO(data), skip_magic=True, emit_chunks=True).records
    record = next(records)  # one record; reading on would hit the end of these bytes (EndOfFile)
    return breakup_chunk(record, validate_crc=True) if isinstance(record, Chunk) else [record]


def _next_chunk(data, start):
    """The offset of the next chunk after start that parses with a good CRC, or None."""
    position = data.find(bytes([CHUNK_OPCODE]), start)
    while position != -1:
        if position + 9 <= len(data):
            end = position + 9 + int.from_bytes(data[position + 1:position + 9], "little")
            if end <= len(data):
                try:
                    _parse_record(data[position:end])
                    return position
                except Exception:  # noqa: BLE001 - not a chunk after all: keep looking
                    pass
        position = data.find(bytes([CHUNK_OPCODE]), position + 1)
    return None


def read_records(path):
    """Every intact record of an MCAP file in file order, as a RecordScan. A chunk that does not
    decompress or fails its CRC is skipped and the reading goes on after it (by its length, or at
    the next chunk that parses when its framing is damaged); a truncated file ends quietly."""
    data = Path(path).read_bytes()
    if not data.startswith(MAGIC):
        raise ValueError(f"{path}: not an MCAP file (no MCAP magic at its start)")
    scan = RecordScan([])
    position = len(MAGIC)
    while position < len(data):
        if data[position:] == MAGIC:
            return scan  # the closing magic after the footer
        end = position + 9 + int.from_bytes(data[position + 1:position + 9], "little")
        framed = position + 9 <= len(data) and data[position] in OPCODES and end <= len(data)
        try:
            if not framed:
                raise ValueError("broken framing")
            scan.records.extend(_parse_record(data[position:end]))
            position = end
            continue
        except Exception:  # noqa: BLE001 - any damage of one record: count it and read on
            resume = end if framed else _next_chunk(data, position + 1)
        scan.lost_chunks += int(data[position] == CHUNK_OPCODE)
        if resume is None:  # nothing readable after here: a crash cut the file short, or its end is damaged
            scan.lost_bytes += len(data) - position
            scan.complete = False
            return scan
        scan.lost_bytes += resume - position
        scan.lost_inside += 1
        position = resume
    scan.complete = False  # no closing magic
    return scan


def is_unfinished(bag_dir):
    """A bag directory whose recording never finished (no metadata.yaml beside its .mcap)."""
    bag_dir = Path(bag_dir)
    return bag_dir.is_dir() and any(bag_dir.glob("*.mcap")) and not (bag_dir / METADATA_FILE).exists()


@dataclass(frozen=True)
class Recovery:
    kept: int                    # messages in the rewritten file
    complete: bool               # the original ended with its footer
    lost_chunks: int
    lost_bytes: int
    original: Path               # the original file, kept beside the rewritten one

    def summary(self):
        lost = "" if not self.lost_chunks and self.complete else (
            f"; lost: {self.lost_chunks} damaged chunk(s), {self.lost_bytes} bytes"
            + ("" if self.complete else ", the file's end missing or damaged"))
        return f"{self.kept} messages kept{lost}; the original is kept as {self.original.name}"


def recover(bag, library="parafoil-bag-recover"):
    """Rewrite a bag's MCAP file with every readable message, from every intact chunk, into a
    valid, indexed one, and write its metadata.yaml. The original is kept beside it as
    NAME.mcap.damaged; nothing is overwritten without that copy."""
    path = mcap_file(bag)
    scan = read_records(path)
    tmp = path.with_suffix(RECOVERING_SUFFIX)
    try:
        kept, summary = _rewrite(scan.records, tmp, library, path.name)
    except BaseException:
        tmp.unlink(missing_ok=True)  # nothing half-written is left behind
        raise
    original = path.with_suffix(DAMAGED_SUFFIX)
    os.replace(path, original)
    os.replace(tmp, path)
    if Path(bag).is_dir():
        write_metadata_yaml(bag, bag_metadata(path.name, summary))
    return Recovery(kept, scan.complete, scan.lost_chunks, scan.lost_bytes, original)


def _rewrite(records, tmp, library, mcap_name):
    """Write records' messages (with their schemas and channels), metadata and attachments to tmp,
    indexed; (messages written, their BagSummary)."""
    schemas = {r.id: r for r in records if isinstance(r, Schema)}
    channels = {r.id: r for r in records if isinstance(r, Channel)}
    stream, writer = open_writer(tmp, library)
    schema_ids, channel_ids = {}, {}
    summary = BagSummary()
    kept = 0
    for record in records:
        if isinstance(record, Message) and record.channel_id in channels \
                and channels[record.channel_id].schema_id in schemas:
            channel = channels[record.channel_id]
            if channel.id not in channel_ids:
                schema = schemas[channel.schema_id]
                if schema.id not in schema_ids:
                    schema_ids[schema.id] = writer.register_schema(schema.name, schema.encoding, schema.data)
                topic = summary.topics[channel.topic] = TopicCount.of_channel(schema.name, channel.metadata)
                channel_ids[channel.id] = writer.register_channel(
                    channel.topic, channel.message_encoding, schema_ids[schema.id],
                    {**channel.metadata, "topic_type_hash": topic.type_hash})
            writer.add_message(channel_ids[channel.id], record.log_time, record.data, record.publish_time,
                               record.sequence)
            summary.add(channel.topic, record.log_time)
            kept += 1
        elif isinstance(record, Metadata) and record.name != ROSBAG2_METADATA:
            writer.add_metadata(record.name, record.metadata)
        elif isinstance(record, Attachment):
            writer.add_attachment(record.create_time, record.log_time, record.name, record.media_type, record.data)
    add_rosbag2_metadata(writer, bag_metadata(mcap_name, summary))
    writer.finish()
    stream.close()
    return kept, summary


class BagDamaged(ValueError):
    """A bag the tools cannot trust: a chunk fails its CRC or does not decompress, its set-up is
    missing or altered, or a message is not what its topic should carry. The message says what."""


@dataclass(frozen=True)
class BagMessage:
    topic: str
    type_name: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes   # CDR
    qos: str      # offered_qos_profiles (YAML)

    def decode(self, msg_class):
        """The message as msg_class, or BagDamaged if it was recorded as another type or its CDR
        does not decode (a forged or foreign bag: the chunk's CRC held)."""
        from rclpy.serialization import deserialize_message

        from .schema import type_name
        where = f"{self.topic} at log time {self.log_time_ns / 1e9:.3f} s"
        expected = type_name(msg_class)
        if self.type_name != expected:
            raise BagDamaged(f"{where}: recorded as {self.type_name}, where {expected} belongs")
        try:
            return deserialize_message(self.data, msg_class)
        except Exception:  # noqa: BLE001 - rmw's deserializer raises whatever the bytes make it raise
            raise BagDamaged(f"{where}: its {len(self.data)} bytes do not decode as {expected}") from None


FOOTER_BYTES = 1 + 8 + 8 + 8 + 4  # opcode, length, summary_start, summary_offset_start, summary_crc
FOOTER_OPCODE = 0x02


def _summary_intact(stream):
    """Whether the file ends with a footer and magic whose summary section passes its CRC: only
    then are its indexes trusted (a flipped chunk offset would otherwise read another chunk twice,
    whose own CRC holds)."""
    size = stream.seek(0, io.SEEK_END)
    if size < len(MAGIC) * 2 + FOOTER_BYTES:
        return False
    footer_start = size - len(MAGIC) - FOOTER_BYTES
    stream.seek(footer_start)
    footer = stream.read(FOOTER_BYTES + len(MAGIC))
    if footer[0] != FOOTER_OPCODE or footer[FOOTER_BYTES:] != MAGIC:
        return False
    summary_start = int.from_bytes(footer[9:17], "little")
    summary_crc = int.from_bytes(footer[25:29], "little")
    if not len(MAGIC) <= summary_start <= footer_start or summary_start == 0 or summary_crc == 0:
        return False
    stream.seek(summary_start)
    covered = stream.read(footer_start - summary_start) + footer[:FOOTER_BYTES - 4]
    return zlib.crc32(covered) == summary_crc


@dataclass
class BagContents:
    """What the tools read of a bag: its metadata records and its CDR messages in file order."""

    metadata: list
    messages: list   # BagMessage


def _readable(channel, schemas):
    """A channel the tools can read: CDR messages of a ros2msg schema (a schemaless or foreign
    channel, JSON or protobuf, is passed over)."""
    schema = schemas.get(channel.schema_id)
    return channel.message_encoding == "cdr" and schema is not None and schema.encoding == "ros2msg"


def _message(channel, schema, record):
    return BagMessage(channel.topic, schema.name, record.log_time, record.publish_time, record.data,
                      channel.metadata.get("offered_qos_profiles", ""))


def _contents_indexed(stream, topics, with_messages):
    """BagContents through the file's indexes, every chunk read checked against its CRC."""
    reader = make_reader(stream, validate_crcs=True)
    summary = reader.get_summary()
    messages = [_message(channel, schema, message)
                for schema, channel, message in reader.iter_messages(topics=topics, log_time_order=False)
                if _readable(channel, summary.schemas)] if with_messages else []
    return BagContents(list(reader.iter_metadata()), messages)


def _contents_scanned(path, topics):
    """BagContents record by record (a file a crash cut short, or one whose indexes are damaged):
    BagDamaged if a damaged record has readable ones after it; a cut end is only the end."""
    scan = read_records(path)
    if scan.lost_inside:
        raise BagDamaged(
            f"{path}: damaged: {scan.lost_inside} record(s) inside the file fail their CRC, do not decompress or "
            f"are cut ({scan.lost_bytes} bytes); parafoil-bag-recover keeps every intact chunk")
    schemas = {r.id: r for r in scan.records if isinstance(r, Schema)}
    channels = {r.id: r for r in scan.records if isinstance(r, Channel)}
    messages = []
    for record in scan.records:
        channel = channels.get(record.channel_id) if isinstance(record, Message) else None
        if channel is not None and (topics is None or channel.topic in topics) and _readable(channel, schemas):
            messages.append(_message(channel, schemas[channel.schema_id], record))
    return BagContents([r for r in scan.records if isinstance(r, Metadata)], messages)


def contents_of(bag, topics=None, with_messages=True):
    """A bag's BagContents, checked: through the indexes when the summary's CRC holds, record by
    record otherwise or when an indexed read fails (which then names the damage). Without
    with_messages, an indexed file's chunks are not read (its metadata only)."""
    path = mcap_file(bag)
    with open(path, "rb") as stream:
        if stream.read(len(MAGIC)) != MAGIC:
            raise BagDamaged(f"{path}: not an MCAP file (no MCAP magic at its start)")
        if _summary_intact(stream):
            stream.seek(0)
            try:
                return _contents_indexed(stream, topics, with_messages)
            except Exception:  # noqa: BLE001 - mcap, zstd and struct raise many kinds on damaged bytes;
                pass           # the record-by-record read below says which part is damaged
    return _contents_scanned(path, topics)


SETUP_CRC_KEY = "setup_crc32"
SETUP_KEYS = ("node", "scenario_path", "scenario_yaml", "canopy_yaml", "parameters_json", "first_stamp_ns")


def setup_crc32(setup):
    """CRC-32 of a set-up's entries (its own key left out): MCAP metadata records carry no CRC,
    and a flipped bit in the stored scenario would re-fly another run."""
    text = "\n".join(f"{key}={value}" for key, value in sorted(setup.items()) if key != SETUP_CRC_KEY)
    return f"{zlib.crc32(text.encode()):08x}"


def sealed_setup(setup):
    """The set-up as the recorder stores it: with its CRC."""
    return {**setup, SETUP_CRC_KEY: setup_crc32(setup)}


def setup_of(bag):
    """The run's set-up stored in the bag (SETUP_METADATA), as a dict of strings, checked against
    its CRC when it carries one and for the keys every tool reads."""
    found = [m for m in contents_of(bag, with_messages=False).metadata if m.name == SETUP_METADATA]
    if not found:
        raise ValueError(f"{bag}: no {SETUP_METADATA} metadata: not a parafoil_sim recording")
    setup = dict(found[0].metadata)
    if SETUP_CRC_KEY in setup and setup[SETUP_CRC_KEY] != setup_crc32(setup):
        raise BagDamaged(f"{bag}: damaged: the recorded set-up fails its CRC")
    missing = [key for key in SETUP_KEYS if key not in setup]
    if missing:
        raise BagDamaged(f"{bag}: the recorded set-up has no {', '.join(missing)}")
    return setup


def messages_of(bag, topics=None):
    """[BagMessage] in log-time order (same-time messages in recorded order), checked as contents_of does."""
    return sorted(contents_of(bag, topics).messages, key=lambda m: m.log_time_ns)  # stable
