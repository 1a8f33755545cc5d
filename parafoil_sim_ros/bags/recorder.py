"""The node's recorder: one bag directory per run, all written by one thread so a tick never waits on disk.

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
import sys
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
_END = object()


class BagWriter:
    """The one thread that does a node's disk work in the order it was asked for: opening each bag,
    writing its messages, flushing it, finishing it, and whatever runs after (retention).

    A reset or a record change then costs the node's thread a few queue puts: no file
    is opened on it, and no thread is started per bag (``Thread.start`` waits until the new thread
    holds the GIL, about 10 ms beside a bag being finished)."""

    def __init__(self):
        self._queue = queue.SimpleQueue()
        self._open = []  # BagRecorders opened and not yet finished: each is flushed once a second
        self._thread = threading.Thread(target=self._run, name="bag-writer", daemon=True)
        self._thread.start()

    @property
    def backlog(self):
        """Messages and jobs queued and not yet done."""
        return self._queue.qsize()

    def put(self, item):
        self._queue.put(item)

    def later(self, job):
        """Run job() on the writer's thread after everything queued before it."""
        self._queue.put((job,))

    def close(self):
        """Do everything queued, then end the thread."""
        if self._thread.is_alive():
            self._queue.put(_END)
            self._thread.join()

    def _run(self):
        while True:
            try:
                item = self._queue.get(timeout=0.1)
            except queue.Empty:
                item = None
            if item is _END:
                return
            if item is not None:
                try:
                    if len(item) == 1:
                        item[0]()
                    else:
                        item[0].write_on_thread(*item[1:])
                except Exception as error:  # noqa: BLE001 - the thread writes every later bag: it lives on
                    print(f"bag writer: {type(error).__name__}: {error}", file=sys.stderr)
            now = time.monotonic()
            for recorder in self._open:
                recorder.flush_if_due(now)

    def opened(self, recorder):
        self._open.append(recorder)

    def finished(self, recorder):
        if recorder in self._open:
            self._open.remove(recorder)


class BagRecorder:
    """Records one run to BAG_DIR/NAME/NAME.mcap plus metadata.yaml, with the marker file that lets
    retention (bags/runs.py) tell the node's own bags from anything else.

    Everything but queueing happens on ``writer``'s thread (a BagWriter shared by the node's bags,
    or one of its own): the directory, the set-up and its first fsync, the messages and finishing
    the file. ``on_stop(reason)`` is called when recording stops on an error, ``on_open()`` once
    the bag is on disk (both from that thread)."""

    def __init__(self, bag_path, setup, attachments, library, on_stop=None, writer=None, on_open=None):
        self.bag_path = Path(bag_path)
        self.mcap_path = self.bag_path / f"{self.bag_path.name}.mcap"
        self.written = 0
        self.dropped = 0
        self._disk_ok = True  # False after a write error: nothing more is written to the file
        self._summary = BagSummary()
        self._channels = {}
        self._schemas = {}
        self._stream = self._writer = None
        self._next_flush_s = None
        self._on_stop = on_stop
        self._own_writer = writer is None
        self._bag_writer = BagWriter() if writer is None else writer
        self._finished = threading.Event()
        self.on_disk = threading.Event()  # set once the bag's directory and set-up are on disk (or cannot be)
        self.state = "recording"
        self._bag_writer.later(lambda: self._open(setup, attachments, library, on_open))

    def record(self, topic, msg_class, cdr, log_time_ns, qos):
        """Queue one message's CDR bytes (qos: (reliability, durability, depth) as offered). Never blocks."""
        if self.state != "recording":
            self.dropped += 1
            return
        if self._bag_writer.backlog > MAX_QUEUED:
            self._stop(f"stopped: disk too slow ({self._bag_writer.backlog} messages waiting)")
            self.dropped += 1
            return
        self._bag_writer.put((self, topic, msg_class, cdr, log_time_ns, qos))

    @property
    def backlog(self):
        """Messages queued and not yet written."""
        return self._bag_writer.backlog

    def finish_later(self, then=None):
        """Write what is queued, then finish the file (summary and indexes) and metadata.yaml, then
        run then() if given, all on the writer's thread; returns at once."""
        self._bag_writer.later(lambda: (self._finish(), then and then()))

    def close(self):
        """Finish the bag as finish_later does, and wait for it."""
        self.finish_later()
        if self._own_writer:
            self._bag_writer.close()
        self._finished.wait()

    # -- on the writer's thread ------------------------------------------------------------------
    def _open(self, setup, attachments, library, on_open):
        try:
            self.bag_path.mkdir(parents=True, exist_ok=False)
            (self.bag_path / BAG_MARKER).write_text(BAG_MARKER_TEXT)
            self._stream, self._writer = open_writer(self.mcap_path, library)
            self._writer.add_metadata(SETUP_METADATA, sealed_setup(setup))
            now_ns = time.time_ns()
            for name, text in attachments.items():
                self._writer.add_attachment(now_ns, 0, name, "application/yaml", text.encode())
            self._flush()  # the set-up on disk before anything else
        except OSError as error:
            self._stop(f"stopped: cannot start: {error.strerror or error}", disk_ok=False)
            return
        finally:
            self.on_disk.set()
        self._bag_writer.opened(self)
        if on_open is not None:
            on_open()

    def write_on_thread(self, topic, msg_class, cdr, log_time_ns, qos):
        if not self._disk_ok:
            return
        try:
            self._write(topic, msg_class, cdr, log_time_ns, qos)  # accepted before any stop: still written
        except OSError as error:
            self._stop(f"stopped: {error.strerror or error}", disk_ok=False)

    def flush_if_due(self, now_s):
        if self._disk_ok and now_s >= self._next_flush_s:
            try:
                self._flush()
            except OSError as error:
                self._stop(f"stopped: {error.strerror or error}", disk_ok=False)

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
        self._next_flush_s = time.monotonic() + FLUSH_PERIOD_S

    def _stop(self, reason, disk_ok=True):
        if self.state == "recording":
            self.state = reason
            if self._on_stop is not None:
                self._on_stop(reason)
        self._disk_ok = self._disk_ok and disk_ok

    def _finish(self):
        if self._stream is not None:
            self._bag_writer.finished(self)
            self._finish_file()
        self._finished.set()

    def _finish_file(self):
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
