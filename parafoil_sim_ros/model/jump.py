"""The whole jump: exit, freefall, deployment and opening, malfunctions, cutaway and the reserve, the
automatic activation device (a scenario's ``jump``).

Phases, as the Observation's ``phase``: freefall -> deploying -> flying (then landed); a cutaway
goes back to freefall, the reserve's deployment to deploying. ``canopy`` says which canopy
carries the jumper: none, main or reserve.

Exit and freefall. The jumper leaves the aircraft with its airspeed along the exit heading and falls
belly to earth, arched and stable: the jumper with the packed rig is a point mass m (payload and main
canopy; after a cutaway, payload and reserve) with drag D = 1/2 rho CdA |v_a| v_a on the air-relative
velocity v_a, CdA the belly-to-earth drag area, and the body holds a level, belly-down attitude at its heading. Its terminal speed is
sqrt(2 m g / (rho CdA)): the thinner air aloft makes it faster (about 56 m/s at sea level for 87 kg and
0.45 m^2, 68 m/s at 4000 m). Toggle commands do nothing: the toggles are stowed.

Deployment. At the pull (``deploy_altitude_m``, or a deploy action) the pilot chute extracts the
bag and the lines are stretched ``line_stretch_s`` later; until then the jumper falls on, with the
pilot chute's drag in the burble added. The reserve's spring-loaded pilot chute and free bag stretch
its lines ``reserve_line_stretch_s`` after its pull.

Opening (opening.py). At line stretch the canopy inflates over ``inflation_s`` (the reserve over
``reserve_inflation_s``; the slider's reefing time) as a drag body above the jumper along the
relative wind, with the system's c.g. placed so that the payload is where the jumper was; once
inflated it surges into its glide in brakes and the canopy's wing model (simulator.ParafoilSimulator)
takes over, its brakes stowed at the canopy file's ``controls.stowed_brake`` until the jumper pulls
each toggle to that setting. The opening shock is not prescribed: it is the deceleration of the
inflation's loads, reported as the load factor |a - g| / g. A main's opening may malfunction
(malfunctions.py).

Cutaway. Releasing the main puts the jumper back in freefall from where the payload is, with the
payload's velocity (the c.g.'s plus omega x r), at the canopy's heading. A released main is gone.
It can be cut away while it opens (a slider hang-up never gets further).

Reserve. The reserve (``reserve_canopy``) opens like the main, always without a malfunction. It is
refused while the main is out or on its way to line stretch (two canopies out are not modelled);
with a pilot chute in tow it may be pulled without a cutaway, as the SIM allows.

Automatic activation device. Like a Cypres (Airtec, Cypres 2 user's guide, "Expert" mode), it fires
the reserve when the jumper is below ``aad_altitude_m`` above the ground (225 m by default) and
descends faster than AAD_DESCENT_MPS, with no canopy open over the jumper and the main not on its
way to line stretch.
"""
import math
from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from .aerodynamics import air_angles
from .atmosphere import G0_MPS2
from .integrator import CLASSIC_RK4, runge_kutta_step
from .malfunctions import MODELS, PILOT_CHUTE_IN_TOW_DRAG_AREA_M2, Malfunction
from .observation import DEPLOYING, FREEFALL, Observation, StepBlock, Touchdown
from .opening import Opening, WingTrim
from .rotation import dcm_body_to_ned, heading_rad, quaternion_from_euler
from .simulator import load_factor
from .state import OMEGA, QUATERNION, VELOCITY, make_state
from .toggles import TogglePositions, check_toggle
from .wind import wind_ned_at

AAD_DESCENT_MPS = 35.0   # Cypres 2 Expert: fires below its altitude when descending faster than 35 m/s
ACTIONS = ("deploy", "cutaway", "deploy_reserve")
# A canopy's stage: packed -> deploying -> open (-> released, the main after a cutaway).
PACKED, ON_ITS_WAY, OPEN, RELEASED = "packed", "deploying", "open", "released"


class ActionRefused(ValueError):
    """A jump action that cannot be taken now; the message says why."""


@dataclass(frozen=True)
class MalfunctionSettings:
    kind: str
    side: str = "right"


@dataclass(frozen=True)
class JumpSettings:
    """A scenario's ``jump`` section (module docstring)."""

    exit_airspeed_mps: float
    deploy_altitude_m: Optional[float] = None   # none: the jumper deploys on a deploy action
    freefall_drag_area_m2: float = 0.45
    line_stretch_s: float = 1.0
    inflation_s: float = 3.0
    malfunction: Optional[MalfunctionSettings] = None
    reserve_line_stretch_s: float = 0.5
    reserve_inflation_s: float = 2.0
    aad_altitude_m: Optional[float] = 225.0     # none: no AAD


class JumpSimulator:
    """A jump from the aircraft door: freefall, then the canopy model of ``main`` (a
    ParafoilSimulator) once its lines are stretched, or of ``reserve``. Steps like a
    ParafoilSimulator; ``act`` takes the jumper's actions between steps."""

    def __init__(self, main, settings, reserve=None):
        self.main = main
        self.reserve = reserve
        if reserve is not None:
            reserve.role = "reserve"
        self.settings = settings
        self._trims = {}             # canopy -> opening.WingTrim, its glide in brakes
        self.dt_s = main.dt_s
        self.mass_props = main.mass_props
        self.reset()

    @property
    def wind(self):
        return self.main.wind

    def reset(self):
        """Back to the aircraft door."""
        self.main.reset()  # its wind and turbulence start again
        altitude_m, heading, north_m, east_m = self.main.initial
        self.heading_rad = heading
        self.step_index = 0
        self.stages = {"main": PACKED, "reserve": PACKED}
        self.line_stretch_at_s = {}  # canopy -> run time of its line stretch
        self.flying = None
        self.opening = None          # the canopy opening now (opening.Opening), until its wing flies
        self.malfunction = None      # the main's malfunction at line stretch (malfunctions.Malfunction)
        self.towed_drag_area_m2 = 0.0
        self.touchdown = None
        self.events = []             # (kind, detail) since the session last took them
        self.position_ned_m = np.array([north_m, east_m, -altitude_m])
        wind_ned = wind_ned_at(self.wind.now(), altitude_m, 0.0, 0.0)
        airspeed = self.settings.exit_airspeed_mps
        self.velocity_ned_mps = airspeed * np.array([math.cos(heading), math.sin(heading), 0.0]) + wind_ned
        self.observation = self._freefall_observation(self.wind.now(), 0.0, 1.0)
        return self.observation

    @property
    def t_s(self):
        return self.step_index * self.dt_s

    @property
    def freefall_mass_kg(self):
        """The falling jumper's mass: payload and main; after a cutaway, payload and the reserve still
        packed (the released main has gone), or the payload alone in a jump without a reserve."""
        if self.stages["main"] != RELEASED:
            return self.main.mass_props.mass_kg
        if self.reserve is not None:
            return self.reserve.mass_props.mass_kg
        return self.main.mass_props.mass_kg - self.main.canopy.mass.canopy_mass_kg

    # -- the jumper's actions (between steps) ----------------------------------------------------
    def act(self, action):
        """Take ``action`` (one of ACTIONS) now: a sentence saying what happened, or ActionRefused."""
        if self.touchdown is not None:
            raise ActionRefused(f"{action}: the jumper has landed")
        if action == "deploy":
            return self._pull("main")
        if action == "deploy_reserve":
            return self._pull("reserve")
        if action == "cutaway":
            return self._cut_away()
        raise ActionRefused(f"unknown action {action!r}; one of {', '.join(ACTIONS)}")

    def _pull(self, canopy):
        stages = self.stages
        if canopy == "reserve" and self.reserve is None:
            raise ActionRefused("deploy_reserve: this jump has no reserve_canopy")
        if stages[canopy] != PACKED:
            raise ActionRefused(f"deploy {canopy}: the {canopy} is already {stages[canopy]}")
        other = "reserve" if canopy == "main" else "main"
        if stages[other] == OPEN or (stages[other] == ON_ITS_WAY and not self._in_tow(other)):
            raise ActionRefused(f"deploy {canopy}: the {other} is out; "
                                + ("cut it away first" if other == "main" else "the main stays in its container")
                                + " (two canopies out are not modelled)")
        stages[canopy] = ON_ITS_WAY
        stretch_s = self.settings.line_stretch_s if canopy == "main" else self.settings.reserve_line_stretch_s
        malfunction = self.settings.malfunction
        if canopy == "main" and malfunction is not None and not MODELS[malfunction.kind].line_stretch:
            self.towed_drag_area_m2 = MODELS[malfunction.kind].towed_drag_area_m2
            self.events.append(("malfunction", f"{malfunction.kind}: the main does not leave its container"))
        else:
            if canopy == "main":  # the pilot chute extracting the bag (the reserve's free bag: not modelled)
                self.towed_drag_area_m2 = PILOT_CHUTE_IN_TOW_DRAG_AREA_M2
            self.line_stretch_at_s[canopy] = self.t_s + stretch_s
        return f"{canopy} pulled at {self.observation.height_m:.0f} m"

    def _in_tow(self, canopy):
        return canopy == "main" and canopy not in self.line_stretch_at_s and self.stages[canopy] == ON_ITS_WAY

    def _cut_away(self):
        if self.stages["main"] not in (ON_ITS_WAY, OPEN):
            raise ActionRefused(f"cutaway: the main is {self.stages['main']}")
        if self.flying is self.main:
            x = self.main.x
            c_b2n = dcm_body_to_ned(x[QUATERNION])
            r = self.mass_props.r_payload_from_cg_m
            self.position_ned_m = x[:3] + c_b2n @ r
            self.velocity_ned_mps = c_b2n @ (x[VELOCITY] + np.cross(x[OMEGA], r))
            self.heading_rad = heading_rad(x[QUATERNION])
            self.flying = None
        elif self.opening is not None and self.opening.simulator is self.main:
            opening = self.opening
            self.position_ned_m = opening.position_ned_m + opening.payload_offset_ned_m()
            self.velocity_ned_mps = opening.velocity_ned_mps.copy()
            self.opening = None
        self.stages["main"] = RELEASED
        self.line_stretch_at_s.pop("main", None)
        self.towed_drag_area_m2 = 0.0
        return f"main released at {self.observation.height_m:.0f} m"

    # -- steps ---------------------------------------------------------------------------------
    def advance(self, commands):
        """Steps as ParafoilSimulator.advance takes them: the flying canopy's, else one in freefall
        or in the opening."""
        if self.flying is None:
            return StepBlock.of(self.step(*commands[0]), self.dt_s)
        block = self.flying.advance(commands)
        self._follow_flying()
        return block

    def _follow_flying(self):
        flying = self.flying
        self.observation, self.step_index, self.touchdown = flying.observation, flying.step_index, flying.touchdown
        self.events += flying.events
        flying.events.clear()

    def step(self, left_command, right_command):
        """One dt_s; the toggle commands act only once a canopy flies."""
        if self.flying is not None:
            self.flying.step(left_command, right_command)
            self._follow_flying()
            return self.observation
        check_toggle("left", left_command)
        check_toggle("right", right_command)
        if self.touchdown is not None:
            self.step_index += 1
            self.observation = (self._opening_observation(self.wind.now(), 0.0, 1.0) if self.opening is not None
                                else self._freefall_observation(self.wind.now(), 0.0, 1.0))
            return self.observation
        if self.opening is not None:
            return self._opening_step()
        sim, dt = self.main, self.dt_s
        height = -self.position_ned_m[2]
        if (self.settings.deploy_altitude_m is not None and height <= self.settings.deploy_altitude_m
                and self.stages["main"] == PACKED and self.stages["reserve"] == PACKED):
            before = len(self.events)
            self.events.insert(before, ("jump_action", self.act("deploy")))  # before what the pull brings
        self._automatic_activation(height)
        air = sim.atmosphere(height + sim.ground_elevation_m)
        wind = self.wind.step(height, self.observation.airspeed_mps, self.heading_rad, sim.canopy.geometry.span_m, dt)
        v_before = self.velocity_ned_mps
        self._freefall_rk4(wind, air.rho_kgpm3, dt)
        self.step_index += 1
        load = load_factor(v_before, self.velocity_ned_mps, dt)
        if self.position_ned_m[2] >= 0.0:
            self.position_ned_m[2] = 0.0
            self.touchdown = Touchdown(self.t_s, float(self.velocity_ned_mps[2]),
                                       float(math.hypot(*self.velocity_ned_mps[:2])))
        for canopy, stretch_s in list(self.line_stretch_at_s.items()):
            if self.touchdown is None and self.t_s >= stretch_s - 1e-9:
                self._line_stretch(canopy, wind)
                return self.observation
        self.observation = self._freefall_observation(wind, dt, load)
        return self.observation

    def _automatic_activation(self, height_m):
        aad_altitude_m = self.settings.aad_altitude_m
        if (aad_altitude_m is not None and self.reserve is not None and self.stages["reserve"] == PACKED
                and height_m < aad_altitude_m
                and self.velocity_ned_mps[2] > AAD_DESCENT_MPS and "main" not in self.line_stretch_at_s):
            self.events.append(("aad_fired", f"AAD fired at {height_m:.0f} m, descending at "
                                             f"{self.velocity_ned_mps[2]:.0f} m/s"))
            self._pull("reserve")

    def _line_stretch(self, canopy, wind):
        """The canopy's lines are stretched: its opening (opening.py) takes over the jumper."""
        del self.line_stretch_at_s[canopy]
        self.stages[canopy] = OPEN
        self.towed_drag_area_m2 = 0.0
        if canopy == "reserve" and self.stages["main"] == ON_ITS_WAY:
            self.stages["main"] = RELEASED  # the main's pilot chute in tow: no longer modelled
        simulator = self.main if canopy == "main" else self.reserve
        settings = self.settings
        self.malfunction = None
        model = None
        if canopy == "main" and settings.malfunction is not None:
            self.malfunction = Malfunction(settings.malfunction.kind, settings.malfunction.side)
            model = self.malfunction.model
            self.events.append(("malfunction", f"{self.malfunction.kind} ({self.malfunction.side}) at line stretch"))
        stowed = simulator.canopy.controls.stowed_brake
        rho = simulator.atmosphere(-self.position_ned_m[2] + simulator.ground_elevation_m).rho_kgpm3
        if canopy not in self._trims:
            self._trims[canopy] = WingTrim(simulator, stowed, rho)
        self.opening = Opening(simulator, self.position_ned_m, self.velocity_ned_mps, self.heading_rad,
                               settings.inflation_s if canopy == "main" else settings.reserve_inflation_s, stowed,
                               self._trims[canopy], 1.0 if model is None else model.area_fraction,
                               flies=model is None or not model.flow_separated)
        self.observation = self._opening_observation(wind, 0.0, self.observation.load_factor)

    def _opening_step(self):
        opening, simulator, dt = self.opening, self.opening.simulator, self.dt_s
        height = opening.height_m
        air = simulator.atmosphere(height + simulator.ground_elevation_m)
        wind = self.wind.step(height, self.observation.airspeed_mps, self.heading_rad,
                              simulator.canopy.geometry.span_m, dt)
        load = opening.step(wind, air.rho_kgpm3, dt)
        self.step_index += 1
        if (opening.position_ned_m + opening.payload_offset_ned_m())[2] >= 0.0:
            v = opening.velocity_ned_mps
            self.touchdown = Touchdown(self.t_s, float(v[2]), float(math.hypot(v[0], v[1])))
        elif opening.flying:
            return self._hand_over()
        self.observation = self._opening_observation(wind, dt, load)
        return self.observation

    def _hand_over(self):
        """The opened canopy flies: its wing model takes over at the opening's attitude (by now the
        trim's angle of attack on the present path) with the impulse of body and carried air."""
        opening, simulator = self.opening, self.opening.simulator
        stowed = simulator.canopy.controls.stowed_brake
        stowed_brakes = (stowed, stowed) if self.malfunction is None else self.malfunction.stowed_brakes(stowed)
        load = self.observation.load_factor
        self.opening = None
        self.flying = simulator
        simulator.begin_flight(opening.position_ned_m, opening.attitude(), opening.impulse_ned, opening.wind_ned_mps,
                               self.step_index, stowed_brakes, self.malfunction)
        self.observation = replace(simulator.observation, load_factor=load)
        return self.observation

    # -- freefall -----------------------------------------------------------------------------
    def _freefall_rk4(self, wind, rho_kgpm3, dt):
        """Position and velocity dt later: classic RK4 of the point mass, density held over the step."""
        drag_area_m2 = self.settings.freefall_drag_area_m2 + self.towed_drag_area_m2
        drag_per_speed = 0.5 * rho_kgpm3 * drag_area_m2 / self.freefall_mass_kg

        def derivative(tau_s, y):
            position, velocity = y[:3], y[3:]
            wind_ned = wind_ned_at(wind, -position[2], -velocity[2], tau_s)
            v_air = velocity - wind_ned
            return np.concatenate((velocity, np.array([0.0, 0.0, G0_MPS2]) - drag_per_speed * np.linalg.norm(v_air)
                                   * v_air))

        y = runge_kutta_step(derivative, np.concatenate((self.position_ned_m, self.velocity_ned_mps)), dt,
                             CLASSIC_RK4)
        self.position_ned_m, self.velocity_ned_mps = y[:3], y[3:]

    def _q_level(self):
        return quaternion_from_euler(0.0, 0.0, self.heading_rad)

    def _freefall_observation(self, wind, tau_s, load):
        sim = self.main
        height = -self.position_ned_m[2]
        air = sim.atmosphere(height + sim.ground_elevation_m)
        wind_ned = wind_ned_at(wind, height, -self.velocity_ned_mps[2], tau_s)
        q_level = self._q_level()
        c_b2n = dcm_body_to_ned(q_level)
        v_air = c_b2n.T @ (self.velocity_ned_mps - wind_ned)
        airspeed, alpha, beta = air_angles(v_air)
        x = make_state(self.position_ned_m, q_level, c_b2n.T @ self.velocity_ned_mps, np.zeros(3))
        deploying = ON_ITS_WAY in self.stages.values()
        malfunction = self.settings.malfunction
        towing = malfunction.kind if self._in_tow("main") and malfunction is not None else "none"
        return Observation(self.step_index, self.t_s, x, TogglePositions(0.0, 0.0), airspeed,
                           alpha, beta, 0.0, v_air, wind_ned, air.rho_kgpm3, air.pressure_pa, air.temperature_k,
                           self.touchdown is not None, self.touchdown, phase=DEPLOYING if deploying else FREEFALL,
                           canopy="none", load_factor=load, malfunction=towing)

    def _opening_observation(self, wind, tau_s, load):
        opening, simulator = self.opening, self.opening.simulator
        air = simulator.atmosphere(opening.height_m + simulator.ground_elevation_m)
        velocity = np.zeros(3) if self.touchdown is not None else opening.velocity_ned_mps
        wind_ned = wind_ned_at(wind, opening.height_m, -velocity[2], tau_s)
        q_b2n = opening.attitude()
        c_b2n = dcm_body_to_ned(q_b2n)
        v_air = c_b2n.T @ (velocity - wind_ned)
        airspeed, alpha, beta = air_angles(v_air)
        x = make_state(opening.position_ned_m, q_b2n, c_b2n.T @ velocity, np.zeros(3))
        return Observation(self.step_index, self.t_s, x, TogglePositions(0.0, 0.0), airspeed, alpha, beta,
                           1.0 - opening.attached, v_air, wind_ned, air.rho_kgpm3, air.pressure_pa,
                           air.temperature_k, self.touchdown is not None, self.touchdown, phase=DEPLOYING,
                           canopy=simulator.role, load_factor=load,
                           malfunction="none" if self.malfunction is None else self.malfunction.kind,
                           inflated_share=opening.area_fraction(opening.elapsed_s))
