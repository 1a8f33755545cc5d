"""Helpers shared by the benchmarks: percentiles and the results file."""
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

RESULTS = Path(__file__).resolve().parent / "results"


def percentiles_us(samples_ns):
    """{p50, p90, p99, max, mean} in microseconds of a list of nanosecond samples."""
    a = np.asarray(samples_ns, dtype=float) / 1e3
    return {"p50": float(np.percentile(a, 50)), "p90": float(np.percentile(a, 90)),
            "p99": float(np.percentile(a, 99)), "max": float(a.max()), "mean": float(a.mean()), "n": int(a.size)}


def write_results(name, figures):
    """Write figures (a dict) with the machine they were measured on to results/NAME.json."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    record = {"benchmark": name, "measured_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
              "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                          "processor": platform.machine()}, **figures}
    path = RESULTS / f"{name}.json"
    path.write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(record, indent=2))
    return path
