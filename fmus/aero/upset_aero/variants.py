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
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from upset_common.frames import body_to_stability_coefficients, body_to_stability_matrix
from upset_common.physics import RAD_PER_DEG

from .b747_build_up import B_REF, CBAR_REF, CG_REF_FRAC, B747Original
from .b747_build_up import TERM_GROUPS as B747_TERM_GROUPS
from .database import B747_DATABASE, ENHANCED_DATABASE, T2_DATABASE, AeroDatabase
from .dynamic import EnhancedDynamic
from .pseudo_codes import (
    LATERAL_RATIO_BAND,
    Bands,
    blend_weight,
    pseudo_code_1,
    pseudo_code_2,
    pseudo_code_3,
)
from .state import AeroState, AeroTerms, OutOfDatabase
from .t2_build_up import BODY, T2Model, T2Options, T2SurfaceMap
from .tables import Axis, OutOfRange, PreLookups, SharedLookup, Table, resample_linear, stack_tables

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
#: Control groups blended by Pseudo Codes #1/#2: (name, T2 term row of t2_build_up.TERM_ROWS).
CONTROL_ROWS = (("elevator", 2), ("stabilizer", 3), ("aileron", 4), ("spoiler", 5), ("rudder", 6),
                ("gear", 8))
#: Rows of the B-747 build-up (b747_build_up.TERM_GROUPS) read by the blends.
_B_BASIC, _B_AEROELASTIC, _B_NZ, _B_GROUND_EFFECT = (B747_TERM_GROUPS.index(g) for g in
                                                     ("basic", "aeroelastic", "nz", "ground_effect"))
_ZEROS = (0.0,) * 6

#: T2 term rows (t2_build_up.TERM_ROWS) -> GROUPS rows 0..10 and the total (row 11).
_T2_GROUPING = np.zeros((len(GROUPS), 10))
_T2_GROUPING[0, 0] = _T2_GROUPING[1, 1] = 1.0                   # basic, dynamic
_T2_GROUPING[2, 2:9] = 1.0                                      # controls
_T2_GROUPING[3:10, 2:9] = np.eye(7)                             # elevator .. gear
_T2_GROUPING[10, 9] = 1.0                                       # other
_T2_GROUPING[11, :] = 1.0                                       # total (the cg row is filled apart)


def write_rows(res, rows: list[list[float]], total: list[float], flags: int) -> None:
    """Rows in :data:`GROUPS` order, their total and flags (plain floats) into an AeroResult."""
    flat: list[float] = []
    for row in rows:
        flat += row
    res.breakdown.reshape(-1)[:] = flat     # one flat list converts twice as fast as nested
    res.coefficients[:] = total
    res.flags = flags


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
        self._grouped = np.zeros((len(GROUPS), 6))
        self._chord_over_span = chord / span
        self._dcg = cg_frac_mac - reference_frac_mac

    def evaluate_into(self, state: AeroState, res) -> None:
        """Breakdown, coefficients and flags of ``state`` into ``res``."""
        rows, flags = self.t2.evaluate(state)
        to_stability = body_to_stability_matrix(state.alpha).T.copy()   # eqs 3.15-3.20, transposed
        bd = res.breakdown
        # groups and total from the T2 term rows in one product, then to stability axes
        np.dot(np.dot(_T2_GROUPING, rows), to_stability, out=self._grouped)
        bd[:11] = self._grouped[:11]
        total = self._grouped[11]
        # CG transfer: eq 3.9 CL (x_cg - 0.25) on Cm; side force on Cn (as the D6-30643 build-up)
        dcg = self._dcg
        cg = bd[11]
        cg[4] = total[0] * dcg
        cg[5] = total[2] * dcg * self._chord_over_span
        res.coefficients[:] = total
        res.coefficients[4] += cg[4]
        res.coefficients[5] += cg[5]
        res.flags = int(flags)


class OriginalB747:
    """Variants ``original_hold`` and ``original_extrapolate``: the baseline B-747 build-up."""

    def __init__(self, data_dir: Path, policy: OutOfRange, cg_frac_mac: float) -> None:
        self.b747 = B747Original(Path(data_dir) / f"{B747_DATABASE}.npz", policy, cg_frac_mac=cg_frac_mac)

    def evaluate_into(self, state: AeroState, res) -> None:
        """Breakdown, coefficients and flags of ``state`` into ``res``."""
        write_rows(res, *self.b747.breakdown_rows(state))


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
    """Variants ``enhanced`` and ``roll`` (module doc); ``coefficients(state) -> AeroTerms``."""

    #: Take :meth:`_b747_regime` where FF = fb = 1; False evaluates every term everywhere (the
    #: reference the shortcut is tested against).
    b747_regime_shortcut: bool = True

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
        self.roll = variant == "roll"
        self.aero_asym = int(aero_asym)
        self.cg_frac_mac = float(cg_frac_mac)
        self.options = options or EnhancedOptions()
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
        #: (T2 term row, b747_build_up.TERM_GROUPS row, T2 scale) of each CONTROL_ROWS group
        self._control_rows = tuple((row, B747_TERM_GROUPS.index(name), self.control_scale.get(name, 1.0))
                                   for name, row in CONTROL_ROWS)
        self._t2_rows_used = (0,) + tuple(row for _, row in CONTROL_ROWS)   # basic and controls
        self.dynamic = EnhancedDynamic(self._pl, db, self.t2, self.b747.source_tables, self.roll,
                                       self.options.pitch_fo_hold)
        clb4 = self.b747.source_tables["Clb#4"]
        zero = np.flatnonzero(clb4.breakpoints[0] == 0.0)
        if zero.size != 1 or not np.allclose(clb4.data[zero[0]], 1.0):
            raise ValueError("graph 5.0-9 (Clb#4) is not 1 at zero sideslip; the Pseudo Code #3 slope "
                             "would need its value there")
        self.last_weights = (1.0, 1.0)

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
        own = [x for x in vars(self).values() if isinstance(x, SharedLookup)]
        return own + self.dynamic.lookups()

    # ------------------------------------------------------------------ evaluation
    def coefficients(self, state: AeroState) -> AeroTerms:
        """Stability-axis CL CD CY Cl Cm Cn with breakdown and OutOfDatabase flags (module doc)."""
        rows, total, flags = self.build_up(state)
        terms = {g: np.array(r) for g, r in zip(ENHANCED_ROWS, rows, strict=True)}
        return AeroTerms(total=np.array(total), terms=terms, flags=flags)

    def evaluate_into(self, state: AeroState, res) -> None:
        """Breakdown (:data:`GROUPS` rows), coefficients and flags of ``state`` into ``res``."""
        rows, total, flags = self.build_up(state)
        write_rows(res, with_controls_row(rows), total, flags)

    def build_up(self, state: AeroState) -> tuple[list[list[float]], list[float], int]:
        """The :data:`ENHANCED_ROWS` rows (stability axes), their total and the flags, in float math."""
        state.validate()
        bands = self.options.bands
        a_deg = state.alpha / RAD_PER_DEG
        b_deg = state.beta / RAD_PER_DEG
        ff = blend_weight(bands.band_alpha(a_deg), bands.alpha)
        fb = blend_weight(abs(b_deg), bands.beta)
        self.last_weights = (ff, fb)
        ca, sa = math.cos(state.alpha), math.sin(state.alpha)
        if ff == 1.0 and fb == 1.0 and self.b747_regime_shortcut:
            return self._b747_regime(state, a_deg, ca, sa)
        t2_rows, t2_flags = self.t2.evaluate(state)
        t2_body = t2_rows.tolist()
        _, p_hat_osc, q_hat_osc, _ = self.t2.nondimensional_rates(self.t2.last_split, state.V_tas)
        flags = int(t2_flags)
        t2 = [None] * len(t2_body)                             # eqs 3.15-3.20, the rows read below
        for row in self._t2_rows_used:
            t2[row] = body_to_stability_coefficients(t2_body[row], ca, sa)
        use_b747 = ff > 0.0
        bterm, v = None, None
        if use_b747:
            bterm, _, b_flags = self.b747.build_up(state, validate=False)      # b747 TERM_GROUPS order
            v = self.b747.values
            flags |= b_flags & int(B747_FLAGS_KEPT)
        pl = self._pl
        pl.set("alpha", a_deg)
        pl.set("flaps", state.flaps / RAD_PER_DEG)
        pl.set("mach", state.mach)
        pl.set("beta", b_deg)
        basic = self._basic(ff, fb, a_deg, ca, sa, t2[0], bterm, v, state.gear)
        controls = self._controls(ff, fb, ca, sa, t2, bterm)
        k_clp = self._alpha_1d.get()[5]
        dyn = self.dynamic.term(ff, state, a_deg, ca, sa, v, t2_body[1], p_hat_osc, q_hat_osc, k_clp)
        if use_b747:
            other = [pseudo_code_1(ff, a + n + g, 0.0) for a, n, g in
                     zip(bterm[_B_AEROELASTIC], bterm[_B_NZ], bterm[_B_GROUND_EFFECT], strict=True)]
        else:
            other = [0.0] * 6
        rows, total = self._with_cg_term(basic, dyn, controls, other)
        return rows, total, flags

    def _basic(self, ff: float, fb: float, a_deg: float, ca: float, sa: float, t2_basic: list[float],
               bterm: list[list[float]] | None, v: dict[str, float] | None, gear: float) -> list[float]:
        """The basic static row (thesis 3.4.1; module doc): alpha, flaps, Mach and beta located."""
        dn, up = self._switch.get()
        fit_dn, fit_cm = self._fit_flaps.get()
        fit_cl = dn * fit_dn + up * self._fit_up.get()[0]
        st_dn, st_up = self._stall_down.get(), self._stall_up.get()
        alpha_stall = dn * st_dn[0] + up * st_up[0]
        cl_max = dn * st_dn[1] + up * st_up[1]
        slope_t2_cy, slope_t2_cl, slope_t2_cn, k_clb, k_cnb, _, asym = self._alpha_1d.get()
        b0 = self._t2_beta0.get()                                # T2 basic at beta 0, body axes
        t2_b0_cd = body_to_stability_coefficients(b0, ca, sa)[1]  # eq 3.16
        b_basic = bterm[_B_BASIC] if bterm is not None else _ZEROS
        d_cd_b747, d_cm_b747 = (v["dCDbeta"], v["dCmsideslip"]) if v is not None else (0.0, 0.0)
        basic = [0.0] * 6
        cl0 = pseudo_code_1(ff, b_basic[0], fit_cl)
        x = cl0 / cl_max
        if a_deg < alpha_stall:
            self._pl.set("x_pre", x)
            d_cl_t2 = cl_max * self._clb_pre.get()[0]
        else:
            self._pl.set("x_post", x)
            d_cl_t2 = cl_max * self._clb_post.get()[0]
        basic[0] = pseudo_code_2(ff, fb, b_basic[0], 0.0, fit_cl + d_cl_t2, d_cl_t2)
        d_cd_t2 = t2_basic[1] - t2_b0_cd
        basic[1] = pseudo_code_2(ff, fb, b_basic[1], d_cd_b747, t2_basic[1], d_cd_t2)
        d_cm_t2 = t2_basic[4] - b0[4]
        basic[4] = pseudo_code_2(ff, fb, b_basic[4], d_cm_b747, fit_cm + d_cm_t2, d_cm_t2)
        lat_raw = (t2_basic[2], t2_basic[3], t2_basic[5])        # CY Cl Cn, raw T2
        lat_t2 = (lat_raw[0], lat_raw[1] * k_clb, lat_raw[2] * k_cnb) if self.roll else lat_raw
        if v is not None:
            scaled = self._scaled_lateral(lat_raw, (slope_t2_cy, slope_t2_cl, slope_t2_cn), v, gear, b_basic)
        else:
            scaled = (0.0, 0.0, 0.0)
        basic[2], basic[3], basic[5] = (pseudo_code_1(ff, s, t) for s, t in zip(scaled, lat_t2, strict=True))
        if self.roll and self.aero_asym:
            basic[3] += self.aero_asym * asym
        return basic

    def _controls(self, ff: float, fb: float, ca: float, sa: float, t2: list,
                  bterm: list[list[float]] | None) -> list[list[float]]:
        """The control rows of :data:`CONTROL_ROWS` (thesis 3.4.2; module doc)."""
        t2_zero = None
        if bterm is not None and fb < 1.0:
            # the control rows of the T2 call at beta 0 (its surfaces and weights re-used)
            rows0 = self.t2.zero_sideslip_rows().tolist()
            t2_zero = [None] * len(rows0)
            for row, _, _ in self._control_rows:
                t2_zero[row] = body_to_stability_coefficients(rows0[row], ca, sa)
        controls = []
        for row, b_row, scale in self._control_rows:
            t2_row = t2[row]
            b747 = bterm[b_row] if bterm is not None else _ZEROS
            zero = t2_zero[row] if t2_zero is not None else t2_row   # fb = 1: no T2 sideslip part
            controls.append([pseudo_code_2(ff, fb, b, 0.0, scale * x, scale * (x - z))
                             for x, b, z in zip(t2_row, b747, zero, strict=True)])
        return controls

    def _b747_regime(self, state: AeroState, a_deg: float, ca: float,
                     sa: float) -> tuple[list[list[float]], list[float], int]:
        """:meth:`build_up` where the B-747 data carry all the weight (FF = fb = 1: alpha below the
        band, |beta| below 5 deg).

        Every T2 term but the basic lateral curves of Pseudo Code #3 has weight zero here, so only
        those are looked up; the rows equal the general path's, whose T2 parts are multiplied by
        zero (tests/aero/test_aero_fast_path.py). The flags are those of the data used: the B-747
        kept flags, the T2 alpha/sideslip bits and a rate beyond the T2 forced-oscillation shapes
        that extend the B-747 damping (the T2 control and Kalviste-rate bits belong to T2 terms
        that have no weight here).
        """
        bterm, _, b_flags = self.b747.build_up(state, validate=False)
        v = self.b747.values
        t2_b, flags = self.t2.basic_row(state.alpha, state.beta)
        flags |= b_flags & int(B747_FLAGS_KEPT)
        self._pl.set("alpha", a_deg)
        slope_t2_cy, slope_t2_cl, slope_t2_cn, _, _, _, asym = self._alpha_1d.get()
        b_basic = bterm[_B_BASIC]
        t2_stability = body_to_stability_coefficients(t2_b, ca, sa)          # eqs 3.15-3.20
        lat_raw = (t2_stability[2], t2_stability[3], t2_stability[5])
        basic = list(b_basic)                        # CL, CD, Cm: the B-747 data (no T2 sideslip part)
        basic[2], basic[3], basic[5] = self._scaled_lateral(lat_raw, (slope_t2_cy, slope_t2_cl, slope_t2_cn),
                                                            v, state.gear, b_basic)
        if self.roll and self.aero_asym:
            basic[3] += self.aero_asym * asym
        controls = [list(bterm[b_row]) for _, b_row, _ in self._control_rows]
        dyn = self.dynamic.b747_term(v, state, ca, sa)
        if self.dynamic.rate_beyond_shapes():
            flags |= _RATE
        other = [a + n + g for a, n, g in zip(bterm[_B_AEROELASTIC], bterm[_B_NZ], bterm[_B_GROUND_EFFECT],
                                              strict=True)]
        rows, total = self._with_cg_term(basic, dyn, controls, other)
        return rows, total, flags

    def _scaled_lateral(self, lat_raw: tuple[float, float, float], slope_t2: tuple[float, float, float],
                        v: dict[str, float], gear: float, b_basic: list[float]) -> list[float]:
        """Pseudo Code #3 for CY, Cl, Cn (stability axes) with this state's B-747 slopes."""
        slope_b = self._b747_beta_slopes(v, gear)
        band = self.options.lateral_ratio_band
        return [pseudo_code_3(slope_b[i], slope_t2[i], lat_raw[i], b_basic[key], band)
                for i, key in enumerate((2, 3, 5))]

    def _with_cg_term(self, basic: list[float], dyn: list[float], controls: list[list[float]],
                      other: list[float]) -> tuple[list[list[float]], list[float]]:
        """The :data:`ENHANCED_ROWS` rows and their total, with the eq 3.9 CG term (module doc)."""
        flaps = [0.0] * 6
        cg = [0.0] * 6
        elevator, stabilizer, aileron, spoiler, rudder, gear = controls
        rows = [basic, dyn, elevator, stabilizer, aileron, spoiler, rudder, flaps, gear, other, cg]
        total = [sum(col) for col in zip(*rows, strict=True)]
        dcg = self.cg_frac_mac - CG_REF_FRAC
        if dcg != 0.0:
            cg[4] = total[0] * dcg
            cg[5] = total[2] * dcg * CBAR_REF / B_REF
            total[4] += cg[4]
            total[5] += cg[5]
        return rows, total

    @staticmethod
    def _b747_beta_slopes(v: dict[str, float], gear: float) -> tuple[float, float, float]:
        """B-747 CY_beta, Cl_beta, Cn_beta per deg at zero sideslip (graphs 7.0-5/6, 5.0-7..11, 6.0-6/7,
        as the B-747 build-up forms them; graph 5.0-9 is 1 at beta 0)."""
        kb = v["KBge"]
        dn, up = v["CLalpha#0"], v["CLalpha#2"]
        cy = (v["dCybsideslip"] * v["dCybaeroelastic"] - 0.002 * gear) * (1.0 + kb * v["FyB"])
        cl = ((dn * v["Clb#1"] + up * v["Clb#3"]) * v["Clb#5"] - 0.0003 * gear) * (1.0 + v["Fbeta"] * kb)
        cn = v["Cnb_alpha"] * v["Cnb_aeroelastic"] * (1.0 + kb * v["Fnbeta"])
        return cy, cl, cn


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
