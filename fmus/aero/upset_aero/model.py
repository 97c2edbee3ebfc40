# cython: boundscheck=False, wraparound=False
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

Variants (:mod:`.variants`): ``t2`` (NASA T2 data applied to the B-747,
:mod:`.t2_build_up`), ``original_hold`` / ``original_extrapolate`` (baseline B-747,
:mod:`.b747_build_up`), ``enhanced`` and ``roll`` (thesis 3.4, :mod:`.pseudo_codes`,
:mod:`.dynamic`).

Reference geometry for every variant: the B-747-100 tables' S = 5500 ft2,
b = 195.68 ft, cbar = 27.31 ft (b747_facts.json ``geometry``); the thesis
applies the nondimensional T2 coefficients to the B-747 with it.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from upset_common.physics import FOOT

try:  # Cython is a build-time dependency: without it (or uncompiled) the plain-Python paths run
    import cython

    _COMPILED = cython.compiled
except ImportError:  # pragma: no cover - the run-time environment of an FMU
    _COMPILED = False

# Every variant's module is imported here, eagerly: pythonfmu may delete an FMU's extraction
# folder while its modules stay cached in the interpreter, so nothing may be imported lazily.
from .state import COEFFICIENTS, AeroState, StateValues, values_of
from .variants import (
    BODY_AT,
    BREAKDOWN_AT,
    COEFFICIENTS_AT,
    FORCES_AT,
    GROUPS,
    MOMENTS_AT,
    RESULT_SIZE,
    VARIANTS,
    make_variant,
)

_G = {g: i for i, g in enumerate(GROUPS)}
#: Typed copies of the result layout's offsets (C integers when compiled, model.pxd).
_COEF, _BODY, _FORCES, _MOMENTS = COEFFICIENTS_AT, BODY_AT, FORCES_AT, MOMENTS_AT


@dataclass(frozen=True)
class ReferenceGeometry:
    """Wing area [m2], span [m], mean aerodynamic chord [m], data reference point [fraction of MAC]."""

    area: float
    span: float
    chord: float
    reference_frac_mac: float = 0.25


#: B-747-100 reference geometry (b747_facts.json geometry.S_ft2, b_ft, cbar_ft,
#: reference_cg_frac_cbar; CR-2144 Table IX-3).
B747_GEOMETRY = ReferenceGeometry(area=5500.0 * FOOT * FOOT, span=195.68 * FOOT, chord=27.31 * FOOT)


class AeroModelError(ValueError):
    """A variant or parameter cannot be used; the message names it."""


class AeroResult:
    """Outputs of one evaluation (see module doc), reused between calls.

    ``values`` holds them all as one float64 buffer (layout of :mod:`.variants`:
    ``COEFFICIENTS_AT`` ...), which the variants write; the arrays are views of it:
    ``coefficients`` (CL CD CY Cl Cm Cn), ``breakdown`` (:data:`GROUPS` x 6), ``body``
    (CX CY CZ Cl Cm Cn), ``forces`` [N] body axes, ``moments`` [N.m] body axes about the CG.
    """

    def __init__(self) -> None:
        self.values = array("d", bytes(8 * RESULT_SIZE))
        view = np.frombuffer(self.values, dtype=np.float64)
        self.coefficients = view[COEFFICIENTS_AT:COEFFICIENTS_AT + 6]
        self.forces = view[FORCES_AT:FORCES_AT + 3]
        self.moments = view[MOMENTS_AT:MOMENTS_AT + 3]
        self.breakdown = view[BREAKDOWN_AT:BREAKDOWN_AT + 6 * len(GROUPS)].reshape(len(GROUPS), 6)
        self.body = view[BODY_AT:BODY_AT + 6]
        self.flags = 0

    def coefficient(self, name: str) -> float:
        return float(self.coefficients[COEFFICIENTS.index(name)])

    def term(self, group: str, name: str) -> float:
        return float(self.breakdown[_G[group], COEFFICIENTS.index(name)])


class AeroModel:
    """The aero unit's core: variant selection, CG transfer, forces and moments.

    Compiled, an extension type with C fields (model.pxd): the geometry as doubles, the result's
    buffer a typed view, the forces and moments a typed C function.

    ``data_dir`` is the folder with the databases the aero prebuild writes
    (``build/data/aero`` or the FMU's ``resources/aero``). ``cg_frac_mac`` is the
    CG position as a fraction of the MAC (0.25 = data reference point).
    ``t2_subtract_fo_zero_rate``: T2 forced-oscillation zero-rate offsets removed
    (default) or kept as GTM_DesignSim (docs/aero_t2.md).
    """

    def __init__(self, variant: str, data_dir: Path, cg_frac_mac: float = 0.25, aero_asym: int = 0,
                 geometry: ReferenceGeometry = B747_GEOMETRY, t2_options=None, t2_mapping=None,
                 t2_subtract_fo_zero_rate: bool = True, enhanced_options=None) -> None:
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
        self._values = self.result.values
        self._state_values = StateValues()
        self._area, self._span, self._chord = geometry.area, geometry.span, geometry.chord
        #: the variant's own model (:mod:`.variants`)
        self.variant_model = make_variant(
            variant, Path(data_dir), cg_frac_mac=self.cg_frac_mac, aero_asym=aero_asym, span=geometry.span,
            chord=geometry.chord, reference_frac_mac=geometry.reference_frac_mac, options=enhanced_options,
            t2_options=t2_options, t2_mapping=t2_mapping, t2_subtract_fo_zero_rate=t2_subtract_fo_zero_rate)

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, state: AeroState) -> AeroResult:
        """Coefficients, breakdown, forces and moments for one state (SI)."""
        res = self.result
        st = values_of(state, self._state_values)     # the fields read once (compiled: C doubles)
        self.variant_model.evaluate_into(st, res)
        _forces_into(self._values, st.alpha, st.rho, st.V_tas, self._area, self._span, self._chord)
        return res

    def output_list(self, n) -> list | None:
        """The last result's first ``n`` values (:data:`upset_aero.variants` layout order; at most
        the buffer's size) as a new list of floats, or None when one of them is NaN or infinite
        (:meth:`first_not_finite` gives its position). Compiled, a C loop on the buffer."""
        self._checked_count(n)
        if not _COMPILED:
            listed = self.result.values.tolist()[:n]
            total = sum(listed)
            if total - total and self.first_not_finite(n) >= 0:   # NaN when a value is not finite
                return None
            return listed
        values = self._values
        if self.first_not_finite(n) >= 0:
            return None
        out = [None] * n
        for i in range(n):
            out[i] = values[i]
        return out

    def _checked_count(self, n) -> int:
        """``n``, the number of values asked for; more than the result's buffer holds is an error."""
        if n > len(self._values):
            raise ValueError(f"aero: {n} outputs asked of a result of {len(self._values)} values")
        return n

    def first_not_finite(self, n) -> int:
        """Position of the first NaN or infinite value among the buffer's first ``n``, else -1."""
        values = self._values
        for i in range(n):
            x = values[i]
            if x - x != 0.0:     # NaN for NaN and infinities
                return i
        return -1


def _forces_into(v, alpha: float, rho: float, v_tas: float, area: float, span: float, chord: float) -> None:
    """In ``v`` (AeroResult.values): the body coefficients from the stability-axis ones (the
    operations of ``upset_common.frames.stability_to_body_coefficients``, inverse of thesis eqs
    3.15-3.20), the forces [N] and the moments [N.m] about the CG, body axes (module doc);
    ``alpha`` [rad], ``rho`` [kg/m3], ``v_tas`` [m/s], ``area`` [m2], ``span``, ``chord`` [m]."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    c = _COEF
    lift, drag, cy, cl, cm, cn = v[c], v[c + 1], v[c + 2], v[c + 3], v[c + 4], v[c + 5]
    cx = lift * sa - drag * ca
    cz = -lift * ca - drag * sa
    cl_b = cl * ca - cn * sa
    cn_b = cl * sa + cn * ca
    b = _BODY
    v[b] = cx
    v[b + 1] = cy
    v[b + 2] = cz
    v[b + 3] = cl_b
    v[b + 4] = cm
    v[b + 5] = cn_b
    qs = 0.5 * rho * v_tas * v_tas * area
    f = _FORCES
    v[f] = qs * cx
    v[f + 1] = qs * cy
    v[f + 2] = qs * cz
    m = _MOMENTS
    v[m] = qs * span * cl_b
    v[m + 1] = qs * chord * cm
    v[m + 2] = qs * span * cn_b
