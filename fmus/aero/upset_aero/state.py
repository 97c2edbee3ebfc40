# cython: boundscheck=False, wraparound=False
"""Inputs and outputs of an aerodynamic model evaluation (shared by every aero variant).

:class:`AeroState` is what the aero unit receives (ICD `docs/icd.md`, Aero
section), all SI: angles in rad, rates in rad/s, speeds in m/s, density in
kg/m3, heights in m. Control signs follow the ICD / thesis nomenclature:
elevator, stabilizer and ailerons positive trailing edge down, rudder positive
trailing edge left (nose-left yaw), spoilers positive up, flaps positive down.

:class:`AeroTerms` is what a model returns: the six stability-axis coefficients
(thesis eqs 3.7-3.12) split into named contributions (basic, dynamic, each
control group ...) plus an out-of-database bit mask (:class:`OutOfDatabase`).
:func:`to_stability_rows` turns rows of coefficients from body to stability axes on float64
buffers (thesis eqs 3.15-3.20).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, fields

import numpy as np

from upset_common.frames import stability_to_body_coefficients
from upset_common.physics import ISA_SEA_LEVEL_DENSITY

try:  # Cython is a build-time dependency: without it (or uncompiled) the plain-Python paths run
    import cython

    _COMPILED = cython.compiled
except ImportError:  # pragma: no cover - the run-time environment of an FMU
    _COMPILED = False

#: Coefficient order of every 6-vector in :class:`AeroTerms` (ICD order).
COEFFICIENTS: tuple[str, ...] = ("CL", "CD", "CY", "Cl", "Cm", "Cn")
N_SPOILERS = 12


class OutOfDatabase(enum.IntFlag):
    """Bits of ``AeroTerms.flags``: which input was outside the model's data."""

    NONE = 0
    ALPHA_LOW = 1       #: alpha below the lowest alpha breakpoint
    ALPHA_HIGH = 2      #: alpha above the highest alpha breakpoint
    BETA = 4            #: |beta| beyond the sideslip data
    MACH = 8            #: Mach beyond the Mach data
    ALTITUDE = 16       #: (density) altitude beyond the data
    CONTROL = 32        #: a surface deflection beyond its data / limits
    RATE = 64           #: a nondimensional angular rate beyond the data
    FLAPS = 128         #: flap angle beyond the flap data


@dataclass(frozen=True)
class AeroState:
    """Air-relative state and surface positions at one instant (SI, see module doc).

    ``p q r`` are body-axis rates; ``altitude`` is the CG height above ground
    (ground effect); ``nz`` the normal load factor (1 in level flight);
    ``spoilers`` the twelve panel deflections, panel 1 = left wing tip;
    ``gear`` 0 (up) .. 1 (down).
    """

    alpha: float
    beta: float
    V_tas: float
    p: float = 0.0
    q: float = 0.0
    r: float = 0.0
    alpha_dot: float = 0.0
    beta_dot: float = 0.0
    rho: float = ISA_SEA_LEVEL_DENSITY
    mach: float = 0.2
    altitude: float = 1000.0
    nz: float = 1.0
    elevator: float = 0.0
    stabilizer: float = 0.0
    aileron_left_inboard: float = 0.0
    aileron_left_outboard: float = 0.0
    aileron_right_inboard: float = 0.0
    aileron_right_outboard: float = 0.0
    spoilers: tuple[float, ...] = (0.0,) * N_SPOILERS
    rudder: float = 0.0
    flaps: float = 0.0
    gear: float = 0.0

    def validate(self) -> None:
        """Raise ValueError naming the first field that is NaN/inf or physically impossible."""
        sp = self.spoilers
        # fast path: a finite sum means every value is finite (NaN and inf propagate); only an
        # overflow of the sum or a failing check goes on to the field-by-field test below
        if (len(sp) == N_SPOILERS and self.V_tas > 0.0 and self.rho > 0.0 and self.mach >= 0.0
                and 0.0 <= self.gear <= 1.0 and math.isfinite(
                    self.alpha + self.beta + self.V_tas + self.p + self.q + self.r + self.alpha_dot
                    + self.beta_dot + self.rho + self.mach + self.altitude + self.nz + self.elevator
                    + self.stabilizer + self.aileron_left_inboard + self.aileron_left_outboard
                    + self.aileron_right_inboard + self.aileron_right_outboard + self.rudder
                    + self.flaps + self.gear + sum(sp))):
            return
        self._validate_fields()

    def _validate_fields(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "spoilers":
                if len(value) != N_SPOILERS:
                    raise ValueError(f"aero state: spoilers needs {N_SPOILERS} panels, got {len(value)}")
                for i, v in enumerate(value):
                    if not math.isfinite(v):
                        raise ValueError(f"aero state: spoiler_{i + 1} is not finite ({v})")
                continue
            if not math.isfinite(value):
                raise ValueError(f"aero state: {f.name} is not finite ({value})")
        if self.V_tas <= 0.0:
            raise ValueError(f"aero state: V_tas must be > 0 m/s, got {self.V_tas}")
        if self.rho <= 0.0:
            raise ValueError(f"aero state: rho must be > 0 kg/m3, got {self.rho}")
        if self.mach < 0.0:
            raise ValueError(f"aero state: mach must be >= 0, got {self.mach}")
        if not 0.0 <= self.gear <= 1.0:
            raise ValueError(f"aero state: gear must be in [0, 1], got {self.gear}")

    def mirrored(self) -> AeroState:
        """The mirror-image state (x-z plane): beta, p, r, beta_dot, left/right surfaces and rudder flip."""
        sp = self.spoilers
        return AeroState(
            alpha=self.alpha, beta=-self.beta, V_tas=self.V_tas,
            p=-self.p, q=self.q, r=-self.r, alpha_dot=self.alpha_dot, beta_dot=-self.beta_dot,
            rho=self.rho, mach=self.mach, altitude=self.altitude, nz=self.nz,
            elevator=self.elevator, stabilizer=self.stabilizer,
            aileron_left_inboard=self.aileron_right_inboard,
            aileron_left_outboard=self.aileron_right_outboard,
            aileron_right_inboard=self.aileron_left_inboard,
            aileron_right_outboard=self.aileron_left_outboard,
            spoilers=tuple(reversed(sp)), rudder=-self.rudder, flaps=self.flaps, gear=self.gear,
        )


class StateValues:
    """The fields of an :class:`AeroState` read once per evaluation (SI, as AeroState).

    Compiled, an extension type whose fields are C doubles (state.pxd), so the build-ups read C
    fields instead of Python attributes; :func:`values_of` fills one at the entry of an evaluation
    from an AeroState (uncompiled it returns the AeroState itself), the aero facade one from its
    inputs (:meth:`fill_inputs`).
    """

    def __init__(self) -> None:
        self.source = None
        self.alpha = self.beta = self.V_tas = self.p = self.q = self.r = 0.0
        self.alpha_dot = self.beta_dot = self.rho = self.mach = self.altitude = self.nz = 0.0
        self.elevator = self.stabilizer = self.rudder = self.flaps = self.gear = 0.0
        self.aileron_left_inboard = self.aileron_left_outboard = 0.0
        self.aileron_right_inboard = self.aileron_right_outboard = 0.0
        self.spoilers = (0.0,) * N_SPOILERS

    def fill(self, state) -> StateValues:
        """This object holding the fields of ``state`` (an AeroState, or a view of one); returned."""
        self.source = state
        self.alpha = state.alpha
        self.beta = state.beta
        self.V_tas = state.V_tas
        self.p = state.p
        self.q = state.q
        self.r = state.r
        self.alpha_dot = state.alpha_dot
        self.beta_dot = state.beta_dot
        self.rho = state.rho
        self.mach = state.mach
        self.altitude = state.altitude
        self.nz = state.nz
        self.elevator = state.elevator
        self.stabilizer = state.stabilizer
        self.aileron_left_inboard = state.aileron_left_inboard
        self.aileron_left_outboard = state.aileron_left_outboard
        self.aileron_right_inboard = state.aileron_right_inboard
        self.aileron_right_outboard = state.aileron_right_outboard
        self.spoilers = state.spoilers
        self.rudder = state.rudder
        self.flaps = state.flaps
        self.gear = state.gear
        return self

    def fill_inputs(self, attributes: dict, spoilers: tuple) -> StateValues:
        """This object holding the aero unit's inputs under their ICD names in ``attributes`` (a
        facade's instance ``__dict__``): the fields of the same name, ``mach`` = V_tas /
        speed_of_sound and the twelve ``spoilers``; returned."""
        self.source = None
        self.alpha = attributes["alpha"]
        self.beta = attributes["beta"]
        self.V_tas = attributes["V_tas"]
        self.p = attributes["p"]
        self.q = attributes["q"]
        self.r = attributes["r"]
        self.alpha_dot = attributes["alpha_dot"]
        self.beta_dot = attributes["beta_dot"]
        self.rho = attributes["rho"]
        self.mach = attributes["V_tas"] / attributes["speed_of_sound"]
        self.altitude = attributes["altitude"]
        self.nz = attributes["nz"]
        self.elevator = attributes["elevator"]
        self.stabilizer = attributes["stabilizer"]
        self.aileron_left_inboard = attributes["aileron_left_inboard"]
        self.aileron_left_outboard = attributes["aileron_left_outboard"]
        self.aileron_right_inboard = attributes["aileron_right_inboard"]
        self.aileron_right_outboard = attributes["aileron_right_outboard"]
        self.spoilers = spoilers
        self.rudder = attributes["rudder"]
        self.flaps = attributes["flaps"]
        self.gear = attributes["gear"]
        return self

    def as_state(self) -> AeroState:
        """The values as an :class:`AeroState`."""
        return AeroState(**{f.name: getattr(self, f.name) for f in fields(AeroState)})

    def validate(self) -> None:
        """:meth:`AeroState.validate` of the values (the source state's on a failing fast check, for
        its message)."""
        sp = self.spoilers
        if (len(sp) == N_SPOILERS and self.V_tas > 0.0 and self.rho > 0.0 and self.mach >= 0.0
                and 0.0 <= self.gear <= 1.0 and math.isfinite(
                    self.alpha + self.beta + self.V_tas + self.p + self.q + self.r + self.alpha_dot
                    + self.beta_dot + self.rho + self.mach + self.altitude + self.nz + self.elevator
                    + self.stabilizer + self.aileron_left_inboard + self.aileron_left_outboard
                    + self.aileron_right_inboard + self.aileron_right_outboard + self.rudder
                    + self.flaps + self.gear + sum(sp))):
            return
        (self.source if self.source is not None else self.as_state()).validate()


def values_of(state, scratch: StateValues):
    """What a build-up reads ``state`` through: compiled, ``scratch`` filled from it (``state`` itself
    if it is a :class:`StateValues` already); uncompiled, ``state``."""
    if not _COMPILED or type(state) is StateValues:
        return state
    return scratch.fill(state)


@dataclass
class AeroTerms:
    """Stability-axis coefficients with their breakdown.

    ``total`` and every entry of ``terms`` are float 6-vectors in the order
    :data:`COEFFICIENTS` (CL CD CY Cl Cm Cn); ``sum(terms.values()) == total``.
    ``flags`` is an :class:`OutOfDatabase` bit mask.
    """

    total: np.ndarray
    terms: dict[str, np.ndarray] = field(default_factory=dict)
    flags: int = 0

    def __getattr__(self, name: str) -> float:
        if name in COEFFICIENTS:
            return float(self.total[COEFFICIENTS.index(name)])
        raise AttributeError(name)

    def term(self, group: str, coefficient: str) -> float:
        """One coefficient of one group (0.0 if the group is absent)."""
        vec = self.terms.get(group)
        return 0.0 if vec is None else float(vec[COEFFICIENTS.index(coefficient)])

    def body_coefficients(self, alpha: float) -> np.ndarray:
        """Body-axis (CX, CY, CZ, Cl, Cm, Cn): inverse of eqs 3.15-3.20 at angle of attack alpha [rad]."""
        ca, sa = math.cos(alpha), math.sin(alpha)
        return np.array(stability_to_body_coefficients([float(v) for v in self.total], ca, sa))


def to_stability_rows(src, s, dst, d, n, ca: float, sa: float) -> None:
    """``n`` rows of 6 from ``src[s:]`` turned from body to stability axes into ``dst[d:]`` (thesis
    eqs 3.15-3.20: the operations of ``upset_common.frames.body_to_stability_coefficients``, on
    float64 buffers, not the same one; ``s``, ``d``, ``n`` ints)."""
    for _ in range(n):
        cx = src[s]
        cz = src[s + 2]
        cl = src[s + 3]
        cn = src[s + 5]
        dst[d] = cx * sa - cz * ca
        dst[d + 1] = -cx * ca - cz * sa
        dst[d + 2] = src[s + 1]
        dst[d + 3] = cl * ca + cn * sa
        dst[d + 4] = src[s + 4]
        dst[d + 5] = -cl * sa + cn * ca
        s += 6
        d += 6
