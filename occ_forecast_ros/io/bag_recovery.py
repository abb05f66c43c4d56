"""
What survives of a bag cut short or damaged: read it record by record, say what was lost.

A recorder killed or a robot losing power leaves an MCAP without its summary and footer
(rosbags' reader needs both), or a sqlite3 ``.db3`` cut part-way (sqlite then calls the
whole file malformed). io/bags.BagReader opens such a bag through ``open_recovered``,
which returns a ``RecoveredBag``: the reading API of rosbags' AnyReader that BagReader
uses (``topics``, ``connections``, ``duration``, ``messages``, ``deserialize``), over the
messages that can still be read, and a ``BagDamage`` saying what was lost.

MCAP: the records are walked from the start (Header, Schema, Channel, Message, Chunk,
MessageIndex, DataEnd, the summary, Footer), each one whole before it is used. A chunk
that cannot be read (its zstd or lz4 data corrupt, a CRC mismatch, records inside it that
do not fit, contents that disagree with the chunk's message index) is skipped and
reported, and reading goes on at the next record, which the chunk record's length
locates; a record whose length makes no sense (over 4 GiB and past the end of the file,
or an opcode no MCAP writer uses) breaks the framing, and reading stops there. The
file's end inside a record is a truncation: every record before it is kept. Messages
come per topic in log-time order, chunks merged the way rosbags merges them (log time, then the
chunk's place in the file). The ``mcap`` package parses each record and decompresses the
chunks; the record framing with byte offsets, the exact reads and the checks are
written here, since its StreamReader stops at the first error without saying where and
reads records short without noticing.

sqlite3: the topics and messages tables are read with the standard library's sqlite3,
told to accept a file shorter than its header says (``PRAGMA writable_schema``), row by
row in id order; where a damaged page stops the scan, reading resumes at the next rows
that can be reached, and each message's data is read once to know it is whole.

Messages are deserialized as rosbags' AnyReader does: with the definitions the bag
carries, else (definitions lost with a damaged chunk, or a .db3 without them) with
io/pointcloud2.jazzy_typestore()'s.
"""
from __future__ import annotations

import heapq
import io
import sqlite3
import struct
from collections import OrderedDict
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable, Iterator, Sequence

from mcap.data_stream import ReadDataStream
from mcap.exceptions import EndOfFile, McapError
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, DataEnd, Footer, Header, Message, MessageIndex, Schema,
                          Statistics)
from mcap.stream_reader import get_chunk_data_stream
from rosbags.interfaces import (Connection, ConnectionExtRosbag2, MessageDefinition,
                                MessageDefinitionFormat, TopicInfo)
from rosbags.typesys import Stores, TypesysError, get_types_from_idl, get_types_from_msg, \
    get_typestore

from ..errors import OccForecastError
from .pointcloud2 import jazzy_typestore

MCAP_MAGIC = b"\x89MCAP0\r\n"
SQLITE_MAGIC = b"SQLite format 3\x00"
RECOVERABLE_SUFFIXES = (".mcap", ".db3")
# A chunk declaring more than this uncompressed is taken as damaged rather than allocated.
MAX_CHUNK_BYTES = 1 << 32
# A record longer than this and than the file breaks the framing (the mcap package's own
# record size limit); a shorter one running past the end is a file cut short.
MAX_RECORD_BYTES = 1 << 32
_NAMED_SKIPS = 3  # skipped chunks named one by one in describe(); the rest are counted
_CACHED_SCANS = 8


class RecoveryError(OccForecastError, RuntimeError):
    """Nothing can be recovered from a bag (or it changed while read); the message names it."""


@dataclass(frozen=True)
class SkippedChunk:
    """A chunk left out: where its record starts, why, and how many messages it held."""

    offset: int
    reason: str
    messages: int | None = None  # from its message index records; None when it has none


@dataclass(frozen=True)
class BagDamage:
    """
    What was lost of one damaged bag file (BagReader.damage; None for a healthy bag).

    size: the file's bytes. end: where the last whole record ends (reading stopped there;
    end == size when the file was read to its end). expected_size: the bytes the file
    declares where it says (a sqlite3 header), else None. stop: why reading stopped
    before the end of the data ("" when it did not). summary_missing: an MCAP without its
    summary and footer. skipped: the chunks left out. recovered: the messages that can be
    read. lost: the messages known to be lost (a skipped chunk's index, or the summary's
    count), None when unknown (a truncated file's lost part). unknown_channel: messages
    whose channel record was lost. more: other damaged files of the same bag.
    """

    path: str
    storage: str  # "mcap" or "sqlite3"
    size: int
    end: int
    recovered: int
    stop: str = ""
    summary_missing: bool = False
    skipped: tuple[SkippedChunk, ...] = ()
    lost: int | None = None
    unknown_channel: int = 0
    expected_size: int | None = None
    more: tuple["BagDamage", ...] = ()

    @property
    def truncated(self) -> bool:
        """Whether the file ends (or its framing breaks) before all its data was read."""
        return bool(self.stop) or self.end < self.size or (
            self.expected_size is not None and self.size < self.expected_size)

    def describe(self) -> str:
        """One line for users: the file, what happened, and how much was recovered."""
        what = []
        if self.stop:
            what.append(self.stop)
        elif self.expected_size is not None and self.size < self.expected_size:
            what.append(f"truncated at byte {self.size} of the {self.expected_size} its "
                        "header declares")
        if self.summary_missing:
            what.append("no summary or footer")
        if self.skipped:
            named = "; ".join(
                f"at byte {s.offset}: {s.reason}"
                + ("" if s.messages is None else f", {s.messages} messages")
                for s in self.skipped[:_NAMED_SKIPS])
            rest = len(self.skipped) - _NAMED_SKIPS
            what.append(f"{len(self.skipped)} damaged chunk{'s' if len(self.skipped) > 1 else ''}"
                        f" skipped ({named}{f'; {rest} more' if rest > 0 else ''})")
        if self.unknown_channel:
            what.append(f"{self.unknown_channel} messages on channels whose definition was "
                        "lost")
        lost = ("" if self.lost is None else f", {self.lost} lost"
                if self.lost else "")
        text = (f"{self.path}: damaged {self.storage} bag, reading what survives: "
                f"{'; '.join(what) or 'damaged'}; {self.recovered} messages recovered{lost}")
        for other in self.more:
            text += f" | {other.describe()}"
        return text


# --- MCAP ---------------------------------------------------------------------------------


class _ExactStream(ReadDataStream):
    """mcap's ReadDataStream over bytes, but a read cut short is an error, not short data."""

    def __init__(self, data: bytes | memoryview) -> None:
        super().__init__(io.BytesIO(data))

    def read(self, length: int) -> bytes:
        data = super().read(length)
        if len(data) != length:
            raise EndOfFile()
        return data


class _Damaged(Exception):
    """A chunk that cannot be read; the message says why."""


# Everything that decompressing and parsing one damaged chunk can raise (zstandard's
# ZstdError and lz4's RuntimeError included; struct.error for fields cut short).
_CHUNK_ERRORS: tuple[type[BaseException], ...] = (
    _Damaged, McapError, ValueError, RuntimeError, struct.error, OverflowError, MemoryError)
try:
    from zstandard import ZstdError as _ZstandardError
    _CHUNK_ERRORS += (_ZstandardError,)
except ImportError:  # pragma: no cover - mcap declares zstandard
    pass

_OPCODES = {int(op) for op in Opcode}
_MIN_LENGTH = {Opcode.MESSAGE: 22, Opcode.CHUNK: 40, Opcode.MESSAGE_INDEX: 6}
_NAMES = {int(op): "".join(w.capitalize() for w in op.name.split("_")) for op in Opcode}


def _record_name(opcode: int) -> str:
    return _NAMES.get(opcode, f"opcode 0x{opcode:02x}")


def _legal(opcode: int) -> bool:
    """Tell whether an MCAP may hold opcode: the defined ones and the user range (0x80-0xff)."""
    return opcode in _OPCODES or opcode >= 0x80


def _chunk_records(chunk: Chunk) -> Iterator[tuple[int, int, Any]]:
    """Yield (opcode, offset inside, record) of a chunk's records; _Damaged if they do not fit."""
    if chunk.compression not in ("", "zstd", "lz4"):
        raise _Damaged(f"unknown compression {chunk.compression!r}")
    if chunk.uncompressed_size > MAX_CHUNK_BYTES:
        raise _Damaged(f"declares {chunk.uncompressed_size} bytes uncompressed")
    stream, size = get_chunk_data_stream(chunk, validate_crc=True)  # the CRC where one is set
    if size != chunk.uncompressed_size:
        raise _Damaged(f"decompresses to {size} bytes, not the {chunk.uncompressed_size} it "
                       "declares")
    data = memoryview(stream.read(size)) if size else memoryview(b"")
    pos = 0
    while pos < size:
        if pos + 9 > size:
            raise _Damaged(f"a record inside it is cut short at {pos}")
        opcode, length = struct.unpack_from("<BQ", data, pos)
        end = pos + 9 + length
        if end > size or length < _MIN_LENGTH.get(opcode, 0):
            raise _Damaged(f"a {_record_name(opcode)} record inside it (at {pos}) does not fit")
        body = _ExactStream(data[pos + 9:end])
        if opcode == Opcode.MESSAGE:
            yield opcode, pos, Message.read(body, length)
        elif opcode == Opcode.SCHEMA:
            yield opcode, pos, Schema.read(body)
        elif opcode == Opcode.CHANNEL:
            yield opcode, pos, Channel.read(body)
        elif not _legal(opcode):
            raise _Damaged(f"it holds a record of unknown opcode 0x{opcode:02x} (at {pos})")
        pos = end


@dataclass
class _ChunkEntry:
    offset: int
    length: int
    start: int  # earliest log time inside
    last: int  # latest
    counts: dict[int, int]  # channel id -> messages
    index: dict[int, list[tuple[int, int]]]  # channel id -> [(offset in chunk, log time)]
    skipped: SkippedChunk | None = None
    indexed: dict[int, list[tuple[int, int]]] = field(default_factory=dict)


@dataclass
class _McapScan:
    """What a walk through an MCAP found: definitions, readable chunks, loose messages."""

    path: Path
    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    chunks: list[_ChunkEntry]
    loose: list[tuple[int, int, int]]  # (log time, record offset, channel id)
    counts: dict[int, int]
    times: tuple[int, int] | None  # (first, last) log time
    damage: BagDamage | None


def _scan_mcap(path: Path) -> _McapScan:
    size = path.stat().st_size
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    entries: list[_ChunkEntry] = []
    loose: list[tuple[int, int, int]] = []
    statistics: Statistics | None = None
    stop, footer = "", False
    with path.open("rb") as f:
        if f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
            raise RecoveryError(f"{path}: not an MCAP file (no MCAP magic at its start)")
        offset = end = len(MCAP_MAGIC)
        pending: _ChunkEntry | None = None  # the last chunk, collecting its message indexes
        data_end = False
        while offset < size:
            head = f.read(9)
            if len(head) < 9:
                stop = f"truncated at byte {offset} of {size} (a record header is cut short)"
                break
            opcode, length = struct.unpack("<BQ", head)
            name = _record_name(opcode)
            if not _legal(opcode) or length > max(size, MAX_RECORD_BYTES):
                detail = (f"opcode 0x{opcode:02x}" if not _legal(opcode)
                          else f"a {name} record of {length} bytes in a file of {size}")
                stop = (f"record framing broken at byte {offset} of {size} ({detail}); "
                        "nothing after it is read")
                break
            if offset + 9 + length > size:
                stop = (f"truncated at byte {offset} of {size} (the {name} record there is cut "
                        "short)")
                break
            data_end = data_end or opcode == Opcode.DATA_END
            if opcode != Opcode.MESSAGE_INDEX and pending is not None:
                _check_index(pending)
                pending = None
            if opcode in (Opcode.CHUNK, Opcode.MESSAGE, Opcode.SCHEMA, Opcode.CHANNEL,
                          Opcode.MESSAGE_INDEX, Opcode.STATISTICS, Opcode.FOOTER):
                body = f.read(length)
                if opcode == Opcode.CHUNK:
                    pending = _scan_chunk(body, offset, length, schemas, channels)
                    entries.append(pending)
                elif opcode == Opcode.MESSAGE_INDEX:
                    _add_index(pending, body)
                else:
                    try:
                        record = _read_record(opcode, body)
                    except _CHUNK_ERRORS as exc:
                        if opcode == Opcode.MESSAGE:
                            loose.append((-1, offset, -1))  # counted as lost below
                        elif opcode == Opcode.FOOTER:
                            stop = f"a damaged Footer at byte {offset} ({_why(exc)})"
                            break
                        offset = end = offset + 9 + length
                        continue
                    if opcode == Opcode.MESSAGE:
                        loose.append((record.log_time, offset, record.channel_id))
                    elif opcode == Opcode.SCHEMA:
                        schemas.setdefault(record.id, record)
                    elif opcode == Opcode.CHANNEL:
                        channels.setdefault(record.id, record)
                    elif opcode == Opcode.STATISTICS:
                        statistics = record
                    else:
                        footer = True
                        closing = f.read(len(MCAP_MAGIC))
                        if closing == MCAP_MAGIC:
                            length += len(closing)  # the file read to its very end
                        else:
                            stop = (f"the closing magic after the Footer (byte "
                                    f"{offset + 9 + length} of {size}) is "
                                    f"{'cut short' if len(closing) < 8 else 'damaged'}")
            else:
                f.seek(length, io.SEEK_CUR)
            offset = end = offset + 9 + length
            if footer:
                break
        if pending is not None:
            _check_index(pending)
    if not footer and not stop:
        stop = f"truncated at byte {end} of {size} (between two records)"
    if data_end and not footer:
        stop += ", in the summary after the whole data section"
    return _finish_scan(path, size, end, stop, footer, schemas, channels, entries, loose,
                        statistics)


def _read_record(opcode: int, body: bytes) -> Any:
    stream = _ExactStream(body)
    if opcode == Opcode.MESSAGE:
        if len(body) < 22:
            raise _Damaged("a Message record too short")
        return Message.read(stream, len(body))
    return {Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel, Opcode.STATISTICS: Statistics,
            Opcode.FOOTER: Footer, Opcode.HEADER: Header, Opcode.DATA_END: DataEnd,
            }[opcode].read(stream)


def _why(exc: BaseException) -> str:
    if isinstance(exc, _Damaged):
        return str(exc)
    name = type(exc).__name__
    text = str(exc).strip()
    if isinstance(exc, EndOfFile) or not text:
        return f"{name}: its fields run past its end" if isinstance(exc, EndOfFile) else name
    return f"{name}: {text}"


def _scan_chunk(body: bytes, offset: int, length: int, schemas: dict[int, Schema],
                channels: dict[int, Channel]) -> _ChunkEntry:
    """Read one chunk whole; a damaged one comes back with ``skipped`` set."""
    entry = _ChunkEntry(offset, length, 0, 0, {}, {})
    try:
        chunk = Chunk.read(_ExactStream(body))
        found_schemas, found_channels = [], []
        times = []
        for opcode, pos, record in _chunk_records(chunk):
            if opcode == Opcode.MESSAGE:
                entry.counts[record.channel_id] = entry.counts.get(record.channel_id, 0) + 1
                entry.index.setdefault(record.channel_id, []).append((pos, record.log_time))
                times.append(record.log_time)
            elif opcode == Opcode.SCHEMA:
                found_schemas.append(record)
            else:
                found_channels.append(record)
    except _CHUNK_ERRORS as exc:
        entry.skipped = SkippedChunk(offset, _why(exc))
        entry.counts, entry.index = {}, {}
        return entry
    for schema in found_schemas:
        schemas.setdefault(schema.id, schema)
    for channel in found_channels:
        channels.setdefault(channel.id, channel)
    entry.start, entry.last = (min(times), max(times)) if times else (0, 0)
    return entry


def _add_index(entry: _ChunkEntry | None, body: bytes) -> None:
    """Keep a MessageIndex record: (log time, offset) of one channel's messages in the chunk."""
    if entry is None:
        return
    try:
        index = MessageIndex.read(_ExactStream(body))
    except _CHUNK_ERRORS:
        entry.indexed[-1] = []  # a damaged index: the chunk's counts cannot be checked
        return
    entry.indexed[index.channel_id] = [(off, t) for t, off in index.records]


def _check_index(entry: _ChunkEntry) -> None:
    """Mark a chunk that disagrees with its message index records damaged (counted lost)."""
    if entry.skipped is not None:
        if entry.indexed and -1 not in entry.indexed:
            entry.skipped = replace(entry.skipped,
                                    messages=sum(map(len, entry.indexed.values())))
        return
    if not entry.indexed or -1 in entry.indexed:
        return
    for cid in set(entry.index) | set(entry.indexed):
        if sorted(entry.indexed.get(cid, [])) != sorted(entry.index.get(cid, [])):
            entry.skipped = SkippedChunk(entry.offset, "its messages disagree with its message "
                                         "index", sum(map(len, entry.indexed.values())))
            entry.counts, entry.index = {}, {}
            return


def _finish_scan(path: Path, size: int, end: int, stop: str, footer: bool,
                 schemas: dict[int, Schema], channels: dict[int, Channel],
                 entries: list[_ChunkEntry], loose: list[tuple[int, int, int]],
                 statistics: Statistics | None) -> _McapScan:
    good = [e for e in entries if e.skipped is None]
    skipped = tuple(e.skipped for e in entries if e.skipped is not None)
    bad_loose = sum(1 for _, _, cid in loose if cid < 0)
    loose = [m for m in loose if m[2] >= 0]
    counts: dict[int, int] = {}
    first, last = None, None
    for e in good:
        for cid, n in e.counts.items():
            counts[cid] = counts.get(cid, 0) + n
        if e.counts:
            first = e.start if first is None else min(first, e.start)
            last = e.last if last is None else max(last, e.last)
        e.index, e.indexed = {}, {}  # checked; reading needs only the counts and times
    for t, _, cid in loose:
        counts[cid] = counts.get(cid, 0) + 1
        first = t if first is None else min(first, t)
        last = t if last is None else max(last, t)
    unknown = sum(n for cid, n in counts.items() if cid not in channels)
    recovered = sum(counts.values()) - unknown
    lost: int | None = None
    if statistics is not None and footer:
        lost = max(0, statistics.message_count - recovered)
    elif skipped and not stop and all(s.messages is not None for s in skipped):
        lost = sum(s.messages or 0 for s in skipped) + bad_loose + unknown
    damage = None
    if stop or not footer or skipped or bad_loose or unknown:
        damage = BagDamage(path=str(path), storage="mcap", size=size, end=end,
                           recovered=recovered, stop=stop, summary_missing=not footer,
                           skipped=skipped, lost=lost, unknown_channel=unknown)
    return _McapScan(path, schemas, channels, good, sorted(loose), counts,
                     None if first is None else (first, last), damage)


class _McapSource:
    """The readable messages of one scanned MCAP file."""

    def __init__(self, scan: _McapScan) -> None:
        self.scan = scan
        self.path = scan.path
        self.damage = scan.damage
        self.location = ""
        self.connections: list[Connection] = []
        self._by_id: dict[int, Connection] = {}
        for cid, channel in sorted(scan.channels.items()):
            schema = scan.schemas.get(channel.schema_id)
            conn = Connection(
                id=cid, topic=channel.topic, msgtype=schema.name if schema else "",
                msgdef=_msgdef(schema), digest="", msgcount=scan.counts.get(cid, 0),
                ext=ConnectionExtRosbag2(channel.message_encoding, []), owner=self)
            self.connections.append(conn)
            self._by_id[cid] = conn

    @property
    def times(self) -> tuple[int, int] | None:
        return self.scan.times

    def messages(self, connections: Iterable[Connection]) -> Iterator[tuple[int, Connection,
                                                                            bytes]]:
        wanted = {c.id: c for c in connections if c.owner is self}
        if not wanted:
            return
        with self.path.open("rb") as f:
            sources = [self._chunk(f, e, wanted) for e in self.scan.chunks
                       if any(e.counts.get(cid) for cid in wanted)]
            sources.append(self._loose(f, wanted))
            for t, offset, seq, conn, data in heapq.merge(*sources):
                if conn is None:
                    continue
                self.location = (f"byte {offset}" if seq < 0 else f"the chunk at byte {offset}")
                yield t, conn, data

    def _chunk(self, f, entry: _ChunkEntry, wanted: dict[int, Connection]):
        yield entry.start, entry.offset, -2, None, None  # decompressed only when its turn comes
        f.seek(entry.offset + 9)
        body = f.read(entry.length)
        try:
            chunk = Chunk.read(_ExactStream(body))
            found = [(rec.log_time, pos, wanted[rec.channel_id], rec.data)
                     for op, pos, rec in _chunk_records(chunk)
                     if op == Opcode.MESSAGE and rec.channel_id in wanted]
        except _CHUNK_ERRORS as exc:
            raise RecoveryError(f"{self.path}: the chunk at byte {entry.offset} no longer reads "
                                f"({_why(exc)}); did the file change?") from None
        found.sort(key=lambda m: (m[0], m[1]))
        for t, pos, conn, data in found:
            yield t, entry.offset, pos, conn, data

    def _loose(self, f, wanted: dict[int, Connection]):
        for t, offset, cid in self.scan.loose:
            if cid not in wanted:
                continue
            length = struct.unpack("<BQ", _read_at(f, offset, 9))[1]
            try:
                record = _read_record(Opcode.MESSAGE, _read_at(f, offset + 9, length))
            except _CHUNK_ERRORS as exc:
                raise RecoveryError(f"{self.path}: the message at byte {offset} no longer "
                                    f"reads ({_why(exc)}); did the file change?") from None
            yield t, offset, -1, wanted[cid], record.data

    def definitions(self) -> dict[str, MessageDefinition]:
        return {c.msgtype: c.msgdef for c in self.connections
                if c.msgtype and c.msgdef.format != MessageDefinitionFormat.NONE}


def _read_at(f, offset: int, length: int) -> bytes:
    f.seek(offset)
    data = f.read(length)
    if len(data) != length:
        raise RecoveryError(f"{f.name}: ends before byte {offset + length}; did the file change?")
    return data


def _msgdef(schema: Schema | None) -> MessageDefinition:
    if schema is None:
        return MessageDefinition(MessageDefinitionFormat.NONE, "")
    fmt = {"ros2msg": MessageDefinitionFormat.MSG, "ros2idl": MessageDefinitionFormat.IDL}.get(
        schema.encoding, MessageDefinitionFormat.NONE)
    try:
        return MessageDefinition(fmt, bytes(schema.data).decode())
    except UnicodeDecodeError:
        return MessageDefinition(MessageDefinitionFormat.NONE, "")


# --- sqlite3 ------------------------------------------------------------------------------


@dataclass
class _SqliteScan:
    path: Path
    topics: list[tuple[int, str, str, str]]  # id, name, type, serialization format
    definitions: dict[str, MessageDefinition]
    rows: list[tuple[int, int, int]]  # (timestamp, id, topic id), sorted
    counts: dict[int, int]
    damage: BagDamage | None


def _connect(path: Path) -> sqlite3.Connection:
    con = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro&immutable=1", uri=True)
    # sqlite refuses a file shorter than its header says unless told not to; read only.
    con.execute("PRAGMA writable_schema=ON")
    return con


def _scan_sqlite(path: Path) -> _SqliteScan:
    size = path.stat().st_size
    with path.open("rb") as f:
        header = f.read(100)
    if not header.startswith(SQLITE_MAGIC):
        raise RecoveryError(f"{path}: not a sqlite3 file (no sqlite header at its start)")
    expected = None
    if len(header) == 100:
        page_size = struct.unpack(">H", header[16:18])[0]
        page_size = 65536 if page_size == 1 else page_size
        pages, change, valid_for = struct.unpack(">I", header[28:32])[0], header[24:28], \
            header[92:96]
        if pages and change == valid_for:
            expected = pages * page_size
    con = _connect(path)
    try:
        try:
            columns = {r[1] for r in con.execute("PRAGMA table_info(topics)")}
            fmt = "serialization_format" if "serialization_format" in columns else "'cdr'"
            topics = [(int(i), str(n), str(t), str(s)) for i, n, t, s in con.execute(
                f"SELECT id, name, type, {fmt} FROM topics ORDER BY id")]
        except sqlite3.DatabaseError as exc:
            raise RecoveryError(f"{path}: its topics table cannot be read ({exc})") from None
        if not topics:
            raise RecoveryError(f"{path}: its topics table is empty or missing")
        definitions = _sqlite_definitions(con)
        ids, failure = _sqlite_row_ids(con)
        rows, unreadable = [], 0
        for rid, tid, stamp in ids:
            try:  # the data too: a message whose data is cut off is lost
                if con.execute("SELECT data FROM messages WHERE id = ?", (rid,)).fetchone():
                    rows.append((stamp, rid, tid))
                    continue
            except sqlite3.DatabaseError as exc:
                failure = failure or str(exc)
            unreadable += 1
    finally:
        con.close()
    rows.sort()
    counts: dict[int, int] = {}
    for _, _, tid in rows:
        counts[tid] = counts.get(tid, 0) + 1
    known = {t[0] for t in topics}
    orphans = sum(n for tid, n in counts.items() if tid not in known)
    short = expected is not None and size < expected
    damage = None
    if failure or unreadable or short or orphans:
        stop = ""
        if failure:
            last = max((r[1] for r in rows), default=0)
            read = f"message rows read up to id {last}" if last else "no message row reads"
            stop = (f"sqlite reports the file malformed ({failure}); {read}"
                    + (f", {unreadable} more without their data" if unreadable else ""))
        if short:
            stop = (f"truncated at byte {size} of the {expected} its header declares"
                    + (f"; {stop}" if stop else ""))
        damage = BagDamage(path=str(path), storage="sqlite3", size=size, end=size,
                           recovered=len(rows) - orphans, stop=stop, lost=unreadable or None,
                           unknown_channel=orphans, expected_size=expected)
    return _SqliteScan(path, topics, definitions, rows, counts, damage)


def _sqlite_definitions(con: sqlite3.Connection) -> dict[str, MessageDefinition]:
    fmts = {"ros2msg": MessageDefinitionFormat.MSG, "ros2idl": MessageDefinitionFormat.IDL}
    try:
        return {str(t): MessageDefinition(fmts[e], str(d)) for t, e, d in con.execute(
            "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions "
            "ORDER BY id") if e in fmts and d}
    except sqlite3.DatabaseError:  # no such table (older bags), or damaged: jazzy's types
        return {}


def _sqlite_row_ids(con: sqlite3.Connection) -> tuple[list[tuple[int, int, int]], str]:
    """(id, topic id, timestamp) of every row that can be reached, and the first error."""
    found: list[tuple[int, int, int]] = []
    failure, after = "", 0
    query = "SELECT id, topic_id, timestamp FROM messages WHERE id > ? ORDER BY id"
    while True:
        try:
            for rid, tid, stamp in con.execute(query, (after,)):
                found.append((int(rid), int(tid), int(stamp)))
                after = int(rid)
            return found, failure
        except sqlite3.DatabaseError as exc:
            failure = failure or str(exc)
        # A damaged page stops the scan: find the next row that can be reached, probing
        # ever farther (a page beyond the end of a cut file cannot be reached at all).
        step, resume = 1, None
        while after + step < 1 << 62:
            try:
                row = con.execute("SELECT id FROM messages WHERE id > ? ORDER BY id LIMIT 1",
                                  (after + step,)).fetchone()
            except sqlite3.DatabaseError:
                step *= 2
                continue
            resume = None if row is None else int(row[0])
            break
        if resume is None:  # nothing farther: the rows just after may still be reached
            for rid in range(after + 1, after + 4097):
                try:
                    row = con.execute("SELECT id, topic_id, timestamp FROM messages "
                                      "WHERE id = ?", (rid,)).fetchone()
                except sqlite3.DatabaseError:
                    row = None
                if row is None:
                    break
                found.append((int(row[0]), int(row[1]), int(row[2])))
            return found, failure
        for rid in range(after + 1, min(resume, after + 4097)):  # the rows in between
            try:
                row = con.execute("SELECT id, topic_id, timestamp FROM messages WHERE id = ?",
                                  (rid,)).fetchone()
            except sqlite3.DatabaseError:
                continue
            if row is not None:
                found.append((int(row[0]), int(row[1]), int(row[2])))
        after = resume - 1


class _SqliteSource:
    """The readable messages of one scanned .db3 file."""

    def __init__(self, scan: _SqliteScan) -> None:
        self.scan = scan
        self.path = scan.path
        self.damage = scan.damage
        self.location = ""
        self.connections = [
            Connection(id=tid, topic=name, msgtype=msgtype,
                       msgdef=scan.definitions.get(msgtype,
                                                   MessageDefinition(MessageDefinitionFormat.NONE,
                                                                     "")),
                       digest="", msgcount=scan.counts.get(tid, 0),
                       ext=ConnectionExtRosbag2(fmt, []), owner=self)
            for tid, name, msgtype, fmt in scan.topics]

    @property
    def times(self) -> tuple[int, int] | None:
        return (self.scan.rows[0][0], self.scan.rows[-1][0]) if self.scan.rows else None

    def messages(self, connections: Iterable[Connection]) -> Iterator[tuple[int, Connection,
                                                                            bytes]]:
        wanted = {c.id: c for c in connections if c.owner is self}
        if not wanted:
            return
        con = _connect(self.path)
        try:
            for stamp, rid, tid in self.scan.rows:
                if tid not in wanted:
                    continue
                try:
                    row = con.execute("SELECT data FROM messages WHERE id = ?", (rid,)).fetchone()
                except sqlite3.DatabaseError as exc:
                    row, why = None, str(exc)
                else:
                    why = "gone"
                if row is None:
                    raise RecoveryError(f"{self.path}: message row {rid} no longer reads ({why}); "
                                        "did the file change?")
                self.location = f"row id {rid}"
                yield stamp, wanted[tid], bytes(row[0])
        finally:
            con.close()

    def definitions(self) -> dict[str, MessageDefinition]:
        return dict(self.scan.definitions)


# --- the reader -----------------------------------------------------------------------------


_SCANS: OrderedDict[tuple[str, int, int], Any] = OrderedDict()


def _scan(path: Path):
    """Scan one storage file; the scan is kept for the next reader of the unchanged file."""
    stat = path.stat()
    key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    if key in _SCANS:
        _SCANS.move_to_end(key)
        return _SCANS[key]
    scan = _scan_mcap(path) if path.suffix == ".mcap" else _scan_sqlite(path)
    _SCANS[key] = scan
    while len(_SCANS) > _CACHED_SCANS:
        _SCANS.popitem(last=False)
    return scan


def storage_files(bag: Path) -> list[Path]:
    """Return a bag's storage files: the file itself, or a rosbag2 folder's .mcap/.db3 files."""
    if bag.is_file():
        return [bag] if bag.suffix in RECOVERABLE_SUFFIXES else []
    listed: list[Path] = []
    try:
        import yaml
        info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        if (info.get("compression_mode") or "none").lower() != "none":
            return []  # whole files or messages compressed: nothing here reads them
        listed = [bag / Path(p).name for p in info.get("relative_file_paths") or []]
    except Exception:  # metadata.yaml unreadable: every storage file in the folder
        listed = []
    files = [p for p in listed if p.is_file()] or sorted(
        p for p in bag.iterdir() if p.is_file() and p.suffix in RECOVERABLE_SUFFIXES)
    suffixes = {p.suffix for p in files}
    return files if len(suffixes) == 1 else []


def recoverable(paths: Sequence[Path]) -> bool:
    """Whether open_recovered can try these bag paths (one rosbag2 bag, not ROS1)."""
    return len(paths) == 1 and bool(storage_files(Path(paths[0])))


def open_recovered(bag: str | Path) -> "RecoveredBag":
    """
    Open the readable messages of a damaged bag (a .mcap/.db3 file or a rosbag2 folder).

    RecoveryError when the bag cannot be read even so (no storage file, not MCAP/sqlite3,
    no readable topics table). ``damage`` is None when every file turns out whole.
    """
    files = storage_files(Path(bag))
    if not files:
        raise RecoveryError(f"{bag}: no .mcap or .db3 storage file to read record by record")
    sources = []
    for path in files:
        scan = _scan(path)
        sources.append(_McapSource(scan) if path.suffix == ".mcap" else _SqliteSource(scan))
    return RecoveredBag(sources)


class RecoveredBag:
    """
    The readable messages of a damaged bag, through the reading API of rosbags' AnyReader.

    topics (name -> TopicInfo with msgtype and msgcount), connections, duration (ns, first
    to last message, as rosbags counts it), messages(connections) -> (connection,
    timestamp ns, raw CDR) in log-time order, deserialize(raw, msgtype), close(); damage
    (BagDamage) and location (where the last message came from: a byte offset or row id).
    """

    def __init__(self, sources: list) -> None:
        self._sources = sources
        self.connections: list[Connection] = [c for s in sources for c in s.connections]
        damages = [s.damage for s in sources if s.damage is not None]
        self.damage: BagDamage | None = (replace(damages[0], more=tuple(damages[1:]))
                                         if damages else None)
        self._typestore = None
        self._last = None

    @property
    def paths(self) -> list[Path]:
        return [s.path for s in self._sources]

    @property
    def location(self) -> str:
        """Where the last message read came from: its file and byte offset or row id."""
        if self._last is None:
            return ""
        return f"{self._last.path}, {self._last.location}"

    @property
    def topics(self) -> dict[str, TopicInfo]:
        out: dict[str, TopicInfo] = {}
        for conn in self.connections:
            old = out.get(conn.topic)
            if old is None:
                out[conn.topic] = TopicInfo(conn.msgtype or None, conn.msgdef, conn.msgcount,
                                            [conn])
            else:
                msgtype = old.msgtype if old.msgtype == conn.msgtype else None
                out[conn.topic] = TopicInfo(msgtype, old.msgdef, old.msgcount + conn.msgcount,
                                            old.connections + [conn])
        return out

    @property
    def duration(self) -> int:
        times = [s.times for s in self._sources if s.times is not None]
        if not times:
            return 0
        return max(t[1] for t in times) - min(t[0] for t in times) + 1

    def messages(self, connections: Sequence[Connection] = ()
                 ) -> Iterator[tuple[Connection, int, bytes]]:
        """Yield (connection, timestamp, raw) of the connections given (all when none), by time."""
        conns = list(connections) or self.connections

        def tagged(source):
            for t, conn, data in source.messages(conns):
                self._last = source
                yield t, conn, data

        for t, conn, data in heapq.merge(*(tagged(s) for s in self._sources),
                                         key=lambda m: m[0]):
            yield conn, t, data

    def deserialize(self, rawdata: bytes, msgtype: str) -> Any:
        """Return a rosbags message from CDR, with the bag's own definitions or jazzy's."""
        if self._typestore is None:
            self._typestore = self._build_typestore()
        return self._typestore.deserialize_cdr(rawdata, msgtype)

    def _build_typestore(self):
        types = dict(jazzy_typestore().fielddefs)
        for source in self._sources:
            for msgtype, msgdef in source.definitions().items():
                try:
                    if msgdef.format == MessageDefinitionFormat.MSG:
                        types.update(get_types_from_msg(msgdef.data, msgtype))
                    else:
                        sep = "=" * 80 + "\n"
                        parts = msgdef.data.split(sep)[1:] if msgdef.data.startswith(
                            f"{sep}IDL: ") else [f"IDL: \n{msgdef.data}"]
                        for part in parts:
                            types.update(get_types_from_idl(part.split("\n", 1)[1]))
                except (TypesysError, ValueError, IndexError, KeyError):
                    continue  # a definition that does not parse: jazzy's, where it has one
        store = get_typestore(Stores.EMPTY)
        store.register(types)
        return store

    def close(self) -> None:
        """Nothing stays open between reads (each messages() call opens its files)."""
