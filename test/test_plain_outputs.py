"""Every file a tool writes holds plain numbers, as standard readers take them:
csv with float(), json with NaN and Infinity refused (RFC 8259), yaml.safe_load with no Python tags."""
import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import yaml

from conftest import CONFIG
from test_batch import batch, rows, scenario, sweep

BIN = Path(sys.executable).parent
PLAIN = (int, float, str, bool, type(None))


def strict_json(text):
    def refuse(constant):
        raise AssertionError(f"{constant} is not JSON")
    return json.loads(text, parse_constant=refuse)


def plain_tree(value, where="value"):
    """Every leaf of a parsed document is a plain scalar and every number finite."""
    if isinstance(value, dict):
        for key, item in value.items():
            assert isinstance(key, str), (where, key)
            plain_tree(item, f"{where}.{key}")
    elif isinstance(value, list):
        for i, item in enumerate(value):
            plain_tree(item, f"{where}[{i}]")
    else:
        assert isinstance(value, PLAIN), (where, type(value))
        assert not (isinstance(value, float) and not math.isfinite(value)), where


def csv_numbers(path, text_columns):
    """{column: [float]} of a CSV read with the csv module; every other cell must be a number or empty."""
    with open(path, newline="") as stream:
        table = list(csv.DictReader(stream))
    assert table
    out = {}
    for name in table[0]:
        if name in text_columns:
            continue
        cells = [row[name] for row in table]
        assert not any("np." in cell or "(" in cell for cell in cells), (name, cells[:3])
        out[name] = [float(cell) for cell in cells if cell != ""]
    return out


def test_the_runners_csv_and_report_are_plain_numbers_and_standard_json(tmp_path):
    flight, report = tmp_path / "flight.csv", tmp_path / "report.json"
    run = subprocess.run([str(BIN / "parafoil-sim-run"), str(scenario(tmp_path)),
                          "--out", flight, "--report", report], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    numbers = csv_numbers(flight, ("phase", "canopy", "malfunction"))
    assert numbers["t_s"][0] == 0.0 and len(numbers["t_s"]) > 100
    landing = strict_json(report.read_text())
    plain_tree(landing)
    assert landing["landed"] is True and isinstance(landing["touchdown_t_s"], float)


def test_batch_rows_summary_and_scenarios_are_plain_numbers(tmp_path):
    plan = sweep(tmp_path, scenario(tmp_path), runs=3)
    assert batch(plan, "--out", tmp_path / "out", "--workers", "1").returncode == 0
    numbers = csv_numbers(tmp_path / "out" / "runs.csv", ("landed", "error", "wind_enu_mps"))
    assert len(numbers["flight_time_s"]) == 3 and all(t > 0 for t in numbers["flight_time_s"])
    assert all(isinstance(w, float) for row in rows(tmp_path / "out") for w in json.loads(row["wind_enu_mps"]))
    plain_tree(strict_json((tmp_path / "out" / "summary.json").read_text()))
    for path in (tmp_path / "out" / "scenarios").iterdir():
        assert "!!python" not in path.read_text()
        plain_tree(yaml.safe_load(path.read_text()))


def test_a_batch_where_no_run_lands_writes_null_where_there_is_no_value(tmp_path):
    base = scenario(tmp_path)
    keys = yaml.safe_load(base.read_text())
    keys["duration_s"] = 1.0
    base.write_text(yaml.safe_dump(keys))
    plan = sweep(tmp_path, base, runs=2)
    assert batch(plan, "--out", tmp_path / "out", "--workers", "1").returncode == 0
    numbers = csv_numbers(tmp_path / "out" / "runs.csv", ("landed", "error", "wind_enu_mps"))
    assert numbers["flight_time_s"] == [1.0, 1.0] and numbers["touchdown_east_m"] == []
    summary = strict_json((tmp_path / "out" / "summary.json").read_text())
    plain_tree(summary)
    assert summary["landed"] == 0 and summary["cep50_m"] is None


def test_identify_writes_plain_yaml(tmp_path):
    out = tmp_path / "identified.yaml"
    run = subprocess.run([str(BIN / "parafoil-identify"), str(CONFIG / "canopies" / "research_2kg.yaml"),
                          "--payload-mass-kg", "2", "--out", out], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    assert "!!python" not in out.read_text()
    estimate = yaml.safe_load(out.read_text())
    plain_tree(estimate)
    assert estimate["derivatives"]
