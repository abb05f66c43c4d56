"""
LiDAR sweeps stored one per file: PCD files and KITTI ``.bin`` files.

``scan_files(folder)`` lists a folder's sweeps in natural name order (``2.pcd`` before
``10.pcd``), all of one kind. ``read_scan(path)`` gives the (N, 3) float32 x, y, z of
the finite points and the other per-point fields aligned with them:
  .pcd   any PCD v0.7 file pypcd4 reads (DATA ascii, binary or binary_compressed): the
         fields as the header names them (intensity, ring, t, ...); a field with
         COUNT k > 1 is an (N, k) array; "_" padding fields are dropped. Organised
         clouds (HEIGHT > 1) pad missing returns with NaN: points whose x, y or z is not
         finite are dropped.
  .bin   KITTI Velodyne scans: float32 x, y, z, reflectance per point (16 bytes); the
         reflectance is the field "intensity".
``write_pcd(path, xyz, fields)`` writes a binary PCD of float32 fields that ``read_scan``
reads back (the rendered clouds of ``occ-forecast render``).
Every problem with a file raises ``ScanError`` naming the file and the problem: a
truncated file, a header that cannot be read, a PCD without x, y or z.
"""
from __future__ import annotations

import re
import struct
import warnings
from pathlib import Path

import numpy as np
import pypcd4

from ..errors import OccForecastError

SCAN_SUFFIXES = (".pcd", ".bin")
KITTI_BIN_FIELDS = 4  # float32 x, y, z, reflectance
_PCD_HEADER_LINES = 10  # pypcd4 reads at most this many header lines (VERSION .. DATA)
_PAD_PREFIX = "#$%&~~"  # pypcd4's name for a "_" padding field


class ScanError(OccForecastError, ValueError):
    """A scan file or folder cannot be read; the message names the file and the problem."""


def _natural_key(path: Path) -> tuple:
    """Sort key: digit runs compare as numbers, so 2.pcd comes before 10.pcd."""
    parts = re.split(r"(\d+)", path.name)
    return tuple((0, int(p), p) if p.isdigit() else (1, 0, p) for p in parts), path.name


def scan_files(folder: str | Path) -> list[Path]:
    """
    Return the .pcd or .bin sweeps of a folder in natural name order.

    Other files, hidden files and sub-folders are ignored. A missing folder, a folder
    without sweeps and a folder holding both .pcd and .bin files raise ScanError.
    """
    folder = Path(folder)
    if not folder.exists():
        raise ScanError(f"{folder}: no such folder")
    if not folder.is_dir():
        raise ScanError(f"{folder}: not a folder (expected a folder of .pcd or .bin sweeps)")
    by_kind: dict[str, list[Path]] = {s: [] for s in SCAN_SUFFIXES}
    for p in folder.iterdir():
        if p.is_file() and not p.name.startswith(".") and p.suffix.lower() in by_kind:
            by_kind[p.suffix.lower()].append(p)
    found = {s: files for s, files in by_kind.items() if files}
    if not found:
        raise ScanError(f"{folder}: holds no .pcd or .bin sweeps")
    if len(found) > 1:
        counts = " and ".join(f"{len(files)} {s}" for s, files in found.items())
        raise ScanError(f"{folder}: holds both .pcd and .bin sweeps ({counts} files); "
                        "keep one kind in a folder")
    (files,) = found.values()
    return sorted(files, key=_natural_key)


def read_scan(path: str | Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """
    Read one sweep: (N, 3) float32 x, y, z of its finite points and its other fields.

    The fields dict maps a name to an (N,) array (or (N, k) for a PCD field of COUNT
    k) aligned with the points, in the file's own dtype. Raises ScanError naming the
    file for a missing, truncated or malformed file.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in SCAN_SUFFIXES:
        raise ScanError(f"{path}: not a .pcd or .bin scan")
    try:
        size = path.stat().st_size
        if not path.is_file():
            raise ScanError(f"{path}: not a file")
        if size == 0:
            raise ScanError(f"{path}: empty file (0 bytes)")
        xyz, fields = _read_bin(path, size) if suffix == ".bin" else _read_pcd(path, size)
    except FileNotFoundError:
        raise ScanError(f"{path}: no such file") from None
    except OSError as exc:
        raise ScanError(f"{path}: cannot read: {exc.strerror or exc}") from None
    finite = np.isfinite(xyz).all(axis=1)
    if not finite.all():
        xyz = xyz[finite]
        fields = {name: values[finite] for name, values in fields.items()}
    return np.ascontiguousarray(xyz, dtype=np.float32), fields


def _read_bin(path: Path, size: int) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    point_bytes = 4 * KITTI_BIN_FIELDS
    if size % point_bytes:
        raise ScanError(f"{path}: truncated: {size} bytes is not a whole number of "
                        f"{point_bytes}-byte points (KITTI .bin: float32 x, y, z, reflectance)")
    data = np.fromfile(path, dtype="<f4").reshape(-1, KITTI_BIN_FIELDS)
    return data[:, :3], {"intensity": data[:, 3].copy()}


def _read_header(path: Path) -> tuple[pypcd4.MetaData, int]:
    """Parse the header as pypcd4 does; return it and the byte offset of the data."""
    lines: list[str] = []
    with path.open("rb") as fp:
        for raw in iter(fp.readline, b""):
            try:
                line = raw.decode("utf-8").strip()
            except UnicodeDecodeError:
                raise ScanError(f"{path}: unreadable PCD header: line {len(lines) + 1} is "
                                "not text (not a PCD file?)") from None
            if line.startswith("#") or not line:
                continue
            lines.append(line)
            if line.startswith("DATA") or len(lines) >= _PCD_HEADER_LINES:
                break
        offset = fp.tell()
    if not lines or not lines[-1].startswith("DATA"):
        raise ScanError(f"{path}: unreadable PCD header: no DATA line in its first "
                        f"{_PCD_HEADER_LINES} lines (not a PCD file?)")
    try:
        meta = pypcd4.MetaData.parse_header(lines)
    except ValueError as exc:  # pydantic.ValidationError is a ValueError
        raise ScanError(f"{path}: unreadable PCD header: {_header_problem(exc)}") from None
    lengths = {len(meta.fields), len(meta.size), len(meta.type), len(meta.count)}
    if len(lengths) != 1:
        raise ScanError(f"{path}: unreadable PCD header: FIELDS, SIZE, TYPE and COUNT have "
                        f"{len(meta.fields)}, {len(meta.size)}, {len(meta.type)} and "
                        f"{len(meta.count)} entries")
    try:
        meta.build_dtype()
    except KeyError:
        bad = [f"{f} {t}{s}" for f, t, s in zip(meta.fields, meta.type, meta.size)
               if (t, s) not in pypcd4.pypcd4.PCD_TYPE_TO_NUMPY_TYPE]
        raise ScanError(f"{path}: unreadable PCD header: no such TYPE/SIZE: "
                        f"{', '.join(bad)}") from None
    return meta, offset


def _header_problem(exc: ValueError) -> str:
    """One line from pydantic's validation error: 'FIELDS: Field required; ...'."""
    errors = getattr(exc, "errors", None)
    if not callable(errors):
        return str(exc).splitlines()[0]
    return "; ".join(f"{'.'.join(str(p) for p in e.get('loc', ())).upper()}: {e.get('msg')}"
                     for e in errors())


def _check_data_size(path: Path, meta: pypcd4.MetaData, offset: int, size: int) -> None:
    """Raise ScanError when the binary data is shorter than the header says."""
    if meta.points == 0:
        return
    expected = meta.points * meta.build_dtype().itemsize
    have = size - offset
    if meta.data == pypcd4.Encoding.BINARY:
        if have < expected:
            raise ScanError(f"{path}: truncated: the header says POINTS {meta.points} "
                            f"({expected} bytes of binary data), the file holds {have} bytes "
                            "after the header")
        return
    if meta.data == pypcd4.Encoding.ASCII:
        return
    if have < 8:
        raise ScanError(f"{path}: truncated: binary_compressed data ends inside its 8-byte "
                        f"size header ({have} bytes after the header)")
    with path.open("rb") as fp:
        fp.seek(offset)
        compressed, uncompressed = struct.unpack("<II", fp.read(8))
    if have - 8 < compressed:
        raise ScanError(f"{path}: truncated: {compressed} bytes of compressed data announced, "
                        f"the file holds {have - 8}")
    if uncompressed != expected:
        raise ScanError(f"{path}: the header says POINTS {meta.points} ({expected} bytes), "
                        f"the compressed data announces {uncompressed} bytes")


def _read_pcd(path: Path, size: int) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    meta, offset = _read_header(path)
    missing = [axis for axis in "xyz" if axis not in meta.fields]
    if missing:
        shown = " ".join("_" if f.startswith(_PAD_PREFIX) else f for f in meta.fields)
        raise ScanError(f"{path}: no {', '.join(missing)} field{'s' * (len(missing) > 1)} "
                        f"(FIELDS {shown})")
    for axis in "xyz":
        count = meta.count[meta.fields.index(axis)]
        if count != 1:
            raise ScanError(f"{path}: field {axis} has COUNT {count}, expected 1")
    _check_data_size(path, meta, offset, size)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # np.loadtxt's "input contained no data"
            cloud = pypcd4.PointCloud.from_path(path)
    except (ValueError, RuntimeError, KeyError, struct.error) as exc:
        problem = str(exc).split(";")[0]  # numpy's loadtxt appends advice after a ';'
        raise ScanError(f"{path}: truncated or corrupt {meta.data.value} PCD data: "
                        f"{problem}") from None
    data = np.atleast_1d(cloud.pc_data)
    if len(data) < meta.points:
        raise ScanError(f"{path}: truncated: the header says POINTS {meta.points}, the data "
                        f"holds {len(data)} points")
    if len(data) > meta.points:
        raise ScanError(f"{path}: the header says POINTS {meta.points}, the data holds "
                        f"{len(data)} points")
    xyz = np.stack([data[a] for a in "xyz"], axis=1).astype(np.float32, copy=False)
    fields: dict[str, np.ndarray] = {}
    for name, count in zip(meta.fields, meta.count):
        if name in ("x", "y", "z") or name.startswith(_PAD_PREFIX):
            continue
        if count == 1:
            fields[name] = np.ascontiguousarray(data[name])
        else:
            fields[name] = np.stack([data[f"{name}__{i:04d}"] for i in range(count)], axis=1)
    return xyz, fields


def write_pcd(path: str | Path, xyz: np.ndarray, fields: dict[str, np.ndarray] | None = None
              ) -> Path:
    """
    Write (N, 3) points and (N,) per-point fields as a binary PCD v0.7 file (float32).

    ``read_scan`` reads it back; returns the path.
    """
    path = Path(path)
    xyz = np.asarray(xyz, dtype=np.float32).reshape(-1, 3)
    names = ["x", "y", "z"]
    columns = [xyz]
    for name, values in (fields or {}).items():
        values = np.asarray(values, dtype=np.float32).reshape(-1, 1)
        if len(values) != len(xyz):
            raise ValueError(f"write_pcd: field {name!r} has {len(values)} values for "
                             f"{len(xyz)} points")
        names.append(name)
        columns.append(values)
    data = np.concatenate(columns, axis=1)
    pypcd4.PointCloud.from_points(data, names, [np.float32] * len(names)).save(path)
    return path
