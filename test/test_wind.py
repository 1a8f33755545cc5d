"""Wind: the log-law surface layer and Dryden turbulence against MIL-F-8785C statistics."""
import math

import numpy as np
import pytest

from parafoil_sim_ros.model.physics.wind import (FT_M, DrydenTurbulence, WindField, WindShear, correlation_time_s,
                                                 dryden_scales_and_sigmas, boundary_layer_depth_m,
                                                 friction_velocity_mps, shear_factor, wind_at)


def test_log_law_shear_profile():
    shear = WindShear(roughness_length_m=0.03, reference_height_m=100.0)
    assert shear_factor(shear, 150.0) == 1.0
    assert shear_factor(shear, 100.0) == 1.0
    assert shear_factor(shear, 0.01) == 0.0
    assert shear_factor(shear, 10.0) == pytest.approx(math.log(10 / 0.03) / math.log(100 / 0.03))
    field = WindField([4.0, -3.0, 0.5], shear).step(10.0, 8.0, 0.0, 8.0, 0.01)
    value, rate = wind_at(field, 10.0, -2.0, 0.0)
    np.testing.assert_allclose(value, [4.0 * 0.71614, -3.0 * 0.71614, 0.5], rtol=1e-4)  # ln(333.3)/ln(3333.3)
    # along the path of a point sinking at 2 m/s: d/dt ln(h/z0)/ln(h_ref/z0) = (dh/dt) / (h ln(h_ref/z0))
    np.testing.assert_allclose(rate, [4.0, -3.0, 0.0] * np.array(-2.0 / (10.0 * math.log(100 / 0.03))), rtol=1e-12)


def test_near_the_ground_the_boundary_layer_is_mil_f_8785c_low_altitude_model():
    # MIL-F-8785C below 1000 ft: sigma_w = 0.1 W20 and L_w = h (W20 = 15 kt light, 30 kt moderate).
    for intensity, w20_kt in (("light", 15.0), ("moderate", 30.0)):
        lengths, sigmas = dryden_scales_and_sigmas(10.0, intensity)
        assert sigmas[2] == pytest.approx(0.1 * w20_kt * 0.514444, rel=0.03)
        assert lengths[2] == pytest.approx(10.0, rel=0.03)


def test_boundary_layer_follows_hannas_neutral_profiles():
    # Hanna 1982: sigma_u = 2.0 u* e^(-3fz/u*), sigma_w = 1.3 u* e^(-2fz/u*),
    # T_L = 0.5 z / sigma_w / (1 + 15 f z / u*), depth 0.3 u* / f, with u* from W20 by the log law.
    u_star = 0.4 * 15 * 0.514444 / math.log(20 * FT_M / 0.03)
    assert friction_velocity_mps("light") == pytest.approx(u_star, rel=1e-12)
    assert boundary_layer_depth_m("light") == pytest.approx(0.3 * u_star / 1e-4, rel=1e-12)
    z = 800.0
    ratio = 1e-4 * z / u_star
    lengths, sigmas = dryden_scales_and_sigmas(z, "light")
    sigma_w = 1.3 * u_star * math.exp(-2 * ratio)
    np.testing.assert_allclose(sigmas, [2.0 * u_star * math.exp(-3 * ratio), sigma_w, sigma_w], rtol=1e-12)
    lagrangian = 0.5 * z / sigma_w / (1 + 15 * ratio)
    assert correlation_time_s(lengths[2], sigmas[2], 0.0) == pytest.approx(lagrangian, rel=1e-9)


@pytest.mark.parametrize("altitude_ft, intensity, sigma_ftps", [
    (12000.0, "light", 6.7 + (4.6 - 6.7) * (12000 - 7500) / (15000 - 7500)),
    (30000.0, "moderate", 6.6 + (5.0 - 6.6) * 0.5),
    (40000.0, "severe", 16.0 + (15.1 - 16.0) * 0.5),
])
def test_above_the_boundary_layer_intensity_interpolates_the_mil_f_8785c_exceedance_table(altitude_ft, intensity,
                                                                                          sigma_ftps):
    # JSBSim FGWinds' table of MIL-F-8785C figure 7 (probability of exceedance 1e-2, 1e-3, 1e-5).
    assert altitude_ft * FT_M > 2 * boundary_layer_depth_m(intensity)
    lengths, sigmas = dryden_scales_and_sigmas(altitude_ft * FT_M, intensity)
    np.testing.assert_allclose(sigmas, sigma_ftps * FT_M, rtol=1e-12)
    np.testing.assert_allclose(lengths, 1750 * FT_M, rtol=1e-12)


def test_a_run_starts_in_stationary_turbulence():
    # the filter states at the exit are drawn from their stationary distribution: over many seeds
    # the initial gust has the intensity's variance, not zero
    height = 600.0
    _, sigmas = dryden_scales_and_sigmas(height, "moderate")
    first = np.array([DrydenTurbulence("moderate", seed).linear_gust_ned(height, 0.0) for seed in range(4000)])
    np.testing.assert_allclose(first.std(axis=0), sigmas, rtol=0.06)


def test_correlation_time_has_taylors_limit_for_a_fast_body_and_the_eddy_lifetime_at_rest():
    # Csanady 1963: T = T_L / sqrt(1 + (V T_L / L)^2) with T_L = 0.5 L / sigma (Hanna 1981).
    length, sigma = 300.0, 1.5
    assert correlation_time_s(length, sigma, 1e4) == pytest.approx(length / 1e4, rel=1e-6)
    assert correlation_time_s(length, sigma, 1e-6) == pytest.approx(0.5 * length / sigma, rel=1e-6)
    assert correlation_time_s(length, sigma, 8.0) < min(length / 8.0, 0.5 * length / sigma)


def gust_series(turbulence, steps, height=300.0, speed=9.0, heading=0.0, axes=0.0, span=8.0, dt=0.01):
    pairs = [turbulence.update(height, speed, axes, heading, span, dt) for _ in range(steps)]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


def test_dryden_gusts_have_the_specified_variance_and_crossing_trajectories_correlation_time():
    height, speed, dt = 300.0, 9.0, 0.01
    lengths, sigmas = dryden_scales_and_sigmas(height, "moderate")
    linear, rotation = gust_series(DrydenTurbulence("moderate", seed=7), 400_000, height, speed)
    np.testing.assert_allclose(linear.std(axis=0), sigmas, rtol=0.12)  # finite-sample spread over 4000 s
    sigma_p = 1.9 * sigmas[2] / math.sqrt(lengths[2] * 8.0)  # MIL-F-8785C roll gust
    assert rotation[:, 0].std() == pytest.approx(sigma_p, rel=0.12)
    # u is first order: autocorrelation exp(-tau / T); check at tau = T.
    lag = int(round(correlation_time_s(lengths[0], sigmas[0], speed) / dt))
    u = linear[:, 0] - linear[:, 0].mean()
    rho = (u[:-lag] @ u[lag:]) / (u @ u)
    assert rho == pytest.approx(math.exp(-1.0), abs=0.08)


def test_linear_gusts_follow_the_mean_wind_not_the_canopy_heading():
    north, _ = gust_series(DrydenTurbulence("light", 5), 500, heading=0.0, axes=0.0)
    turned, _ = gust_series(DrydenTurbulence("light", 5), 500, heading=1.3, axes=0.0)
    east, _ = gust_series(DrydenTurbulence("light", 5), 500, heading=0.0, axes=math.pi / 2)
    np.testing.assert_array_equal(north, turned)
    np.testing.assert_allclose(east, np.column_stack([-north[:, 1], north[:, 0], north[:, 2]]), atol=1e-12)
    assert WindField([0.0, 3.0, 0.0]).gust_axes_rad == pytest.approx(math.pi / 2)


def test_turbulence_repeats_with_the_same_seed_and_after_a_reset_and_differs_with_another():
    first = gust_series(DrydenTurbulence("light", 3), 100)[0]
    turbulence = DrydenTurbulence("light", 3)
    gust_series(turbulence, 37)
    turbulence.reset()
    np.testing.assert_array_equal(first, gust_series(turbulence, 100)[0])
    assert not np.allclose(first, gust_series(DrydenTurbulence("light", 4), 100)[0])


def test_unknown_turbulence_intensity_is_named():
    with pytest.raises(ValueError, match="extreme"):
        DrydenTurbulence("extreme", 0)


def test_noise_drawn_in_blocks_is_the_stream_of_one_draw_a_step():
    turbulence = DrydenTurbulence("light", 9)
    rng = np.random.default_rng(9)
    rng.standard_normal(6)  # the stationary start's draws
    drawn = turbulence.noise_ahead()
    assert np.array_equal(drawn[:500], np.array([rng.standard_normal(4) for _ in range(500)]))


def test_convergence_the_span_averaged_gusts_rate_keeps_its_variance_as_the_step_shrinks():
    # The gust the canopy feels is the point gust through 1 / (1 + (4b / (pi V)) s), so its rate has a
    # finite variance: the same at dt 0.01 and 0.0025 (finite-sample spread), where a first-order
    # Dryden gust's rate, white, has twice the standard deviation at a quarter of the step.
    rates = []
    for dt in (0.01, 0.0025):
        linear, _ = gust_series(DrydenTurbulence("moderate", seed=3), int(round(2000.0 / dt)), dt=dt)
        rates.append((np.diff(linear, axis=0) / dt).std(axis=0))
    np.testing.assert_allclose(rates[1], rates[0], rtol=0.15)
