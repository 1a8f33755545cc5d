"""ISA 1976 against its published tables, and the seed's linear law against the ISA (docs/model.md section 5)."""
import pytest

from parafoil_sim_ros.model.physics.atmosphere import atmosphere_by_name, isa_1976, seed_linear


@pytest.mark.parametrize("altitude_m, temperature_k, pressure_pa, rho", [
    # U.S. Standard Atmosphere 1976, Table I (geometric altitude)
    (0.0, 288.150, 101325.0, 1.2250),
    (1000.0, 281.651, 89874.6, 1.1117),
    (5000.0, 255.676, 54048.3, 0.73643),
    (15000.0, 216.650, 12111.8, 0.19476),
])
def test_isa_1976_matches_the_published_table(altitude_m, temperature_k, pressure_pa, rho):
    air = isa_1976(altitude_m)
    assert air.temperature_k == pytest.approx(temperature_k, abs=0.01)
    assert air.pressure_pa == pytest.approx(pressure_pa, rel=5e-4)
    assert air.rho_kgpm3 == pytest.approx(rho, rel=5e-4)


@pytest.mark.parametrize("altitude_m, ratio_minus_one", [(0, -0.020), (1000, 0.028), (2000, 0.079), (3000, 0.131)])
def test_seed_linear_law_differs_from_isa_as_physics_md_says(altitude_m, ratio_minus_one):
    assert seed_linear(altitude_m).rho_kgpm3 / isa_1976(altitude_m).rho_kgpm3 - 1 == pytest.approx(
        ratio_minus_one, abs=0.002)


def test_unknown_atmosphere_is_named():
    with pytest.raises(ValueError, match="standard"):
        atmosphere_by_name("standard")
