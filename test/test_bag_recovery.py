"""
Bags cut short or damaged: BagReader reads every whole message that survives and says what was lost.

Every case starts from the project's held-out bag (bags/sim_heldout.mcap: zstd chunks
written by rosbags' Writer), copied into tmp_path and then cut or damaged there: an MCAP
cut inside a chunk, between two chunks, between a chunk and its message index, inside
the summary and just after its header; bytes flipped in a chunk a third of the way in
(with the footer whole, and cut too); a chunk length that breaks the record framing; a
sqlite3 bag without metadata.yaml, and cut. The frames read must be exactly those of the
whole messages (the intact bag's, same stamps, identical points), ``damage`` must say
what was lost, and the one warning must name the file. The commands run for real on a
cut bag, each in its own process with a timeout so a hang fails.
"""
from __future__ import annotations

import io
import logging
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Chunk
from mcap.stream_reader import breakup_chunk
from mcap.writer import CompressionType, Writer as McapWriter
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer

from occ_forecast_ros.io.bags import BagError, BagReader
from occ_forecast_ros.io.pointcloud2 import jazzy_typestore

HELD_OUT = Path(__file__).resolve().parents[1] / "bags" / "sim_heldout.mcap"
CLOUDS, ODOM = "/points", "/odom"
TIMEOUT_S = 120  # per command: a hang fails the test instead of stalling the suite

pytestmark = pytest.mark.skipif(not HELD_OUT.is_file(), reason="bags/sim_heldout.mcap missing")


# --- the intact bag, record by record --------------------------------------------------------


def records(data: bytes) -> list[tuple[int, int, int]]:
    """(offset, opcode, length) of every record of an intact MCAP."""
    out, offset = [], 8
    while offset + 9 <= len(data):
        opcode, length = struct.unpack_from("<BQ", data, offset)
        out.append((offset, opcode, length))
        offset += 9 + length
    return out


class Layout:
    """The held-out bag's records, and which topic each chunk's messages are on."""

    def __init__(self, path: Path) -> None:
        self.data = path.read_bytes()
        self.records = records(self.data)
        with path.open("rb") as f:
            topics = {cid: ch.topic for cid, ch in make_reader(f).get_summary().channels.items()}
        self.chunks = []  # (offset, end, {topic: count})
        for offset, opcode, length in self.records:
            if opcode != Opcode.CHUNK:
                continue
            body = self.data[offset + 9:offset + 9 + length]
            chunk = Chunk.read(ReadDataStream(io.BytesIO(body)))
            counts: dict[str, int] = {}
            for rec in breakup_chunk(chunk):
                if hasattr(rec, "log_time"):
                    counts[topics[rec.channel_id]] = counts.get(topics[rec.channel_id], 0) + 1
            self.chunks.append((offset, offset + 9 + length, counts))

    def whole_before(self, cut: int) -> dict[str, int]:
        """Messages per topic in the chunks wholly before byte cut."""
        out: dict[str, int] = {}
        for _, end, counts in self.chunks:
            if end <= cut:
                for topic, n in counts.items():
                    out[topic] = out.get(topic, 0) + n
        return out

    def chunk_at(self, byte: int) -> tuple[int, int, dict[str, int]]:
        return next(c for c in self.chunks if c[0] <= byte < c[1])

    def first(self, opcode: int) -> tuple[int, int, int]:
        return next(r for r in self.records if r[1] == opcode)


@pytest.fixture(scope="module")
def layout() -> Layout:
    return Layout(HELD_OUT)


@pytest.fixture(scope="module")
def intact():
    """Read every frame of the intact bag, and its topic counts."""
    reader = BagReader(HELD_OUT)
    return list(reader.frames()), reader.topics()


def copy_cut(tmp_path: Path, data: bytes, cut: int | None = None, name: str = "cut.mcap"
             ) -> Path:
    path = tmp_path / name
    path.write_bytes(data if cut is None else data[:cut])
    return path


def assert_same_frames(frames, expected) -> None:
    """Check the same stamps, identical points and the same poses."""
    assert [f.stamp_ns for f in frames] == [f.stamp_ns for f in expected]
    for got, want in zip(frames, expected):
        np.testing.assert_array_equal(got.points, want.points)
        np.testing.assert_allclose(got.T_world_sensor, want.T_world_sensor, atol=1e-9)


def warnings_of(caplog) -> list[str]:
    return [r.getMessage() for r in caplog.records
            if r.name == "occ_forecast_ros.io.bags" and r.levelno == logging.WARNING]


# --- MCAPs cut short ------------------------------------------------------------------------


def cut_points(layout: Layout) -> dict[str, int]:
    chunk = layout.chunk_at(len(layout.data) // 2)
    data_end = layout.first(Opcode.DATA_END)
    summary_start = data_end[0] + 9 + data_end[2]
    return {
        "inside a chunk": 5_000_000,
        "between two chunks": chunk[0],
        "between a chunk and its message index": chunk[1],
        "inside the summary": (summary_start + len(layout.data)) // 2,
    }


@pytest.mark.parametrize("where", ["inside a chunk", "between two chunks",
                                   "between a chunk and its message index",
                                   "inside the summary"])
def test_cut_mcap_gives_every_whole_message(tmp_path, layout, intact, caplog, where):
    cut = cut_points(layout)[where]
    path = copy_cut(tmp_path, layout.data, cut)
    frames_all, topics_all = intact
    expected = layout.whole_before(cut)
    caplog.set_level(logging.WARNING)

    reader = BagReader(path)
    frames = list(reader.frames())

    assert {t: n for t, (_, n) in reader.topics().items()} == {
        t: expected.get(t, 0) for t in topics_all}
    assert_same_frames(frames, frames_all[:expected[CLOUDS]])
    damage = reader.damage
    assert damage is not None and damage.truncated and damage.summary_missing
    assert damage.recovered == sum(expected.values()) and damage.skipped == ()
    assert damage.size == cut and damage.end <= cut
    text = damage.describe()
    assert text.startswith(f"{path}: damaged mcap bag, reading what survives: truncated at "
                           f"byte {damage.end} of {cut}")
    assert f"{damage.recovered} messages recovered" in text
    if where == "inside a chunk":
        assert "(the Chunk record there is cut short)" in text
    elif where == "inside the summary":
        assert "after the whole data section" in text
        assert expected == {t: n for t, (_, n) in topics_all.items()}  # nothing lost
    else:
        assert "(between two records)" in text and damage.end == cut
    assert warnings_of(caplog) == [text]


def test_mcap_cut_after_its_header_is_a_one_line_error(tmp_path, layout, caplog):
    header = layout.first(Opcode.HEADER)
    path = copy_cut(tmp_path, layout.data, header[0] + 9 + header[2])
    caplog.set_level(logging.WARNING)
    with pytest.raises(BagError) as err:
        BagReader(path)
    assert str(err.value) == (
        f"{path}: no sensor_msgs/msg/PointCloud2 topic (topics: none; damaged mcap bag, reading "
        "what survives: truncated at byte 43 of 43 (between two records); no summary or "
        "footer; 0 messages recovered)")
    assert warnings_of(caplog) == [f"{path}: damaged mcap bag, reading what survives: truncated "
                                   "at byte 43 of 43 (between two records); no summary or "
                                   "footer; 0 messages recovered"]


# --- damaged chunks -------------------------------------------------------------------------


def flipped(layout: Layout) -> tuple[bytes, tuple[int, int, dict[str, int]]]:
    """Flip 8 bytes in the middle of the chunk a third of the way in; return it and the chunk."""
    chunk = layout.chunk_at(len(layout.data) // 3)
    middle = (chunk[0] + chunk[1]) // 2
    data = bytearray(layout.data)
    data[middle:middle + 8] = bytes(b ^ 0xFF for b in data[middle:middle + 8])
    return bytes(data), chunk


def test_flipped_bytes_skip_their_chunk_and_name_it(tmp_path, layout, intact, caplog):
    data, (offset, _, lost) = flipped(layout)
    path = copy_cut(tmp_path, data)
    # What made this necessary: rosbags opens the bag (its footer is whole) and fails part
    # way, in the zstd library, with an error of its own.
    with AnyReader([path], default_typestore=jazzy_typestore()) as raw:
        with pytest.raises(Exception) as failure:
            for _ in raw.messages():
                pass
    assert type(failure.value).__name__ == "ZstdError"
    caplog.set_level(logging.WARNING)
    frames_all, topics_all = intact

    reader = BagReader(path)
    assert reader.damage is None  # the summary is whole: nothing is known wrong yet
    frames = list(reader.frames())

    gone = set(range(sum(c[2].get(CLOUDS, 0) for c in layout.chunks if c[0] < offset),
                     sum(c[2].get(CLOUDS, 0) for c in layout.chunks if c[0] <= offset)))
    assert len(gone) == lost[CLOUDS] > 0
    assert_same_frames(frames, [f for k, f in enumerate(frames_all) if k not in gone])
    damage = reader.damage
    assert damage is not None and not damage.truncated and not damage.summary_missing
    assert [s.offset for s in damage.skipped] == [offset]
    assert damage.skipped[0].messages == sum(lost.values()) == damage.lost
    assert "ZstdError" in damage.skipped[0].reason
    assert reader.topics()[CLOUDS][1] == topics_all[CLOUDS][1] - lost[CLOUDS]
    text = damage.describe()
    assert text.startswith(f"{path}: damaged mcap bag, reading what survives: 1 damaged chunk "
                           f"skipped (at byte {offset}: ZstdError")
    assert text.endswith(f"{damage.recovered} messages recovered, {damage.lost} lost")
    assert warnings_of(caplog) == [text]


def test_flipped_and_cut(tmp_path, layout, intact):
    data, (offset, _, lost) = flipped(layout)
    cut = 5_000_000
    path = copy_cut(tmp_path, data, cut)
    reader = BagReader(path)  # no footer: the recovery from the start
    frames = list(reader.frames(points=False))
    expected = layout.whole_before(cut)
    before = sum(c[2].get(CLOUDS, 0) for c in layout.chunks if c[0] < offset)
    stamps = [f.stamp_ns for f in intact[0][:expected[CLOUDS]]]
    assert [f.stamp_ns for f in frames] == stamps[:before] + stamps[before + lost[CLOUDS]:]
    damage = reader.damage
    assert [s.offset for s in damage.skipped] == [offset] and damage.truncated
    assert damage.recovered == sum(expected.values()) - sum(lost.values())
    assert damage.lost is None  # what the cut took is unknown


def test_impossible_length_stops_the_framing(tmp_path, layout, intact):
    offset, end, _ = layout.chunk_at(len(layout.data) // 2)
    data = bytearray(layout.data[:-100])  # no footer (with one, rosbags needs no framing)
    data[offset + 1:offset + 9] = struct.pack("<Q", 1 << 62)
    path = copy_cut(tmp_path, bytes(data))
    reader = BagReader(path)
    expected = layout.whole_before(offset)
    assert_same_frames(list(reader.frames()), intact[0][:expected[CLOUDS]])
    assert reader.damage.describe().startswith(
        f"{path}: damaged mcap bag, reading what survives: record framing broken at byte "
        f"{offset} of {len(data)} (a Chunk record of {1 << 62} bytes in a file of {len(data)}); "
        "nothing after it is read; no summary or footer;")


def test_garbage_after_the_header_stops_cleanly(tmp_path, layout):
    header = layout.first(Opcode.HEADER)
    start = header[0] + 9 + header[2]
    data = layout.data[:start] + np.random.default_rng(0).bytes(100_000)
    path = copy_cut(tmp_path, data)
    with pytest.raises(BagError, match=rf"{path}: no sensor_msgs/msg/PointCloud2 topic "
                                       r"\(topics: none; damaged mcap bag, .*0 messages"):
        BagReader(path)


@pytest.fixture(scope="module")
def library_bags(tmp_path_factory):
    """Write the held-out bag's first 20 clouds' messages with the mcap package's Writer."""
    folder = tmp_path_factory.mktemp("mcap_writer")
    with HELD_OUT.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        messages = []
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            messages.append((channel.id, message.log_time, message.data))
            if channel.topic == CLOUDS and sum(
                    summary.channels[c].topic == CLOUDS for c, _, _ in messages) == 20:
                break
    paths = {}
    for kind, compression, chunked in (("lz4", CompressionType.LZ4, True),
                                       ("none", CompressionType.NONE, True),
                                       ("unchunked", CompressionType.NONE, False)):
        paths[kind] = folder / f"{kind}.mcap"
        with paths[kind].open("wb") as out:
            writer = McapWriter(out, compression=compression, use_chunking=chunked,
                                chunk_size=512 * 1024, enable_crcs=True)
            writer.start(profile="ros2")
            schema_ids = {sid: writer.register_schema(s.name, s.encoding, s.data)
                          for sid, s in summary.schemas.items()}
            channel_ids = {cid: writer.register_channel(c.topic, c.message_encoding,
                                                        schema_ids[c.schema_id], c.metadata)
                           for cid, c in summary.channels.items()}
            for cid, stamp, data in messages:
                writer.add_message(channel_ids[cid], stamp, data, stamp)
            writer.finish()
    return paths


@pytest.mark.parametrize("kind", ["lz4", "none"])
def test_crc_and_lz4_chunks(tmp_path, library_bags, intact, kind):
    layout = Layout(library_bags[kind])
    offset, end, lost = layout.chunk_at(len(layout.data) // 3)
    data = bytearray(layout.data)
    data[end - 4000:end - 3992] = bytes(b ^ 0xFF for b in data[end - 4000:end - 3992])
    cut = int(len(data) * 0.8)
    path = copy_cut(tmp_path, bytes(data), cut)
    reader = BagReader(path)
    frames = list(reader.frames(points=False))
    expected = layout.whole_before(cut)
    before = sum(c[2].get(CLOUDS, 0) for c in layout.chunks if c[0] < offset)
    stamps = [f.stamp_ns for f in intact[0][:expected[CLOUDS]]]
    assert [f.stamp_ns for f in frames] == stamps[:before] + stamps[before + lost.get(CLOUDS, 0):]
    (skipped,) = reader.damage.skipped
    assert skipped.offset == offset and skipped.messages == sum(lost.values())
    if kind == "none":
        assert skipped.reason.startswith("CRCValidationError: crc validation failed in Chunk")
    assert reader.damage.recovered == sum(expected.values()) - sum(lost.values())


def test_unchunked_mcap_cut(tmp_path, library_bags, intact):
    data = library_bags["unchunked"].read_bytes()
    cut = len(data) // 2
    path = copy_cut(tmp_path, data, cut)
    with library_bags["unchunked"].open("rb") as f:
        topics = {c.id: c.topic for c in make_reader(f).get_summary().channels.values()}
    whole = [topics[struct.unpack_from("<H", data, o + 9)[0]] for o, op, n in records(data)
             if op == Opcode.MESSAGE and o + 9 + n <= cut]
    reader = BagReader(path)
    assert_same_frames(list(reader.frames()), intact[0][:whole.count(CLOUDS)])
    assert reader.damage.recovered == len(whole) and reader.damage.truncated


def test_a_message_that_does_not_deserialize_is_a_one_line_error(tmp_path):
    # The bag is whole (rosbags opens it, every chunk reads): one message's CDR is garbage.
    folder = tmp_path / "garbled"
    typestore = jazzy_typestore()
    with AnyReader([HELD_OUT], default_typestore=typestore) as src, \
            Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP) as dst:
        conns, odom = {}, 0
        for conn, stamp, raw in src.messages():
            if conn.topic not in conns:
                conns[conn.topic] = dst.add_connection(conn.topic, conn.msgtype,
                                                       typestore=typestore)
            if conn.topic == ODOM:
                odom += 1
                if odom == 5:
                    raw, garbled = b"\x00\x01\x00\x00" + bytes(range(9)), stamp
            dst.write(conns[conn.topic], stamp, raw)
            if odom == 10:
                break
    reader = BagReader(folder)
    with pytest.raises(BagError) as err:
        list(reader.frames())
    assert str(err.value).startswith(
        f"{folder}: the message at {garbled} ns on '/odom' does not deserialize as "
        "nav_msgs/msg/Odometry (corrupt?): ")
    assert reader.damage is None and "\n" not in str(err.value)


# --- sqlite3 bags -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def db3_bag(tmp_path_factory):
    """Write a rosbag2 sqlite3 folder holding the held-out bag's first 20 clouds' messages."""
    folder = tmp_path_factory.mktemp("db3") / "drive"
    typestore = jazzy_typestore()
    with AnyReader([HELD_OUT], default_typestore=typestore) as src, \
            Writer(folder, version=9, storage_plugin=StoragePlugin.SQLITE3) as dst:
        conns, clouds = {}, 0
        for conn, stamp, raw in src.messages():
            if conn.topic not in conns:
                conns[conn.topic] = dst.add_connection(conn.topic, conn.msgtype,
                                                       typestore=typestore)
            dst.write(conns[conn.topic], stamp, raw)
            clouds += conn.topic == CLOUDS
            if clouds == 20:
                break
    return folder


def test_db3_without_metadata_yaml(tmp_path, db3_bag, intact):
    folder = tmp_path / "drive"
    shutil.copytree(db3_bag, folder)
    (folder / "metadata.yaml").unlink()
    for path in (folder, folder / "drive.db3"):  # the folder resolves to its .db3
        reader = BagReader(path)  # rosbags reads a bare .db3: its tables say everything
        assert reader.damage is None
        assert_same_frames(list(reader.frames()), intact[0][:20])


@pytest.mark.parametrize("keep", [0.6, 0.9])
def test_cut_db3_gives_the_rows_that_read(tmp_path, db3_bag, intact, caplog, keep):
    folder = tmp_path / "drive"
    shutil.copytree(db3_bag, folder)
    (folder / "metadata.yaml").unlink()
    db = folder / "drive.db3"
    size = db.stat().st_size
    db.write_bytes(db.read_bytes()[:int(size * keep)])
    caplog.set_level(logging.WARNING)
    reader = BagReader(folder)
    frames = list(reader.frames())
    assert 0 < len(frames) < 20
    assert_same_frames(frames, intact[0][:len(frames)])
    damage = reader.damage
    assert damage.storage == "sqlite3" and damage.truncated
    text = damage.describe()
    assert text.startswith(f"{db}: damaged sqlite3 bag, reading what survives: truncated at "
                           f"byte {int(size * keep)} of the {size} its header declares; sqlite "
                           "reports the file malformed")
    assert f"; {damage.recovered} messages recovered" in text
    assert warnings_of(caplog) == [text]


def test_db3_cut_to_its_first_pages_is_a_one_line_error(tmp_path, db3_bag):
    db = tmp_path / "drive.db3"
    db.write_bytes((db3_bag / "drive.db3").read_bytes()[:4096])
    with pytest.raises(BagError, match=rf"^{db}: not a readable bag \(truncated or corrupt\?\): "
                                       r"AnyReaderError: .*malformed"):
        BagReader(db)


# --- the commands ---------------------------------------------------------------------------


def occ_forecast(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "occ_forecast_ros.cli", *args],
                          capture_output=True, text=True, timeout=TIMEOUT_S)


@pytest.fixture(scope="module")
def cut_bag(tmp_path_factory, layout) -> Path:
    return copy_cut(tmp_path_factory.mktemp("cut"), layout.data, 5_000_000)


def test_info_on_a_cut_bag(cut_bag, layout):
    proc = occ_forecast("info", str(cut_bag))
    assert proc.returncode == 0, proc.stderr
    expected = layout.whole_before(5_000_000)
    warning = (f"{cut_bag}: damaged mcap bag, reading what survives: truncated at byte 4499075 "
               f"of 5000000 (the Chunk record there is cut short); no summary or footer; "
               f"{sum(expected.values())} messages recovered")
    assert proc.stderr.splitlines().count(warning) == 1, proc.stderr
    n = expected[CLOUDS]
    assert f"frames: {n} of {n} clouds have a pose" in proc.stdout
    assert f"damaged: {warning}" in proc.stdout.splitlines()  # info names it in its report


def test_info_on_damaged_bags(tmp_path, layout):
    data, (offset, _, _) = flipped(layout)
    proc = occ_forecast("info", str(copy_cut(tmp_path, data, name="flipped.mcap")))
    assert proc.returncode == 0, proc.stderr
    assert f"flipped.mcap: damaged mcap bag, reading what survives: 1 damaged chunk skipped " \
           f"(at byte {offset}: ZstdError" in proc.stderr
    assert "Traceback" not in proc.stderr
    empty = copy_cut(tmp_path, layout.data, 43, name="header.mcap")
    proc = occ_forecast("info", str(empty))
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.splitlines()[-1].startswith(
        f"occ-forecast info: error: {empty}: no sensor_msgs/msg/PointCloud2 topic (topics: "
        "none; damaged mcap bag")


def test_evaluate_and_train_on_a_cut_bag(tmp_path, cut_bag):
    proc = occ_forecast("evaluate", "--baseline-only", "--preset", "cpu-1s", "--out",
                        str(tmp_path / "e"), "--no-progress", "--max-samples", "2", "--plots",
                        "0", "--device", "cpu", str(cut_bag))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "e" / "metrics.json").is_file()
    assert f"{cut_bag}: damaged mcap bag" in proc.stderr and "Traceback" not in proc.stderr
    proc = occ_forecast("train", "--preset", "cpu-1s", "--out", str(tmp_path / "t"),
                        "--no-progress", "--max-steps", "1", "--max-val-samples", "1",
                        "--device", "cpu", "--stride", "25", str(cut_bag))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "t" / "model.pt").is_file()
    assert f"{cut_bag}: damaged mcap bag" in proc.stderr and "Traceback" not in proc.stderr
