"""Malfunctions of a main canopy's opening (a scenario's ``jump.malfunction: {kind, side}``).

Each is a parametric model of what the malfunction does to the canopy model, after the
descriptions of the USPA Skydiver's Information Manual (SIM, 2024, section 5-1, "Equipment
emergency procedures") and Poynter's Parachute Manual (vol. 2, 1991, ch. 6, malfunctions). The
values are stated assumptions, not measurements (docs/model.md section 10). ``side`` is the side
the malfunction holds down, the side the canopy turns toward.

    line_twists          the risers are twisted above the jumper: the twisted lines hold the
                         trailing edge of ``side`` down (LINE_TWISTS_HELD_EDGE of full travel) and
                         draw the tips together (LINE_TWISTS_AREA_FRACTION of the area flies); the
                         toggles, above the twists, do nothing. The canopy spins and sinks until
                         the jumper has kicked out, LINE_TWISTS_KICK_OUT_S after line stretch.
    line_over            a line over the top pinches off a lobe of the canopy's ``side``
                         (LINE_OVER_AREA_FRACTION flies) and holds that trailing edge fully down,
                         for good: a spinning, fast-sinking canopy to cut away.
    end_cell_closure     the end cell of ``side`` stays closed and drags that side
                         (END_CELL_HELD_EDGE) until it reinflates, END_CELL_REINFLATION_S later.
    brake_fire           a brake released on opening: the other, on ``side``, is still stowed at
                         the brake setting (STOWED_BRAKE) and turns the canopy until the jumper
                         pulls that toggle down to it, which releases it.
    pilot_chute_in_tow   the pilot chute is out but the container stays closed: no line stretch;
                         the jumper falls on, slowed only by the pilot chute's drag area in the
                         burble (PILOT_CHUTE_IN_TOW_DRAG_AREA_M2). jump.py handles it.
    slider_hang_up       the slider stays up the lines and holds the mouth closed: the canopy
                         inflates to SLIDER_HANG_UP_AREA_FRACTION of its area, never flies (its
                         flow separated) and falls as a drag body, for good.
"""
from dataclasses import dataclass, replace
from typing import Optional

from .toggles import TogglePositions

LINE_TWISTS_HELD_EDGE = 0.8
LINE_TWISTS_AREA_FRACTION = 0.7         # the twisted lines draw the canopy's tips together
LINE_TWISTS_KICK_OUT_S = 10.0
LINE_OVER_AREA_FRACTION = 0.8           # the lobe beyond the line is pinched off
END_CELL_HELD_EDGE = 0.3
END_CELL_REINFLATION_S = 8.0
STOWED_BRAKE = 0.3                      # brakes set: a third of the toggle's travel
PILOT_CHUTE_IN_TOW_DRAG_AREA_M2 = 0.3   # a 0.9 m pilot chute (CD 0.6, 0.64 m^2) at half its drag in the burble
SLIDER_HANG_UP_AREA_FRACTION = 0.4


@dataclass(frozen=True)
class MalfunctionModel:
    """What a kind of malfunction does to the canopy model (module docstring)."""

    held_edge: float = 0.0                  # trailing-edge deflection held down on its side, 0..1
    toggles_act: bool = True
    clears_after_s: Optional[float] = None  # after line stretch; None: only a cutaway ends it
    released_by_toggle: bool = False        # the hold ends when that side's toggle reaches it
    area_fraction: float = 1.0              # the share of its area the canopy inflates to
    flow_separated: bool = False            # no attached flow: the canopy is a drag body
    line_stretch: bool = True               # False: the canopy never leaves the container
    towed_drag_area_m2: float = 0.0


MODELS = {
    "line_twists": MalfunctionModel(held_edge=LINE_TWISTS_HELD_EDGE, toggles_act=False,
                                    clears_after_s=LINE_TWISTS_KICK_OUT_S, area_fraction=LINE_TWISTS_AREA_FRACTION),
    "line_over": MalfunctionModel(held_edge=1.0, area_fraction=LINE_OVER_AREA_FRACTION),
    "end_cell_closure": MalfunctionModel(held_edge=END_CELL_HELD_EDGE, clears_after_s=END_CELL_REINFLATION_S),
    "brake_fire": MalfunctionModel(held_edge=STOWED_BRAKE, released_by_toggle=True),
    "pilot_chute_in_tow": MalfunctionModel(line_stretch=False, towed_drag_area_m2=PILOT_CHUTE_IN_TOW_DRAG_AREA_M2),
    "slider_hang_up": MalfunctionModel(area_fraction=SLIDER_HANG_UP_AREA_FRACTION, flow_separated=True),
}
KINDS = tuple(MODELS)
SIDES = ("left", "right")


@dataclass(frozen=True)
class Malfunction:
    """One malfunction of an opened canopy, elapsed_s after line stretch."""

    kind: str
    side: str = "right"
    elapsed_s: float = 0.0

    @property
    def model(self):
        return MODELS[self.kind]

    def trailing_edges(self, toggles):
        """The deflections the canopy feels with its toggles at ``toggles``."""
        model = self.model
        left, right = (toggles.left, toggles.right) if model.toggles_act else (0.0, 0.0)
        if self.side == "left":
            left = max(left, model.held_edge)
        else:
            right = max(right, model.held_edge)
        return TogglePositions(left, right)

    def after(self, toggles, dt_s):
        """This malfunction dt_s later with the toggles at ``toggles``, or None once it has cleared."""
        model = self.model
        elapsed_s = self.elapsed_s + dt_s
        if model.clears_after_s is not None and elapsed_s >= model.clears_after_s - 1e-9:
            return None
        if model.released_by_toggle and getattr(toggles, self.side) >= model.held_edge:
            return None
        return replace(self, elapsed_s=elapsed_s)
