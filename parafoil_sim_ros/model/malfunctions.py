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
                         the jumper has kicked out, LINE_TWISTS_KICK_OUT_S after the canopy flies.
    line_over            a line over the top pinches off a lobe of the canopy's ``side``
                         (LINE_OVER_AREA_FRACTION flies) and the pinched lobe drags that side as a
                         trailing edge held LINE_OVER_HELD_EDGE full travels down would, more than
                         any toggle can, for good: a spinning, fast-sinking canopy to cut away. The
                         two values are a calibration: the USPA's account of spinning malfunctions
                         (Parachutist, 2019; SIM section 5-1.E) gives altitude losses of up to 300 ft
                         (91 m) a revolution, and the spin must sink and turn clearly faster than a
                         full one-sided toggle turn (test_emergencies.py).
    end_cell_closure     the end cell of ``side`` stays closed and drags that side
                         (END_CELL_HELD_EDGE) until it reinflates, END_CELL_REINFLATION_S later.
    brake_fire           a brake released on opening: the other, on ``side``, is still stowed at
                         the canopy file's stowed setting and turns the canopy until the jumper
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


LINE_TWISTS_HELD_EDGE = 0.8
LINE_TWISTS_AREA_FRACTION = 0.7         # the twisted lines draw the canopy's tips together
LINE_TWISTS_KICK_OUT_S = 10.0
LINE_OVER_AREA_FRACTION = 0.7           # the lobe beyond the line is pinched off (calibration)
LINE_OVER_HELD_EDGE = 2.0               # the pinched lobe's drag, in full trailing-edge travels (calibration)
END_CELL_HELD_EDGE = 0.6                # the closed cell drags its side past the stowed brakes
END_CELL_REINFLATION_S = 8.0
PILOT_CHUTE_IN_TOW_DRAG_AREA_M2 = 0.3   # a 0.9 m pilot chute (CD 0.6, 0.64 m^2) at half its drag in the burble
SLIDER_HANG_UP_AREA_FRACTION = 0.4


@dataclass(frozen=True)
class MalfunctionModel:
    """What a kind of malfunction does to the canopy model (module docstring)."""

    held_edge: float = 0.0                  # trailing-edge deflection held down on its side, 0..1
    toggles_act: bool = True
    clears_after_s: Optional[float] = None  # after the canopy flies; None: only a cutaway ends it
    one_brake_released: bool = False        # the other side's stowed brake released at the opening;
                                            # it ends when the jumper releases the one left
    area_fraction: float = 1.0              # the share of its area the canopy inflates to
    flow_separated: bool = False            # no attached flow: the canopy is a drag body
    line_stretch: bool = True               # False: the canopy never leaves the container
    towed_drag_area_m2: float = 0.0


MODELS = {
    "line_twists": MalfunctionModel(held_edge=LINE_TWISTS_HELD_EDGE, toggles_act=False,
                                    clears_after_s=LINE_TWISTS_KICK_OUT_S, area_fraction=LINE_TWISTS_AREA_FRACTION),
    "line_over": MalfunctionModel(held_edge=LINE_OVER_HELD_EDGE, area_fraction=LINE_OVER_AREA_FRACTION),
    "end_cell_closure": MalfunctionModel(held_edge=END_CELL_HELD_EDGE, clears_after_s=END_CELL_REINFLATION_S),
    "brake_fire": MalfunctionModel(one_brake_released=True),
    "pilot_chute_in_tow": MalfunctionModel(line_stretch=False, towed_drag_area_m2=PILOT_CHUTE_IN_TOW_DRAG_AREA_M2),
    "slider_hang_up": MalfunctionModel(area_fraction=SLIDER_HANG_UP_AREA_FRACTION, flow_separated=True),
}
KINDS = tuple(MODELS)
SIDES = ("left", "right")


@dataclass(frozen=True)
class Malfunction:
    """One malfunction of an opened canopy, elapsed_s after it began to fly."""

    kind: str
    side: str = "right"
    elapsed_s: float = 0.0

    @property
    def model(self):
        return MODELS[self.kind]

    def stowed_brakes(self, stowed_brake):
        """(left, right) stowed settings at the opening of a canopy whose brakes are set at stowed_brake."""
        if not self.model.one_brake_released:
            return stowed_brake, stowed_brake
        return (stowed_brake, 0.0) if self.side == "left" else (0.0, stowed_brake)

    def after(self, toggles, dt_s, brakes_stowed):
        """This malfunction dt_s later with the toggles at ``toggles`` and brakes_stowed (left, right)
        still stowed, or None once it has cleared."""
        model = self.model
        elapsed_s = self.elapsed_s + dt_s
        if model.clears_after_s is not None and elapsed_s >= model.clears_after_s - 1e-9:
            return None
        if model.one_brake_released and not any(brakes_stowed):
            return None
        return replace(self, elapsed_s=elapsed_s)
