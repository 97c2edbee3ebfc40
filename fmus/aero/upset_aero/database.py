"""The project's own aerodynamic database container (written to ``build/data/aero/``).

Database names (file stems in the folder): :data:`T2_DATABASE` (NASA T2, ``upset_aero_build.import_t2``),
:data:`B747_DATABASE` (the digitised D6-30643 tables, ``upset_aero_build.import_b747``, read by
:func:`load_b747_tables`) and :data:`ENHANCED_DATABASE` (the enhanced tables derived from both,
``upset_aero_build.enhanced_tables``).

An :class:`AeroDatabase` is a set of gridded tables (named axes, stacked
outputs), constant vectors and a provenance record. On disk it is two files:

* ``<name>.npz`` - ``<table>__data`` and ``<table>__axis<k>`` arrays,
  ``<const>__const`` arrays (float64);
* ``<name>.json`` - table layout (axis names, outputs, notes), and the
  provenance: every source file with its sha256, size, where to obtain it and
  its license notice, the importer and the change-log statement the source
  license asks for (NOSA 1.3 clause 3C for the NASA data).

At run time :meth:`AeroDatabase.table` turns a record into a
:class:`~upset_aero.tables.Table`; axes with equal name and breakpoints are
returned as the *same* :class:`~upset_aero.tables.Axis` object, so one
:class:`~upset_aero.tables.PreLookup` per breakpoint vector serves every table
on it (thesis end of 3.4.3).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .tables import Axis, OutOfRange, Table

FORMAT_VERSION = 1
T2_DATABASE = "t2"
B747_DATABASE = "b747_d6_30643"
ENHANCED_DATABASE = "enhanced_b747"


class DatabaseError(RuntimeError):
    """A database file is missing, corrupt or inconsistent; the message names the file."""


@dataclass
class TableRecord:
    """One gridded table as stored: axis names and breakpoints, data, output names."""

    name: str
    axis_names: tuple[str, ...]
    breakpoints: tuple[np.ndarray, ...]
    data: np.ndarray
    outputs: tuple[str, ...]
    note: str = ""

    def __post_init__(self) -> None:
        self.breakpoints = tuple(np.asarray(b, dtype=np.float64).reshape(-1) for b in self.breakpoints)
        self.data = np.asarray(self.data, dtype=np.float64)
        shape = tuple(b.size for b in self.breakpoints) + (len(self.outputs),)
        if self.data.shape != shape:
            raise DatabaseError(f"table '{self.name}': data shape {self.data.shape} != {shape}")


@dataclass
class SourceFile:
    """Provenance of one source file read by an importer."""

    file: str            #: file name as read (relative to the data directory)
    sha256: str
    size_bytes: int
    obtain_from: str     #: where a user gets the original
    license: str         #: license notice (short form; full text in the FMU documentation)
    note: str = ""


def sha256_of(path: Path) -> str:
    """Hex sha256 of a file."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def write_npz_deterministic(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """``np.savez`` with fixed zip timestamps, so equal data give byte-identical files.

    The FMU build hashes the bundled data to decide whether to rebuild; numpy's
    own savez stamps the current time into the archive.
    """
    import io
    import zipfile

    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_STORED) as archive:
        for key, value in arrays.items():
            buffer = io.BytesIO()
            np.lib.format.write_array(buffer, np.ascontiguousarray(value), allow_pickle=False)
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            archive.writestr(info, buffer.getvalue())


@dataclass
class AeroDatabase:
    """Tables, constants and provenance of one source model (e.g. ``t2``)."""

    name: str
    tables: dict[str, TableRecord] = field(default_factory=dict)
    constants: dict[str, np.ndarray] = field(default_factory=dict)
    sources: list[SourceFile] = field(default_factory=list)
    info: dict[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._axes: dict[tuple[str, bytes], Axis] = {}

    # ---------------------------------------------------------------- building
    def add_table(self, record: TableRecord) -> None:
        self.tables[record.name] = record

    def add_constant(self, name: str, value: Sequence[float] | np.ndarray) -> None:
        self.constants[name] = np.asarray(value, dtype=np.float64)

    # ---------------------------------------------------------------- run time
    def axis(self, name: str, breakpoints: np.ndarray) -> Axis:
        """The shared :class:`Axis` for this name and breakpoint vector."""
        bp = np.asarray(breakpoints, dtype=np.float64).reshape(-1)
        key = (name, bp.tobytes())
        found = self._axes.get(key)
        if found is None:
            found = Axis(name, bp)
            self._axes[key] = found
        return found

    def record(self, name: str) -> TableRecord:
        try:
            return self.tables[name]
        except KeyError:
            raise DatabaseError(f"database '{self.name}': no table '{name}' "
                                f"(has {sorted(self.tables)})") from None

    def table(self, name: str, policy: OutOfRange | Sequence[OutOfRange],
              data: np.ndarray | None = None, outputs: Sequence[str] | None = None) -> Table:
        """Build a :class:`Table` from a record (optionally with derived data on the same grid)."""
        rec = self.record(name)
        axes = [self.axis(n, b) for n, b in zip(rec.axis_names, rec.breakpoints, strict=True)]
        return Table(name, axes, rec.data if data is None else data, policy,
                     rec.outputs if outputs is None else outputs)

    def constant(self, name: str) -> np.ndarray:
        try:
            return self.constants[name]
        except KeyError:
            raise DatabaseError(f"database '{self.name}': no constant '{name}'") from None

    # ---------------------------------------------------------------- files
    def paths(self, directory: Path) -> tuple[Path, Path]:
        return Path(directory) / f"{self.name}.npz", Path(directory) / f"{self.name}.json"

    def save(self, directory: Path) -> list[Path]:
        """Write ``<name>.npz`` and ``<name>.json`` into ``directory``; returns both paths."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        npz_path, json_path = self.paths(directory)
        arrays: dict[str, np.ndarray] = {}
        layout = {}
        for rec in self.tables.values():
            arrays[f"{rec.name}__data"] = rec.data
            for k, bp in enumerate(rec.breakpoints):
                arrays[f"{rec.name}__axis{k}"] = bp
            layout[rec.name] = {"axes": list(rec.axis_names), "outputs": list(rec.outputs),
                                "shape": list(rec.data.shape), "note": rec.note}
        for cname, value in self.constants.items():
            arrays[f"{cname}__const"] = value
        write_npz_deterministic(npz_path, arrays)
        meta = {
            "format_version": FORMAT_VERSION,
            "database": self.name,
            "tables": layout,
            "constants": sorted(self.constants),
            "sources": [vars(s) for s in self.sources],
            "info": self.info,
            "npz_sha256": sha256_of(npz_path),
        }
        json_path.write_text(json.dumps(meta, indent=1))
        return [npz_path, json_path]

    @classmethod
    def load(cls, directory: Path, name: str) -> AeroDatabase:
        """Read a database written by :meth:`save`; checks the npz against its recorded sha256."""
        npz_path, json_path = Path(directory) / f"{name}.npz", Path(directory) / f"{name}.json"
        for path in (npz_path, json_path):
            if not path.is_file():
                raise DatabaseError(f"aero database file {path} is missing; rebuild the aero FMU "
                                    "(master/build.py runs the importers)")
        try:
            meta = json.loads(json_path.read_text())
        except (OSError, ValueError) as exc:
            raise DatabaseError(f"aero database file {json_path} is not valid JSON: {exc}") from exc
        if meta.get("format_version") != FORMAT_VERSION:
            raise DatabaseError(f"{json_path}: format version {meta.get('format_version')} "
                                f"!= {FORMAT_VERSION}")
        if sha256_of(npz_path) != meta.get("npz_sha256"):
            raise DatabaseError(f"{npz_path}: sha256 does not match {json_path.name}; rebuild it")
        db = cls(name, info=meta.get("info", {}),
                 sources=[SourceFile(**s) for s in meta.get("sources", [])])
        with np.load(npz_path) as arrays:
            for tname, lay in meta["tables"].items():
                bps = tuple(arrays[f"{tname}__axis{k}"] for k in range(len(lay["axes"])))
                db.add_table(TableRecord(tname, tuple(lay["axes"]), bps, arrays[f"{tname}__data"],
                                         tuple(lay["outputs"]), lay.get("note", "")))
            for cname in meta["constants"]:
                db.add_constant(cname, arrays[f"{cname}__const"])
        return db


@dataclass
class B747Table:
    """One table of the B-747 database: its D6-30643 graph, axis variables, breakpoints and data."""

    key: str
    function: str
    graph: str
    variables: list[str]
    breakpoints: list[np.ndarray]
    data: np.ndarray
    notes: list[str] = field(default_factory=list)


def load_b747_tables(npz_path: Path) -> tuple[dict[str, B747Table], dict]:
    """Read the B-747 database (``b747_d6_30643.npz`` and its ``.json`` sidecar): tables by key and
    the sidecar metadata."""
    npz_path = Path(npz_path)
    meta_path = npz_path.with_suffix(".json")
    for p in (npz_path, meta_path):
        if not p.is_file():
            raise DatabaseError(f"B-747 database file missing: {p}; rebuild the aero FMU "
                                "(master/build.py runs the importers)")
    try:
        meta = json.loads(meta_path.read_text())
        with np.load(npz_path) as arrays:
            tables = {}
            for entry in meta["tables"]:
                key = entry["key"]
                bps = [np.asarray(arrays[f"{key}|bp{k}"]) for k in range(len(entry["variables"]))]
                tables[key] = B747Table(key, entry["function"], entry["graph"], list(entry["variables"]),
                                        bps, np.asarray(arrays[f"{key}|data"]), list(entry.get("notes", [])))
    except (KeyError, ValueError, OSError) as exc:
        raise DatabaseError(f"B-747 database {npz_path} is corrupt ({exc}); rebuild it") from exc
    return tables, meta
