# cython: boundscheck=False, wraparound=False
"""The aero unit's five variants (thesis 3.4): how each forms its breakdown rows.

:func:`make_variant` returns, for a variant name of :data:`VARIANTS`, an object whose
``evaluate_into(state, result)`` writes the stability-axis breakdown rows (:data:`GROUPS`), the
total and the out-of-database bits into an :class:`upset_aero.model.AeroResult`:

* ``t2``: :class:`T2Variant`, the NASA T2 build-up (:mod:`.t2_build_up`, body axes) grouped and
  turned to stability axes (eqs 3.15-3.20);
* ``original_hold``, ``original_extrapolate``: :class:`OriginalB747`, the baseline B-747 build-up
  (:mod:`.b747_build_up`) holding or extrapolating its alpha/sideslip data;
* ``enhanced``, ``roll``: :class:`EnhancedB747`, the blend below.

Enhanced model. One evaluation combines the B-747 build-up (hold policy, evaluated only where its
data have weight), the T2 build-up and the stored enhanced tables (written at build time by
``upset_aero_build.enhanced_tables``), all in stability axes. With ``FF`` the Pseudo Code #1
weight of the B-747 data and ``fb`` the Pseudo Code #2 sideslip weight
(:mod:`.pseudo_codes`, bands and the alpha they apply to in :class:`~.pseudo_codes.Bands`):

* **CL,basic**: Pseudo Code #1 between the B-747 lift and the Menzies fit ``CL_fit(alpha, flaps,
  M)``, and Pseudo Code #2 for the sideslip effect of fig 3.6(b) ``CL_max dCL(CL0/CL_max, beta)``
  (pre- or post-stall table, alpha against the fitted alpha_stall; the B-747 CL has no sideslip
  effect, so small sideslip at small alpha keeps the original value).
* **CD,basic**: Pseudo Code #2 between the B-747 drag (flaps up: the Mach/CL* table; flaps down:
  graph 3.0-5; K switch of eq 3.8; sideslip graph 3.0-19) and the T2 flaps-up drag (fig 3.3).
* **Cm,basic**: Pseudo Code #2 between graph 4.0-8/9 (sideslip 4.0-36) and the fitted T2 curve.
* **CY, Cl, Cn basic**: Pseudo Code #3 at run time (the T2 curve times the ratio of the B-747
  sideslip derivative of this state's Mach, flaps and ground effect to the T2 slope, moving to the
  B-747 data where the ratio is too large), blended in alpha with the raw T2 curve (#1).
* **Controls** (elevator, stabilizer, ailerons, spoilers, rudder, gear; thesis 3.4.2): Pseudo
  Code #2 with the B-747 sideslip effect taken as zero, the same AeroState driving both
  (deflections matched at equal angle, T2 data used to the end of its tables, T2 left aileron by
  mirroring: footnote 3). The T2 aileron (the total aileron effect) is driven by
  ``share x inboard + (1 - share) x outboard`` of each wing, ``share`` the inboard ailerons' part
  of the B-747 rolling moment, and the T2 rudder term is the "fitted NASA data" of fig 3.11(a)
  (stored ``control_fit``; option ``fit_lateral_controls``). Flaps: the B-747 flap effect is
  inside its tables; at high alpha the T2 flaps-up data apply: the ``flaps`` group is 0.
* **Dynamic** (thesis 3.4.3): :class:`~.dynamic.EnhancedDynamic`.
* **Other** (aeroelastic, nz, ground effect; B-747 only): Pseudo Code #1 with T2 zero.
* **CG**: ``Cm += CL (x_cg - 0.25)`` (eq 3.9), ``Cn += CY (x_cg - 0.25) c/b``.

Roll variant (thesis 3.5.3, profile built by ``upset_aero_build.roll_profile``): the T2 Cl,basic,
Cn,basic and dCl(alpha, p) multiplied by the stored roll profile, plus ``aero_asym x`` the
asymmetry Cl(alpha) in the basic term.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from upset_common.physics import RAD_PER_DEG

from . import pseudo_codes
from .b747_build_up import B_REF, CBAR_REF, CG_REF_FRAC, B747Original
from .b747_build_up import TABLE_KEYS as B747_TABLE_KEYS
from .b747_build_up import TERM_GROUPS as B747_TERM_GROUPS
from .database import B747_DATABASE, ENHANCED_DATABASE, T2_DATABASE, AeroDatabase
from .dynamic import EnhancedDynamic
from .pseudo_codes import LATERAL_RATIO_BAND, Bands
from .state import AeroState, AeroTerms, OutOfDatabase, StateValues, to_stability_rows, values_of
from .t2_build_up import BODY, N_TERMS, T2Model, T2Options, T2SurfaceMap
from .tables import (
    Axis,
    OutOfRange,
    PreLookups,
    SharedLookup,
    Table,
    locate_group,
    resample_linear,
    stack_tables,
)

VARIANTS = ("t2", "original_hold", "original_extrapolate", "enhanced", "roll")
#: Breakdown groups (rows of AeroResult.breakdown), stability axes.
CONTROL_GROUPS = ("elevator", "stabilizer", "aileron", "spoiler", "rudder", "flaps", "gear")
GROUPS = ("basic", "dynamic", "controls") + CONTROL_GROUPS + ("other", "cg")
#: Rows the enhanced build-up forms (GROUPS without the "controls" sum).
ENHANCED_ROWS = ("basic", "dynamic", "elevator", "stabilizer", "aileron", "spoiler", "rudder", "flaps",
                 "gear", "other", "cg")
#: B-747 flags kept in the enhanced model (its alpha/beta envelope is extended, not left).
B747_FLAGS_KEPT = OutOfDatabase.MACH | OutOfDatabase.ALTITUDE | OutOfDatabase.CONTROL
_RATE = int(OutOfDatabase.RATE)
_B747_KEPT = int(B747_FLAGS_KEPT)
#: Control groups blended by Pseudo Codes #1/#2: (name, T2 term row of t2_build_up.TERM_ROWS).
CONTROL_ROWS = (("elevator", 2), ("stabilizer", 3), ("aileron", 4), ("spoiler", 5), ("rudder", 6),
                ("gear", 8))
#: Offsets in the B-747 term buffer (B747Original.term_buffer: b747_build_up.TERM_GROUPS rows of 6) of
#: the rows read by the blends (C integers when compiled, variants.pxd).
_B_BASIC, _B_AEROELASTIC, _B_NZ, _B_GROUND_EFFECT = (6 * B747_TERM_GROUPS.index(g) for g in
                                                     ("basic", "aeroelastic", "nz", "ground_effect"))
#: Slots in the B-747 value buffer (B747Original.value_buffer: b747_build_up.TABLE_KEYS order, the
#: build-up's ``S_<key>``) of the tables read by the blends.
(_S_dCDbeta, _S_dCmsideslip, _S_KBge, _S_CLalpha_0, _S_CLalpha_2, _S_dCybsideslip, _S_dCybaeroelastic,
 _S_FyB, _S_Clb_1, _S_Clb_3, _S_Clb_5, _S_Fbeta, _S_Cnb_alpha, _S_Cnb_aeroelastic, _S_Fnbeta) = (
    B747_TABLE_KEYS.index(k) for k in ("dCDbeta", "dCmsideslip", "KBge", "CLalpha#0", "CLalpha#2",
                                       "dCybsideslip", "dCybaeroelastic", "FyB", "Clb#1", "Clb#3", "Clb#5",
                                       "Fbeta", "Cnb_alpha", "Cnb_aeroelastic", "Fnbeta"))

#: Layout of ``AeroResult.values`` (:class:`upset_aero.model.AeroResult`), the order of the aero
#: unit's Real outputs: coefficients (6), forces (3), moments (3), breakdown (GROUPS x 6, row-major),
#: then the body-axis coefficients (6).
COEFFICIENTS_AT = 0
FORCES_AT = 6
MOMENTS_AT = 9
BREAKDOWN_AT = 12
BODY_AT = BREAKDOWN_AT + 6 * len(GROUPS)
RESULT_SIZE = BODY_AT + 6
#: Offsets in ``AeroResult.values`` of the coefficients, the breakdown and its rows (GROUPS order;
#: C integers when compiled, variants.pxd).
_COEF = COEFFICIENTS_AT
_BD = BREAKDOWN_AT
_BASIC, _DYNAMIC, _CONTROLS, _ELEVATOR = (BREAKDOWN_AT + 6 * GROUPS.index(g) for g in
                                          ("basic", "dynamic", "controls", "elevator"))
_FLAPS, _OTHER, _CG = (BREAKDOWN_AT + 6 * GROUPS.index(g) for g in ("flaps", "other", "cg"))
#: Offsets of the CONTROL_ROWS groups' rows in ``AeroResult.values``.
_CONTROL_AT = tuple(BREAKDOWN_AT + 6 * GROUPS.index(name) for name, _ in CONTROL_ROWS)


def with_controls_row(rows: list[list[float]]) -> list[list[float]]:
    """:data:`ENHANCED_ROWS` -> :data:`GROUPS` rows: the "controls" sum of the seven control groups added."""
    basic, dyn, elevator, stabilizer, aileron, spoiler, rudder, flaps, gear, other, cg = rows
    controls = [e + s + a + p + r + f + g for e, s, a, p, r, f, g
                in zip(elevator, stabilizer, aileron, spoiler, rudder, flaps, gear, strict=True)]
    return [basic, dyn, controls, elevator, stabilizer, aileron, spoiler, rudder, flaps, gear, other, cg]


class T2Variant:
    """Variant ``t2``: the T2 term rows grouped, in stability axes, with the CG transfer."""

    def __init__(self, data_dir: Path, span: float, chord: float, cg_frac_mac: float,
                 reference_frac_mac: float, options: T2Options | None = None,
                 mapping: T2SurfaceMap | None = None, subtract_fo_zero_rate: bool = True) -> None:
        options = options or T2Options(subtract_fo_zero_rate=bool(subtract_fo_zero_rate), span=span,
                                       chord=chord)
        self.t2 = T2Model(AeroDatabase.load(data_dir, T2_DATABASE), options, mapping)
        self._grouped = array("d", bytes(8 * 6 * 12))   # GROUPS rows 0..10 and the total, body axes
        self._chord_over_span = chord / span
        self._dcg = cg_frac_mac - reference_frac_mac

    def evaluate_into(self, state: AeroState, res) -> None:
        """Breakdown, coefficients and flags of ``state`` into ``res``."""
        flags = self.t2.evaluate_flat(state)
        _t2_groups(self.t2.flat, self._grouped)
        ca, sa = math.cos(state.alpha), math.sin(state.alpha)
        v = res.values
        g = self._grouped
        to_stability_rows(g, 0, v, _BD, 11, ca, sa)     # eqs 3.15-3.20
        to_stability_rows(g, 66, v, _COEF, 1, ca, sa)
        # CG transfer: eq 3.9 CL (x_cg - 0.25) on Cm; side force on Cn (as the D6-30643 build-up)
        dcg = self._dcg
        for i in range(6):
            v[_CG + i] = 0.0
        v[_CG + 4] = v[_COEF] * dcg
        v[_CG + 5] = v[_COEF + 2] * dcg * self._chord_over_span
        v[_COEF + 4] += v[_CG + 4]
        v[_COEF + 5] += v[_CG + 5]
        res.flags = int(flags)


def _t2_groups(rows, out) -> None:
    """T2 term rows (t2_build_up.TERM_ROWS, 10 x 6 flat) -> GROUPS rows 0..10 and the total (row 11):
    basic, dynamic, controls (the sum of rows 2..8), elevator .. gear, other; total: all ten."""
    for j in range(6):
        out[j] = rows[j]
        out[6 + j] = rows[6 + j]
        acc = rows[12 + j]
        for t in range(3, 9):
            acc += rows[6 * t + j]
        out[12 + j] = acc
        for t in range(2, 9):
            out[6 * (t + 1) + j] = rows[6 * t + j]
        out[60 + j] = rows[54 + j]
        acc = rows[j]
        for t in range(1, 10):
            acc += rows[6 * t + j]
        out[66 + j] = acc


class OriginalB747:
    """Variants ``original_hold`` and ``original_extrapolate``: the baseline B-747 build-up."""

    def __init__(self, data_dir: Path, policy: OutOfRange, cg_frac_mac: float) -> None:
        self.b747 = B747Original(Path(data_dir) / f"{B747_DATABASE}.npz", policy, cg_frac_mac=cg_frac_mac)

    def evaluate_into(self, state: AeroState, res) -> None:
        """Breakdown, coefficients and flags of ``state`` into ``res`` (no lists built)."""
        res.flags = self.b747.breakdown_into(state, res.breakdown, res.coefficients)


@dataclass(frozen=True)
class EnhancedOptions:
    """Switches of the enhanced model (module doc); defaults = the thesis reading."""

    bands: Bands = field(default_factory=Bands)
    pitch_fo_hold: bool = False
    #: T2 aileron driven by the B-747 inboard/outboard split, T2 rudder scaled onto the B-747
    #: (stored ``control_fit``); False: T2 aileron = inboard aileron, raw T2 rudder.
    fit_lateral_controls: bool = True
    lateral_ratio_band: tuple[float, float] = LATERAL_RATIO_BAND


class EnhancedB747:
    """Variants ``enhanced`` and ``roll`` (module doc); ``coefficients(state) -> AeroTerms``.

    Compiled, an extension type with C fields (variants.pxd): its buffers typed views, its lookups'
    kept forms and the shared pre-lookups called at C level.
    """

    def __init__(self, data_dir: Path, variant: str = "enhanced", cg_frac_mac: float = CG_REF_FRAC,
                 aero_asym: int = 0, options: EnhancedOptions | None = None) -> None:
        if variant not in ("enhanced", "roll"):
            raise ValueError(f"enhanced model variant '{variant}' unknown (enhanced, roll)")
        if aero_asym not in (-1, 0, 1):
            raise ValueError(f"aero_asym = {aero_asym} must be -1, 0 or +1")
        if aero_asym != 0 and variant != "roll":
            raise ValueError("aero_asym applies to the 'roll' variant only")
        data_dir = Path(data_dir)
        self.variant = variant
        #: take :meth:`_b747_regime` where FF = fb = 1; False evaluates every term everywhere (the
        #: reference the shortcut is tested against)
        self.b747_regime_shortcut = True
        self.roll = variant == "roll"
        self.aero_asym = int(aero_asym)
        self.cg_frac_mac = float(cg_frac_mac)
        self.options = options or EnhancedOptions()
        bands = self.options.bands
        #: the bands as floats [deg] (Bands.band_alpha: alpha + the offset where on_wing_alpha)
        self._alpha_lo, self._alpha_hi = bands.alpha
        self._beta_lo, self._beta_hi = bands.beta
        self._alpha_offset = bands.alpha_offset_deg if bands.on_wing_alpha else 0.0
        self._ratio_lo, self._ratio_hi = self.options.lateral_ratio_band
        self.b747 = B747Original(data_dir / f"{B747_DATABASE}.npz", OutOfRange.HOLD, cg_frac_mac=CG_REF_FRAC)
        t2db = AeroDatabase.load(data_dir, T2_DATABASE)
        self.db = db = AeroDatabase.load(data_dir, ENHANCED_DATABASE)
        share, rudder_fit = (float(x) for x in db.constant("control_fit"))
        if not self.options.fit_lateral_controls:
            share, rudder_fit = 1.0, 1.0
        self.t2 = T2Model(t2db, T2Options(subtract_fo_zero_rate=True),
                          T2SurfaceMap(aileron_inboard_weight=share, aileron_outboard_weight=1.0 - share))
        self._pl = PreLookups()
        self._static_lookups(db, t2db)
        #: factor on a T2 control term (the "fitted NASA data" of fig 3.11a), by group
        self.control_scale = {"rudder": rudder_fit}
        #: (T2 term row, offset of the b747_build_up.TERM_GROUPS row in the B-747 term buffer, T2 scale,
        #: offset in AeroResult.values) of each CONTROL_ROWS group
        self._control_rows = tuple((row, 6 * B747_TERM_GROUPS.index(name), self.control_scale.get(name, 1.0),
                                    at) for (name, row), at in zip(CONTROL_ROWS, _CONTROL_AT, strict=True))
        #: the B-747 build-up's term and value buffers (refilled by each of its evaluations), and a term
        #: buffer of zeros (where its build-up has no weight)
        self._b747_terms = self.b747.term_buffer
        self._b747_values = self.b747.value_buffer
        self._zero_terms = array("d", bytes(8 * 6 * len(B747_TERM_GROUPS)))
        self._t2_rows_used = (0,) + tuple(row for _, row in CONTROL_ROWS)   # basic and controls
        #: scratch buffers (10 x 6 flat): T2 term rows in stability axes, at beta 0 in body and
        #: stability axes
        self._t2s = array("d", bytes(8 * 60))
        self._t2_zero_body = array("d", bytes(8 * 60))
        self._t2_zero = array("d", bytes(8 * 60))
        #: where the rows are written (AeroResult.values layout; evaluate_into points it at its result)
        self._own_out = self._out = array("d", bytes(8 * RESULT_SIZE))
        self.dynamic = EnhancedDynamic(self._pl, db, self.t2, self.b747.source_tables, self.roll,
                                       self.options.pitch_fo_hold)
        clb4 = self.b747.source_tables["Clb#4"]
        zero = np.flatnonzero(clb4.breakpoints[0] == 0.0)
        if zero.size != 1 or not np.allclose(clb4.data[zero[0]], 1.0):
            raise ValueError("graph 5.0-9 (Clb#4) is not 1 at zero sideslip; the Pseudo Code #3 slope "
                             "would need its value there")
        self.last_weights = (1.0, 1.0)
        self._state_values = StateValues()   # the state's fields, read once per evaluation
        # the lookups' kept forms (typed when compiled)
        (self._k_fit_flaps, self._k_fit_up, self._k_stall_down, self._k_stall_up, self._k_switch,
         self._k_clb_pre, self._k_clb_post, self._k_alpha_1d, self._k_t2_beta0) = (
            lk.kept for lk in self._static())
        #: the pre-lookups of each variable the blend locates (PreLookups.group)
        (self._alpha_pls, self._flaps_pls, self._mach_pls, self._beta_pls, self._x_pre_pls,
         self._x_post_pls) = (self._pl.group(n) for n in ("alpha", "flaps", "mach", "beta", "x_pre",
                                                          "x_post"))

    def _static(self) -> list[SharedLookup]:
        """The lookups of the basic static term (:meth:`_static_lookups`)."""
        return [self._fit_flaps, self._fit_up, self._stall_down, self._stall_up, self._switch, self._clb_pre,
                self._clb_post, self._alpha_1d, self._t2_beta0]

    def _static_lookups(self, db: AeroDatabase, t2db: AeroDatabase) -> None:
        """The lookups of the basic static term on the shared pre-lookups."""
        hold, ext = OutOfRange.HOLD, OutOfRange.EXTRAPOLATE
        reg = self._pl
        fits = stack_tables("fits_flaps", [db.table("cl_fit_down", hold), db.table("cm_fit", hold)], hold)
        self._fit_flaps = SharedLookup(fits, ("alpha", "flaps"), reg)
        self._fit_up = SharedLookup(db.table("cl_fit_up", hold), ("alpha", "mach"), reg)
        self._stall_down = SharedLookup(db.table("cl_stall_down", hold), ("flaps",), reg)
        self._stall_up = SharedLookup(db.table("cl_stall_up", hold), ("mach",), reg)
        self._switch = SharedLookup(db.table("flap_switch", hold), ("flaps",), reg)
        self._clb_pre = SharedLookup(db.table("clbeta_pre", (hold, ext)), ("x_pre", "beta"), reg)
        self._clb_post = SharedLookup(db.table("clbeta_post", (hold, ext)), ("x_post", "beta"), reg)
        # alpha-only data: T2 sideslip slopes (3), roll multipliers (3), roll asymmetry (1)
        alpha_tables = [db.table(n, hold) for n in ("t2_beta_slope", "roll_scale", "roll_asym")]
        self._alpha_1d = SharedLookup(stack_tables("alpha_1d", alpha_tables, hold), ("alpha",), reg)
        # T2 basic at zero sideslip on the 1-deg alpha grid (exact: the T2 alpha breakpoints are whole
        # degrees, and linear extrapolation is preserved), sharing the alpha pre-lookup
        bas = t2db.record("C6_bas")
        j0 = int(np.flatnonzero(bas.breakpoints[1] == 0.0)[0])
        grid = self._alpha_1d.table.axes[0]
        beta0 = resample_linear(Axis("alpha_deg", bas.breakpoints[0]), bas.data[:, j0, :], grid.breakpoints)
        self._t2_beta0 = SharedLookup(Table("t2_basic_beta0", [grid], beta0, ext, BODY), ("alpha",), reg)

    def lookups(self) -> list[SharedLookup]:
        """Every table lookup on the shared pre-lookups (static and dynamic terms)."""
        return self._static() + self.dynamic.lookups()

    # ------------------------------------------------------------------ evaluation
    def coefficients(self, state: AeroState) -> AeroTerms:
        """Stability-axis CL CD CY Cl Cm Cn with breakdown and OutOfDatabase flags (module doc)."""
        rows, total, flags = self.build_up(state)
        terms = {g: np.array(r) for g, r in zip(ENHANCED_ROWS, rows, strict=True)}
        return AeroTerms(total=np.array(total), terms=terms, flags=flags)

    def build_up(self, state: AeroState) -> tuple[list[list[float]], list[float], int]:
        """The :data:`ENHANCED_ROWS` rows (stability axes), their total and the flags (lists of floats;
        the slower path of figures and tests: :meth:`evaluate_into` is the hot one)."""
        self._out = v = self._own_out
        flags = self._evaluate_flat(state)
        rows = [v[_BD + 6 * GROUPS.index(g):_BD + 6 * GROUPS.index(g) + 6].tolist()
                for g in ENHANCED_ROWS]
        return rows, v[_COEF:_COEF + 6].tolist(), flags

    def evaluate_into(self, state: AeroState, res) -> None:
        """Breakdown (:data:`GROUPS` rows), coefficients and flags of ``state`` into ``res``."""
        self._out = res.values
        res.flags = self._evaluate_flat(state)

    def _evaluate_flat(self, state: AeroState) -> int:
        """The breakdown rows (:data:`GROUPS`) and the total into ``self._out`` (the AeroResult
        layout of this module, stability axes, float math); the flags."""
        st = values_of(state, self._state_values)     # the fields read once (compiled: C doubles)
        st.validate()
        a_deg = st.alpha / RAD_PER_DEG
        b_deg = st.beta / RAD_PER_DEG
        ff = pseudo_codes.blend_weight_scalar(a_deg + self._alpha_offset, self._alpha_lo, self._alpha_hi)
        fb = pseudo_codes.blend_weight_scalar(abs(b_deg), self._beta_lo, self._beta_hi)
        self.last_weights = (ff, fb)
        ca, sa = math.cos(st.alpha), math.sin(st.alpha)
        if ff == 1.0 and fb == 1.0 and self.b747_regime_shortcut:
            return self._b747_regime(st, a_deg, ca, sa)
        t2 = self.t2
        flags = int(t2.evaluate_flat(st))
        t2_body = t2._flat             # the same buffer as t2.flat (typed when compiled)
        t2s = self._t2s
        to_stability_rows(t2_body, 0, t2s, 0, N_TERMS, ca, sa)           # eqs 3.15-3.20
        p_hat_osc, q_hat_osc = t2.p_hat_osc, t2.q_hat_osc      # of its Kalviste split at V_tas
        use_b747 = ff > 0.0
        bterm, v = self._zero_terms, None
        if use_b747:
            b_flags = self.b747.evaluate_buffers(st)
            bterm, v = self._b747_terms, self._b747_values            # b747 TERM_GROUPS rows, table slots
            flags |= b_flags & _B747_KEPT
        locate_group(self._alpha_pls, a_deg)
        locate_group(self._flaps_pls, st.flaps / RAD_PER_DEG)
        locate_group(self._mach_pls, st.mach)
        locate_group(self._beta_pls, b_deg)
        out = self._out
        self._basic(out, ff, fb, a_deg, ca, sa, t2s, bterm, v, st.gear)
        zero = t2s                                               # fb = 1: no T2 sideslip part
        if use_b747 and fb < 1.0:
            # the control rows of the T2 call at beta 0 (its surfaces and weights re-used)
            z_body = self._t2_zero_body
            t2.zero_sideslip_flat(z_body)
            zero = self._t2_zero
            to_stability_rows(z_body, 0, zero, 0, N_TERMS, ca, sa)
        _controls(out, t2s, zero, bterm, self._control_rows, ff, fb)
        self._k_alpha_1d.update()
        k_clp = self._k_alpha_1d.vals[5]
        self.dynamic.term_into(out, _DYNAMIC, ff, st, a_deg, ca, sa, v, t2_body, 6, p_hat_osc, q_hat_osc,
                               k_clp)      # row 1 of the T2 terms: the Kalviste row
        if use_b747:
            _other_row(out, bterm, ff)
        else:
            for j in range(6):
                out[_OTHER + j] = 0.0
        self._with_cg_term(out)
        return flags

    def _basic(self, out, ff: float, fb: float, a_deg: float, ca: float, sa: float, t2s,
               bterm, v, gear: float) -> None:
        """The basic static row (thesis 3.4.1; module doc) into ``out``: alpha, flaps, Mach and beta
        located; ``t2s`` the T2 term rows in stability axes (row 0: basic), ``bterm`` the B-747 term
        buffer (zeros where FF = 0), ``v`` its value buffer (None where FF = 0)."""
        # the kept lookups' outputs (KeptLookup.update, then its vals)
        switch, fits, fit_up = self._k_switch, self._k_fit_flaps, self._k_fit_up
        stall_dn, stall_up = self._k_stall_down, self._k_stall_up
        alpha_1d, b0 = self._k_alpha_1d, self._k_t2_beta0
        for lk in (switch, fits, fit_up, stall_dn, stall_up, alpha_1d, b0):
            lk.update()
        dn, up = switch.vals[0], switch.vals[1]
        fit_dn, fit_cm = fits.vals[0], fits.vals[1]
        fit_cl = dn * fit_dn + up * fit_up.vals[0]
        alpha_stall = dn * stall_dn.vals[0] + up * stall_up.vals[0]
        cl_max = dn * stall_dn.vals[1] + up * stall_up.vals[1]
        a1 = alpha_1d.vals
        slope_t2_cy, slope_t2_cl, slope_t2_cn, k_clb, k_cnb, asym = a1[0], a1[1], a1[2], a1[3], a1[4], a1[6]
        t2_b0_cd = -b0.vals[0] * ca - b0.vals[2] * sa            # T2 basic at beta 0, body axes: eq 3.16
        b_cl, b_cd, b_cm = _b747_lift_drag_pitch(bterm)
        d_cd_b747, d_cm_b747 = _b747_sideslip_drag_pitch(v) if v is not None else (0.0, 0.0)
        cl0 = pseudo_codes.pseudo_code_1_scalar(ff, b_cl, fit_cl)
        x = cl0 / cl_max
        if a_deg < alpha_stall:
            locate_group(self._x_pre_pls, x)
            self._k_clb_pre.update()
            d_cl_t2 = cl_max * self._k_clb_pre.vals[0]
        else:
            locate_group(self._x_post_pls, x)
            self._k_clb_post.update()
            d_cl_t2 = cl_max * self._k_clb_post.vals[0]
        o = _BASIC
        out[o] = pseudo_codes.pseudo_code_2_scalar(ff, fb, b_cl, 0.0, fit_cl + d_cl_t2, d_cl_t2)
        d_cd_t2 = t2s[1] - t2_b0_cd
        out[o + 1] = pseudo_codes.pseudo_code_2_scalar(ff, fb, b_cd, d_cd_b747, t2s[1], d_cd_t2)
        d_cm_t2 = t2s[4] - b0.vals[4]
        out[o + 4] = pseudo_codes.pseudo_code_2_scalar(ff, fb, b_cm, d_cm_b747, fit_cm + d_cm_t2,
                                                       d_cm_t2)
        raw_cy, raw_cl, raw_cn = t2s[2], t2s[3], t2s[5]          # CY Cl Cn, raw T2
        t2_cy, t2_cl, t2_cn = raw_cy, raw_cl, raw_cn
        if self.roll:
            t2_cl = raw_cl * k_clb
            t2_cn = raw_cn * k_cnb
        if v is not None:
            cy, cl, cn = _scaled_lateral(raw_cy, raw_cl, raw_cn, slope_t2_cy, slope_t2_cl, slope_t2_cn, v,
                                         gear, bterm, self._ratio_lo, self._ratio_hi)
        else:
            cy, cl, cn = 0.0, 0.0, 0.0
        out[o + 2] = pseudo_codes.pseudo_code_1_scalar(ff, cy, t2_cy)
        out[o + 3] = pseudo_codes.pseudo_code_1_scalar(ff, cl, t2_cl)
        out[o + 5] = pseudo_codes.pseudo_code_1_scalar(ff, cn, t2_cn)
        if self.roll and self.aero_asym:
            out[o + 3] += self.aero_asym * asym

    def _b747_regime(self, st: StateValues, a_deg: float, ca: float, sa: float) -> int:
        """:meth:`_evaluate_flat` where the B-747 data carry all the weight (FF = fb = 1: alpha below
        the band, |beta| below 5 deg).

        Every T2 term but the basic lateral curves of Pseudo Code #3 has weight zero here, so only
        those are looked up; the rows equal the general path's, whose T2 parts are multiplied by
        zero (tests/aero/test_aero_fast_path.py). The flags are those of the data used: the B-747
        kept flags, the T2 alpha/sideslip bits and a rate beyond the T2 forced-oscillation shapes
        that extend the B-747 damping (the T2 control and Kalviste-rate bits belong to T2 terms
        that have no weight here).
        """
        b_flags = self.b747.evaluate_buffers(st)
        bterm, v = self._b747_terms, self._b747_values
        t2_b, flags = self.t2.basic_row(st.alpha, st.beta)
        flags |= b_flags & _B747_KEPT
        locate_group(self._alpha_pls, a_deg)
        a1d = self._k_alpha_1d
        a1d.update()
        slope_t2_cy, slope_t2_cl, slope_t2_cn, asym = a1d.vals[0], a1d.vals[1], a1d.vals[2], a1d.vals[6]
        t2s = self._t2s
        body = self._t2_zero_body                                # scratch: the row as a buffer
        for j in range(6):
            body[j] = t2_b[j]
        to_stability_rows(body, 0, t2s, 0, 1, ca, sa)             # eqs 3.15-3.20
        out = self._out
        _b747_rows(out, bterm, self._control_rows)    # basic (CL, CD, Cm: no T2 sideslip part), controls
        o = _BASIC
        out[o + 2], out[o + 3], out[o + 5] = _scaled_lateral(t2s[2], t2s[3], t2s[5], slope_t2_cy, slope_t2_cl,
                                                             slope_t2_cn, v, st.gear, bterm,
                                                             self._ratio_lo, self._ratio_hi)
        if self.roll and self.aero_asym:
            out[o + 3] += self.aero_asym * asym
        self.dynamic.b747_term_into(out, _DYNAMIC, v, st, ca, sa)
        if self.dynamic.rate_beyond_shapes():
            flags |= _RATE
        self._with_cg_term(out)
        return flags

    def _with_cg_term(self, out) -> None:
        """The flaps (0), controls and cg rows and the total with the eq 3.9 CG term, in ``out``."""
        _sum_rows(out, self.cg_frac_mac - CG_REF_FRAC, CBAR_REF, B_REF)


def _b747_lift_drag_pitch(bterm) -> tuple[float, float, float]:
    """CL, CD, Cm of the basic row of the B-747 term buffer ``bterm`` (stability axes)."""
    return bterm[_B_BASIC], bterm[_B_BASIC + 1], bterm[_B_BASIC + 4]


def _b747_sideslip_drag_pitch(v) -> tuple[float, float]:
    """The B-747 sideslip drag (graph 3.0-19) and pitching moment (4.0-36) of the value buffer ``v``."""
    return v[_S_dCDbeta], v[_S_dCmsideslip]


def _b747_rows(out, bterm, control_rows) -> None:
    """Where FF = fb = 1 (:meth:`EnhancedB747._b747_regime`): the B-747 basic row, the
    :data:`CONTROL_ROWS` groups' rows (``control_rows`` as in :func:`_controls`) and the other row
    (aeroelastic + nz + ground effect) of the term buffer ``bterm`` into ``out``."""
    for j in range(6):
        out[_BASIC + j] = bterm[_B_BASIC + j]
    for _, b_row, _, o in control_rows:
        for j in range(6):
            out[o + j] = bterm[b_row + j]
    for j in range(6):
        out[_OTHER + j] = bterm[_B_AEROELASTIC + j] + bterm[_B_NZ + j] + bterm[_B_GROUND_EFFECT + j]


def _other_row(out, bterm, ff: float) -> None:
    """The other row (aeroelastic + nz + ground effect of the term buffer ``bterm``; B-747 only):
    Pseudo Code #1 with T2 zero, into ``out``."""
    for j in range(6):
        out[_OTHER + j] = pseudo_codes.pseudo_code_1_scalar(
            ff, bterm[_B_AEROELASTIC + j] + bterm[_B_NZ + j] + bterm[_B_GROUND_EFFECT + j], 0.0)


def _scaled_lateral(raw_cy: float, raw_cl: float, raw_cn: float, slope_cy: float, slope_cl: float,
                    slope_cn: float, v, gear: float, bterm, lo: float,
                    hi: float) -> tuple[float, float, float]:
    """Pseudo Code #3 for CY, Cl, Cn (stability axes; ``raw_*`` the T2 values, ``slope_*`` the T2
    slopes, ``lo``, ``hi`` the ratio band) with this state's B-747 slopes (value buffer ``v``) and
    basic row (term buffer ``bterm``)."""
    b_cy, b_cl, b_cn = _b747_beta_slopes(v, gear)
    b = _B_BASIC
    return (pseudo_codes.pseudo_code_3_scalar(b_cy, slope_cy, raw_cy, bterm[b + 2], lo, hi),
            pseudo_codes.pseudo_code_3_scalar(b_cl, slope_cl, raw_cl, bterm[b + 3], lo, hi),
            pseudo_codes.pseudo_code_3_scalar(b_cn, slope_cn, raw_cn, bterm[b + 5], lo, hi))


def _b747_beta_slopes(v, gear: float) -> tuple[float, float, float]:
    """B-747 CY_beta, Cl_beta, Cn_beta per deg at zero sideslip (graphs 7.0-5/6, 5.0-7..11, 6.0-6/7,
    as the B-747 build-up forms them; graph 5.0-9 is 1 at beta 0) from its value buffer ``v``."""
    kb = v[_S_KBge]
    dn, up = v[_S_CLalpha_0], v[_S_CLalpha_2]
    cy = (v[_S_dCybsideslip] * v[_S_dCybaeroelastic] - 0.002 * gear) * (1.0 + kb * v[_S_FyB])
    cl = ((dn * v[_S_Clb_1] + up * v[_S_Clb_3]) * v[_S_Clb_5] - 0.0003 * gear) * (1.0 + v[_S_Fbeta] * kb)
    cn = v[_S_Cnb_alpha] * v[_S_Cnb_aeroelastic] * (1.0 + kb * v[_S_Fnbeta])
    return cy, cl, cn


def _controls(out, t2s, zero, bterm, control_rows, ff: float, fb: float) -> None:
    """The control rows of :data:`CONTROL_ROWS` (thesis 3.4.2; module doc), Pseudo Code #2 with the
    B-747 sideslip effect zero, into ``out``: ``t2s`` and ``zero`` the T2 term rows in stability
    axes at (alpha, beta) and at beta 0, ``bterm`` the B-747 term buffer, ``control_rows`` the
    groups' (T2 row, B-747 row, T2 scale, offset in ``out``)."""
    for row, b_row, scale, o in control_rows:
        t = 6 * row
        for j in range(6):
            x = t2s[t + j]
            out[o + j] = pseudo_codes.pseudo_code_2_scalar(ff, fb, bterm[b_row + j], 0.0, scale * x,
                                                           scale * (x - zero[t + j]))


def _sum_rows(out, dcg: float, chord: float, span: float) -> None:
    """In ``out`` (AeroResult.values): the flaps row (0), the controls row (the sum of the seven
    control groups), the total (the rows summed in :data:`ENHANCED_ROWS` order) and the cg row with
    the eq 3.9 CG term CL (x_cg - 0.25) on Cm and CY (x_cg - 0.25) c/b on Cn (``dcg`` = x_cg - 0.25,
    ``chord``, ``span`` [m])."""
    for j in range(6):
        out[_FLAPS + j] = 0.0
        out[_CG + j] = 0.0
        e = _ELEVATOR + j
        # controls: elevator + stabilizer + aileron + spoiler + rudder + flaps + gear (GROUPS 3..9)
        out[_CONTROLS + j] = (out[e] + out[e + 6] + out[e + 12] + out[e + 18] + out[e + 24] + out[e + 30]
                              + out[e + 36])
        # total: basic, dynamic, the seven control groups, other, cg
        out[_COEF + j] = (out[_BASIC + j] + out[_DYNAMIC + j] + out[e] + out[e + 6] + out[e + 12]
                                    + out[e + 18] + out[e + 24] + out[e + 30] + out[e + 36] + out[_OTHER + j]
                                    + 0.0)
    if dcg != 0.0:
        out[_CG + 4] = out[_COEF] * dcg
        out[_CG + 5] = out[_COEF + 2] * dcg * chord / span
        out[_COEF + 4] += out[_CG + 4]
        out[_COEF + 5] += out[_CG + 5]


def make_variant(variant: str, data_dir: Path, *, cg_frac_mac: float = CG_REF_FRAC, aero_asym: int = 0,
                 span: float = B_REF, chord: float = CBAR_REF, reference_frac_mac: float = CG_REF_FRAC,
                 options: EnhancedOptions | None = None, t2_options: T2Options | None = None,
                 t2_mapping: T2SurfaceMap | None = None, t2_subtract_fo_zero_rate: bool = True):
    """The variant object (module doc) for :class:`upset_aero.model.AeroModel`; ``span`` and
    ``chord`` [m] the reference geometry the T2 rates are made nondimensional with (B-747's)."""
    data_dir = Path(data_dir)
    if variant in ("enhanced", "roll"):
        return EnhancedB747(data_dir, variant, cg_frac_mac=cg_frac_mac, aero_asym=aero_asym, options=options)
    if variant == "t2":
        return T2Variant(data_dir, span, chord, cg_frac_mac, reference_frac_mac, t2_options, t2_mapping,
                         t2_subtract_fo_zero_rate)
    if variant in ("original_hold", "original_extrapolate"):
        policy = OutOfRange.HOLD if variant == "original_hold" else OutOfRange.EXTRAPOLATE
        return OriginalB747(data_dir, policy, cg_frac_mac)
    raise ValueError(f"variant '{variant}' unknown; choose one of {', '.join(VARIANTS)}")
