"""The equations (model/__init__.py lists the rooms)."""
