"""An MCAP file read record by record, without trusting its summary: what recovery and the readers
of a damaged or unfinished bag fall back on (the MCAP specification's records and chunks)."""
import contextlib
import io
import os
from dataclasses import dataclass

from mcap.records import Chunk
from mcap.stream_reader import StreamReader, breakup_chunk

MAGIC = b"\x89MCAP0\r\n"
OPCODES = range(0x01, 0x10)  # Header .. DataEnd (the MCAP specification's record types)
CHUNK_OPCODE = 0x06
FIND_WINDOW_BYTES = 1 << 20  # how much of the file a search for the next chunk reads at once


@dataclass
class RecordScan:
    """What a record-by-record read of an MCAP file found."""

    records: list
    complete: bool = True        # the file ended with its footer and magic
    lost_chunks: int = 0         # chunks whose compression or CRC failed, or whose framing was broken
    lost_bytes: int = 0          # bytes passed over: damaged records, and what a false length claimed
    lost_inside: int = 0         # damaged records with intact ones after them (not only a cut end)


def _parse_record(data):
    """The records of one top-level record's bytes: a chunk opened and its CRC checked."""
    records = StreamReader(io.BytesIO(data), skip_magic=True, emit_chunks=True).records
    record = next(records)  # one record; reading on would hit the end of these bytes (EndOfFile)
    return breakup_chunk(record, validate_crc=True) if isinstance(record, Chunk) else [record]


def _chunk_end(data, position):
    """Where a chunk at position ends by its own fields (the specification's Chunk: start and end
    times, uncompressed size, CRC, the compression's name, then the records' length and bytes), or None
    if they run past the file. A chunk's record length can lie while its fields stay intact."""
    fields = position + 9 + 8 + 8 + 8 + 4
    if fields + 4 > len(data):
        return None
    records_at = fields + 4 + int.from_bytes(data[fields:fields + 4], "little")
    if records_at + 8 > len(data):
        return None
    end = records_at + 8 + int.from_bytes(data[records_at:records_at + 8], "little")
    return end if end <= len(data) else None


def _starts_record(data, position):
    """Whether a record plausibly starts at position: a known opcode and a length inside the file (a
    chunk's matching where its own fields end), or the closing magic."""
    if len(data) - position == len(MAGIC):
        return data[position:] == MAGIC
    if position + 9 > len(data) or data[position] not in OPCODES:
        return False
    end = position + 9 + int.from_bytes(data[position + 1:position + 9], "little")
    return end <= len(data) and (data[position] != CHUNK_OPCODE or _chunk_end(data, position) == end)


def _next_chunk(data, start):
    """The offset of the next chunk after start that parses with a good CRC, or None."""
    position = data.find(bytes([CHUNK_OPCODE]), start)
    while position != -1:
        end = _chunk_end(data, position)
        if end is not None:
            try:
                _parse_record(data[position:end])
                return position
            except Exception:  # noqa: BLE001 - not a chunk after all: keep looking
                pass
        position = data.find(bytes([CHUNK_OPCODE]), position + 1)
    return None


def read_records(path):
    """Every intact record of an MCAP file in file order, as a RecordScan (scan_records, collected)."""
    with scan_records(path) as (scan, records):
        scan.records = list(records)
    return scan


@contextlib.contextmanager
def scan_records(path):
    """(RecordScan, an iterator of the file's intact records in file order): its counts fill as the
    iterator runs and are whole when it ends; scan.records stays empty, so a consumer that streams
    (recovery) holds one chunk at a time. A chunk that does not decompress or fails its CRC is skipped
    and the reading goes on after it (by its length when a record starts there, else at the next chunk
    that parses); a chunk whose length field claims more than its own fields hold is read to their end
    and the reading goes on from there, so a false length never hides the chunks after it; a
    truncated file ends quietly.

    The file is read by offset, a record at a time, and each byte is looked at once: the time a scan
    takes grows linearly with the file and its memory with its largest record (docs/reliability.md
    gives the figures)."""
    with open(path, "rb") as stream:
        data = _FileBytes(stream.fileno())
        if data[:len(MAGIC)] != MAGIC:
            raise ValueError(f"{path}: not an MCAP file (no MCAP magic at its start)")
        scan = RecordScan([])
        yield scan, _records(data, scan)


class _FileBytes:
    """An open file's bytes as the scan reads them (a length, a byte, a slice, a search), each read
    from the file when asked (os.pread), so the scan holds a record at a time, never the file."""

    def __init__(self, fd):
        self.fd, self.size = fd, os.fstat(fd).st_size

    def __len__(self):
        return self.size

    def __getitem__(self, key):
        if isinstance(key, slice):
            start, stop = key.start or 0, self.size if key.stop is None else min(key.stop, self.size)
            return os.pread(self.fd, max(0, stop - start), start)
        return os.pread(self.fd, 1, key)[0]

    def find(self, needle, start):
        """The offset of the first byte equal to needle (one byte) from start on, or -1."""
        while start < self.size:
            window = os.pread(self.fd, FIND_WINDOW_BYTES, start)
            if (at := window.find(needle)) != -1:
                return start + at
            start += len(window)
        return -1


def _records(data, scan):
    position, size = len(MAGIC), len(data)
    while position < size:
        if size - position == len(MAGIC) and data[position:] == MAGIC:
            return  # the closing magic after the footer
        opcode = data[position]
        end = position + 9 + int.from_bytes(data[position + 1:position + 9], "little")
        framed = position + 9 <= size and opcode in OPCODES and end <= size
        own_end = _chunk_end(data, position) if framed and opcode == CHUNK_OPCODE else None
        if own_end is not None and own_end < end:  # a length claiming more than the chunk holds
            scan.lost_inside += 1  # the file is damaged, though nothing in it is lost: read on from its own end
            end = own_end
            record = bytes([opcode]) + (end - position - 9).to_bytes(8, "little") + data[position + 9:end]
        else:
            record = data[position:end] if framed else b""
        try:
            if not framed:
                raise ValueError("broken framing")
            parsed = _parse_record(record)
        except Exception:  # noqa: BLE001 - any damage of one record: count it and read on
            # by its length when a record starts there, else at the next chunk: a damaged length misleads
            resume = end if framed and _starts_record(data, end) else _next_chunk(data, position + 1)
        else:
            yield from parsed
            position = end
            continue
        scan.lost_chunks += int(opcode == CHUNK_OPCODE)
        if resume is None:  # nothing readable after here: a crash cut the file short, or its end is damaged
            scan.lost_bytes += size - position
            scan.complete = False
            return
        scan.lost_bytes += resume - position
        scan.lost_inside += 1
        position = resume
    scan.complete = False  # no closing magic
