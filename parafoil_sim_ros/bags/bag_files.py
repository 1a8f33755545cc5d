"""Bag directories: the rosbag2 ``metadata.yaml``, QoS strings, reading records, and recovery.

Pure file handling with the ``mcap`` package; no rclpy, so the tools run anywhere.
"""
import os
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.records import Attachment, Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, IndexType, Writer

METADATA_FILE = "metadata.yaml"
SETUP_METADATA = "parafoil_sim_setup"
PROFILE = "ros2"
MAX_DURATION = {"sec": 2147483647, "nsec": 4294967295}  # rosbag2's "infinite" QoS durations


def qos_yaml(reliability, durability, depth):
    """offered_qos_profiles as rosbag2 (Jazzy and later) writes it, one profile."""
    return yaml.safe_dump([{
        "history": "keep_last", "depth": depth, "reliability": reliability, "durability": durability,
        "deadline": dict(MAX_DURATION), "lifespan": dict(MAX_DURATION), "liveliness": "automatic",
        "liveliness_lease_duration": dict(MAX_DURATION), "avoid_ros_namespace_conventions": False}],
        sort_keys=False)


def open_writer(path, library):
    """An MCAP writer: zstd chunks and every index (metadata and attachments findable by seeking readers)."""
    stream = open(path, "wb")
    writer = Writer(stream, compression=CompressionType.ZSTD, index_types=IndexType.ALL)
    writer.start(profile=PROFILE, library=library)
    return stream, writer


@dataclass
class TopicCount:
    type_name: str
    qos: str
    count: int = 0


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


def write_metadata_yaml(bag_dir, mcap_name, summary):
    """rosbag2_bagfile_information (version 9), so `ros2 bag info/play` and rosbags open the directory."""
    start, end = summary.start_ns or 0, summary.end_ns or 0
    total = sum(t.count for t in summary.topics.values())
    info = {"rosbag2_bagfile_information": {
        "version": 9,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": end - start},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": total,
        "topics_with_message_count": [
            {"topic_metadata": {"name": name, "type": t.type_name, "serialization_format": "cdr",
                                "offered_qos_profiles": t.qos, "type_description_hash": ""},
             "message_count": t.count}
            for name, t in sorted(summary.topics.items())],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [mcap_name],
        "files": [{"path": mcap_name, "starting_time": {"nanoseconds_since_epoch": start},
                   "duration": {"nanoseconds": end - start}, "message_count": total}],
        "custom_data": {},
        "ros_distro": "kilted",
    }}
    tmp = Path(bag_dir) / (METADATA_FILE + ".tmp")
    tmp.write_text(yaml.safe_dump(info, sort_keys=False))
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


def read_records(path):
    """Every complete record of an MCAP file in file order, stopping quietly where it is truncated.

    Returns (records, complete): complete is False when the file ended early (a crash).
    """
    records = []
    with open(path, "rb") as stream:
        try:
            for record in StreamReader(stream, skip_magic=False).records:
                records.append(record)
        except Exception:  # noqa: BLE001 - a truncated chunk or record ends what can be read
            return records, False
    return records, True


def is_unfinished(bag_dir):
    """A bag directory whose recording never finished (no metadata.yaml beside its .mcap)."""
    bag_dir = Path(bag_dir)
    return bag_dir.is_dir() and any(bag_dir.glob("*.mcap")) and not (bag_dir / METADATA_FILE).exists()


def recover(bag, library="parafoil-bag-recover"):
    """Rewrite a bag's MCAP file with every readable message into a valid, indexed one, and write
    its metadata.yaml. Returns (messages kept, file was complete)."""
    path = mcap_file(bag)
    records, complete = read_records(path)
    schemas = {r.id: r for r in records if isinstance(r, Schema)}
    channels = {r.id: r for r in records if isinstance(r, Channel)}
    tmp = path.with_suffix(".mcap.recovering")
    stream, writer = open_writer(tmp, library)
    schema_ids, channel_ids = {}, {}
    summary = BagSummary()
    kept = 0
    for record in records:
        if isinstance(record, Message) and record.channel_id in channels:
            channel = channels[record.channel_id]
            if channel.id not in channel_ids:
                schema = schemas[channel.schema_id]
                if schema.id not in schema_ids:
                    schema_ids[schema.id] = writer.register_schema(schema.name, schema.encoding, schema.data)
                channel_ids[channel.id] = writer.register_channel(channel.topic, channel.message_encoding,
                                                                  schema_ids[schema.id], channel.metadata)
                summary.topics[channel.topic] = TopicCount(schema.name, channel.metadata.get("offered_qos_profiles", ""))
            writer.add_message(channel_ids[channel.id], record.log_time, record.data, record.publish_time,
                               record.sequence)
            summary.add(channel.topic, record.log_time)
            kept += 1
        elif isinstance(record, Metadata):
            writer.add_metadata(record.name, record.metadata)
        elif isinstance(record, Attachment):
            writer.add_attachment(record.create_time, record.log_time, record.name, record.media_type, record.data)
    writer.finish()
    stream.close()
    os.replace(tmp, path)
    if Path(bag).is_dir():
        write_metadata_yaml(bag, path.name, summary)
    return kept, complete


def setup_of(bag):
    """The run's set-up stored in the bag (SETUP_METADATA), as a dict of strings."""
    records, _ = read_records(mcap_file(bag))
    for record in records:
        if isinstance(record, Metadata) and record.name == SETUP_METADATA:
            return dict(record.metadata)
    raise ValueError(f"{bag}: no {SETUP_METADATA} metadata: not a parafoil_sim recording")


def messages_of(bag, topics=None):
    """[(topic, schema name, log_time_ns, publish_time_ns, cdr bytes, qos yaml)] in log-time order."""
    records, _ = read_records(mcap_file(bag))
    schemas = {r.id: r for r in records if isinstance(r, Schema)}
    channels = {r.id: r for r in records if isinstance(r, Channel)}
    out = []
    for record in records:
        if isinstance(record, Message) and record.channel_id in channels:
            channel = channels[record.channel_id]
            if topics is None or channel.topic in topics:
                out.append((channel.topic, schemas[channel.schema_id].name, record.log_time, record.publish_time,
                            record.data, channel.metadata.get("offered_qos_profiles", "")))
    out.sort(key=lambda m: m[2])  # stable: same-time messages keep their recorded order
    return out
