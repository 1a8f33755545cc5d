"""Recovery of an unfinished bag (a killed recorder): its records rewritten into a finished, indexed
file with rosbag2's metadata, the original kept beside it."""
import os
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Attachment, Channel, Message, Metadata, Schema

from .bag_files import (METADATA_FILE, ROSBAG2_METADATA, BagSummary, TopicCount, add_rosbag2_metadata, bag_metadata,
                        mcap_file, open_writer, write_metadata_yaml)
from .mcap_records import scan_records

# Beside a bag's NAME.mcap while recovery rewrites it, and the original it keeps afterwards.
RECOVERING_SUFFIX, DAMAGED_SUFFIX = ".mcap.recovering", ".mcap.damaged"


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
    NAME.mcap.damaged; nothing is overwritten without that copy. The file is streamed, a chunk at a
    time (mcap_records.scan_records)."""
    path = mcap_file(bag)
    tmp = path.with_suffix(RECOVERING_SUFFIX)
    try:
        with scan_records(path) as (scan, records):
            kept, summary = _rewrite(records, tmp, library, path.name)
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
    indexed, in one pass; (messages written, their BagSummary). An MCAP writer puts a channel's
    records before its first message, so a message waits only when they come later (a damaged first
    chunk, whose channels a finished file's summary repeats at its end)."""
    schemas, channels = {}, {}
    stream, writer = open_writer(tmp, library)
    schema_ids, channel_ids = {}, {}
    summary = BagSummary()
    waiting = []  # messages whose channel or schema has not been read yet
    kept = 0

    def known(message):
        return message.channel_id in channels and channels[message.channel_id].schema_id in schemas

    def write(message):
        channel = channels[message.channel_id]
        if channel.id not in channel_ids:
            schema = schemas[channel.schema_id]
            if schema.id not in schema_ids:
                schema_ids[schema.id] = writer.register_schema(schema.name, schema.encoding, schema.data)
            topic = summary.topics[channel.topic] = TopicCount.of_channel(schema.name, channel.metadata)
            channel_ids[channel.id] = writer.register_channel(
                channel.topic, channel.message_encoding, schema_ids[schema.id],
                {**channel.metadata, "topic_type_hash": topic.type_hash})
        writer.add_message(channel_ids[channel.id], message.log_time, message.data, message.publish_time,
                           message.sequence)
        summary.add(channel.topic, message.log_time)

    for record in records:
        if isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, Message):
            if known(record):
                write(record)
                kept += 1
            else:
                waiting.append(record)
        elif isinstance(record, Metadata) and record.name != ROSBAG2_METADATA:
            writer.add_metadata(record.name, record.metadata)
        elif isinstance(record, Attachment):
            writer.add_attachment(record.create_time, record.log_time, record.name, record.media_type, record.data)
    for message in waiting:
        if known(message):
            write(message)
            kept += 1
    add_rosbag2_metadata(writer, bag_metadata(mcap_name, summary))
    writer.finish()
    stream.close()
    return kept, summary
