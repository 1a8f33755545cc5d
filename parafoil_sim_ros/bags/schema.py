"""ros2msg schema text: a message's .msg definition followed by every dependency's, as rosbag2 writes it."""
import functools
import importlib
import json
import re
import sys
from pathlib import Path

SEPARATOR = "=" * 80
PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
              "int64", "uint64", "string", "wstring"}
FIELD = re.compile(r"^\s*([A-Za-z][\w/]*)(\[[^\]]*\])?\s+\w+")


def type_name(msg_class):
    """'geometry_msgs/msg/PoseStamped' of a generated message class."""
    package = msg_class.__module__.split(".")[0]
    return f"{package}/msg/{msg_class.__name__}"


def message_class(name):
    """The generated class of 'pkg/msg/Type' (or 'pkg/Type')."""
    package, *_, type_ = name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), type_)


def _share_dir(package):
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(package))
    except Exception:  # noqa: BLE001 - the PyPI wheels install share/ under the venv prefix
        return Path(sys.prefix) / "share" / package


@functools.lru_cache(maxsize=None)
def type_hash(name):
    """RIHS01 type hash of 'pkg/msg/Type' (REP-2011), from the type description the package
    installs beside its .msg file; '' where none is installed (older distributions)."""
    package, *_, type_ = name.split("/")
    try:
        description = json.loads((_share_dir(package) / "msg" / f"{type_}.json").read_text())
    except (OSError, ValueError):
        return ""
    return description["type_hashes"][0]["hash_string"]


@functools.lru_cache(maxsize=None)
def msg_text(package, type_):
    path = _share_dir(package) / "msg" / f"{type_}.msg"
    return path.read_text()


def _dependencies(package, text):
    """(package, type) of each non-primitive field of a .msg text, in order (constants skipped)."""
    for line in text.splitlines():
        line = line.split("#", 1)[0]
        match = FIELD.match(line)
        if match is None or "=" in line:  # blank, comment, or a constant "TYPE NAME=VALUE"
            continue
        field_type = match.group(1)
        if field_type in PRIMITIVES:
            continue
        if field_type == "Header":
            yield "std_msgs", "Header"
        elif "/" in field_type:
            yield field_type.split("/")[0], field_type.split("/")[-1]
        else:
            yield package, field_type


@functools.lru_cache(maxsize=None)
def schema_text(name):
    """Full ros2msg definition of 'pkg/msg/Type'."""
    package, *_, type_ = name.split("/")
    top = msg_text(package, type_)
    seen, order = set(), []

    def visit(pkg, typ):
        for dep in _dependencies(pkg, msg_text(pkg, typ)):
            if dep not in seen:
                seen.add(dep)
                order.append(dep)
                visit(*dep)
    visit(package, type_)
    parts = [top.rstrip("\n")]
    for pkg, typ in order:
        parts.append(f"{SEPARATOR}\nMSG: {pkg}/{typ}\n{msg_text(pkg, typ).rstrip(chr(10))}")
    return "\n".join(parts) + "\n"
