"""T2 importer: reads the original GTM_DesignSim .mat, writes the project database with provenance."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from upset.build import default_data_dir
from upset_aero.database import AeroDatabase, DatabaseError
from upset_aero_build.import_t2 import KNOWN_SHA256, MAT_RELATIVE, TABLE_LAYOUT, import_t2

DATA_DIR = default_data_dir()
MAT = DATA_DIR / MAT_RELATIVE
pytestmark = pytest.mark.skipif(not MAT.is_file(), reason=f"T2 source data not found at {MAT}")


@pytest.fixture(scope="module")
def t2_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("t2db")
    import_t2(DATA_DIR, out)
    return out


def test_database_equals_independent_npz_conversion(t2_dir):
    """The values read from the .mat equal the separately converted npz (gtm/ folder) element by element."""
    db = AeroDatabase.load(t2_dir, "t2")
    reference = np.load(DATA_DIR / "gtm" / "gtm_t2_aero_tables.npz")
    assert set(db.tables) == set(TABLE_LAYOUT)
    for name, record in db.tables.items():
        np.testing.assert_array_equal(record.data, reference[f"{name}__data"], err_msg=name)
    for seg in ("flaplob", "flaplib", "flaprib", "flaprob"):
        np.testing.assert_array_equal(db.constant(seg), reference[f"flaps__{seg}"].reshape(-1))
    # INVENTORY section 4 grids
    alpha = db.tables["C6_bas"].breakpoints[0]
    assert alpha.size == 32 and alpha[0] == -5 and alpha[-1] == 85
    assert list(db.tables["dC6_rud"].breakpoints[2]) == [-45, -30, -10, 0]
    assert list(db.tables["dC6_spo"].breakpoints[2]) == [0, 30, 65]
    assert db.tables["dC3_q"].breakpoints[0][-1] == 50 and db.tables["dC3_r"].breakpoints[0][-1] == 60


def test_provenance_is_stored(t2_dir):
    meta = json.loads((t2_dir / "t2.json").read_text())
    (source,) = meta["sources"]
    assert source["file"] == "gtm/T2_polynomial_aerodatabase.mat"
    assert source["sha256"] == KNOWN_SHA256
    assert source["size_bytes"] == MAT.stat().st_size
    assert "GTM_DesignSim" in source["obtain_from"]
    assert "NASA Open Source Agreement 1.3" in source["license"]
    assert "Copyright 2009 United States Government" in source["license"]
    assert "Derived from NASA Original Software" in meta["info"]["change_log"]
    assert (t2_dir / "NOSA-1.3-LicenseAgreement.pdf").read_bytes()[:4] == b"%PDF"


def test_output_is_deterministic(t2_dir, tmp_path):
    import_t2(DATA_DIR, tmp_path)
    assert (tmp_path / "t2.npz").read_bytes() == (t2_dir / "t2.npz").read_bytes()


def test_missing_file_names_file_and_source(tmp_path):
    with pytest.raises(DatabaseError) as info:
        import_t2(tmp_path, tmp_path / "out")
    message = str(info.value)
    assert "T2_polynomial_aerodatabase.mat" in message
    assert "not found" in message
    assert "GTM_DesignSim" in message and "gtm_design/config/T2_polynomial_aerodatabase.mat" in message


@pytest.mark.parametrize("damage", ["garbage", "truncated", "flipped"])
def test_corrupt_file_names_file_and_source(tmp_path, damage):
    data = tmp_path / "data"
    (data / "gtm").mkdir(parents=True)
    shutil.copy(DATA_DIR / "gtm" / "LicenseAgreement.pdf", data / "gtm")
    original = MAT.read_bytes()
    if damage == "garbage":
        content = b"not a MATLAB file at all" * 100
    elif damage == "truncated":
        content = original[: len(original) // 2]
    else:  # one byte changed inside the data: readable, caught by the checksum
        content = bytearray(original)
        content[-1000] ^= 0xFF
        content = bytes(content)
    (data / MAT_RELATIVE).write_bytes(content)
    with pytest.raises(DatabaseError) as info:
        import_t2(data, tmp_path / "out")
    message = str(info.value)
    assert str(data / MAT_RELATIVE) in message
    assert "GTM_DesignSim" in message


def test_corrupt_database_is_rejected_at_load(t2_dir, tmp_path):
    for name in ("t2.npz", "t2.json"):
        shutil.copy(t2_dir / name, tmp_path / name)
    with open(tmp_path / "t2.npz", "r+b") as handle:
        handle.seek(5000)
        handle.write(b"\x00\x01\x02\x03")
    with pytest.raises(DatabaseError, match="t2.npz"):
        AeroDatabase.load(tmp_path, "t2")
    with pytest.raises(DatabaseError, match="missing"):
        AeroDatabase.load(tmp_path / "nowhere", "t2")


def test_prebuild_hook_writes_the_bundled_folder(tmp_path):
    from upset_aero_build.bundle import prebuild

    (folder,) = prebuild(DATA_DIR, tmp_path)
    assert folder == tmp_path / "data" / "aero"
    names = {p.name for p in folder.iterdir()}
    assert {"t2.npz", "t2.json", "NOSA-1.3-LicenseAgreement.pdf"} <= names
    from upset_aero_build import import_b747

    if hasattr(import_b747, "import_b747") and (DATA_DIR / "b747").is_dir():
        assert any(n.startswith("b747") and n.endswith(".npz") for n in names)


def test_prebuild_is_skipped_while_its_data_code_and_outputs_are_unchanged(tmp_path):
    import shutil

    from upset_aero_build.bundle import prebuild

    data = tmp_path / "data_copy"
    for folder in ("gtm", "b747"):
        shutil.copytree(DATA_DIR / folder, data / folder)
    build = tmp_path / "build"
    (folder,) = prebuild(data, build)
    enhanced = folder / "enhanced_b747.npz"
    first = enhanced.stat().st_mtime_ns
    prebuild(data, build)
    assert enhanced.stat().st_mtime_ns == first                 # skipped: nothing changed
    (folder / "t2.json").unlink()
    prebuild(data, build)
    assert (folder / "t2.json").is_file() and enhanced.stat().st_mtime_ns != first   # an output was lost
    second = enhanced.stat().st_mtime_ns
    meta = data / "gtm" / "gtm_t2_params.json"
    meta.write_text(meta.read_text() + "\n")                    # a source file changed
    prebuild(data, build)
    assert enhanced.stat().st_mtime_ns != second
    shutil.rmtree(data / "gtm")                                 # missing data: the importer's error
    with pytest.raises(DatabaseError, match="T2_polynomial_aerodatabase.mat: not found"):
        prebuild(data, build)
