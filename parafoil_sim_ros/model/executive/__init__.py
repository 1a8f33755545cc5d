"""What steps a run (model/__init__.py lists the rooms)."""
