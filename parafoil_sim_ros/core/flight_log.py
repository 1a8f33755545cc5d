"""A flight as columns in REP-103 frames: the CSV of ``parafoil-sim-run`` and the debrief figure's (bags/figure.py).

One table serves both the headless runner and the bag tools, so the columns are named once.
"""
import csv
import io
from typing import Callable, NamedTuple

import numpy as np

from ..common import input_limits
from ..model import (ROW_AIRSPEED, ROW_ALPHA, ROW_BETA, ROW_LOAD_FACTOR, ROW_RHO, ROW_STALL_FRACTION, ROW_TOGGLE_LEFT,
                     ROW_TOGGLE_RIGHT)
from .frames import enu_states



class Column(NamedTuple):
    name: str
    frame: str         # where a vector's component is taken: ENU, FLU; empty for a scalar
    values: Callable   # (Flight, its EnuState (frames.enu_states)) -> (n,) array


def _row(index):
    return lambda flight, state: flight.rows[:, index]


def _enu(field, axis):
    return lambda flight, state: getattr(state, field)[:, axis]


# The CSV's numbers, in order (docs/tools.md): the unit ends the name (_m, _mps, _rad, ...), a vector's
# component says its frame.
NUMBER_COLUMNS = (
    Column("t_s", "", lambda flight, state: flight.t_s),
    Column("east_m", "ENU", _enu("position_enu_m", 0)),
    Column("north_m", "ENU", _enu("position_enu_m", 1)),
    Column("up_m", "ENU", _enu("position_enu_m", 2)),
    Column("roll_rad", "FLU->ENU", lambda flight, state: state.roll_rad),
    Column("pitch_rad", "FLU->ENU", lambda flight, state: state.pitch_rad),
    Column("yaw_rad", "FLU->ENU", lambda flight, state: state.yaw_rad),
    Column("vel_east_mps", "ENU", _enu("velocity_enu_mps", 0)),
    Column("vel_north_mps", "ENU", _enu("velocity_enu_mps", 1)),
    Column("vel_up_mps", "ENU", _enu("velocity_enu_mps", 2)),
    Column("p_radps", "FLU", _enu("omega_flu_radps", 0)),
    Column("q_radps", "FLU", _enu("omega_flu_radps", 1)),
    Column("r_radps", "FLU", _enu("omega_flu_radps", 2)),
    Column("airspeed_mps", "", _row(ROW_AIRSPEED)),
    Column("alpha_rad", "", _row(ROW_ALPHA)),
    Column("beta_rad", "", _row(ROW_BETA)),
    Column("rho_kgpm3", "", _row(ROW_RHO)),
    Column("toggle_left", "", _row(ROW_TOGGLE_LEFT)),
    Column("toggle_right", "", _row(ROW_TOGGLE_RIGHT)),
    Column("landed", "", lambda flight, state: flight.landed),
    Column("stall_fraction", "", _row(ROW_STALL_FRACTION)),
    Column("wind_east_mps", "ENU", _enu("wind_enu_mps", 0)),
    Column("wind_north_mps", "ENU", _enu("wind_enu_mps", 1)),
    Column("wind_up_mps", "ENU", _enu("wind_enu_mps", 2)),
    Column("load_factor", "", _row(ROW_LOAD_FACTOR)),
)
COLUMNS = [column.name for column in NUMBER_COLUMNS]
# Words, after the numbers: the run's phase (freefall, deploying, flying, landed), the canopy
# overhead (none, main, reserve) and the malfunction in force (none, or its kind: malfunctions.py).
TEXT_COLUMNS = ["phase", "canopy", "malfunction"]


def table(flight):
    """(numbers (n, len(COLUMNS)) in ENU / FLU, words (n, len(TEXT_COLUMNS))) of a Flight
    (model/executive/observation.py)."""
    state = enu_states(flight.t_s, flight.rows)
    numbers = np.column_stack([column.values(flight, state) for column in NUMBER_COLUMNS])
    words = np.column_stack((np.where(flight.landed, "landed", flight.phase), flight.canopy, flight.malfunction))
    return numbers, words


def columns(flight):
    """{column name: array} of a Flight (text columns as arrays of str)."""
    numbers, words = table(flight)
    cols = {name: numbers[:, i] for i, name in enumerate(COLUMNS)}
    cols.update({name: words[:, i] for i, name in enumerate(TEXT_COLUMNS)})
    return cols


ROW_FORMAT = ",".join(["%.9g"] * len(COLUMNS)) + ",%s,%s,%s\r\n"


def write_csv(path, flight):
    """The CSV of a Flight: a header of COLUMNS and TEXT_COLUMNS, then a row a step."""
    numbers, words = table(flight)
    with open(path, "w", newline="") as stream:
        stream.write(",".join(COLUMNS + TEXT_COLUMNS) + "\r\n")
        stream.writelines(ROW_FORMAT % (*values, *texts) for values, texts in zip(numbers.tolist(), words.tolist()))


# The CSV of the longest run a scenario allows (scenario.MAX_STEPS) is about 130 MB.
MAX_CSV_BYTES = 1 << 30


def read_csv(path):
    """{column name: array} of a CSV written by write_csv: numbers as floats, TEXT_COLUMNS as str.
    Raises OSError, or ValueError naming the line and column of what is not such a CSV."""
    try:
        with io.TextIOWrapper(input_limits.open_regular(path, MAX_CSV_BYTES), newline="") as stream:
            reader = csv.reader(stream)
            header = next(reader, None)
            lines = list(reader)
    except (input_limits.InputTooLarge, UnicodeDecodeError, csv.Error) as error:
        raise ValueError(f"{path}: not a flight CSV: {error}") from None
    if not header:
        raise ValueError(f"{path}: empty, no header line")
    for number, line in enumerate(lines, start=2):
        if len(line) != len(header):
            raise ValueError(f"{path}: line {number} has {len(line)} values, the header {len(header)}")
    out = {}
    for i, name in enumerate(header):
        values = [line[i] for line in lines]
        try:
            out[name] = np.array(values, dtype=str if name in TEXT_COLUMNS else float)
        except ValueError:
            number, bad = next((n, v) for n, v in enumerate(values, start=2) if not _is_number(v))
            raise ValueError(f"{path}: line {number}, column {name}: {input_limits.excerpt(bad)} "
                             "is not a number") from None
    return out


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False
