"""Prebuild hook of the aero FMU: import the source databases into ``build/data/aero/``.

``master/build.py`` calls :func:`prebuild` before packing the FMU; the returned
folder is bundled as ``resources/aero/`` and read at run time by
:class:`upset_aero.model.AeroModel`.

The import takes a few seconds (the enhanced tables most of it), so it is skipped when the folder
already holds what the same source data and the same ``upset_aero``, ``upset_aero_build`` and
``upset_common`` code wrote: a stamp file beside the folder (``build/data/aero.prebuild.json``,
not bundled) records a digest of them and the files written.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

#: Source data folders (under the data directory) the importers read.
SOURCE_FOLDERS = ("gtm", "b747")


def prebuild(data_dir: Path, build_dir: Path) -> list[Path]:
    """Write the T2 and B-747 databases, then the enhanced tables derived from both; return the folder."""
    from upset_aero_build.enhanced_tables import build_enhanced_database
    from upset_aero_build.import_b747 import import_b747
    from upset_aero_build.import_t2 import import_t2

    out_dir = Path(build_dir) / "data" / "aero"
    stamp = out_dir.with_name("aero.prebuild.json")
    digest = inputs_digest(Path(data_dir))
    if _up_to_date(out_dir, stamp, digest):
        return [out_dir]
    out_dir.mkdir(parents=True, exist_ok=True)
    stamp.unlink(missing_ok=True)
    import_t2(Path(data_dir), out_dir)
    import_b747(Path(data_dir), out_dir)
    build_enhanced_database(out_dir)
    written = sorted(p.name for p in out_dir.iterdir() if p.is_file())
    stamp.write_text(json.dumps({"digest": digest, "files": written}))
    return [out_dir]


def inputs_digest(data_dir: Path) -> str:
    """sha256 over the ``upset_aero``, ``upset_aero_build`` and ``upset_common`` sources and every
    file of the source data folders."""
    import upset_aero
    import upset_common

    digest = hashlib.sha256()
    packages = [Path(m.__file__).resolve().parent for m in (upset_aero, upset_common)]
    packages.insert(1, Path(__file__).resolve().parent)
    groups = [(package, sorted(package.glob("*.py"))) for package in packages]
    groups.append((data_dir, sorted(p for folder in SOURCE_FOLDERS for p in (data_dir / folder).rglob("*")
                                    if p.is_file())))
    for root, paths in groups:
        for path in paths:
            digest.update(f"{root.name}/{path.relative_to(root)}".encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def _up_to_date(out_dir: Path, stamp: Path, digest: str) -> bool:
    try:
        recorded = json.loads(stamp.read_text())
    except (OSError, ValueError):
        return False
    return recorded.get("digest") == digest and all((out_dir / name).is_file()
                                                    for name in recorded.get("files", ()))
