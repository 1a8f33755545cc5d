"""The node's runs on disk: one bag per run under bag_dir, its name and stored set-up, finishing
in the background, recovery of bags an earlier process left unfinished, and retention: with a
size limit, the oldest finished bags go first, never the one being written or finished."""
import json
import re
import shutil
import threading
import time
from pathlib import Path

from .. import __version__
from .bag_files import METADATA_FILE, is_unfinished, recover
from .recorder import BagRecorder


class RunRecordings:
    def __init__(self, bag_dir, namespace, logger, max_mb=0.0):
        self.bag_dir = Path(bag_dir)
        self.label = re.sub(r"\W+", "-", namespace).strip("-") or "root"
        self.logger = logger
        self.max_mb = max_mb  # bag_dir's size limit in MB (1e6 bytes); 0: no limit
        self.recorder = None
        self.state = "off"
        self._finishing = []  # threads finishing earlier runs' bags
        self._retention = threading.Lock()  # one sweep at a time (finishing threads run them)

    @property
    def active(self):
        return self.recorder is not None

    def recover_unfinished(self):
        """Rewrite every unfinished bag in bag_dir (a crash or power loss of an earlier run)."""
        for bag in sorted(self.bag_dir.glob("*")) if self.bag_dir.is_dir() else []:
            if is_unfinished(bag):
                try:
                    kept, complete = recover(bag)
                    self.logger.warning(f"recovered unfinished bag {bag}: {kept} messages"
                                        + ("" if complete else " (the file was truncated)"))
                except (OSError, ValueError) as error:
                    self.logger.error(f"cannot recover {bag}: {error}")

    def set_bag_dir(self, bag_dir):
        """Where the next bag goes (the one being written stays where it is)."""
        self.bag_dir = Path(bag_dir)

    def start(self, run_index, scenario, params, first_stamp_ns, run_start_ns, node_name):
        """Open the bag of a run, storing everything needed to reproduce it. A bag whose first
        stamp is not the run's start (recording switched on mid-run) says so in run_start_stamp_ns."""
        name = "_".join([time.strftime("%Y%m%d-%H%M%S"), Path(scenario.path).stem, self.label, f"run{run_index}"])
        setup = {"scenario_path": str(scenario.path), "scenario_yaml": scenario.source_text,
                 "canopy_yaml": scenario.canopy.source_text, "parameters_json": json.dumps(params),
                 "package_version": __version__, "model_step_s": repr(scenario.dt_s),
                 "random_seed": str((scenario.turbulence or {}).get("seed", "none")),
                 "first_stamp_ns": str(first_stamp_ns), "run_start_stamp_ns": str(run_start_ns), "node": node_name}
        attachments = {"scenario.yaml": scenario.source_text, "canopy.yaml": scenario.canopy.source_text}
        if scenario.reserve_canopy is not None:
            setup["reserve_canopy_yaml"] = attachments["reserve_canopy.yaml"] = scenario.reserve_canopy.source_text
        try:
            self.recorder = BagRecorder(self.bag_dir / name, setup, attachments, f"parafoil_sim_ros {__version__}")
            self.logger.info(f"recording run {run_index} to {self.recorder.bag_path}")
        except OSError as error:
            self.recorder = None
            self.state = f"stopped: cannot start: {error.strerror or error}"
            self.logger.error(f"recording disabled: {self.state}")

    def record(self, topic, msg_class, cdr, log_time_ns, qos):
        if self.recorder is not None:
            self.recorder.record(topic, msg_class, cdr, log_time_ns, qos)

    def finish(self):
        """Finish the run's bag in the background: writing the indexes must not delay a tick."""
        recorder, self.recorder = self.recorder, None
        if recorder is not None:
            self.state = f"finished {recorder.bag_path.name}"
            finishing = threading.Thread(target=self._close_then_retain, args=(recorder,), name="bag-close")
            finishing.start()
            self._finishing = [thread for thread in self._finishing if thread.is_alive()] + [finishing]

    def _close_then_retain(self, recorder):
        recorder.close()
        self.retain()

    def retain(self):
        """Delete the oldest finished bags in bag_dir while it holds more than max_mb. A bag still
        being written or finished has no metadata.yaml yet and is never a candidate."""
        if not self.max_mb or not self.bag_dir.is_dir():
            return
        with self._retention:
            bags = [(path, _size_bytes(path)) for path in self.bag_dir.iterdir() if path.is_dir() and any(path.glob("*.mcap"))]
            total = sum(size for _, size in bags)
            finished = sorted(((path, size) for path, size in bags if (path / METADATA_FILE).exists()),
                              key=lambda bag: (_finished_at(bag[0]), bag[0].name))
            for path, size in finished:
                if total <= self.max_mb * 1e6:
                    break
                try:
                    shutil.rmtree(path)
                except OSError as error:
                    self.logger.error(f"bag_dir_max_mb: cannot remove {path}: {error}")
                    continue
                total -= size
                self.logger.info(f"bag_dir_max_mb {self.max_mb:g}: removed the oldest finished run {path.name} "
                                 f"({size / 1e6:.1f} MB)")

    def close(self):
        """At shutdown: write everything queued and leave indexed files."""
        if self.recorder is not None:
            self.recorder.close()
            self.recorder = None
        for finishing in self._finishing:
            finishing.join()

    def set_max_mb(self, max_mb):
        self.max_mb = max_mb
        threading.Thread(target=self.retain, name="bag-retention").start()

    def backlog(self):
        """Messages the current bag's writer has still to write (0 when not recording)."""
        return self.recorder.backlog if self.recorder is not None else 0

    def status(self):
        """Diagnostics key-values."""
        r = self.recorder
        return {"recorder": r.state if r else self.state, "bag": r.bag_path.name if r else "",
                "recorded_messages": r.written if r else 0, "recorder_dropped": r.dropped if r else 0}


def _size_bytes(path):
    return sum(f.stat().st_size for f in path.rglob("*") if f.is_file())


def _finished_at(path):
    """When a bag was finished: its metadata.yaml is written last."""
    metadata = path / METADATA_FILE
    return (metadata if metadata.exists() else path).stat().st_mtime
