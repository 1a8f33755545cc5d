"""Canopy files load, and bad ones are refused with a message naming the key."""
import numpy as np
import pytest
import yaml

from conftest import CONFIG
from parafoil_sim_ros.model.files.canopy import CanopyFileError, load_canopy, mass_parameters, parse_canopy
from parafoil_sim_ros.model.physics.mass_properties import system_mass_properties

RA1_TEXT = (CONFIG / "canopies" / "ra1.yaml").read_text()


def edited(change):
    raw = yaml.safe_load(RA1_TEXT)
    change(raw)
    return yaml.safe_dump(raw)


def test_shipped_canopies_load_with_their_assumptions_listed(ra1, research_2kg):
    assert ra1.geometry.area_m2 == pytest.approx(32.7)  # seed: 24 N/m^2 at 80 kg
    assert ra1.payload.max_suspended_mass_kg == pytest.approx(204.0)
    for key in ("geometry.span_m", "aerodynamics.Cm0", "stall.alpha_stall_rad"):
        assert key in ra1.assumptions
    assert "stall.alpha_stall_rad" in research_2kg.assumptions


def test_research_2kg_reproduces_published_set_a_mass_properties(research_2kg):
    # set A as published (docs/model.md section 7): 2.2 kg, I about the c.g., aero centre (0,0,-1.2), payload (0,0,0.1).
    props = system_mass_properties(mass_parameters(research_2kg), 2.0308)
    assert props.mass_kg == pytest.approx(2.2, abs=1e-9)
    np.testing.assert_allclose(props.inertia_kgm2, [[1.68, 0, 0.09], [0, 0.80, 0], [0.09, 0, 0.32]], atol=2e-4)
    np.testing.assert_allclose(props.r_canopy_from_cg_m, [0, 0, -1.2], atol=1e-3)
    np.testing.assert_allclose(props.r_payload_from_cg_m, [0, 0, 0.1], atol=1e-3)


@pytest.mark.parametrize("change, key", [
    (lambda raw: raw["geometry"].pop("area_m2"), "geometry.area_m2"),
    (lambda raw: raw["geometry"].update(area_m2=-3.0), "geometry.area_m2"),
    (lambda raw: raw["mass"].update(canopy_mass_kg=-1.0), "mass.canopy_mass_kg"),
    (lambda raw: raw["mass"].update(canopy_inertia_kgm2=[[1, 0, 0], [0, -2, 0], [0, 0, 1]]),
     "mass.canopy_inertia_kgm2"),
    (lambda raw: raw["stall"].update(alpha_stall_drop_full_brake_rad=0.4), "stall"),
    (lambda raw: raw["aerodynamics"].update(coefficient_source="cfd"), "aerodynamics.coefficient_source"),
    (lambda raw: raw["mass"].update(apparent_mass_sea_level_kg=[1.0, 1.0, 30.0]), "apparent_inertia_sea_level_kgm2"),
    (lambda raw: raw["controls"].update(toggle_lag_s=-1.0), "controls.toggle_lag_s"),
    (lambda raw: raw["geometry"].update(rigging_angle_deg=5.0), "geometry.rigging_angle_deg"),
    (lambda raw: raw["geometry"].update(rigging_angle_rad=-6.0), "geometry.rigging_angle_rad"),
    (lambda raw: raw["aerodynamics"].update(Cm_q=1.49), "aerodynamics.Cm_q"),
    (lambda raw: raw["aerodynamics"].update(CY_beta=0.23), "aerodynamics.CY_beta"),
    (lambda raw: raw["aerodynamics"].update(CL0="0.2 per rad"), "aerodynamics.CL0"),
    (lambda raw: raw["aerodynamics"].update(CD0=float("nan")), "aerodynamics.CD0"),
    (lambda raw: raw["mass"].update(canopy_inertia_kgm2=[[1, 0], [0, 1]]), "mass.canopy_inertia_kgm2"),
    (lambda raw: raw["mass"].update(canopy_centre_from_payload_m=[0, 0]), "mass.canopy_centre_from_payload_m"),
    (lambda raw: raw.pop("stall"), "stall"),
    (lambda raw: raw["controls"].update(brake_mapping="average"), "controls.brake_mapping"),
    (lambda raw: raw["assumptions"].update({"geometry.wingspan": "x"}), "geometry.wingspan"),
])
def test_invalid_canopy_is_rejected_naming_the_key(change, key):
    with pytest.raises(CanopyFileError, match=key.replace(".", r"\.")):
        parse_canopy(edited(change), "bad.yaml")


def test_broken_yaml_and_missing_file_give_clear_errors(tmp_path):
    with pytest.raises(CanopyFileError, match="not valid YAML"):
        parse_canopy("geometry: [unclosed", "broken.yaml")
    with pytest.raises(CanopyFileError, match="cannot read"):
        load_canopy(tmp_path / "absent.yaml")
