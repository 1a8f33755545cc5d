"""An MCAP file read record by record, without trusting its summary: what recovery and the readers
of a damaged or unfinished bag fall back on (the MCAP specification's records and chunks)."""
import io
from dataclasses import dataclass
from pathlib import Path

from mcap.records import Chunk
from mcap.stream_reader import StreamReader, breakup_chunk

MAGIC = b"\x89MCAP0\r\n"
OPCODES = range(0x01, 0x10)  # Header .. DataEnd (the MCAP specification's record types)
CHUNK_OPCODE = 0x06


@dataclass
class RecordScan:
    """What a record-by-record read of an MCAP file found."""

    records: list
    complete: bool = True        # the file ended with its footer and magic
    lost_chunks: int = 0         # chunks whose compression or CRC failed, or whose framing was broken
    lost_bytes: int = 0
    lost_inside: int = 0         # damaged records with intact ones after them (not only a cut end)


def _parse_record(data):
    """The records of one top-level record's bytes: a chunk opened and its CRC checked."""
    records = StreamReader(io.BytesIO(data), skip_magic=True, emit_chunks=True).records
    record = next(records)  # one record; reading on would hit the end of these bytes (EndOfFile)
    return breakup_chunk(record, validate_crc=True) if isinstance(record, Chunk) else [record]


def _next_chunk(data, start):
    """The offset of the next chunk after start that parses with a good CRC, or None."""
    position = data.find(bytes([CHUNK_OPCODE]), start)
    while position != -1:
        if position + 9 <= len(data):
            end = position + 9 + int.from_bytes(data[position + 1:position + 9], "little")
            if end <= len(data):
                try:
                    _parse_record(data[position:end])
                    return position
                except Exception:  # noqa: BLE001 - not a chunk after all: keep looking
                    pass
        position = data.find(bytes([CHUNK_OPCODE]), position + 1)
    return None


def read_records(path):
    """Every intact record of an MCAP file in file order, as a RecordScan. A chunk that does not
    decompress or fails its CRC is skipped and the reading goes on after it (by its length, or at
    the next chunk that parses when its framing is damaged); a truncated file ends quietly."""
    data = Path(path).read_bytes()
    if not data.startswith(MAGIC):
        raise ValueError(f"{path}: not an MCAP file (no MCAP magic at its start)")
    scan = RecordScan([])
    position = len(MAGIC)
    while position < len(data):
        if data[position:] == MAGIC:
            return scan  # the closing magic after the footer
        end = position + 9 + int.from_bytes(data[position + 1:position + 9], "little")
        framed = position + 9 <= len(data) and data[position] in OPCODES and end <= len(data)
        try:
            if not framed:
                raise ValueError("broken framing")
            scan.records.extend(_parse_record(data[position:end]))
            position = end
            continue
        except Exception:  # noqa: BLE001 - any damage of one record: count it and read on
            resume = end if framed else _next_chunk(data, position + 1)
        scan.lost_chunks += int(data[position] == CHUNK_OPCODE)
        if resume is None:  # nothing readable after here: a crash cut the file short, or its end is damaged
            scan.lost_bytes += len(data) - position
            scan.complete = False
            return scan
        scan.lost_bytes += resume - position
        scan.lost_inside += 1
        position = resume
    scan.complete = False  # no closing magic
    return scan
