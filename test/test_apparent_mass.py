"""Lissaman & Brown apparent mass: against set B's published values (the one independent set), and a
regression against a hand evaluation of the formulas (docs/model.md section 3)."""
import math

import numpy as np
import pytest

from parafoil_sim_ros.model.physics.mass_properties import lissaman_brown_per_rho

RHO = 1.225


# (span, chord, thickness, arc height) [m]
RA1_LIKE = (math.sqrt(32.7 * 2), math.sqrt(32.7 / 2), 0.15 * math.sqrt(32.7 / 2), 0.1 * math.sqrt(32.7 * 2))


def test_lissaman_brown_reproduces_set_b_published_apparent_masses():
    # The one independent set: Ceaser626/Parafoil_sim (heavy parafoil, Aerosp. Sci. Technol. 2024)
    # publishes m_a = diag(9.39, 18.75, 336.64) kg and J_a = diag(4720, 440, 180) kg m^2 for
    # b 14.3, c 5.8, t 0.87, a 2.16 m at sea level, computed by its own code.
    mass_per_rho, inertia_per_rho = lissaman_brown_per_rho(14.3, 5.8, 0.87, 2.16)
    np.testing.assert_allclose(RHO * mass_per_rho, [9.39, 18.75, 336.64], rtol=0.005)
    np.testing.assert_allclose(RHO * inertia_per_rho, [4720, 440, 180], rtol=0.015)


@pytest.mark.parametrize("geom, mass, inertia, rtol, atol", [
    # set A: S 1.5, b 1.88, c 0.80, a 0.1, t 0.075 (values quoted to 1-3 digits)
    # to half the last digit
    ((1.88, 0.80, 0.075, 0.1), [0.009, 0.007, 0.814], [0.201, 0.020, 0.003], 0.0, 0.0005),
    # RA-1-like: S 32.7, AR 2, t 0.15 c, a 0.1 b
    (RA1_LIKE, [2.49, 2.18, 85.6], [388, 54.4, 14.3], 0.005, 0.0),
])
def test_lissaman_brown_regression_against_an_independent_evaluation_of_the_formulas(geom, mass, inertia, rtol, atol):
    # Consistency only (the same published formulas, evaluated by hand once): guards against the
    # known slips (a for a/b, a^3 for a*^2, 8/3 as integer division), not against the formulas.
    mass_per_rho, inertia_per_rho = lissaman_brown_per_rho(*geom)
    np.testing.assert_allclose(RHO * mass_per_rho, mass, rtol=rtol, atol=atol)
    np.testing.assert_allclose(RHO * inertia_per_rho, inertia, rtol=rtol, atol=atol)


def test_normal_apparent_mass_of_ra1_is_about_the_system_mass(ra1):
    # docs/model.md section 3: "about the whole system mass" for an RA-1-size canopy at 80 kg.
    mass_per_rho, _ = lissaman_brown_per_rho(ra1.geometry.span_m, ra1.geometry.chord_m,
                                       ra1.geometry.thickness_m, ra1.geometry.arc_height_m)
    assert 0.8 < RHO * mass_per_rho[2] / 87.0 < 1.2
