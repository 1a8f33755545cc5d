"""Values as every standard reader reads them: Python numbers, not numpy's, and JSON without NaN.

numpy 2 prints a numpy scalar as ``np.float64(152.2)``, which a CSV written with repr() then holds
as text; and Python's json writes NaN and Infinity, which are not JSON (RFC 8259) and
which strict readers (a browser's JSON.parse, jq) refuse. Every file a tool writes passes its
numbers through here.
"""
import json
import math

import numpy as np


def python_values(value):
    """value with numpy scalars and arrays as Python numbers and lists, recursively; a non-finite
    float becomes None (JSON's null: "no value")."""
    if isinstance(value, dict):
        return {key: python_values(item) for key, item in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [python_values(item) for item in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_text(value, **options):
    """Standard JSON of value (json.dumps of python_values(value), NaN refused)."""
    return json.dumps(python_values(value), allow_nan=False, **options)


def csv_cell(value):
    """A CSV cell: a float as its shortest exact decimal (repr of a Python float), '' for no value."""
    value = python_values(value)
    if value is None:
        return ""
    return repr(value) if isinstance(value, float) else value
