"""Files and tools under any input: damaged and hostile bags through every bag tool, hostile
YAML through every file reader, replay that imports only ROS message types.

The bag fuzz runs the tools' own main() on mutated copies of the shipped sample (its first seconds),
in one process of its own (test/helpers/fuzz_bag_tools.py); the file readers are the model's loaders
and the command-line runner, as a user calls them.
"""
import json
import os
import subprocess
import sys

import pytest

import ros_harness as rh
from conftest import CONFIG, REPO
from helpers.fuzz_bag_tools import BOMB as ALIAS_BOMB
from parafoil_sim_ros.bags.schema import message_class
from parafoil_sim_ros.common import input_limits
from parafoil_sim_ros.model.files.canopy import CanopyFileError, load_canopy
from parafoil_sim_ros.model.files.scenario import ScenarioFileError, load_scenario, parse_scenario

SAMPLE = REPO / "bags" / "sample_toggles"
FUZZ = REPO / "test" / "helpers" / "fuzz_bag_tools.py"
BIT_FLIPS, CUTS = 12, 4
TOOLS_READING_POSES = ("parafoil-report", "parafoil-plot", "parafoil-resim")


@pytest.fixture(scope="module")
def fuzz_results(tmp_path_factory):
    work = tmp_path_factory.mktemp("fuzz")
    run = subprocess.run([sys.executable, str(FUZZ), str(SAMPLE), str(work), "23", str(BIT_FLIPS), str(CUTS)],
                         cwd=REPO, env={**os.environ, **rh.ROS_ENV}, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr[-3000:]
    rows = [json.loads(line) for line in run.stdout.splitlines()]
    return {(row["case"], row["tool"]): row for row in rows}


@pytest.mark.slow
def test_no_bag_tool_ends_in_a_traceback_or_leaves_a_half_written_file(fuzz_results):
    assert len(fuzz_results) >= 6 * (16 + BIT_FLIPS + CUTS)
    for (case, tool), row in fuzz_results.items():
        assert not row["traceback"], f"{tool} on {case}:\n{row['traceback']}"
        assert row["rc"] in (0, 1, 2), (case, tool, row)
        if row["rc"] == 2:
            lines = row["stderr"].strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith(f"{tool}: "), (case, tool, row["stderr"])
            assert len(lines[0]) < 400, lines[0]
        assert not (row["output_left"] and row["rc"] != 0), (case, tool)


def test_the_intact_bag_passes_every_tool_so_the_refusals_are_the_damages(fuzz_results):
    for tool in TOOLS_READING_POSES + ("parafoil-replay", "parafoil-bag-recover"):
        assert fuzz_results[("intact", tool)]["rc"] == 0, fuzz_results[("intact", tool)]


def test_a_bit_flipped_inside_a_chunk_is_caught_by_its_crc_in_every_tool(fuzz_results):
    flips = [case for case, tool in fuzz_results if case.startswith("chunk_flip") and tool == "parafoil-report"]
    assert len(flips) == BIT_FLIPS // 2
    for case in flips:
        for tool in TOOLS_READING_POSES + ("parafoil-replay",):
            row = fuzz_results[(case, tool)]
            assert row["rc"] == 2 and "damaged" in row["stderr"], (case, tool, row)
        assert fuzz_results[(case, "parafoil-bag-recover")]["rc"] == 0  # and recovery keeps the rest


def test_an_altered_set_up_fails_its_crc_and_hostile_set_ups_are_refused_by_name(fuzz_results):
    for tool in TOOLS_READING_POSES + ("parafoil-identify",):
        assert "set-up fails its CRC" in fuzz_results[("setup_altered", tool)]["stderr"], tool
        assert "no canopy_yaml" in fuzz_results[("setup_missing_key", tool)]["stderr"], tool
        assert "expands to more than" in fuzz_results[("setup_alias_bomb", tool)]["stderr"], tool
    assert "nested deeper" in fuzz_results[("setup_deep_json", "parafoil-resim")]["stderr"]
    assert "wrong kind" in fuzz_results[("setup_params_wrong", "parafoil-resim")]["stderr"]


def test_foreign_channels_are_passed_over_and_wrong_types_on_our_topics_refused(fuzz_results):
    for case in ("schemaless_channel", "json_channel", "qos_bomb"):
        for tool in TOOLS_READING_POSES + ("parafoil-replay",):
            assert fuzz_results[(case, tool)]["rc"] == 0, (case, tool, fuzz_results[(case, tool)])
    assert "recorded as this/msg/Zen" in fuzz_results[("module_in_schema", "parafoil-report")]["stderr"]
    assert "do not decode as nav_msgs/msg/Odometry" in fuzz_results[("odom_not_odometry", "parafoil-plot")]["stderr"]
    for case in ("landing_forged", "landing_deep"):
        for tool in ("parafoil-report", "parafoil-resim"):
            assert "/landing" in fuzz_results[(case, tool)]["stderr"], (case, tool)


def test_replay_never_imports_a_module_a_schema_names(fuzz_results):
    row = fuzz_results[("module_in_schema", "parafoil-replay")]
    assert row["rc"] == 2 and "no such message type is installed" in row["stderr"]
    assert "Beautiful is better than ugly" not in row["stderr"]
    for name in ("this/msg/Zen", "os/msg/System", "geometry_msgs/msg/../../os", "std_msgs/String", "x" * 500):
        with pytest.raises(ValueError):
            message_class(name)
    assert "this" not in sys.modules
    assert message_class("std_msgs/msg/String").__name__ == "String"


# -- file readers ------------------------------------------------------------------------------

HOSTILE_YAML = {
    "alias_bomb": (ALIAS_BOMB, "expands to more than"),
    "self_alias": ("a: &a [*a]\n", "expands to more than"),
    "deep": ("[" * 10_000 + "]" * 10_000, "nested deeper than"),
    "huge": ("a: " + "1" * (input_limits.MAX_FILE_BYTES + 10), "larger than"),
    "binary": ("\x00\x01\x02\x89PNG", "not valid YAML"),
    "not_a_mapping": ("- 1\n- 2\n", "top level must be a mapping"),
}


@pytest.mark.parametrize("case", sorted(HOSTILE_YAML))
def test_hostile_yaml_is_refused_with_a_short_message_naming_the_file(case, tmp_path):
    text, expected = HOSTILE_YAML[case]
    path = tmp_path / f"{case}.yaml"
    path.write_text(text)
    for load, error_cls in ((load_scenario, ScenarioFileError), (load_canopy, CanopyFileError)):
        with pytest.raises(error_cls) as error:
            load(path)
        assert expected in str(error.value) and str(path) in str(error.value)
        assert len(str(error.value)) < 500


def test_a_long_bad_value_is_quoted_as_an_excerpt():
    text = (CONFIG / "scenarios" / "default.yaml").read_text().replace("payload_mass_kg: 80",
                                                                       f"payload_mass_kg: '{'9' * 100_000}'")
    with pytest.raises(ScenarioFileError) as error:
        parse_scenario(text, "long.yaml", base_dir=CONFIG / "scenarios")
    message = str(error.value)
    assert "payload_mass_kg" in message and "(100002 characters)" in message and len(message) < 300


def test_devices_pipes_and_directories_are_refused_before_reading(tmp_path):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)  # open() of a FIFO for reading would wait for a writer for ever
    for path, why in (("/dev/zero", "not a regular file"), (fifo, "not a regular file"), (tmp_path, "Is a directory")):
        with pytest.raises(ScenarioFileError, match=why):
            load_scenario(path)
    scenario = tmp_path / "zero_canopy.yaml"
    scenario.write_text((CONFIG / "scenarios" / "default.yaml").read_text().replace(
        "canopy: ../canopies/ra1.yaml", "canopy: /dev/zero"))
    with pytest.raises(ScenarioFileError, match="canopy: /dev/zero: cannot read canopy file: not a regular file"):
        load_scenario(scenario)


def test_the_runner_ends_a_hostile_scenario_with_one_line(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(ALIAS_BOMB)
    run = subprocess.run([rh.command("parafoil-sim-run"), str(path), "--out", str(tmp_path / "x.csv")],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and run.stderr.count("\n") == 1 and "expands to more than" in run.stderr
    assert not (tmp_path / "x.csv").exists()


def test_every_shipped_file_is_within_the_limits():
    for path in sorted(CONFIG.rglob("*.yaml")):
        assert path.stat().st_size < input_limits.MAX_FILE_BYTES / 100, path
        input_limits.load_yaml(input_limits.read_text(path))


def run_main(main, argv, capsys):
    """(exit code, stderr) of a tool's main() in this process; anything escaping it fails the test."""
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exit_:
        rc = exit_.code
    return rc, capsys.readouterr().err


@pytest.mark.slow
def test_identify_ends_every_damaged_flight_csv_with_one_line(tmp_path, capsys):
    from parafoil_sim_ros.tools import identify
    from test_batch import scenario
    flight = tmp_path / "flight.csv"
    run = subprocess.run([rh.command("parafoil-sim-run"), str(scenario(tmp_path, turbulence=False)), "--out", flight],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    data = flight.read_bytes()
    rng = __import__("random").Random(23)
    lines = data.split(b"\r\n")
    mutations = {
        "intact": data,
        "empty": b"",
        "header_only": lines[0] + b"\r\n",
        "ragged_row": b"\r\n".join(lines[:50] + [lines[50] + b",1.0"] + lines[51:]),
        "word_for_a_number": b"\r\n".join(lines[:50] + [lines[50].replace(b",", b",abc,", 1)[: len(lines[50]) + 3]]
                                          + lines[51:]),
        "nan_row": b"\r\n".join(lines[:80] + [b",".join([b"nan"] * (lines[80].count(b",") + 1))] + lines[81:]),
        "cut_mid_line": data[: len(data) // 2],
        "binary": bytes(rng.randrange(256) for _ in range(4000)),
        "not_a_flight": b"a,b,c\r\n1,2,3\r\n",
    }
    for i in range(8):
        flipped = bytearray(data)
        flipped[rng.randrange(len(data))] ^= 1 << rng.randrange(8)
        mutations[f"flip_{i}"] = bytes(flipped)
    for name, content in mutations.items():
        path = tmp_path / f"{name}.csv"
        path.write_bytes(content)
        out = tmp_path / f"{name}.yaml"
        rc, err = run_main(identify.main, [CONFIG / "canopies" / "ra1.yaml", "--payload-mass-kg", 80, "--out", out,
                                           "--from", path], capsys)
        assert rc in (0, 2), (name, rc, err)
        if name == "intact":
            assert rc == 0, err
        elif rc == 2:
            assert err.count("\n") == 1 and err.startswith("parafoil-identify: ") and len(err) < 400, (name, err)
            assert not out.exists(), name
    for path in ("/dev/zero", tmp_path):
        rc, err = run_main(identify.main, [CONFIG / "canopies" / "ra1.yaml", "--payload-mass-kg", 80, "--out",
                                           tmp_path / "x.yaml", "--from", path], capsys)
        assert rc == 2 and err.count("\n") == 1, (path, err)


@pytest.mark.parametrize("case", sorted(HOSTILE_YAML))
def test_a_hostile_sweep_file_ends_the_batch_with_one_line_and_nothing_written(case, tmp_path, capsys):
    from parafoil_sim_ros.tools import batch
    text, expected = HOSTILE_YAML[case]
    path = tmp_path / "sweep.yaml"
    path.write_text(text)
    rc, err = run_main(batch.main, [path, "--out", tmp_path / "out"], capsys)
    assert rc == 2 and expected in err and err.count("\n") == 1 and len(err) < 500, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("canopy_file, mass_kg", [("ghoreyshi_closed_inlet.yaml", 80), ("ra1.yaml", 80),
                                                  ("g12.yaml", 100)])
def test_extreme_canopy_values_end_the_runner_with_one_line_never_a_traceback(canopy_file, mass_kg, tmp_path, capsys):
    """Every number of a shipped canopy set, one at a time, to 0, its negative, a thousand times it or
    +-1e6: refused by the file's rules, no steady glide, a diverged step, or a flight; never an
    exception from inside a compiled step (ZeroDivisionError was, before numpy's error model)."""
    import random
    import yaml
    from parafoil_sim_ros.tools import run_scenario
    text = (CONFIG / "canopies" / canopy_file).read_text()
    keys = yaml.safe_load(text)
    numbers = [(section, key) for section in ("aerodynamics", "geometry", "mass") for key, value in
               (keys.get(section) or {}).items() if isinstance(value, (int, float)) and not isinstance(value, bool)]
    rng = random.Random(canopy_file)
    outcomes = set()
    for section, key in rng.sample(numbers, min(12, len(numbers))):
        value = keys[section][key]
        for new in rng.sample([0.0, -value, value * 1e3, 1e6, -1e6], 2):
            edited = yaml.safe_load(text)
            edited[section][key] = new
            canopy = tmp_path / "canopy.yaml"
            canopy.write_text(yaml.safe_dump(edited))
            scenario = tmp_path / "scenario.yaml"
            scenario.write_text(yaml.safe_dump({"canopy": str(canopy), "payload_mass_kg": mass_kg,
                                                "initial": {"altitude_m": 500}, "duration_s": 3,
                                                "toggles": [[0, 0, 0], [1, 0.5, 0], [2, 1, 1]]}))
            rc, err = run_main(run_scenario.main, [scenario, "--out", tmp_path / "flight.csv"], capsys)
            assert rc in (0, 2), (key, new, rc, err)
            assert rc == 0 or (err.count("\n") == 1 and len(err) < 600), (key, new, err)
            outcomes.add(rc)
    assert 0 in outcomes  # some edits still fly: the refusals are the edits'


def test_a_scenario_is_bounded_in_steps_since_a_run_keeps_every_one():
    from parafoil_sim_ros.model.files.scenario import MAX_STEPS
    text = (CONFIG / "scenarios" / "default.yaml").read_text()
    assert "duration_s: 3600" in text
    longest = text.replace("duration_s: 3600", f"duration_s: {MAX_STEPS * 0.01:g}")
    assert parse_scenario(longest, "longest.yaml", base_dir=CONFIG / "scenarios").duration_s == MAX_STEPS * 0.01
    for change in (f"duration_s: {MAX_STEPS * 0.01 + 0.02:g}", "duration_s: 600\ndt_s: 0.0001"):
        with pytest.raises(ScenarioFileError, match=f"more than {MAX_STEPS}"):
            parse_scenario(text.replace("duration_s: 3600", change), "long.yaml", base_dir=CONFIG / "scenarios")
