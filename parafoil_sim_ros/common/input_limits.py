"""What any file or text a user hands the tools may be: bounded in size, nesting and YAML alias
expansion, so that no input can make a reader hang, exhaust memory or end in a traceback.

A canopy, scenario or sweep file is a few kilobytes. PyYAML builds an alias once and shares it, so a
"billion laughs" document (nine anchors of nine aliases each, 484 bytes) loads as a small graph
whose expansion, walked by a validator or printed in an error message, is 9^9 values; and it
composes nested collections recursively, so 10,000 opening brackets end in RecursionError. The
loader here refuses both before anything walks the document. Error messages quote the offending
value through ``excerpt``, never whole.
"""
import json
import os
import stat

import yaml

MAX_FILE_BYTES = 1 << 20       # a canopy or scenario file is about 3 kB, a sweep under 1 kB
MAX_YAML_DEPTH = 32            # YAML and JSON; the deepest shipped file nests 4 levels
MAX_YAML_VALUES = 100_000      # scalars and collections with every alias expanded
EXCERPT_CHARS = 60


class InputTooLarge(ValueError):
    """An input beyond these limits; the message says which and by how much."""


def excerpt(value, limit=EXCERPT_CHARS):
    """repr(value), cut to about `limit` characters with the length said: error messages quote
    what was wrong without printing a whole hostile value."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def open_regular(path, max_bytes):
    """A binary stream of a regular file of at most max_bytes, for a reader that streams it. Raises
    OSError (as open does) or InputTooLarge, a device or pipe refused before it is read."""
    stream = open(path, "rb", opener=lambda name, flags: os.open(name, flags | os.O_NONBLOCK))
    info = os.fstat(stream.fileno())
    if not stat.S_ISREG(info.st_mode) or info.st_size > max_bytes:
        stream.close()
        raise InputTooLarge("not a regular file" if not stat.S_ISREG(info.st_mode)
                            else f"larger than {max_bytes} bytes")
    return stream


def read_text(path):
    """The UTF-8 text of a regular file of at most MAX_FILE_BYTES. Raises OSError (as open does),
    InputTooLarge, or UnicodeDecodeError; a device or pipe (/dev/zero, a FIFO) is refused before it is
    read, since reading it may never end."""
    with open_regular(path, MAX_FILE_BYTES) as stream:
        data = stream.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:  # it grew since
        raise InputTooLarge(f"larger than {MAX_FILE_BYTES} bytes")
    return data.decode("utf-8")


class _BoundedLoader(yaml.SafeLoader):
    """PyYAML's safe loader with the nesting bounded while it composes."""

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {MAX_YAML_DEPTH} levels",
                                                  self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def _expanded_values(node, sizes, open_nodes):
    """How many values node stands for with every alias expanded (sizes: memo by id; a node
    that contains itself, `&a [*a]`, expands without end)."""
    key = id(node)
    if key in sizes:
        return sizes[key]
    if key in open_nodes:
        return MAX_YAML_VALUES + 1
    open_nodes.add(key)
    total = 1
    if isinstance(node, yaml.SequenceNode):
        children = node.value
    elif isinstance(node, yaml.MappingNode):
        children = [part for pair in node.value for part in pair]
    else:
        children = []
    for child in children:
        total += _expanded_values(child, sizes, open_nodes)
        if total > MAX_YAML_VALUES:
            break
    open_nodes.discard(key)
    sizes[key] = total
    return total


def load_yaml(text):
    """yaml.safe_load of text within these limits. Raises yaml.YAMLError for bad YAML (its
    message quotes the line, as PyYAML does) and InputTooLarge for text beyond the limits."""
    if len(text) > MAX_FILE_BYTES:
        raise InputTooLarge(f"YAML text larger than {MAX_FILE_BYTES} bytes")
    loader = _BoundedLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        if _expanded_values(node, {}, set()) > MAX_YAML_VALUES:
            raise InputTooLarge(f"the YAML expands to more than {MAX_YAML_VALUES} values (anchors and aliases "
                                "repeated within each other)")
        return loader.construct_document(node)
    finally:
        loader.dispose()


def yaml_error_text(error):
    """A YAMLError as one line: what is wrong and where (PyYAML's own text adds the line's snippet
    over several lines)."""
    if isinstance(error, yaml.MarkedYAMLError):
        where = error.problem_mark or error.context_mark
        what = "; ".join(part for part in (error.context, error.problem) if part)
        return f"{what} (line {where.line + 1}, column {where.column + 1})" if where else what
    return " ".join(str(error).split())


def load_json(text):
    """json.loads of text within MAX_FILE_BYTES and MAX_YAML_DEPTH; InputTooLarge beyond them,
    ValueError for text that is not JSON (Python's parser recurses: 100,000 brackets would end in
    RecursionError)."""
    check_json_size(text)
    return json.loads(text)


def check_json_size(text):
    """InputTooLarge if JSON text is beyond MAX_FILE_BYTES or nested deeper than MAX_YAML_DEPTH, for a
    reader that parses it itself."""
    if len(text) > MAX_FILE_BYTES:
        raise InputTooLarge(f"JSON text larger than {MAX_FILE_BYTES} bytes")
    depth = deepest = 0
    in_string = escaped = False
    for char in text:  # brackets outside strings: the nesting json.loads would recurse into
        if in_string:
            escaped, in_string = (False, True) if escaped else (char == "\\", char != '"')
        elif char == '"':
            in_string = True
        elif char in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif char in "]}":
            depth -= 1
    if deepest > MAX_YAML_DEPTH:
        raise InputTooLarge(f"JSON nested deeper than {MAX_YAML_DEPTH} levels")
