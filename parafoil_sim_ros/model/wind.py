"""Wind at every point of the system: a mean vector, a logarithmic surface layer and Dryden
turbulence fit for a slow body, all in NED (docs/model.md section 6).

The mean wind is ``wind_ned_mps`` above the surface layer. With shear enabled, its horizontal
part scales below ``reference_height_m`` by the neutral log law
    w(h) = w_ref ln(h / z0) / ln(h_ref / z0)     (zero at h <= z0)
(Stull, *An Introduction to Boundary Layer Meteorology*, 1988, eq. 9.7.5b). The derivative looks
the wind up where each load acts (canopy and payload, wind_at), so shear acts on each, and takes
the rate at which the canopy's wind changes along its path, which drives the apparent-mass gust
load of equations_of_motion.py.

Turbulence: Dryden forming filters of MIL-F-8785C (JSBSim FGWinds convention) with intensities and
scales of the air a parachute flies in. In the boundary layer (depth 0.3 u*/f), Hanna's (1982)
neutral profiles, with the friction velocity u* of MIL-F-8785C's named surface wind; near the
ground they are MIL-F-8785C's low-altitude model. Above it, MIL-F-8785C's free atmosphere: the
exceedance table (light 1e-2, moderate 1e-3, severe 1e-5) interpolated in altitude, L = 1750 ft,
blended in over one more boundary-layer depth. MIL-F-8785C turns spatial scales L into times with
Taylor's frozen-turbulence hypothesis, T = L/V, which needs V >> sigma: at parachute airspeeds the
eddies change while the canopy crosses them. The filters here use Csanady's (1963)
crossing-trajectories time scale
    T = T_L / sqrt(1 + (V T_L / L)^2),     T_L = 0.5 L / sigma
with the Lagrangian (eddy-lifetime) scale T_L of Hanna (1981; 0.5 z / sigma_w near the surface,
where L_w = z): T -> L/V for a fast body, T -> T_L for one at rest in the air. The u filter is
first order, v and w are (1 + sqrt(3) T s)/(1 + T s)^2, each stepped exactly from unit-variance
lags. Rotational gusts follow MIL-F-8785C (p from its own filter, q and r from the spanwise-constant
w and v gradients along the path); they grow where L_w falls towards the span. Linear gusts are
taken along the mean wind (u), across it (v) and down (w); without mean wind along north (the
horizontal field is then isotropic). A seeded numpy Generator drives it, so a run repeats exactly.
"""
import math
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numba import njit

FT_M = 0.3048
KT_MPS = 0.514444
# Wind at 20 ft (MIL-F-8785C low-altitude model) for each named intensity [kt].
W20_KT = {"light": 15.0, "moderate": 30.0, "severe": 45.0}
# MIL-F-8785C high-altitude sigma [ft/s] against altitude [ft] for the probability of exceedance of
# each named intensity (light 1e-2, moderate 1e-3, severe 1e-5), as JSBSim's FGWinds tabulates it.
EXCEEDANCE_ALTITUDES_FT = (500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0,
                           55000.0, 65000.0, 75000.0, 80000.0)
EXCEEDANCE_SIGMA_FTPS = {
    "light": (6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0),
    "moderate": (8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0),
    "severe": (15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1),
}
HIGH_ALTITUDE_SCALE_FT = 1750.0
MIN_TURBULENCE_HEIGHT_FT = 10.0  # the scales vanish at the ground; JSBSim clamps there too
VON_KARMAN = 0.4
# Open terrain (Davenport's class); with it 1.3 u* is MIL-F-8785C's sigma_w = 0.1 W20 to 2 %.
SURFACE_ROUGHNESS_M = 0.03
CORIOLIS_PER_S = 1.0e-4          # f = 2 Omega sin(latitude) at 43 deg
LAGRANGIAN_SCALE_FACTOR = 0.5    # T_L = 0.5 L / sigma (Hanna 1981)
SQRT2, SQRT3 = math.sqrt(2.0), math.sqrt(3.0)


MEAN_CHANGE_S = 2.0  # a live change of the mean wind is reached over this time


@dataclass(frozen=True)
class WindShear:
    roughness_length_m: float
    reference_height_m: float


class WindStep(NamedTuple):
    """The wind over one model step, for the compiled derivative (wind_at).

    mean_ned_mps : array (3,), mean wind above the surface layer [m/s]
    roughness_length_m, reference_height_m : log-law shear; reference 0 means no shear [m]
    gust_ned_mps : array (3,), turbulence at the start of the step [m/s]
    gust_rate_ned_mps2 : array (3,), its change per second over the step (linear in time) [m/s^2]
    gust_rotation_frd_radps : array (3,), rotational gust (air rate) held over the step, FRD [rad/s]
    """

    mean_ned_mps: np.ndarray
    roughness_length_m: float
    reference_height_m: float
    gust_ned_mps: np.ndarray
    gust_rate_ned_mps2: np.ndarray
    gust_rotation_frd_radps: np.ndarray


def steady_wind(wind_ned_mps):
    """A WindStep of a uniform, constant wind (verification and trim)."""
    return WindStep(np.asarray(wind_ned_mps, float), 0.0, 0.0, np.zeros(3), np.zeros(3), np.zeros(3))


@njit(cache=True)
def shear_factor_and_slope(roughness_length_m, reference_height_m, height_m):
    """(log-law factor on the horizontal mean wind [-], its height derivative [1/m]) at height_m."""
    if reference_height_m <= 0.0 or height_m >= reference_height_m:
        return 1.0, 0.0
    if height_m <= roughness_length_m:
        return 0.0, 0.0
    per_log = 1.0 / math.log(reference_height_m / roughness_length_m)
    return math.log(height_m / roughness_length_m) * per_log, per_log / height_m


def shear_factor(shear, height_m):
    """Log-law factor on the horizontal mean wind at height_m above the ground."""
    if shear is None:
        return 1.0
    return shear_factor_and_slope(shear.roughness_length_m, shear.reference_height_m, height_m)[0]


@njit(cache=True)
def wind_at(wind, height_m, climb_rate_mps, tau_s):
    """(wind NED [m/s], its rate of change along the point's path [m/s^2]) for a point at
    height_m above ground climbing at climb_rate_mps, tau_s seconds into the step."""
    factor, slope = shear_factor_and_slope(wind.roughness_length_m, wind.reference_height_m, height_m)
    mean = wind.mean_ned_mps
    value = wind.gust_ned_mps + tau_s * wind.gust_rate_ned_mps2
    rate = wind.gust_rate_ned_mps2.copy()
    for i in range(2):
        value[i] += factor * mean[i]
        rate[i] += slope * climb_rate_mps * mean[i]
    value[2] += mean[2]
    return value, rate


def exceedance_sigma_mps(altitude_m, intensity):
    """MIL-F-8785C high-altitude sigma [m/s] at altitude_m, interpolated in the exceedance table."""
    return FT_M * float(np.interp(altitude_m / FT_M, EXCEEDANCE_ALTITUDES_FT, EXCEEDANCE_SIGMA_FTPS[intensity]))


@lru_cache(maxsize=None)
def friction_velocity_mps(intensity):
    """u* of the named intensity: MIL-F-8785C's wind at 20 ft through the log law over open terrain."""
    return VON_KARMAN * W20_KT[intensity] * KT_MPS / math.log(20.0 * FT_M / SURFACE_ROUGHNESS_M)


def boundary_layer_depth_m(intensity):
    """Depth of the neutral boundary layer, h = 0.3 u* / f (Hanna 1982)."""
    return 0.3 * friction_velocity_mps(intensity) / CORIOLIS_PER_S


def dryden_scales_and_sigmas(height_m, intensity):
    """((L_u, L_v, L_w) [m], (sigma_u, sigma_v, sigma_w) [m/s]) at height_m above ground.

    In the boundary layer, Hanna's (1982) neutral profiles: sigma_u = 2.0 u* exp(-3 f z / u*),
    sigma_v = sigma_w = 1.3 u* exp(-2 f z / u*), Lagrangian time T_L = 0.5 z / sigma_w /
    (1 + 15 f z / u*), and the scales L = T_L sigma / 0.5 that give each component that T_L.
    Near the ground this is MIL-F-8785C's low-altitude model (sigma_w = 0.1 W20, L_w = z). Above
    the boundary layer, MIL-F-8785C's free atmosphere: L = 1750 ft and the exceedance table;
    blended linearly between h and 2 h.
    """
    z = max(height_m, MIN_TURBULENCE_HEIGHT_FT * FT_M)
    u_star = friction_velocity_mps(intensity)
    depth = boundary_layer_depth_m(intensity)
    height_ratio = CORIOLIS_PER_S * min(z, depth) / u_star
    sigma_u = 2.0 * u_star * math.exp(-3.0 * height_ratio)
    sigma_w = 1.3 * u_star * math.exp(-2.0 * height_ratio)
    lagrangian_s = 0.5 * min(z, depth) / sigma_w / (1.0 + 15.0 * height_ratio)
    length_u, length_w = (sigma_u * lagrangian_s / LAGRANGIAN_SCALE_FACTOR,
                          sigma_w * lagrangian_s / LAGRANGIAN_SCALE_FACTOR)
    blend = min(max((z - depth) / depth, 0.0), 1.0)
    if blend > 0.0:
        high_length, high_sigma = HIGH_ALTITUDE_SCALE_FT * FT_M, exceedance_sigma_mps(z, intensity)
        length_u, length_w = [(1.0 - blend) * low + blend * high_length for low in (length_u, length_w)]
        sigma_u, sigma_w = [(1.0 - blend) * low + blend * high_sigma for low in (sigma_u, sigma_w)]
    return (length_u, length_w, length_w), (sigma_u, sigma_w, sigma_w)


def correlation_time_s(length_m, sigma_mps, airspeed_mps):
    """Time over which a body moving at airspeed_mps through turbulence of scale length_m and
    intensity sigma_mps sees a gust decorrelate (Csanady 1963; module docstring) [s]."""
    if sigma_mps <= 0.0:
        return length_m / max(airspeed_mps, 1e-3)
    lagrangian_s = LAGRANGIAN_SCALE_FACTOR * length_m / sigma_mps
    return lagrangian_s / math.sqrt(1.0 + (airspeed_mps * lagrangian_s / length_m) ** 2)


def _exact_lag(state, decay, noise):
    """One exact step of a unit-variance first-order Gauss-Markov process."""
    return decay * state + math.sqrt(1.0 - decay * decay) * noise


class DrydenTurbulence:
    """Dryden gusts along the mean wind / across it / down [m/s] and rotational gusts (p, q, r)
    [rad/s]; one update per model step. A run starts in stationary turbulence: the filter states
    are drawn from their stationary distribution, so the air is already turbulent at the exit."""

    def __init__(self, intensity, seed):
        if intensity not in W20_KT:
            raise ValueError(f"turbulence.intensity must be one of {sorted(W20_KT)}, got {intensity!r}")
        self.intensity = intensity
        self.seed = int(seed)
        self.reset()

    def reset(self):
        """Generator re-seeded and filter states drawn again: the gust history repeats from here.

        Unit-variance states: the u lag; first and second lags of v and of w (stationary: x1 unit
        variance, x2 = x1 filtered once more, variance 1/2 and covariance 1/2 with x1); the p lag;
        the q and r filters' outputs (from rest: they follow the gusts' changes).
        """
        self.rng = np.random.default_rng(self.seed)
        n = self.rng.standard_normal(6)
        self.lag_u = n[0]
        self.lags_v = (n[1], 0.5 * n[1] + 0.5 * n[2])
        self.lags_w = (n[3], 0.5 * n[3] + 0.5 * n[4])
        self.lag_p = n[5]
        self.rotation_qr = (0.0, 0.0)
        self.previous_lateral_down = None

    @staticmethod
    def _shaped(lags):
        """Output of (1 + sqrt(3) T s)/(1 + T s)^2 from its two lags: y = x2 + sqrt(3)(x1 - x2); for
        unit-variance x1 its variance is 2 (the integral of |G(jw)|^2), hence 1/sqrt(2)."""
        first, second = lags
        return (second + SQRT3 * (first - second)) / SQRT2

    @staticmethod
    def _advance_pair(lags, decay, noise):
        first, second = lags
        return _exact_lag(first, decay, noise), decay * second + (1.0 - decay) * first

    def linear_gust_ned(self, height_m, gust_axes_rad, sigmas=None):
        """The linear gust [m/s] of the present filter states at height_m, NED (sigmas, if given,
        are those of that height)."""
        sigmas = sigmas or dryden_scales_and_sigmas(height_m, self.intensity)[1]
        gust_u, gust_v = sigmas[0] * self.lag_u, sigmas[1] * self._shaped(self.lags_v)
        cos_a, sin_a = math.cos(gust_axes_rad), math.sin(gust_axes_rad)
        return np.array([gust_u * cos_a - gust_v * sin_a, gust_u * sin_a + gust_v * cos_a,
                         sigmas[2] * self._shaped(self.lags_w)])

    def update(self, height_m, airspeed_mps, gust_axes_rad, heading_rad, span_m, dt_s):
        """Advance the filters by dt_s; return (gust NED [m/s], rotational gust FRD [rad/s]).

        gust_axes_rad is the bearing of the u axis (the mean wind's), heading_rad the canopy's.
        """
        lengths, sigmas = dryden_scales_and_sigmas(height_m, self.intensity)
        speed = max(airspeed_mps, 1e-3)
        times = [correlation_time_s(length, sigma, speed) for length, sigma in zip(lengths, sigmas)]
        noise_u, noise_v, noise_w, noise_p = self.rng.standard_normal(4)
        if self.previous_lateral_down is None:
            before = self.linear_gust_ned(height_m, gust_axes_rad, sigmas)
            self.previous_lateral_down = (-math.sin(heading_rad) * before[0] + math.cos(heading_rad) * before[1],
                                          before[2])
        self.lag_u = _exact_lag(self.lag_u, math.exp(-dt_s / times[0]), noise_u)
        self.lags_v = self._advance_pair(self.lags_v, math.exp(-dt_s / times[1]), noise_v)
        self.lags_w = self._advance_pair(self.lags_w, math.exp(-dt_s / times[2]), noise_w)
        gust_ned = self.linear_gust_ned(height_m, gust_axes_rad, sigmas)

        # MIL-F-8785C rotational gusts with the same slow-body time scale: p with
        # sigma_p = 1.9 sigma_w / sqrt(L_w b) and scale L_p = sqrt(L_w b) / 2.6; q and r the
        # gradients of w and of the canopy-lateral gust along the path, (s/V) / (1 + T s) with
        # T = 4b / (pi V) and 3b / (pi V), stepped as lags of the per-step change over V dt.
        length_w, sigma_w = lengths[2], sigmas[2]
        length_p = math.sqrt(length_w * span_m) / 2.6
        self.lag_p = _exact_lag(self.lag_p, math.exp(-dt_s / correlation_time_s(length_p, sigma_w, speed)),
                                noise_p)
        lateral = -math.sin(heading_rad) * gust_ned[0] + math.cos(heading_rad) * gust_ned[1]
        lateral_before, down_before = self.previous_lateral_down
        q_before, r_before = self.rotation_qr
        decay_q = math.exp(-dt_s * math.pi * speed / (4.0 * span_m))
        decay_r = math.exp(-dt_s * math.pi * speed / (3.0 * span_m))
        rotation_q = decay_q * q_before + (1.0 - decay_q) * (gust_ned[2] - down_before) / (speed * dt_s)
        rotation_r = decay_r * r_before - (1.0 - decay_r) * (lateral - lateral_before) / (speed * dt_s)
        self.rotation_qr = (rotation_q, rotation_r)
        self.previous_lateral_down = (lateral, gust_ned[2])
        sigma_p = 1.9 * sigma_w / math.sqrt(length_w * span_m)
        return gust_ned, np.array([sigma_p * self.lag_p, rotation_q, rotation_r])


def finite_wind(wind_ned_mps):
    """wind_ned_mps as an array of 3 finite numbers, or ValueError."""
    wind = np.asarray(wind_ned_mps, dtype=float)
    if wind.shape != (3,) or not np.all(np.isfinite(wind)):
        raise ValueError(f"wind must be 3 finite numbers [m/s], got {wind_ned_mps!r}")
    return wind


class WindField:
    """Mean wind, optional surface-layer shear and optional turbulence, NED.

    A new mean wind set while flying (``change_mean``: an instructor's live condition) is reached
    linearly over MEAN_CHANGE_S: the difference still to come rides with the gusts, so the canopy
    feels its rate as it feels a gust's (the apparent-mass gust load) and never a jump in the air.
    """

    def __init__(self, wind_ned_mps, shear=None, turbulence=None):
        self.mean_ned_mps = finite_wind(wind_ned_mps)
        self.shear = shear
        self.turbulence = turbulence
        self._set_gust_axes()
        self.gust_ned_mps = np.zeros(3)      # the turbulence's linear gusts
        self.change_ned_mps = np.zeros(3)    # the part of a new mean wind not yet reached
        self.change_rate_ned_mps2 = np.zeros(3)

    def _set_gust_axes(self):
        # u gusts along the mean wind; with no horizontal mean wind any axis will do: north.
        wind = self.mean_ned_mps
        self.gust_axes_rad = math.atan2(wind[1], wind[0]) if math.hypot(wind[0], wind[1]) > 0.0 else 0.0

    def reset(self, height_m):
        """Back to the start of a run at height_m above ground: the same gust history again."""
        self.gust_ned_mps = np.zeros(3)
        self.change_ned_mps, self.change_rate_ned_mps2 = np.zeros(3), np.zeros(3)
        if self.turbulence is not None:
            self.turbulence.reset()
            self.gust_ned_mps = self.turbulence.linear_gust_ned(height_m, self.gust_axes_rad)

    def change_mean(self, wind_ned_mps, over_s=MEAN_CHANGE_S):
        """A new mean wind, reached linearly over over_s from the wind blowing now (0: at once)."""
        new = finite_wind(wind_ned_mps)
        if over_s > 0.0:
            self.change_ned_mps = self.change_ned_mps + self.mean_ned_mps - new
            self.change_rate_ned_mps2 = -self.change_ned_mps / over_s
        self.mean_ned_mps = new
        self._set_gust_axes()

    def change_turbulence(self, turbulence, height_m):
        """New turbulence (or None), stationary from now at height_m: its gusts replace the old."""
        self.turbulence = turbulence
        self.gust_ned_mps = np.zeros(3)
        if turbulence is not None:
            turbulence.reset()
            self.gust_ned_mps = turbulence.linear_gust_ned(height_m, self.gust_axes_rad)

    def _field(self, gust_rate_ned_mps2, rotation_frd_radps):
        shear = self.shear or WindShear(0.0, 0.0)
        return WindStep(self.mean_ned_mps, shear.roughness_length_m, shear.reference_height_m,
                        self.gust_ned_mps + self.change_ned_mps, gust_rate_ned_mps2, rotation_frd_radps)

    def now(self):
        """The WindStep of the present instant, held (no change in time)."""
        return self._field(np.zeros(3), np.zeros(3))

    def step(self, height_m, airspeed_mps, heading_rad, span_m, dt_s):
        """The WindStep for the next dt_s (advances the turbulence and a mean-wind change by one step)."""
        change_rate, change_after = self._change_over(dt_s)
        if self.turbulence is None:
            field = self._field(change_rate, np.zeros(3))
        else:
            start = self.gust_ned_mps
            end, rotation = self.turbulence.update(height_m, airspeed_mps, self.gust_axes_rad, heading_rad,
                                                   span_m, dt_s)
            field = self._field((end - start) / dt_s + change_rate, rotation)
            self.gust_ned_mps = end
        self.change_ned_mps = change_after
        return field

    def _change_over(self, dt_s):
        """(rate over the next dt_s, value after it) of the mean-wind change still to come."""
        remaining = self.change_ned_mps
        if not remaining.any():
            return remaining, remaining
        after = remaining + self.change_rate_ned_mps2 * dt_s
        if np.dot(after, remaining) <= 0.0:  # reached within this step
            after = np.zeros(3)
        return (after - remaining) / dt_s, after
