"""Importer: NASA GTM_DesignSim ``T2_polynomial_aerodatabase.mat`` -> the project's T2 database.

Reads the *original* MATLAB v5 file (one struct per table, see
``gtm/INVENTORY.md`` section 4) from the data directory and writes
``t2.npz`` + ``t2.json`` (tables, flap constants, provenance) with
:class:`upset_aero.database.AeroDatabase`. The numbers are not changed:
breakpoints and data are cast to float64 in their MATLAB axis order.

Run: ``python -m upset_aero_build.import_t2 [DATA_DIR] [OUT_DIR]`` (from ``fmus/aero``);
the aero FMU build calls :func:`import_t2` through ``bundle.prebuild``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from upset_aero.database import T2_DATABASE, AeroDatabase, DatabaseError, SourceFile, TableRecord, sha256_of

MAT_NAME = "T2_polynomial_aerodatabase.mat"
#: Path of the file inside the data directory.
MAT_RELATIVE = Path("gtm") / MAT_NAME
#: Where a user obtains the original file.
OBTAIN_FROM = ("NASA GTM_DesignSim repository (github, nasa/GTM_DesignSim), "
               "file gtm_design/config/T2_polynomial_aerodatabase.mat")
#: sha256 of the file at GTM_DesignSim commit d867066 (unchanged at HEAD 9717143),
#: from gtm/gtm_t2_aero_tables_meta.json source.sha256.
KNOWN_SHA256 = "7f34845a54bcecdd788f91226b6be6b386612b3cb691a42538854b4c49466f5c"
LICENSE = ("NASA Open Source Agreement 1.3 (GTM_DesignSim, LAR-17625-1). Copyright 2009 United States "
           "Government as represented by the Administrator of the National Aeronautics and Space "
           "Administration. No copyright is claimed in the United States under Title 17, U.S. Code. "
           "All Other Rights Reserved. Full text: documentation/NOSA-1.3-notice.txt in the aero FMU.")
CHANGE_LOG = ("Derived from NASA Original Software GTM_DesignSim (LAR-17625-1): the undamaged tables of "
              "T2_polynomial_aerodatabase.mat re-stored as float64 arrays (values and axis order "
              "unchanged) in the upset-sim database container; no NASA endorsement is implied.")

SIX = ("CX", "CY", "CZ", "Cl", "Cm", "Cn")
LONG = ("CX", "CZ", "Cm")
LAT = ("CY", "Cl", "Cn")

#: table -> (axis fields in the struct, in array order; output names). INVENTORY.md section 4.
TABLE_LAYOUT: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "C6_bas": (("alpha", "beta"), SIX),
    "dC3_sym": (("alpha", "beta"), LAT),
    "dC3_ele": (("alpha", "beta", "stab", "elev"), LONG),
    "dC6_ail": (("alpha", "beta", "ail"), SIX),
    "dC6_rud": (("alpha", "beta", "rud"), SIX),
    "dC6_spo": (("alpha", "beta", "spo"), SIX),
    "dC3_lgr": (("alpha", "gear"), LONG),
    "dC3_p": (("alpha", "phat"), LAT),
    "dC3_q": (("alpha", "qhat"), LONG),
    "dC3_r": (("alpha", "rhat"), LAT),
    "dC6_w": (("alpha", "what", "beta"), SIX),
}
FLAP_SEGMENTS = ("flaplob", "flaplib", "flaprib", "flaprob")


def _fail(path: Path, reason: str) -> DatabaseError:
    return DatabaseError(f"NASA T2 aero data file {path}: {reason}. Get the original from the "
                         f"{OBTAIN_FROM} and put it at <data dir>/{MAT_RELATIVE.as_posix()} "
                         "(data dir: $UPSET_DATA_DIR, default ../shared/data)")


def _field(struct: np.ndarray, name: str, table: str, path: Path) -> np.ndarray:
    if struct.dtype.names is None or name not in struct.dtype.names:
        raise _fail(path, f"struct '{table}' has no field '{name}'")
    return np.asarray(struct[0, 0][name])


def read_mat(path: Path) -> dict:
    """loadmat with errors that name the file."""
    import scipy.io

    if not path.is_file():
        raise _fail(path, "not found")
    try:
        return scipy.io.loadmat(str(path), squeeze_me=False, struct_as_record=True)
    except Exception as exc:  # scipy raises ValueError/TypeError/MatReadError on corrupt files
        raise _fail(path, f"cannot be read as a MATLAB 5 file ({type(exc).__name__}: {exc})") from exc


def build_database(path: Path, expect_sha256: str | None = KNOWN_SHA256) -> AeroDatabase:
    """Read the .mat and return the T2 database (not yet written)."""
    path = Path(path)
    mat = read_mat(path)
    digest = sha256_of(path)
    if expect_sha256 is not None and digest != expect_sha256:
        raise _fail(path, f"sha256 {digest} is not the GTM_DesignSim release ({expect_sha256}); "
                    "the file is corrupt or a different version")
    db = AeroDatabase(T2_DATABASE)
    for table, (axis_fields, outputs) in TABLE_LAYOUT.items():
        if table not in mat:
            raise _fail(path, f"table '{table}' missing")
        struct = mat[table]
        data = _field(struct, "data", table, path).astype(np.float64)
        if table == "dC3_lgr":  # the gear axis is implicit: [gear_up gear_down]
            bps = (_field(struct, "alpha", table, path).astype(np.float64).reshape(-1),
                   np.array([0.0, 1.0]))
        else:
            bps = tuple(_field(struct, f, table, path).astype(np.float64).reshape(-1) for f in axis_fields)
        shape = tuple(b.size for b in bps) + (len(outputs),)
        if data.shape != shape:
            raise _fail(path, f"table '{table}' has shape {data.shape}, expected {shape}")
        if not np.all(np.isfinite(data)):
            raise _fail(path, f"table '{table}' contains NaN or inf")
        note = ""
        for doc_field in ("dim", "doc", "note"):
            if struct.dtype.names and doc_field in struct.dtype.names:
                note += " ".join(str(x) for x in np.ravel(struct[0, 0][doc_field])) + " "
        db.add_table(TableRecord(table, axis_fields, bps, data, outputs, note.strip()))
    if "flaps" not in mat:
        raise _fail(path, "struct 'flaps' missing")
    for seg in FLAP_SEGMENTS:
        value = _field(mat["flaps"], seg, "flaps", path).astype(np.float64).reshape(-1)
        if value.size != 6:
            raise _fail(path, f"flaps.{seg} has {value.size} values, expected 6")
        db.add_constant(seg, value)
    version = " ".join(str(x) for x in np.ravel(mat.get("ver", [""])))
    db.sources.append(SourceFile(file=MAT_RELATIVE.as_posix(), sha256=digest,
                                 size_bytes=path.stat().st_size, obtain_from=OBTAIN_FROM,
                                 license=LICENSE, note=f"ver: {version}"))
    db.info.update({"importer": "upset_aero_build.import_t2", "change_log": CHANGE_LOG,
                    "conventions": "body axes [CX CY CZ Cl Cm Cn] about 25% MAC; angles in deg; "
                                   "rates nondimensional (b/2V, c/2V); see gtm/INVENTORY.md",
                    "not_imported": "dC6_damage (damage cases; the upset-sim T2 variant is undamaged)"})
    return db


LICENSE_RELATIVE = Path("gtm") / "LicenseAgreement.pdf"
LICENSE_BUNDLED = "NOSA-1.3-LicenseAgreement.pdf"


def import_t2(data_dir: Path, out_dir: Path) -> list[Path]:
    """Read ``<data_dir>/gtm/T2_polynomial_aerodatabase.mat``, write ``t2.npz``/``t2.json`` to out_dir.

    Also places the NOSA 1.3 agreement (``gtm/LicenseAgreement.pdf``, shipped with
    GTM_DesignSim) next to the database: NOSA 1.3 asks every redistribution to carry it.
    """
    data_dir, out_dir = Path(data_dir), Path(out_dir)
    db = build_database(data_dir / MAT_RELATIVE)
    written = db.save(out_dir)
    agreement = data_dir / LICENSE_RELATIVE
    if not agreement.is_file():
        raise DatabaseError(f"NASA licence file {agreement} not found; get LicenseAgreement.pdf from the "
                            "NASA GTM_DesignSim repository (top level) and put it there")
    target = out_dir / LICENSE_BUNDLED
    content = agreement.read_bytes()
    if not target.is_file() or target.read_bytes() != content:
        target.write_bytes(content)
    return written + [target]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    root = Path(__file__).resolve().parents[3]
    data_dir = Path(argv[0]) if argv else _default_data_dir(root)
    out_dir = Path(argv[1]) if len(argv) > 1 else root / "build" / "data" / "aero"
    for p in import_t2(data_dir, out_dir):
        print(p)
    return 0


def _default_data_dir(root: Path) -> Path:
    import os

    env = os.environ.get("UPSET_DATA_DIR")
    return Path(env) if env else root.parent / "shared" / "data"


if __name__ == "__main__":
    raise SystemExit(main())
