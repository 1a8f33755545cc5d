"""Packed layouts: the flat arrays of floats the compiled code carries from step to step or writes a
step at a time (the state x, a step's row, what the wing carries to its next step, an opening's
state, the REP-103 table of the outputs), each declared once as its fields in order, with their width,
unit and frame. Every index and slice the code uses is derived from a declaration (numba takes a
module's int and slice constants as compile-time constants), so adding a field is one line in its
layout, and a field's unit and frame are read where it is declared.
"""
from typing import NamedTuple


class Field(NamedTuple):
    name: str
    width: int
    unit: str       # SI, "-" for a ratio or a flag
    frame: str = ""  # NED, FRD, ENU, FLU for a vector; empty for a scalar
    meaning: str = ""


class Layout:
    """Fields packed in order: ``layout[name]`` is a field's index in the array (width 1) or its slice."""

    def __init__(self, *fields):
        self.fields = fields
        self._at, offset = {}, 0
        for field in fields:
            if field.name in self._at:
                raise ValueError(f"field {field.name!r} is declared twice")
            self._at[field.name] = offset
            offset += field.width
        self.width = offset

    def __getitem__(self, name):
        field = self.field(name)
        at = self._at[name]
        return at if field.width == 1 else slice(at, at + field.width)

    def field(self, name):
        return next(f for f in self.fields if f.name == name)

    def span(self, first, last):
        """The slice from field first to field last, both included."""
        return slice(self._at[first], self._at[last] + self.field(last).width)

    def names(self):
        return [field.name for field in self.fields]
