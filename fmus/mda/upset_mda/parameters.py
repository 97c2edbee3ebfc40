"""Named MDA parameter sets, read from TOML files (``parameter_sets/<name>.toml``).

A file may name a ``base`` set; its tables are then merged key by key over the base set, so an
alternative only writes what it changes.  Every key is checked: unknown keys, wrong lengths and
non-positive break frequencies are errors naming the file and the key.  Units: break frequencies
rad/s, angles deg (keys ending ``_deg``), lengths m, specific force m/s2, rates rad/s.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .constants import G
from .hexapod import HexapodGeometry

PARAMETER_SET_DIR = Path(__file__).resolve().parent / "parameter_sets"


class ParameterSetError(ValueError):
    """A parameter set is missing or wrong; the message names the file and the key."""


Triple = tuple[float, float, float]


@dataclass(frozen=True)
class Scaling:
    """Input scaling and soft limiting (MOTION_ENV_QLC 1.2 step 1), axes x y z / p q r."""

    force_gain: Triple = (0.5, 0.5, 0.5)
    rate_gain: Triple = (0.5, 0.5, 0.5)
    #: Soft limit on the aircraft specific-force deviation from (0, 0, -g), before the gain [m/s2].
    force_limit: Triple = (G, G, 14.7)
    #: Soft limit on the aircraft body rates, before the gain [rad/s].
    rate_limit: Triple = (0.6, 0.6, 0.6)
    #: Fraction of the limit up to which the limiter is the identity.
    knee: float = 0.7


@dataclass(frozen=True)
class Translational:
    """W_h = s^2/(s^2 + 2 zeta wn s + wn^2) * s/(s + wb) per inertial axis (x y z)."""

    omega_n: Triple = (2.0, 2.0, 4.0)
    zeta: Triple = (1.0, 1.0, 1.0)
    omega_b: Triple = (0.5, 0.5, 1.0)


@dataclass(frozen=True)
class Rotational:
    """Rotational high-pass on the Euler rates (roll pitch yaw), order 1, 2 or 3.

    order 1: s/(s + omega); 2: s^2/(s^2 + 2 zeta omega s + omega^2); 3: the second-order form
    times s/(s + omega_b).
    """

    order: int = 1
    omega: Triple = (0.7, 0.7, 0.5)
    zeta: Triple = (1.0, 1.0, 1.0)
    omega_b: Triple = (0.2, 0.2, 0.2)


@dataclass(frozen=True)
class Tilt:
    """Tilt coordination: W_L = wL^2/(s^2 + 2 zeta wL s + wL^2), then angle and rate limits."""

    omega: float = 1.0
    zeta: float = 1.0
    rate_limit_deg: float = 3.0
    angle_limit_deg: float = 15.0


@dataclass(frozen=True)
class BodyFrame:
    """Optional body-frame first-order high-pass stage s/(s + omega) before the inertial filters."""

    enabled: bool = False
    omega_force: Triple = (0.3, 0.3, 0.3)
    omega_rate: Triple = (0.3, 0.3, 0.3)


@dataclass(frozen=True)
class Limiting:
    """Actuator software limiting (MOTION_ENV_QLC 1.6)."""

    #: Margin kept free of the stroke end [m]: usable travel = stroke - margin.
    margin: float = 0.027
    #: Deceleration a leg can always brake with [m/s2]: v^2 <= 2 a (e_lim - |e|).
    brake_acceleration: float = 5.0
    #: Scale the filter states with the pose when a limit acts (back-calculation).
    anti_windup: bool = True


@dataclass(frozen=True)
class Cockpit:
    """Where the pilot's head is, from the upper-joint centroid in platform axes [m]."""

    pilot_offset: Triple = (0.0, 0.0, -1.0)


@dataclass(frozen=True)
class MdaParameters:
    """One complete parameter set."""

    name: str
    description: str = ""
    scaling: Scaling = field(default_factory=Scaling)
    translational: Translational = field(default_factory=Translational)
    rotational: Rotational = field(default_factory=Rotational)
    tilt: Tilt = field(default_factory=Tilt)
    body_frame: BodyFrame = field(default_factory=BodyFrame)
    hexapod: HexapodGeometry = field(default_factory=HexapodGeometry)
    limiting: Limiting = field(default_factory=Limiting)
    cockpit: Cockpit = field(default_factory=Cockpit)
    source: str = ""

    @property
    def usable_extension(self) -> float:
        """Software travel limit e_lim = stroke - margin [m]."""
        return self.hexapod.stroke - self.limiting.margin

    def with_scale(self, scale: float) -> MdaParameters:
        """Copy with every force and rate gain set to ``scale``."""
        import dataclasses

        if not (math.isfinite(scale) and 0.0 < scale <= 1.0):
            raise ParameterSetError(f"scale override {scale!r} must lie in (0, 1]")
        scaling = dataclasses.replace(self.scaling, force_gain=(scale,) * 3, rate_gain=(scale,) * 3)
        return dataclasses.replace(self, scaling=scaling)


_SECTIONS = {
    "scaling": Scaling, "translational": Translational, "rotational": Rotational, "tilt": Tilt,
    "body_frame": BodyFrame, "hexapod": HexapodGeometry, "limiting": Limiting, "cockpit": Cockpit,
}
_POSITIVE = {
    "translational": ("omega_n", "zeta", "omega_b"), "rotational": ("omega", "zeta", "omega_b"),
    "tilt": ("omega", "zeta", "rate_limit_deg", "angle_limit_deg"),
    "body_frame": ("omega_force", "omega_rate"), "scaling": ("force_gain", "rate_gain", "force_limit",
                                                             "rate_limit", "knee"),
    "limiting": ("margin", "brake_acceleration"),
}


def available_sets() -> list[str]:
    """Names of the bundled parameter sets."""
    return sorted(p.stem for p in PARAMETER_SET_DIR.glob("*.toml"))


def load_parameter_set(name_or_path: str | Path) -> MdaParameters:
    """Load a bundled set by name (``"cw2_like"``) or a TOML file by path."""
    path = _resolve(name_or_path)
    raw = _read_merged(path, seen=())
    return _build(raw, path)


def _resolve(name_or_path: str | Path) -> Path:
    text = str(name_or_path)
    if text.endswith(".toml") or "/" in text or "\\" in text:
        path = Path(text)
        if not path.is_file():
            raise ParameterSetError(f"parameter file '{path}' does not exist")
        return path
    path = PARAMETER_SET_DIR / f"{text}.toml"
    if not path.is_file():
        raise ParameterSetError(f"unknown parameter_set '{text}'; available: {', '.join(available_sets())}")
    return path


def _read_merged(path: Path, seen: tuple[Path, ...]) -> dict[str, Any]:
    if path in seen:
        raise ParameterSetError(f"parameter file '{path}': circular 'base' chain")
    try:
        raw = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ParameterSetError(f"parameter file '{path}': {exc}") from exc
    base_name = raw.pop("base", None)
    if base_name is None:
        return raw
    merged = _read_merged(_resolve(base_name), seen + (path,))
    merged.pop("name", None)
    merged.pop("description", None)
    for key, value in raw.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = {**merged[key], **value}
        else:
            merged[key] = value
    return merged


def _build(raw: dict[str, Any], path: Path) -> MdaParameters:
    where = f"parameter file '{path}'"
    unknown = set(raw) - set(_SECTIONS) - {"name", "description"}
    if unknown:
        raise ParameterSetError(f"{where}: unknown table(s) {sorted(unknown)}")
    if "name" not in raw:
        raise ParameterSetError(f"{where}: missing 'name'")
    sections = {}
    for section, cls in _SECTIONS.items():
        table = dict(raw.get(section, {}))
        defaults = cls()
        for key, value in table.items():
            if not hasattr(defaults, key):
                raise ParameterSetError(f"{where}: unknown key '{section}.{key}'")
            table[key] = _coerce(value, getattr(defaults, key), f"{where}: '{section}.{key}'")
        for key in _POSITIVE.get(section, ()):
            value = table.get(key, getattr(defaults, key))
            values = value if isinstance(value, tuple) else (value,)
            if not all(math.isfinite(v) and v > 0.0 for v in values):
                raise ParameterSetError(f"{where}: '{section}.{key}' = {value!r} must be positive")
        sections[section] = cls(**table)
    rot = sections["rotational"]
    if rot.order not in (1, 2, 3):
        raise ParameterSetError(f"{where}: 'rotational.order' = {rot.order} must be 1, 2 or 3")
    knee = sections["scaling"].knee
    if not knee < 1.0:
        raise ParameterSetError(f"{where}: 'scaling.knee' = {knee} must be below 1")
    return MdaParameters(name=str(raw["name"]), description=str(raw.get("description", "")),
                         source=str(path), **sections)


def _coerce(value: Any, default: Any, where: str) -> Any:
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ParameterSetError(f"{where} must be true or false, got {value!r}")
        return value
    if isinstance(default, tuple):
        if not (isinstance(value, list) and len(value) == len(default)):
            raise ParameterSetError(f"{where} must be a list of {len(default)} numbers, got {value!r}")
        return tuple(_number(v, where) for v in value)
    if isinstance(default, int) and not isinstance(default, bool):
        if not isinstance(value, int) or isinstance(value, bool):
            raise ParameterSetError(f"{where} must be an integer, got {value!r}")
        return value
    return _number(value, where)


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ParameterSetError(f"{where} must be a finite number, got {value!r}")
    return float(value)
