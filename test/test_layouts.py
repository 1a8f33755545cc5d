"""The packed layouts (model/physics/layout.py): declared once, read the same way by every writer and reader."""
import csv
import re

import numpy as np
import pytest

from conftest import CONFIG
from parafoil_sim_ros.core.flight_log import COLUMNS, NUMBER_COLUMNS, TEXT_COLUMNS, write_csv
from parafoil_sim_ros.core.frames import ENU, EnuState
from parafoil_sim_ros.core.session import run_scenario
from parafoil_sim_ros.model.physics.layout import Field, Layout
from parafoil_sim_ros.model.executive.observation import ROW, ROW_WIDTH, ROW_X
from parafoil_sim_ros.model.files.scenario import load_scenario
from parafoil_sim_ros.model.physics.state import STATE

# The units a CSV column's name may end with (docs/tools.md); a few are counts or ratios.
UNIT_SUFFIXES = ("_s", "_m", "_mps", "_rad", "_radps", "_kgpm3")
UNITLESS = {"toggle_left", "toggle_right", "landed", "stall_fraction", "load_factor"}


@pytest.fixture(scope="module")
def jump_flight():
    return run_scenario(load_scenario(CONFIG / "scenarios" / "jump.yaml"))


def test_a_layout_packs_its_fields_in_order_and_refuses_a_name_twice():
    layout = Layout(Field("a", 3, "m", "NED"), Field("b", 1, "-"), Field("c", 2, "m/s"))
    assert (layout["a"], layout["b"], layout["c"], layout.width) == (slice(0, 3), 3, slice(4, 6), 6)
    assert layout.span("b", "c") == slice(3, 6)
    with pytest.raises(ValueError, match="'a' is declared twice"):
        Layout(Field("a", 1, "-"), Field("a", 2, "-"))


def test_a_row_begins_with_the_state_and_every_observation_reads_back_to_its_own_row(jump_flight):
    # StepBlock.observation (row -> Observation) and Observation.row (Observation -> row) both follow ROW:
    # every row of a whole jump, in every phase, makes an Observation whose row is that row, bit for bit
    # (a field added to ROW that an Observation does not carry leaves its entry unwritten, and fails here).
    assert ROW.fields[:len(STATE.fields)] == STATE.fields and ROW_X == slice(0, STATE.width)
    assert ROW.width == ROW_WIDTH
    rows = np.array([observation.row() for observation in jump_flight])
    np.testing.assert_array_equal(rows, jump_flight.rows)
    assert set(jump_flight.phase) == {"freefall", "deploying", "flying"}


def test_the_enu_table_names_each_enustate_field_once_in_order():
    assert ["t_s", *ENU.names()] == [name for name in EnuState.__dataclass_fields__]
    assert all(field.frame for field in ENU.fields), "a vector of the REP-103 table without its frame"


def test_every_csv_column_says_its_unit_and_python_csv_reads_the_header_the_declaration_gives(tmp_path, jump_flight):
    for column in NUMBER_COLUMNS:
        assert column.name in UNITLESS or column.name.endswith(UNIT_SUFFIXES), column.name
        if re.search(r"_(east|north|up)_|^(east|north|up)_m$|^[pqr]_radps$", column.name):
            assert column.frame, f"{column.name} is a vector's component without its frame"
    path = tmp_path / "jump.csv"
    write_csv(path, jump_flight)
    with open(path, newline="") as handle:
        reader = csv.reader(handle)
        header, first = next(reader), next(reader)
    assert header == COLUMNS + TEXT_COLUMNS and len(first) == len(header)
    assert float(first[COLUMNS.index("up_m")]) == pytest.approx(jump_flight[0].height_m, abs=1e-6)

