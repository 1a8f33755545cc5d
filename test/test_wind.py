"""Wind: the log-law surface layer and Dryden turbulence against MIL-F-8785C statistics."""
import math

import numpy as np
import pytest

from parafoil_sim_ros.model.wind import (FT_M, DrydenTurbulence, WindField, WindShear, dryden_scales_and_sigmas,
                                         shear_factor)


def test_log_law_shear_profile():
    shear = WindShear(roughness_length_m=0.03, reference_height_m=100.0)
    assert shear_factor(shear, 150.0) == 1.0
    assert shear_factor(shear, 100.0) == 1.0
    assert shear_factor(shear, 0.01) == 0.0
    assert shear_factor(shear, 10.0) == pytest.approx(math.log(10 / 0.03) / math.log(100 / 0.03))
    field = WindField([4.0, -3.0, 0.5], shear)
    np.testing.assert_allclose(field.update(10.0, 0.0, 8.0, 0.01), [4.0 * 0.71614, -3.0 * 0.71614, 0.5], rtol=1e-4)  # ln(333.3)/ln(3333.3)


def test_dryden_low_altitude_scales_follow_mil_f_8785c():
    lengths, sigmas = dryden_scales_and_sigmas(500 * FT_M, "light")
    factor = 0.177 + 0.000823 * 500
    assert lengths[2] == pytest.approx(500 * FT_M)
    assert lengths[0] == pytest.approx(500 / factor ** 1.2 * FT_M)
    assert sigmas[2] == pytest.approx(0.1 * 15 * 0.514444)
    assert sigmas[0] == pytest.approx(sigmas[2] / factor ** 0.4)
    high_lengths, high_sigmas = dryden_scales_and_sigmas(3000 * FT_M, "moderate")
    np.testing.assert_allclose(high_lengths, 1750 * FT_M)


def test_dryden_gusts_have_the_specified_variance_and_correlation_time():
    turbulence = DrydenTurbulence("moderate", seed=7)
    height, speed, dt = 300.0, 9.0, 0.01
    lengths, sigmas = dryden_scales_and_sigmas(height, "moderate")
    gusts = np.array([turbulence.update(height, speed, dt) for _ in range(400_000)])
    np.testing.assert_allclose(gusts.std(axis=0), sigmas, rtol=0.12)  # finite-sample spread: 4000 s is ~200 L_u/V
    # u is first order: autocorrelation exp(-V tau / L_u); check at tau = L_u / V.
    lag = int(round(lengths[0] / speed / dt))
    u = gusts[:, 0] - gusts[:, 0].mean()
    rho = (u[:-lag] @ u[lag:]) / (u @ u)
    assert rho == pytest.approx(math.exp(-1.0), abs=0.08)


def test_turbulence_repeats_with_the_same_seed_and_differs_with_another():
    def series(seed):
        t = DrydenTurbulence("light", seed)
        return np.array([t.update(200.0, 8.0, 0.01) for _ in range(100)])
    np.testing.assert_array_equal(series(3), series(3))
    assert not np.allclose(series(3), series(4))


def test_unknown_turbulence_intensity_is_named():
    with pytest.raises(ValueError, match="extreme"):
        DrydenTurbulence("extreme", 0)
