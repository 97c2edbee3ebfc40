"""Variant dispatch of the aero unit: one coefficient set, its breakdown, forces and moments.

:class:`AeroModel` evaluates the selected variant for an
:class:`~upset_aero.state.AeroState` and returns an :class:`AeroResult`:

* the six stability-axis coefficients CL CD CY Cl Cm Cn (thesis eqs 3.15-3.20
  convert the body-axis T2 data), Cm about the CG (eq 3.9 term CL (x_cg - 0.25));
* the breakdown :data:`GROUPS` (basic, dynamic, all controls, each control
  group, other terms, the CG term), each a stability-axis 6-vector, summing to
  the total (thesis figs 3.17-3.18);
* body-axis coefficients and the forces [N] and moments [N.m] about the CG:
  F = q S [CX CY CZ], M = q S [b Cl, c Cm, b Cn] (body axes), q = rho V^2 / 2;
* the :class:`~upset_aero.state.OutOfDatabase` bit mask.

Variants: ``t2`` (NASA T2 data applied to the B-747, :mod:`.t2`),
``original_hold`` / ``original_extrapolate`` (baseline B-747,
:class:`upset_aero.b747.B747Original`), ``enhanced`` and ``roll`` (thesis 3.4,
:class:`upset_aero.enhanced_model.EnhancedB747`).

Reference geometry for every variant: the B-747-100 tables' S = 5500 ft2,
b = 195.68 ft, cbar = 27.31 ft (b747_facts.json ``geometry``); the thesis
applies the nondimensional T2 coefficients to the B-747 with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from upset_common.physics import FOOT

# Every variant's module is imported here, eagerly: pythonfmu may delete an FMU's extraction
# folder while its modules stay cached in the interpreter, so nothing may be imported lazily.
from .b747 import B747Original
from .database import AeroDatabase
from .enhanced_model import make_variant
from .import_b747 import DATABASE_NAME as B747_DATABASE
from .state import COEFFICIENTS, AeroState
from .t2 import T2Model, T2Options
from .tables import OutOfRange

FT = FOOT  #: m per ft


@dataclass(frozen=True)
class ReferenceGeometry:
    """Wing area [m2], span [m], mean aerodynamic chord [m], data reference point [fraction of MAC]."""

    area: float
    span: float
    chord: float
    reference_frac_mac: float = 0.25


#: B-747-100 reference geometry (b747_facts.json geometry.S_ft2, b_ft, cbar_ft,
#: reference_cg_frac_cbar; CR-2144 Table IX-3).
B747_GEOMETRY = ReferenceGeometry(area=5500.0 * FT * FT, span=195.68 * FT, chord=27.31 * FT)

#: Breakdown groups (rows of AeroResult.breakdown), stability axes.
CONTROL_GROUPS = ("elevator", "stabilizer", "aileron", "spoiler", "rudder", "flaps", "gear")
GROUPS = ("basic", "dynamic", "controls") + CONTROL_GROUPS + ("other", "cg")
_G = {g: i for i, g in enumerate(GROUPS)}

#: T2 term rows (upset_aero.t2.TERM_ROWS) -> GROUPS rows 0..10 and the total (row 11).
_T2_GROUPING = np.zeros((len(GROUPS), 10))
_T2_GROUPING[0, 0] = _T2_GROUPING[1, 1] = 1.0                   # basic, dynamic
_T2_GROUPING[2, 2:9] = 1.0                                      # controls
_T2_GROUPING[3:10, 2:9] = np.eye(7)                             # elevator .. gear
_T2_GROUPING[10, 9] = 1.0                                       # other
_T2_GROUPING[11, :] = 1.0                                       # total (the cg row is filled apart)

VARIANTS = ("t2", "original_hold", "original_extrapolate", "enhanced", "roll")


class AeroModelError(ValueError):
    """A variant or parameter cannot be used; the message names it."""


@dataclass
class AeroResult:
    """Outputs of one evaluation (see module doc); arrays are reused between calls."""

    coefficients: np.ndarray = field(default_factory=lambda: np.zeros(6))   # CL CD CY Cl Cm Cn
    breakdown: np.ndarray = field(default_factory=lambda: np.zeros((len(GROUPS), 6)))
    body: np.ndarray = field(default_factory=lambda: np.zeros(6))           # CX CY CZ Cl Cm Cn
    forces: np.ndarray = field(default_factory=lambda: np.zeros(3))         # [N] body axes
    moments: np.ndarray = field(default_factory=lambda: np.zeros(3))        # [N.m] body, about CG
    flags: int = 0

    def coefficient(self, name: str) -> float:
        return float(self.coefficients[COEFFICIENTS.index(name)])

    def term(self, group: str, name: str) -> float:
        return float(self.breakdown[_G[group], COEFFICIENTS.index(name)])


def body_to_stability_matrix(alpha: float) -> np.ndarray:
    """6x6 matrix: [CX CY CZ Cl Cm Cn]_body -> [CL CD CY Cl Cm Cn]_stability (eqs 3.15-3.20)."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    return np.array([
        [sa, 0.0, -ca, 0.0, 0.0, 0.0],     # CL = CX sin a - CZ cos a       (3.15)
        [-ca, 0.0, -sa, 0.0, 0.0, 0.0],    # CD = -CX cos a - CZ sin a      (3.16)
        [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],    # CY = CY                        (3.20)
        [0.0, 0.0, 0.0, ca, 0.0, sa],      # Cl_s = Cl cos a + Cn sin a     (3.18)
        [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],    # Cm = Cm                        (3.17)
        [0.0, 0.0, 0.0, -sa, 0.0, ca],     # Cn_s = -Cl sin a + Cn cos a    (3.19)
    ])


def stability_to_body(c: np.ndarray, alpha: float) -> np.ndarray:
    """[CL CD CY Cl Cm Cn]_stability -> [CX CY CZ Cl Cm Cn]_body (inverse of eqs 3.15-3.20)."""
    return body_to_stability_matrix(alpha).T @ np.asarray(c, dtype=np.float64)


class AeroModel:
    """The aero unit's core: variant selection, axis transforms, CG transfer, forces and moments.

    ``data_dir`` is the folder with the databases written by :mod:`.bundle`
    (``build/data/aero`` or the FMU's ``resources/aero``). ``cg_frac_mac`` is the
    CG position as a fraction of the MAC (0.25 = data reference point).
    ``t2_subtract_fo_zero_rate``: T2 forced-oscillation zero-rate offsets removed
    (default) or kept as GTM_DesignSim (docs/aero_t2.md).
    """

    def __init__(self, variant: str, data_dir: Path, cg_frac_mac: float = 0.25, aero_asym: int = 0,
                 geometry: ReferenceGeometry = B747_GEOMETRY, t2_options=None, t2_mapping=None,
                 t2_subtract_fo_zero_rate: bool = True) -> None:
        if variant not in VARIANTS:
            raise AeroModelError(f"variant '{variant}' unknown; choose one of {', '.join(VARIANTS)}")
        if not math.isfinite(cg_frac_mac) or not -0.5 <= cg_frac_mac <= 1.0:
            raise AeroModelError(f"cg_frac_mac = {cg_frac_mac} outside [-0.5, 1]")
        if aero_asym not in (-1, 0, 1):
            raise AeroModelError(f"aero_asym = {aero_asym} must be -1, 0 or +1")
        if aero_asym != 0 and variant != "roll":
            raise AeroModelError(f"aero_asym = {aero_asym} applies to the 'roll' variant only")
        self.variant = variant
        self.geometry = geometry
        self.cg_frac_mac = float(cg_frac_mac)
        self.result = AeroResult()
        data_dir = Path(data_dir)
        if variant in ("enhanced", "roll"):
            self._b747 = make_variant(variant, data_dir, cg_frac_mac=self.cg_frac_mac, aero_asym=aero_asym)
            self._evaluate = self._evaluate_b747
        elif variant == "t2":
            options = t2_options or T2Options(subtract_fo_zero_rate=bool(t2_subtract_fo_zero_rate),
                                              span=geometry.span, chord=geometry.chord)
            self._t2 = T2Model(AeroDatabase.load(data_dir, "t2"), options, t2_mapping)
            self._to_stability = body_to_stability_matrix(0.0).T.copy()
            self._grouped = np.zeros((len(GROUPS), 6))
            self._chord_over_span = geometry.chord / geometry.span
            self._evaluate = self._evaluate_t2
        else:
            policy = OutOfRange.HOLD if variant == "original_hold" else OutOfRange.EXTRAPOLATE
            self._b747 = B747Original(data_dir / f"{B747_DATABASE}.npz", policy, cg_frac_mac=self.cg_frac_mac)
            self._evaluate = self._evaluate_b747

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, state: AeroState) -> AeroResult:
        """Coefficients, breakdown, forces and moments for one state (SI)."""
        res = self.result
        self._evaluate(state, res)
        self._forces(state, res)
        return res

    def _evaluate_t2(self, state: AeroState, res: AeroResult) -> None:
        rows, flags = self._t2.evaluate(state)
        ca, sa = math.cos(state.alpha), math.sin(state.alpha)
        m = self._to_stability  # eqs 3.15-3.20, transposed, updated in place
        m[0, 0], m[0, 1], m[2, 0], m[2, 1] = sa, -ca, -ca, -sa
        m[3, 3], m[3, 5], m[5, 3], m[5, 5] = ca, -sa, sa, ca
        bd = res.breakdown
        # groups and total from the T2 term rows in one product, then to stability axes
        np.dot(np.dot(_T2_GROUPING, rows), m, out=self._grouped)
        bd[:11] = self._grouped[:11]
        total = self._grouped[11]
        # CG transfer: eq 3.9 CL (x_cg - 0.25) on Cm; side force on Cn (as the D6-30643 build-up)
        dcg = self.cg_frac_mac - self.geometry.reference_frac_mac
        cg = bd[11]
        cg[4] = total[0] * dcg
        cg[5] = total[2] * dcg * self._chord_over_span
        res.coefficients[:] = total
        res.coefficients[4] += cg[4]
        res.coefficients[5] += cg[5]
        res.flags = int(flags)

    def _evaluate_b747(self, state: AeroState, res: AeroResult) -> None:
        """B-747-based variants: rows already in :data:`GROUPS` order, plain floats."""
        rows, total, flags = self._b747.breakdown_rows(state)
        flat: list[float] = []
        for row in rows:
            flat += row
        res.breakdown.reshape(-1)[:] = flat     # one flat list converts twice as fast as nested
        res.coefficients[:] = total
        res.flags = flags

    def _forces(self, state: AeroState, res: AeroResult) -> None:
        """Body coefficients, forces [N] and moments [N.m] about the CG (module doc)."""
        c = res.coefficients
        ca, sa = math.cos(state.alpha), math.sin(state.alpha)
        CL, CD, CY, Cl_s, Cm, Cn_s = c.tolist()
        cx = CL * sa - CD * ca
        cz = -CL * ca - CD * sa
        cl_b = Cl_s * ca - Cn_s * sa
        cn_b = Cl_s * sa + Cn_s * ca
        res.body[:] = (cx, CY, cz, cl_b, Cm, cn_b)
        g = self.geometry
        qs = 0.5 * state.rho * state.V_tas * state.V_tas * g.area
        res.forces[:] = (qs * cx, qs * CY, qs * cz)
        res.moments[:] = (qs * g.span * cl_b, qs * g.chord * Cm, qs * g.span * cn_b)
