"""A ram-air canopy's opening, from line stretch to the flying wing (jump.py runs it).

After line stretch the canopy is not yet a wing: it inflates as a drag body trailing above the
jumper along the relative wind while the slider, reefing its mouth, is blown down the lines; once
inflated it surges forward and begins to fly, in brakes, and the gliding-wing model
(simulator.ParafoilSimulator) takes over. Knacke (1992, Parachute Recovery Systems Design Manual,
ch. 5-6) computes opening loads this way, as a point mass whose drag area grows over the filling
time, and Potvin's studies of slider-reefed ram-air openings describe the same sequence: line stretch,
inflation under the slider, the slider's descent and the surge (docs/model.md section 10).

Inflation. The system (jumper, rig, canopy) is a point mass m at its c.g. The canopy's inflated share
of its area grows as f = (t / t_inflation)^2 from line stretch (the mouth's diameter growing in time,
Knacke ch. 5), up to what a malfunction lets it reach. As a drag body its flow is separated: drag
coefficient CD_post_stall + CD_post_stall_delta_s delta_stowed on the area f S, the canopy file's
separated-flow drag at the stowed brake setting, plus the jumper's own drag area.

The air carried along. The canopy carries the fluid mass of the wing model (apparent mass and enclosed
air, mass_properties.py) times f^(3/2), a volume's growth with area, as the tensor M of its attitude.
The state is the impulse of jumper, canopy and that air together, Pi = m v + M (v - w), which changes
only by the external forces: dPi/dt = m g + F_aero. The velocity follows from it,
v = w + (m 1 + M)^-1 (Pi - m w). This is the classical inflation force: written for v it reads
(m + M) dv/dt = F - (dM/dt)(v - w), the fluid's momentum d(m_a V)/dt that the canopy must give the air
it takes up, so no momentum is created when the fluid mass grows.

The surge. Once inflated (f at its limit) the flow attaches as the separated fraction relaxes in the
stall model's lag (aerodynamics.stall_step: reattachment_lag_chords chord transit times, Goman &
Khrabrov 1994): the attached share a blends the drag body into the wing at its trimmed glide with the
brakes stowed (the lift and drag of the whole system in that glide, so the blend's equilibrium is the
wing model's trim), lift acting normal to the relative wind toward the heading. The path turns from
the fall toward the glide and the canopy pitches from above the jumper along the relative wind to its
trimmed angle. At a = HANDOVER_ATTACHED the wing model takes over: same c.g., pitched to its trim
angle of attack on the present path, no rotation, the toggles up and the brakes stowed; its velocity
is solved so that the impulse of body and carried air is unchanged.

The attitude is held over a step (zero-order hold, as the stepper holds its inputs), and so is the
air density: the fluid mass changes with density between steps as the wing model's does.
"""
import math

import numpy as np

from .atmosphere import G0_MPS2
from .integrator import CLASSIC_RK4, runge_kutta_step
from .rotation import dcm_body_to_ned, quaternion_from_euler
from .simulator import load_factor, trim_glide
from .wind import wind_ned_at

HANDOVER_ATTACHED = 0.95   # attached share of the flow at which the wing model takes over
MIN_LAG_AIRSPEED_MPS = 0.5  # the lag's c / V at no less than this, as the stall model's


class WingTrim:
    """The wing's trimmed glide with the brakes stowed, as the surge blends toward it: the whole
    system's lift and drag coefficients on the canopy area and the c.g.'s angle of attack."""

    def __init__(self, simulator, stowed_brake, rho_kgpm3):
        props = simulator.mass_props
        v_air_frd, pitch_rad = trim_glide(simulator.aero, props, rho_kgpm3, delta_s=stowed_brake)
        self.alpha_rad = math.atan2(v_air_frd[2], v_air_frd[0])
        gamma = pitch_rad - self.alpha_rad            # the glide's flight-path angle (negative: descending)
        airspeed = float(np.linalg.norm(v_air_frd))
        q_s = 0.5 * rho_kgpm3 * airspeed ** 2 * simulator.aero.area_m2
        weight = props.mass_kg * G0_MPS2              # the aerodynamic force carries it, straight up
        self.CD = weight * -math.sin(gamma) / q_s     # along the relative wind's reverse
        self.CL = weight * math.cos(gamma) / q_s      # normal to it


def path_angle_rad(v_air_ned, heading_rad):
    """Flight-path angle of the relative wind in the vertical plane of the heading (-pi/2: falling)."""
    along = v_air_ned[0] * math.cos(heading_rad) + v_air_ned[1] * math.sin(heading_rad)
    return math.atan2(-v_air_ned[2], along)


def lift_direction_ned(v_air_ned, heading_rad):
    """Unit normal to the relative wind in the heading's vertical plane, toward the heading when falling
    and up when gliding: the lift of a wing flying that way."""
    speed = math.sqrt(float(v_air_ned @ v_air_ned))
    if speed <= 1e-9:
        return np.zeros(3)
    along = (v_air_ned[0] * math.cos(heading_rad) + v_air_ned[1] * math.sin(heading_rad)) / speed
    down = v_air_ned[2] / speed
    return np.array([down * math.cos(heading_rad), down * math.sin(heading_rad), -along])


class Opening:
    """One canopy's opening (module docstring), stepped like the freefall in jump.py.

    simulator : the canopy's ParafoilSimulator (its canopy, mass properties and atmosphere)
    payload_ned_m, velocity_ned_mps : the jumper at line stretch and the velocity of every point
    area_limit : the share of the area the canopy can inflate to (1, or a malfunction's)
    flies : False when the flow never attaches (a slider hang-up)
    """

    def __init__(self, simulator, payload_ned_m, velocity_ned_mps, heading_rad, inflation_s, stowed_brake,
                 wing_trim, area_limit=1.0, flies=True):
        self.simulator = simulator
        self.heading_rad = heading_rad
        self.inflation_s = float(inflation_s)
        self.area_limit = float(area_limit)
        self.flies = flies
        self.trim = wing_trim
        aero, stall = simulator.aero, simulator.canopy.stall
        self.drag_body_cd = stall.CD_post_stall + stall.CD_post_stall_delta_s * stowed_brake
        self.payload_drag_area_m2 = aero.payload_drag_area_m2 * aero.payload_drag_coefficient
        self.lag_chords = stall.reattachment_lag_chords
        self.elapsed_s = 0.0
        self.attached = 0.0
        self.velocity_ned_mps = np.array(velocity_ned_mps, dtype=float)
        self.wind_ned_mps = np.zeros(3)  # at the c.g. as the last step ended
        self.pitch_rad = self._pitch(self.velocity_ned_mps)  # the wind at line stretch is the jumper's: no gust yet
        self.position_ned_m = np.asarray(payload_ned_m, dtype=float) - self.payload_offset_ned_m()
        rho = simulator.atmosphere(self.height_m + simulator.ground_elevation_m).rho_kgpm3
        self.impulse_ned = self._impulse(self.velocity_ned_mps, np.zeros(3), rho, self.area_fraction(0.0))

    # -- what the opening has reached --------------------------------------------------------
    @property
    def height_m(self):
        return -float(self.position_ned_m[2])

    def area_fraction(self, elapsed_s):
        """Inflated share f of the canopy's area elapsed_s after line stretch."""
        if self.inflation_s <= 0.0:
            return self.area_limit
        return min(self.area_limit, (elapsed_s / self.inflation_s) ** 2)

    @property
    def inflated(self):
        return self.area_fraction(self.elapsed_s) >= self.area_limit

    @property
    def flying(self):
        """The flow has attached enough for the wing model to take over."""
        return self.attached >= HANDOVER_ATTACHED

    def attitude(self):
        """q body FRD -> NED: level in roll, at the heading, pitched so that the lines lie along the
        relative wind while the flow is separated and at the wing's trim angle once it flies."""
        return quaternion_from_euler(0.0, self.pitch_rad, self.heading_rad)

    def payload_offset_ned_m(self):
        """From the c.g. to the jumper, NED [m]."""
        return dcm_body_to_ned(self.attitude()) @ self.simulator.mass_props.r_payload_from_cg_m

    def _pitch(self, v_air_ned):
        blend = min(1.0, self.attached / HANDOVER_ATTACHED)
        alpha = self.trim.alpha_rad + (1.0 - blend) * (0.5 * math.pi - self.trim.alpha_rad)
        return path_angle_rad(v_air_ned, self.heading_rad) + alpha

    def _fluid_mass_ned(self, rho_kgpm3, fraction):
        c_b2n = dcm_body_to_ned(self.attitude())
        per_rho = self.simulator.mass_props.fluid_mass_per_rho_m3
        return (rho_kgpm3 * fraction ** 1.5) * (c_b2n @ per_rho @ c_b2n.T)

    def _impulse(self, velocity_ned, wind_ned, rho_kgpm3, fraction):
        mass = self.simulator.mass_props.mass_kg
        return mass * velocity_ned + self._fluid_mass_ned(rho_kgpm3, fraction) @ (velocity_ned - wind_ned)

    def _velocity(self, impulse_ned, wind_ned, rho_kgpm3, fraction):
        mass = self.simulator.mass_props.mass_kg
        total = mass * np.eye(3) + self._fluid_mass_ned(rho_kgpm3, fraction)
        return wind_ned + np.linalg.solve(total, impulse_ned - mass * wind_ned)

    def aerodynamic_force_ned(self, v_air_ned, rho_kgpm3, fraction):
        """Drag body blended into the flying wing by the attached share (module docstring) [N]."""
        speed = math.sqrt(float(v_air_ned @ v_air_ned))
        area = self.simulator.aero.area_m2
        a = self.attached
        drag_area = (1.0 - a) * (fraction * area * self.drag_body_cd + self.payload_drag_area_m2) + a * area * self.trim.CD
        half_rho_v = 0.5 * rho_kgpm3 * speed
        lift = (a * half_rho_v * speed * area * self.trim.CL) * lift_direction_ned(v_air_ned, self.heading_rad)
        return -half_rho_v * drag_area * v_air_ned + lift

    # -- a step ----------------------------------------------------------------------------------
    def step(self, wind, rho_kgpm3, dt_s):
        """Advance dt_s in the wind of the step (wind.WindStep) at density rho_kgpm3 (held over the
        step); returns the load factor of the step."""
        mass = self.simulator.mass_props.mass_kg
        gravity = np.array([0.0, 0.0, mass * G0_MPS2])
        start_s = self.elapsed_s

        def derivative(tau_s, y):
            position, impulse = y[:3], y[3:]
            fraction = self.area_fraction(start_s + tau_s)
            # the climb rate in the wind's shear term: of the c.g. as the step began (held)
            wind_ned = wind_ned_at(wind, -position[2], -self.velocity_ned_mps[2], tau_s)
            velocity = self._velocity(impulse, wind_ned, rho_kgpm3, fraction)
            return np.concatenate((velocity, gravity + self.aerodynamic_force_ned(velocity - wind_ned, rho_kgpm3,
                                                                                  fraction)))

        v_before = self.velocity_ned_mps
        y = runge_kutta_step(derivative, np.concatenate((self.position_ned_m, self.impulse_ned)), dt_s, CLASSIC_RK4)
        self.position_ned_m, self.impulse_ned = y[:3], y[3:]
        self.elapsed_s = start_s + dt_s
        wind_ned = wind_ned_at(wind, self.height_m, -v_before[2], dt_s)
        self.wind_ned_mps = wind_ned
        self.velocity_ned_mps = self._velocity(self.impulse_ned, wind_ned, rho_kgpm3,
                                               self.area_fraction(self.elapsed_s))
        v_air = self.velocity_ned_mps - wind_ned
        if self.flies and self.inflated:
            speed = max(math.sqrt(float(v_air @ v_air)), MIN_LAG_AIRSPEED_MPS)
            time_constant_s = self.lag_chords * self.simulator.aero.chord_m / speed
            self.attached = 1.0 - (1.0 - self.attached) * math.exp(-dt_s / time_constant_s)
        self.pitch_rad = self._pitch(v_air)
        self.velocity_ned_mps = self._velocity(self.impulse_ned, wind_ned, rho_kgpm3, self.area_fraction(self.elapsed_s))
        return load_factor(v_before, self.velocity_ned_mps, dt_s)
