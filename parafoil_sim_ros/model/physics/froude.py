"""Froude scaling of a canopy file: a full-scale counterpart of a wind-tunnel model, or back.

Two geometrically similar bodies fly similar trajectories in the same gravity and air when their
Froude numbers V^2 / (g L) are equal and their densities relative to the air are the same (DLR's
airdrop process chain, seed 003, eqs. 1-3: v_M = sqrt(M) v_O, t_M = sqrt(M) t_O,
(rho_M / rho_O) S^3 = m_M / m_O). For a body scaled by the length ratio M in the same air that
means lengths x M, areas x M^2, volumes and masses x M^3, inertias x M^5, times x sqrt(M), rates and
frequencies / sqrt(M), and every coefficient and angle unchanged. A canopy file names its unit in
every key, so the scaling follows the key's suffix. A file that says

    froude: {model: dlr_cargo_drogue.yaml, length_ratio: 16}

is the file ``model`` (relative to it) scaled by ``length_ratio``; its own name, description and
sources replace the model's, and the result is kept as a complete canopy file (its source text),
so a recording of it reproduces without the model file.
"""
import yaml

# (key suffix, power of the length ratio), longest suffix first so that _kgm2 is not read as _m2.
SCALING_BY_SUFFIX = (("_kgm2", 5.0), ("_kg", 3.0), ("_m3", 3.0), ("_m2", 2.0), ("_per_s", -0.5), ("_m", 1.0),
                     ("_s", 0.5))
# Keys of the scaled file that are its own, not the model's.
OWN_KEYS = ("name", "description", "sources")


def length_power(key):
    """The power of the length ratio a value of this key scales by (0: dimensionless)."""
    return next((power for suffix, power in SCALING_BY_SUFFIX if key.endswith(suffix)), 0.0)


def scaled(value, power, length_ratio):
    """A number, or nested lists of numbers, times length_ratio ** power."""
    if isinstance(value, list):
        return [scaled(v, power, length_ratio) for v in value]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    return value * length_ratio ** power


def froude_scaled(model, length_ratio):
    """The canopy-file mapping `model` scaled by length_ratio (module docstring)."""
    out = {}
    for key, value in model.items():
        if isinstance(value, dict) and key != "assumptions":
            out[key] = {k: scaled(v, length_power(k), length_ratio) for k, v in value.items()}
        else:
            out[key] = value
    return out


def expand(raw, read_model):
    """The canopy mapping of a file with a ``froude`` key, and its complete YAML text.

    read_model(name) returns the model file's mapping; raises ValueError naming what is wrong.
    """
    spec = raw["froude"]
    if not isinstance(spec, dict) or set(spec) != {"model", "length_ratio"}:
        raise ValueError("froude: must be {model: FILE, length_ratio: M}")
    ratio = spec["length_ratio"]
    if isinstance(ratio, bool) or not isinstance(ratio, (int, float)) or not 0.0 < ratio < 1e4:
        raise ValueError(f"froude.length_ratio: must be a number in (0, 1e4), got {ratio!r}")
    unknown = set(raw) - {"froude", *OWN_KEYS}
    if unknown:
        raise ValueError(f"a froude-scaled file holds only froude, {', '.join(OWN_KEYS)}; "
                         f"unknown key {sorted(unknown)[0]}")
    model = read_model(spec["model"])
    if "froude" in model:
        raise ValueError("froude.model: must be a canopy file itself, not another scaled one")
    mapping = froude_scaled(model, float(ratio))
    mapping.update({key: raw[key] for key in OWN_KEYS if key in raw})
    note = f"Froude-scaled by length ratio {ratio:g} from {spec['model']} (froude.py)"
    text = f"# {note}\n" + yaml.safe_dump(mapping, sort_keys=False)
    return mapping, text
