"""Shared fixtures: repository paths and the two shipped canopies."""
from pathlib import Path

import pytest

from parafoil_sim_ros.model.canopy import load_canopy

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config"


@pytest.fixture(scope="session")
def ra1():
    return load_canopy(CONFIG / "canopies" / "ra1.yaml")


@pytest.fixture(scope="session")
def research_2kg():
    return load_canopy(CONFIG / "canopies" / "research_2kg.yaml")
