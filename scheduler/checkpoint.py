"""Append-only, crash-safe checkpoints of a batch (the paths of a solve, for example).

A checkpoint file is a magic line followed by records, each framed as a 4-byte big-endian
length, a 4-byte CRC-32 and that many bytes of msgpack.  The first record names the plan (its
digest: system, seed, options) and the number of items; every further record holds the result
columns of one finished task and the items they belong to, written and ``fsync``-ed as the task
arrives.  A run killed while writing
leaves at most one torn record at the end: it is recognised (short or failing its CRC) and cut
off when the run resumes.  Anything else that does not read back — a wrong magic, a corrupt
record before the end, a plan other than the current one — is refused and the file left as it is.
"""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

import msgpack

from aspect_dist.continuation.execution import unpack_columns
from aspect_dist.continuation.plain import pack_array, unpack_array
from aspect_dist.errors import InvalidInputError

MAGIC = b"aspect-dist checkpoint 2\n"
FRAME = struct.Struct(">II")


class CheckpointError(InvalidInputError):
    """A checkpoint file cannot be used for this solve (corrupt, or written for another one)."""


def _records(data: bytes, path: Path):
    """Yield ``(record, end offset)``; stops before a torn final record."""
    offset = len(MAGIC)
    while offset < len(data):
        if offset + FRAME.size > len(data):
            return                                   # torn frame header at the end
        length, crc = FRAME.unpack_from(data, offset)
        start, end = offset + FRAME.size, offset + FRAME.size + length
        if end > len(data):
            return                                   # torn payload at the end
        body = data[start:end]
        if zlib.crc32(body) != crc:
            if end == len(data):
                return                               # torn last record
            raise CheckpointError(f"checkpoint: {path} is corrupt (bad record at byte {offset})")
        try:
            yield msgpack.unpackb(body), end
        except (ValueError, msgpack.UnpackException) as exc:
            raise CheckpointError(f"checkpoint: {path} is corrupt (unreadable record at byte {offset})") from exc
        offset = end


class Checkpoint:
    """The results recorded so far for one batch, and an appender for new ones.

    Constructing it only reads and validates the file; :meth:`open` (on the one process that
    schedules) creates it or prepares it for appending.

    Args:
        path: the checkpoint file (created by :meth:`open` if missing or empty).
        digest: the plan's digest; a file written for another plan is refused.
        n_items: the batch's number of items.

    Attributes:
        parts: ``(item indices, result columns)`` of every task recorded.

    Raises:
        CheckpointError: the file is not a checkpoint, is corrupt, or belongs to another solve.
    """

    def __init__(self, path, digest: str, n_items: int):
        self.path = Path(path)
        self.parts: list = []
        self._header = {"format": "aspect-dist checkpoint", "plan": digest, "paths": int(n_items)}
        self._valid_end = None       # where appending resumes; None: a new file
        self._file = None
        header = self._header
        try:
            data = self.path.read_bytes() if self.path.exists() else b""
        except OSError as exc:
            raise CheckpointError(f"checkpoint: cannot read {self.path} ({exc.strerror})") from None
        if not data:
            return
        if not data.startswith(MAGIC):
            raise CheckpointError(f"checkpoint: {self.path} is not an aspect-dist checkpoint")
        valid_end = len(MAGIC)
        records = _records(data, self.path)
        first = next(records, None)
        if first is None:
            raise CheckpointError(f"checkpoint: {self.path} is corrupt (no header record)")
        found, valid_end = first
        if not isinstance(found, dict) or found.get("format") != header["format"]:
            raise CheckpointError(f"checkpoint: {self.path} is corrupt (bad header record)")
        if found.get("plan") != digest or found.get("paths") != header["paths"]:
            raise CheckpointError(f"checkpoint: {self.path} was written for a different system, seed or "
                                  "options; use another file or remove it")
        for record, valid_end in records:
            try:
                self.parts.append((unpack_array(record["items"]), unpack_columns(record["columns"])))
            except (KeyError, TypeError, ValueError):
                raise CheckpointError(f"checkpoint: {self.path} is corrupt (malformed record)") from None
        self._valid_end = valid_end

    def open(self) -> None:
        """Create the file, or cut off a torn last record and append after the valid ones."""
        try:
            if self._valid_end is None:
                self._file = open(self.path, "wb")
                self._file.write(MAGIC)
                self._append(self._header)
            else:
                self._file = open(self.path, "r+b")
                self._file.truncate(self._valid_end)      # a torn record left by a killed run
                self._file.seek(self._valid_end)
        except OSError as exc:
            raise CheckpointError(f"checkpoint: cannot write {self.path} ({exc.strerror})") from None

    def _append(self, record: dict) -> None:
        body = msgpack.packb(record)
        self._file.write(FRAME.pack(len(body), zlib.crc32(body)) + body)
        self._file.flush()
        os.fsync(self._file.fileno())

    def add(self, indices, packed: dict) -> None:
        """Record the result columns of one finished task (durably, before returning):
        ``packed`` as the task returned them, for the items ``indices``."""
        self._append({"items": pack_array(indices), "columns": packed})

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
