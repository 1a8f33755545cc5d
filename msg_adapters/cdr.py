"""Each message's CDR bytes, encoded once for DDS, the bag and the live view; and the exact CDR
length of a message, to cut what rclpy's serializer reports beyond it.

rmw_fastrtps_cpp 9.3.3 (Kilted) serializes rcl_interfaces/ParameterValue with 8 bytes more than its
content (an uninitialised tail after the last, empty, sequence), and the rosbags reader refuses such
a message ("CDR message size mismatch"), and with it the whole bag read. ``to_cdr`` trims those
message types to the length computed here: plain CDR (XCDR1, little endian), alignment counted
from the end of the 4-byte encapsulation header, no element alignment for empty sequences
(Fast CDR's rule, eProsima/Fast-CDR PR #6).
"""
import re

from rcl_interfaces.msg import ParameterEvent
from rclpy.serialization import serialize_message

HEADER_BYTES = 4
PRIMITIVE_BYTES = {"boolean": 1, "octet": 1, "char": 1, "uint8": 1, "int8": 1, "int16": 2, "uint16": 2,
                   "int32": 4, "uint32": 4, "float": 4, "int64": 8, "uint64": 8, "double": 8}
# Types rclpy serializes with bytes beyond their content: trimmed, so every reader reads them.
OVERSIZED_TYPES = (ParameterEvent,)
SEQUENCE = re.compile(r"^sequence<([^,>]+)(?:, \d+)?>$")
ARRAY = re.compile(r"^(.+)\[(\d+)\]$")


def _align(offset, size):
    return offset + (-offset) % size


def _value(type_name, value, offset):
    if type_name in PRIMITIVE_BYTES:
        size = PRIMITIVE_BYTES[type_name]
        return _align(offset, size) + size
    if type_name in ("string", "wstring") or type_name.startswith("string<"):
        return _align(offset, 4) + 4 + len(value.encode()) + 1
    if (match := SEQUENCE.match(type_name)) is not None:
        offset = _align(offset, 4) + 4
        return _elements(match.group(1), value, offset)
    if (match := ARRAY.match(type_name)) is not None:
        return _elements(match.group(1), value, offset)
    return _message(value, offset)


def _elements(type_name, values, offset):
    if len(values) and type_name in PRIMITIVE_BYTES:
        size = PRIMITIVE_BYTES[type_name]
        return _align(offset, size) + size * len(values)
    for value in values:
        offset = _value(type_name, value, offset)
    return offset


def _message(msg, offset):
    for name, type_name in msg.get_fields_and_field_types().items():
        offset = _value(type_name, getattr(msg, name), offset)
    return offset


def cdr_length(msg):
    """Bytes of msg's CDR serialization, header included."""
    return HEADER_BYTES + _message(msg, 0)


def to_cdr(msg):
    """msg as CDR bytes (header included), exactly as long as its content."""
    data = serialize_message(msg)
    return data[:cdr_length(msg)] if type(msg) in OVERSIZED_TYPES else data
