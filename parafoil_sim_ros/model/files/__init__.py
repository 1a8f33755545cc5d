"""Canopy and scenario files: their schema, checks and what they build for the physics (model/__init__.py)."""
