"""A flight as columns in REP-103 frames: the CSV of ``parafoil-sim-run`` and the debrief plots.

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


def stages(cols):
    """[(t_s, words)] where the phase, canopy or malfunction changes (a jump's stages: freefall,
    deploying main, flying main line_over, ...), the first row's included."""
    keys = [k for k in ("phase", "canopy", "malfunction") if k in cols]
    out = []
    for i in range(len(cols["t_s"])):
        words = " ".join(str(cols[k][i]) for k in keys if str(cols[k][i]) != "none")
        if not out or out[-1][1] != words:
            out.append((float(cols["t_s"][i]), words))
    return out


def plot_flight(cols, path, title):
    """Debrief figure: 3-D trajectory, ground track with the landing point, and altitude,
    airspeed, sink rate and toggles against time (the seed's Figs. 3-5, on one page)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = cols["t_s"]
    figure = plt.figure(figsize=(15, 8.5))
    figure.suptitle(title)
    axis3d = figure.add_subplot(2, 3, 1, projection="3d")
    axis3d.plot(cols["east_m"], cols["north_m"], cols["up_m"], lw=1.2)
    axis3d.set_xlabel("east [m]")
    axis3d.set_ylabel("north [m]")
    axis3d.set_zlabel("up [m]")
    axis3d.set_title("trajectory (map, ENU)")

    track = figure.add_subplot(2, 3, 2)
    track.plot(cols["east_m"], cols["north_m"], lw=1.2)
    track.plot(cols["east_m"][0], cols["north_m"][0], "go", label="start")
    landed = np.flatnonzero(cols["landed"] > 0)
    end = landed[0] if landed.size else -1
    track.plot(cols["east_m"][end], cols["north_m"][end], "rx" if landed.size else "ko", ms=10,
               label="landing" if landed.size else "end")
    track.set_aspect("equal", adjustable="datalim")
    track.set_xlabel("east [m]")
    track.set_ylabel("north [m]")
    track.set_title("ground track")
    track.legend()

    panels = [("altitude above ground [m]", [("up_m", None)]),
              ("airspeed [m/s]", [("airspeed_mps", None)]),
              ("sink rate [m/s]", [("vel_up_mps", -1.0)]),
              ("toggles [-] (0 up, 1 full brake)", [("toggle_left", None), ("toggle_right", None)])]
    for i, (label, series) in enumerate(panels):
        axis = figure.add_subplot(4, 3, [3, 6, 9, 12][i])
        for name, scale in series:
            axis.plot(t, cols[name] * (scale or 1.0), lw=1.0, label=name)
        axis.set_ylabel(label, fontsize=8)
        axis.grid(alpha=0.3)
        if len(series) > 1:
            axis.legend(fontsize=7)
        for change_s, _ in stages(cols)[1:]:
            axis.axvline(change_s, color="0.5", lw=0.6, ls=":")
        if i == 0:  # the stages, listed
            axis.text(0.99, 0.95, "\n".join(f"{t_s:6.1f} s  {words}" for t_s, words in stages(cols)),
                      transform=axis.transAxes, fontsize=6, family="monospace", va="top", ha="right",
                      bbox={"facecolor": "white", "alpha": 0.8, "lw": 0})
    axis.set_xlabel("t [s]")

    glide = figure.add_subplot(2, 3, 4)
    horizontal = np.hypot(cols["vel_east_mps"], cols["vel_north_mps"])
    glide.plot(t, horizontal, label="horizontal speed [m/s]")
    glide.plot(t, -cols["vel_up_mps"], label="sink rate [m/s]")
    glide.set_xlabel("t [s]")
    glide.legend(fontsize=8)
    glide.grid(alpha=0.3)
    glide.set_title("speeds over ground")

    attitude = figure.add_subplot(2, 3, 5)
    for name in ("roll_rad", "pitch_rad"):
        attitude.plot(t, np.degrees(cols[name]), label=name.replace("_rad", " [deg]"))
    attitude.plot(t, np.degrees(np.unwrap(cols["yaw_rad"])), label="yaw [deg] (0 east, ccw)")
    attitude.set_xlabel("t [s]")
    attitude.legend(fontsize=8)
    attitude.grid(alpha=0.3)
    attitude.set_title("attitude (REP-103)")
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)
