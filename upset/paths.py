"""Where the project keeps its units, builds, outputs and source data."""

from __future__ import annotations

import os
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parent.parent
FMUS_ROOT = PROJECT_ROOT / "fmus"
DEFAULT_BUILD_DIR = PROJECT_ROOT / "build"
OUT_ROOT = PROJECT_ROOT / "out"
#: Environment variable naming the source-data directory (NASA T2, B-747 tables).
DATA_DIR_ENV = "UPSET_DATA_DIR"


def default_data_dir() -> Path:
    """``$UPSET_DATA_DIR`` if set, else ``../shared/data`` beside the project."""
    env = os.environ.get(DATA_DIR_ENV)
    return Path(env) if env else PROJECT_ROOT.parent / "shared" / "data"
