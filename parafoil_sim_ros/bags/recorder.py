"""The node's recorder: one bag directory per run, written by a thread so a tick never waits on disk.

The node hands over each message's CDR bytes (the same bytes it published, ``cdr.to_cdr``) with
its type and sim-time stamp; the thread writes zstd chunks and flushes (and fsyncs)
at least once a second, so a kill -9 loses at most the last second and a power loss no more.
A write error (a full disk, a file-size limit) or a queue that outgrows what a slow disk can take
stops the recording cleanly; the simulation goes on and diagnostics say why. After a full queue the
file is still sound: what was queued is written and the bag is finished with its indexes. After a
write error it is closed as it stands, and the next start-up recovers it.
"""
import os
import queue
import threading
import time
from pathlib import Path

from .bag_files import (SETUP_METADATA, BagSummary, TopicCount, add_rosbag2_metadata, bag_metadata, open_writer,
                        qos_profiles, qos_yaml, sealed_setup, write_metadata_yaml)
from .schema import schema_text, type_hash, type_name

FLUSH_PERIOD_S = 1.0
# In each bag directory this node writes: retention removes only directories that carry it.
BAG_MARKER = ".parafoil_sim_bag"
BAG_MARKER_TEXT = "written by parafoil_sim_ros; bag_dir_max_mb retention may remove this directory\n"
MAX_QUEUED = 50_000  # ~5 s of every topic at 100 Hz: beyond that the disk is not keeping up
_CLOSE = object()


class BagRecorder:
    """Records one run to BAG_DIR/NAME/NAME.mcap plus metadata.yaml, with the marker file that lets
    retention (bags/runs.py) tell the node's own bags from anything else.

    The caller's thread opens the file and writes the set-up (a few milliseconds of Python, between
    two ticks); the first flush and its fsync, which can take a busy disk a few hundred
    milliseconds, are the recorder thread's, as is finishing the file. ``on_stop(reason)`` is
    called when recording stops on an error (from that thread)."""

    def __init__(self, bag_path, setup, attachments, library, on_stop=None):
        self.bag_path = Path(bag_path)
        self.mcap_path = self.bag_path / f"{self.bag_path.name}.mcap"
        self.written = 0
        self.dropped = 0
        self._queue = queue.SimpleQueue()
        self._disk_ok = True  # False after a write error: nothing more is written to the file
        self._summary = BagSummary()
        self._channels = {}
        self._schemas = {}
        self._on_stop = on_stop
        self._open(setup, attachments, library)
        self.state = "recording"
        self._thread = threading.Thread(target=self._run, name="bag-recorder", daemon=True)
        self._thread.start()

    def record(self, topic, msg_class, cdr, log_time_ns, qos):
        """Queue one message's CDR bytes (qos: (reliability, durability, depth) as offered). Never blocks."""
        if self.state != "recording":
            self.dropped += 1
            return
        if self._queue.qsize() > MAX_QUEUED:
            self._stop(f"stopped: disk too slow ({self._queue.qsize()} messages waiting)")
            self.dropped += 1
            return
        self._queue.put((topic, msg_class, cdr, log_time_ns, qos))

    @property
    def backlog(self):
        """Messages queued and not yet written."""
        return self._queue.qsize()

    def close(self):
        """Write what is queued, finish the file (summary and indexes) and metadata.yaml."""
        if self._thread.is_alive():
            self._queue.put(_CLOSE)
            self._thread.join()

    # -- the writer thread ------------------------------------------------------------------
    def _open(self, setup, attachments, library):
        self.bag_path.mkdir(parents=True, exist_ok=False)
        (self.bag_path / BAG_MARKER).write_text(BAG_MARKER_TEXT)
        self._stream, self._writer = open_writer(self.mcap_path, library)
        self._writer.add_metadata(SETUP_METADATA, sealed_setup(setup))
        now_ns = time.time_ns()
        for name, text in attachments.items():
            self._writer.add_attachment(now_ns, 0, name, "application/yaml", text.encode())

    def _run(self):
        try:
            self._flush()  # the set-up on disk before anything else
        except OSError as error:
            self._stop(f"stopped: {error.strerror or error}", disk_ok=False)
        next_flush = time.monotonic() + FLUSH_PERIOD_S
        while True:
            try:
                item = self._queue.get(timeout=0.1)
            except queue.Empty:
                item = None
            if item is _CLOSE:
                break
            try:
                if item is not None and self._disk_ok:
                    self._write(*item)  # accepted before any stop: still written
                if time.monotonic() >= next_flush and self._disk_ok:
                    self._flush()
                    next_flush = time.monotonic() + FLUSH_PERIOD_S
            except OSError as error:
                self._stop(f"stopped: {error.strerror or error}", disk_ok=False)
        self._finish()

    def _write(self, topic, msg_class, cdr, log_time_ns, qos):
        channel = self._channels.get(topic)
        if channel is None:
            name = type_name(msg_class)
            if name not in self._schemas:
                self._schemas[name] = self._writer.register_schema(name, "ros2msg", schema_text(name).encode())
            profiles, hash_string = qos_profiles(*qos), type_hash(name)
            channel = self._writer.register_channel(topic, "cdr", self._schemas[name], {
                "offered_qos_profiles": qos_yaml(profiles), "topic_type_hash": hash_string})
            self._channels[topic] = channel
            self._summary.topics[topic] = TopicCount(name, profiles, hash_string)
        self._writer.add_message(channel, log_time_ns, cdr, log_time_ns)
        self._summary.add(topic, log_time_ns)
        self.written += 1

    def _flush(self):
        self._writer.flush()
        os.fsync(self._stream.fileno())

    def _stop(self, reason, disk_ok=True):
        if self.state == "recording":
            self.state = reason
            if self._on_stop is not None:
                self._on_stop(reason)
        self._disk_ok = self._disk_ok and disk_ok

    def _finish(self):
        if self._disk_ok:
            try:
                metadata = bag_metadata(self.mcap_path.name, self._summary)
                add_rosbag2_metadata(self._writer, metadata)
                self._writer.finish()
                self._stream.close()
                write_metadata_yaml(self.bag_path, metadata)
                if self.state == "recording":
                    self.state = "closed"
                return
            except OSError as error:
                self._stop(f"stopped: {error.strerror or error}", disk_ok=False)
        try:  # a failed disk: keep what was flushed; the next start-up recovers the bag
            self._stream.close()
        except OSError:
            pass
