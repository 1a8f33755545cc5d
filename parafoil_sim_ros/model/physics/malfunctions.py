"""Malfunctions of a main canopy's opening (a scenario's ``jump.malfunction: {kind, side}``).

Each is a parametric model of what the malfunction does to the canopy model, after the
descriptions of the USPA Skydiver's Information Manual (SIM, 2024, section 5-1, "Equipment
emergency procedures") and Poynter's Parachute Manual (vol. 2, 1991, ch. 6, malfunctions). The
values are stated assumptions, not measurements (docs/model.md section 10). ``side`` is the side
the malfunction holds down, the side the canopy turns toward; ``seed`` draws what is not fixed (a
malfunction's course: Malfunction.begin).

Spinning malfunctions get worse unless handled: the USPA's Safety Check on spinning line twists
(J. Crouch, Parachutist, April 2019) and SIM section 5-1.E ("spinning main parachute malfunctions can
lose altitude significantly faster and require a rapid response"): line twists are a nuisance on a
docile student canopy flying level, not when it spins, where the spin winds them tighter and jumpers
lose up to 300 ft (91 m) a revolution. A spinning malfunction's held edge grows from its first value
toward a tighter one as 1 - exp(-t / SPIN_TIGHTENS_S) (an assumption: a few seconds, as two or three
twists become ten in a filmed case), so its spin turns and sinks faster until the jumper cuts away.

    line_twists          the risers are twisted above the jumper: the twisted lines hold the
                         trailing edge of ``side`` down (LINE_TWISTS_HELD_EDGE of full travel) and
                         draw the tips together (LINE_TWISTS_AREA_FRACTION of the area flies); the
                         toggles, above the twists, do nothing. Drawn from the seed: the jumper
                         kicks out of them (a kick-out time between LINE_TWISTS_KICK_OUT_S), or, in
                         LINE_TWISTS_SPINNING_SHARE of the draws, they are spinning line twists that
                         tighten toward LINE_TWISTS_TIGHT_EDGE and never clear.
    line_over            a line over the top pinches off a lobe of the canopy's ``side``
                         (LINE_OVER_AREA_FRACTION flies) and the pinched lobe drags that side as a
                         trailing edge held LINE_OVER_HELD_EDGE full travels down would, more than
                         any toggle can, tightening toward LINE_OVER_TIGHT_EDGE, for good: a
                         spinning, fast-sinking canopy to cut away. The first two values are a
                         calibration: the USPA's 91 m a revolution at most, and the spin must sink
                         and turn clearly faster than a full one-sided toggle turn
                         (test_emergencies.py).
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
import math
from dataclasses import dataclass, replace
from typing import Optional

import numpy as np


SPIN_TIGHTENS_S = 8.0                   # a spinning malfunction's held edge tightens over this (assumption)
LINE_TWISTS_HELD_EDGE = 0.8
LINE_TWISTS_AREA_FRACTION = 0.7         # the twisted lines draw the canopy's tips together
LINE_TWISTS_KICK_OUT_S = (5.0, 15.0)    # a kick-out's time after the canopy flies, drawn uniformly (assumption)
LINE_TWISTS_SPINNING_SHARE = 0.25       # of line twists, those that spin and tighten (a choice: none published)
LINE_TWISTS_TIGHT_EDGE = 2.0            # spinning twists tighten to a line-over's drag
LINE_OVER_AREA_FRACTION = 0.7           # the lobe beyond the line is pinched off (calibration)
LINE_OVER_HELD_EDGE = 2.0               # the pinched lobe's drag, in full trailing-edge travels (calibration)
LINE_OVER_TIGHT_EDGE = 3.0              # as the spin loads it (assumption; the model stays above the horizon)
END_CELL_HELD_EDGE = 0.6                # the closed cell drags its side past the stowed brakes
END_CELL_REINFLATION_S = 8.0
PILOT_CHUTE_IN_TOW_DRAG_AREA_M2 = 0.3   # a 0.9 m pilot chute (CD 0.6, 0.64 m^2) at half its drag in the burble
SLIDER_HANG_UP_AREA_FRACTION = 0.4


@dataclass(frozen=True)
class MalfunctionModel:
    """What a kind of malfunction does to the canopy model (module docstring)."""

    held_edge: float = 0.0                  # trailing-edge deflection held down on its side, in full travels
    tight_edge: Optional[float] = None      # what a spinning one's held edge tightens toward; None: it holds
    toggles_act: bool = True
    clears_after_s: Optional[float] = None  # after the canopy flies; None: only a cutaway ends it
    one_brake_released: bool = False        # the other side's stowed brake released at the opening;
                                            # it ends when the jumper releases the one left
    area_fraction: float = 1.0              # the share of its area the canopy inflates to
    flow_separated: bool = False            # no attached flow: the canopy is a drag body
    line_stretch: bool = True               # False: the canopy never leaves the container
    towed_drag_area_m2: float = 0.0


MODELS = {
    # the course of line twists is drawn (Malfunction.begin): a kick-out time, or spinning and tightening
    "line_twists": MalfunctionModel(held_edge=LINE_TWISTS_HELD_EDGE, toggles_act=False,
                                    area_fraction=LINE_TWISTS_AREA_FRACTION),
    "line_over": MalfunctionModel(held_edge=LINE_OVER_HELD_EDGE, tight_edge=LINE_OVER_TIGHT_EDGE,
                                  area_fraction=LINE_OVER_AREA_FRACTION),
    "end_cell_closure": MalfunctionModel(held_edge=END_CELL_HELD_EDGE, clears_after_s=END_CELL_REINFLATION_S),
    "brake_fire": MalfunctionModel(one_brake_released=True),
    "pilot_chute_in_tow": MalfunctionModel(line_stretch=False, towed_drag_area_m2=PILOT_CHUTE_IN_TOW_DRAG_AREA_M2),
    "slider_hang_up": MalfunctionModel(area_fraction=SLIDER_HANG_UP_AREA_FRACTION, flow_separated=True),
}
KINDS = tuple(MODELS)
SIDES = ("left", "right")


@dataclass(frozen=True)
class Malfunction:
    """One malfunction of an opened canopy, elapsed_s after it began to fly, on the course ``model``
    (its kind's MalfunctionModel, with what begin drew)."""

    kind: str
    side: str = "right"
    elapsed_s: float = 0.0
    model: MalfunctionModel = None

    @classmethod
    def begin(cls, kind, side="right", seed=0):
        """The malfunction at line stretch, its course drawn from seed (module docstring)."""
        model = MODELS[kind]
        if kind == "line_twists":
            draw = np.random.default_rng(seed)
            if draw.random() < LINE_TWISTS_SPINNING_SHARE:
                model = replace(model, tight_edge=LINE_TWISTS_TIGHT_EDGE)
            else:
                model = replace(model, clears_after_s=float(draw.uniform(*LINE_TWISTS_KICK_OUT_S)))
        return cls(kind, side, 0.0, model)

    @property
    def held_edge(self):
        """The trailing-edge deflection it holds down now, in full travels (a spinning one tightens)."""
        model = self.model
        if model.tight_edge is None:
            return model.held_edge
        return model.tight_edge + (model.held_edge - model.tight_edge) * math.exp(-self.elapsed_s / SPIN_TIGHTENS_S)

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
