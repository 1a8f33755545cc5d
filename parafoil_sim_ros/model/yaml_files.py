"""Reading the model's YAML files (canopies, scenarios) with errors that name the file and key.

Each caller passes its own error class, so a canopy problem is a CanopyFileError and a scenario
problem a ScenarioFileError, with one wording for both.
"""
import math
from pathlib import Path

import yaml


def read_text(path, what, error_cls):
    """The text of file `path`, or error_cls("PATH: cannot read WHAT: reason")."""
    try:
        return Path(path).read_text()
    except OSError as error:
        raise error_cls(f"{path}: cannot read {what}: {error.strerror}") from None


def yaml_mapping(text, path, error_cls):
    """The top-level mapping of YAML text, or error_cls naming what is wrong."""
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise error_cls(f"{path}: not valid YAML: {error}") from None
    if not isinstance(raw, dict):
        raise error_cls(f"{path}: top level must be a mapping")
    return raw


def finite_number(path, key, value, error_cls, low=-math.inf, high=math.inf):
    """value as a float in [low, high], or error_cls naming the key (booleans are not numbers)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise error_cls(f"{path}: {key} must be a finite number, got {value!r}")
    if not low <= value <= high:
        raise error_cls(f"{path}: {key} must be in [{low}, {high}], got {value!r}")
    return float(value)
