"""Wind at the canopy: a constant earth-frame vector (seed), a logarithmic surface layer and
Dryden turbulence (MIL-F-8785C), all in NED.

The mean wind is ``wind_ned_mps`` above the surface layer. With shear enabled, its horizontal
part scales below ``reference_height_m`` by the neutral log law
    w(h) = w_ref ln(h / z0) / ln(h_ref / z0)     (zero at h <= z0)
(e.g. Stull, *An Introduction to Boundary Layer Meteorology*, 1988, eq. 9.7.5b).

Turbulence follows the Dryden forming filters of MIL-F-8785C as restated in
docs/model.md section 6 (JSBSim FGWinds convention): scales and intensities from the
low-altitude model below 1000 ft, constant L = 1750 ft and the exceedance-table intensity above
2000 ft, linearly blended between. The u filter is first order and is stepped exactly (a
Gauss-Markov process with the spectrum's variance and correlation time L/V); the v and w
filters are (1 + sqrt(3) T s) / (1 + T s)^2 with T = L/V, built from two exactly-stepped lags.
Components are taken along the canopy's horizontal heading (u), to its right (v) and down (w).
A seeded numpy Generator drives it, so a run with the same seed repeats exactly.
"""
import math
from dataclasses import dataclass

import numpy as np

FT_M = 0.3048
KT_MPS = 0.514444
# Wind at 20 ft (MIL-F-8785C low-altitude model) for each named intensity [kt].
W20_KT = {"light": 15.0, "moderate": 30.0, "severe": 45.0}
# High-altitude sigma [ft/s] from the exceedance table at 2000 ft; midpoints of the ranges in
# MIL-F-8785C's exceedance table as JSBSim codes it (light 6.6-7.4, moderate 8.6-10.6). Severe: MIL-F-8785C
# figure 10 at 2000 ft. Assumption: midpoint of the quoted range.
SIGMA_HIGH_FTPS = {"light": 7.0, "moderate": 9.6, "severe": 15.0}
LOW_ALTITUDE_FT = 1000.0
HIGH_ALTITUDE_FT = 2000.0
HIGH_ALTITUDE_SCALE_FT = 1750.0
MIN_TURBULENCE_HEIGHT_FT = 10.0  # the low-altitude scales vanish at the ground; JSBSim clamps too
SQRT2, SQRT3 = math.sqrt(2.0), math.sqrt(3.0)


@dataclass(frozen=True)
class WindShear:
    roughness_length_m: float
    reference_height_m: float


def shear_factor(shear, height_m):
    """Log-law factor on the horizontal mean wind at height_m above the ground."""
    if shear is None or height_m >= shear.reference_height_m:
        return 1.0
    if height_m <= shear.roughness_length_m:
        return 0.0
    return math.log(height_m / shear.roughness_length_m) / math.log(shear.reference_height_m
                                                                    / shear.roughness_length_m)


def dryden_scales_and_sigmas(height_m, intensity):
    """((L_u, L_v, L_w) [m], (sigma_u, sigma_v, sigma_w) [m/s]) at height_m, MIL-F-8785C."""
    h_ft = min(max(height_m / FT_M, MIN_TURBULENCE_HEIGHT_FT), HIGH_ALTITUDE_FT)
    blend = min(max((h_ft - LOW_ALTITUDE_FT) / (HIGH_ALTITUDE_FT - LOW_ALTITUDE_FT), 0.0), 1.0)
    h_low = min(h_ft, LOW_ALTITUDE_FT)
    factor = 0.177 + 0.000823 * h_low
    sigma_w = 0.1 * W20_KT[intensity] * KT_MPS / FT_M
    sigma_uv = sigma_w / factor ** 0.4
    length_uv = h_low / factor ** 1.2
    high_sigma = SIGMA_HIGH_FTPS[intensity]
    mix = lambda low, high: FT_M * ((1.0 - blend) * low + blend * high)  # noqa: E731
    lengths = (mix(length_uv, HIGH_ALTITUDE_SCALE_FT), mix(length_uv, HIGH_ALTITUDE_SCALE_FT),
               mix(h_low, HIGH_ALTITUDE_SCALE_FT))
    sigmas = (mix(sigma_uv, high_sigma), mix(sigma_uv, high_sigma), mix(sigma_w, high_sigma))
    return lengths, sigmas


class DrydenTurbulence:
    """Dryden gusts (u, v, w) along heading / right / down [m/s]; one update per model step."""

    def __init__(self, intensity, seed):
        if intensity not in W20_KT:
            raise ValueError(f"turbulence.intensity must be one of {sorted(W20_KT)}, got {intensity!r}")
        self.intensity = intensity
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        # Unit-variance filter states: the u lag; first and second lags of v and of w.
        self.lag_u = 0.0
        self.lags_v = (0.0, 0.0)
        self.lags_w = (0.0, 0.0)

    @staticmethod
    def _shaped(lags, decay, noise):
        """Advance (first, second) lag by one step; return the new lags and the shaped output.

        y = x2 + sqrt(3) T dx2/dt = x2 + sqrt(3)(x1 - x2); for unit-variance x1 its variance is
        2 (the integral of |G(jw)|^2 for G = (1 + sqrt(3) T s)/(1 + T s)^2), hence 1/sqrt(2).
        """
        first, second = lags
        second = decay * second + (1.0 - decay) * first
        first = decay * first + math.sqrt(1.0 - decay * decay) * noise
        return (first, second), (second + SQRT3 * (first - second)) / SQRT2

    def update(self, height_m, airspeed_mps, dt_s):
        """Advance the filters by dt_s and return the gust (heading, right, down) [m/s]."""
        lengths, sigmas = dryden_scales_and_sigmas(height_m, self.intensity)
        speed = max(airspeed_mps, 1.0)  # the filters' time constant L/V needs V > 0
        noise_u, noise_v, noise_w = self.rng.standard_normal(3)
        decay_u = math.exp(-speed * dt_s / lengths[0])
        self.lag_u = decay_u * self.lag_u + math.sqrt(1.0 - decay_u * decay_u) * noise_u
        self.lags_v, gust_v = self._shaped(self.lags_v, math.exp(-speed * dt_s / lengths[1]), noise_v)
        self.lags_w, gust_w = self._shaped(self.lags_w, math.exp(-speed * dt_s / lengths[2]), noise_w)
        return sigmas[0] * self.lag_u, sigmas[1] * gust_v, sigmas[2] * gust_w


class WindField:
    """Mean wind, optional surface-layer shear and optional turbulence, at the canopy, NED."""

    def __init__(self, wind_ned_mps, shear=None, turbulence=None):
        wind = np.asarray(wind_ned_mps, dtype=float)
        if wind.shape != (3,) or not np.all(np.isfinite(wind)):
            raise ValueError(f"wind must be 3 finite numbers [m/s], got {wind_ned_mps!r}")
        self.mean_ned_mps = wind
        self.shear = shear
        self.turbulence = turbulence

    def update(self, height_m, heading_rad, airspeed_mps, dt_s):
        """Wind NED [m/s] for the next step at height_m above ground (advances turbulence)."""
        factor = shear_factor(self.shear, height_m)
        wind = np.array([factor * self.mean_ned_mps[0], factor * self.mean_ned_mps[1],
                         self.mean_ned_mps[2]])
        if self.turbulence is not None:
            gust_u, gust_v, gust_w = self.turbulence.update(height_m, airspeed_mps, dt_s)
            cos_h, sin_h = math.cos(heading_rad), math.sin(heading_rad)
            wind += np.array([gust_u * cos_h - gust_v * sin_h, gust_u * sin_h + gust_v * cos_h, gust_w])
        return wind
