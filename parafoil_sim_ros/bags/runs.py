"""The node's runs on disk: one bag per run under bag_dir, its name and stored set-up, finishing
in the background, and recovery of bags an earlier process left unfinished."""
import json
import re
import threading
import time
from pathlib import Path

from .. import __version__
from .bag_files import is_unfinished, recover
from .recorder import BagRecorder


class RunRecordings:
    def __init__(self, bag_dir, namespace, logger):
        self.bag_dir = Path(bag_dir)
        self.label = re.sub(r"\W+", "-", namespace).strip("-") or "root"
        self.logger = logger
        self.recorder = None
        self.state = "off"
        self._finishing = []  # threads finishing earlier runs' bags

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
            finishing = threading.Thread(target=recorder.close, name="bag-close")
            finishing.start()
            self._finishing.append(finishing)

    def close(self):
        """At shutdown: write everything queued and leave indexed files."""
        if self.recorder is not None:
            self.recorder.close()
            self.recorder = None
        for finishing in self._finishing:
            finishing.join()

    def backlog(self):
        """Messages the current bag's writer has still to write (0 when not recording)."""
        return self.recorder.backlog if self.recorder is not None else 0

    def status(self):
        """Diagnostics key-values."""
        r = self.recorder
        return {"recorder": r.state if r else self.state, "bag": r.bag_path.name if r else "",
                "recorded_messages": r.written if r else 0, "recorder_dropped": r.dropped if r else 0}
