"""Run-time enhanced B-747 model (thesis 3.4): variants ``enhanced`` and ``roll``.

One evaluation combines the baseline B-747 build-up (:class:`upset_aero.b747.B747Original`,
hold policy, evaluated only where its data have weight), the NASA T2 build-up
(:class:`upset_aero.t2.T2Model`) and the stored enhanced tables (:mod:`.enhanced_db`), all in
stability axes. With ``FF`` the Pseudo Code #1 weight of the B-747 data (1 below alpha 15 deg,
0 above 25, linear between) and ``fb`` the Pseudo Code #2 sideslip weight (1 for |beta| < 5,
0 beyond 15), per term:

* **CL,basic**: ``FF CL_B747 + (1 - FF) CL_fit(alpha, flaps, M)`` (Menzies fit), plus the
  sideslip effect of fig 3.6(b) ``CL_max dCL(CL0/CL_max, beta)`` from the pre- or post-stall
  table (alpha against the fitted alpha_stall), weighted like the T2 part of Pseudo Code #2
  (``FF (1 - fb) + (1 - FF)``: the B-747 CL has no sideslip effect, so small sideslip at small
  alpha keeps the original value).
* **CD,basic**: real-time Pseudo Code #1 (fig 3.3) between the B-747 drag (flaps up: the
  Mach/CL* table; flaps down: graph 3.0-5; K switch of eq 3.8) and the T2 flaps-up drag, with
  the sideslip effect of Pseudo Code #2 (B-747 graph 3.0-19 below |beta| 5, T2 beyond 15).
* **Cm,basic**: Pseudo Code #1 between graph 4.0-8/9 and the fitted T2 curve, Pseudo Code #2
  for sideslip (graph 4.0-36, T2).
* **CY, Cl, Cn basic**: Pseudo Code #3 evaluated at run time: the T2 curve times the ratio
  of the B-747 sideslip derivative (this state's Mach, flaps, ground effect) to the T2 slope over
  beta +-4 deg, blended in alpha with the raw T2 curve. Where the T2 slope is near zero the
  ratio of two slopes amplifies the T2 curve without bound; so as |ratio| goes from
  :attr:`EnhancedOptions.lateral_ratio_band` [0] to [1] the extended data move linearly from
  the scaled T2 curve to the B-747 data themselves (continuous in alpha; never used where
  |ratio| > [1]).
* **Controls** (elevator, stabilizer, ailerons, spoilers, rudder, gear; thesis 3.4.2):
  ``FF [B747 + (1 - fb) dT2_beta] + (1 - FF) T2`` (Pseudo Codes #1, #2 with the B-747 sideslip
  effect taken as zero), the same AeroState driving both (deflections matched at equal angle,
  T2 data used to the end of its tables, T2 left aileron by mirroring: footnote 3). The T2
  aileron (the total aileron effect) is driven by ``share x inboard + (1 - share) x outboard``
  of each wing, ``share`` the inboard ailerons' part of the B-747 rolling moment (equal angle
  when both move; only that part with the outboard ailerons locked out, flaps up), and the T2
  rudder term is the "fitted NASA data" of fig 3.11(a), scaled onto the B-747 at small alpha
  (stored ``control_fit``; option ``fit_lateral_controls``). Spoilers are
  blended in real time like the rest. Flaps: the B-747 flap effect is inside its tables; at high
  alpha the T2 flaps-up data apply (the T2 flap constants are not used): the ``flaps`` group is 0.
* **Dynamic** (thesis 3.4.3): ``FF D_B747 + (1 - FF) D_T2``. D_B747 is the B-747 damping
  build-up in stability rates (eqs 3.24-3.26) with each rate term extended to large rates by the
  T2 forced-oscillation shape (``derivative x shape(alpha, rate)``, Pseudo Code #3 with beta
  replaced by q, p, r, eqs 3.27-3.29). D_T2 is the T2 Hybrid Kalviste term (eqs 3.21-3.23) with
  the pitch forced-oscillation part scaled by B-747 CL_q / T2 CL_q(25 deg) (Cm likewise) for
  continuity (fig 3.13). Footnote 12: beyond alpha 50 (pitch) and 60 (yaw) the T2
  forced-oscillation tables extrapolate linearly, as in the thesis; ``pitch_fo_hold`` holds
  the pitch data at alpha 50 instead.
* **Other** (aeroelastic, nz, ground effect; B-747 only): weighted by FF.
* **CG**: ``Cm += CL (x_cg - 0.25)`` (eq 3.9), ``Cn += CY (x_cg - 0.25) c/b``.

Roll variant (:mod:`.roll`): the T2 Cl,basic, Cn,basic and dCl(alpha, p) multiplied by the
stored roll profile, plus ``aero_asym x`` the asymmetry Cl(alpha) in the basic term.

Which alpha: the thesis' bands are in the B-747 model's angle of attack, the alpha of the
simulation (body / FRL alpha, the alpha every figure of 3.5 is plotted against); the D6-30643
tables are indexed by wing alpha = body + 2 deg, so their data end at body 23 deg and the B-747
part is held there for the top 2 deg of the band. ``band_on_wing_alpha=True`` applies the bands
to the wing alpha instead (body 13-23 deg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .b747 import ALPHA_OFFSET_DEG, B_REF, CBAR_REF, CG_REF_FRAC, B747Original, density_altitude_ft
from .b747 import TERM_GROUPS as B747_TERM_GROUPS
from .database import AeroDatabase
from .enhanced_db import B747_DATABASE, load_enhanced_database, table_of
from .state import AeroState, AeroTerms, OutOfDatabase
from .t2 import T2Model, T2Options, T2SurfaceMap
from .tables import Axis, OutOfRange, PreLookup, Table, resample_linear

DEG = math.pi / 180.0
#: Pitch forced-oscillation data end [deg] (gtm/INVENTORY.md 4, dC3_q), footnote 12.
PITCH_FO_ALPHA_MAX = 50.0
#: B-747 flags kept in the enhanced model (its alpha/beta envelope is extended, not left).
B747_FLAGS_KEPT = OutOfDatabase.MACH | OutOfDatabase.ALTITUDE | OutOfDatabase.CONTROL
_RATE = int(OutOfDatabase.RATE)
BODY = ("CX", "CY", "CZ", "Cl", "Cm", "Cn")
GROUPS = ("basic", "dynamic", "elevator", "stabilizer", "aileron", "spoiler", "rudder", "flaps",
          "gear", "other", "cg")
#: Control groups blended by Pseudo Codes #1/#2: (name, T2 term row of upset_aero.t2.TERM_ROWS).
CONTROL_ROWS = (("elevator", 2), ("stabilizer", 3), ("aileron", 4), ("spoiler", 5), ("rudder", 6),
                ("gear", 8))
#: Rows of the B-747 build-up (upset_aero.b747.TERM_GROUPS) read by the blends.
_B_BASIC, _B_AEROELASTIC, _B_NZ, _B_GROUND_EFFECT = (B747_TERM_GROUPS.index(g) for g in
                                                     ("basic", "aeroelastic", "nz", "ground_effect"))


@dataclass(frozen=True)
class EnhancedOptions:
    """Switches of the enhanced model (module doc); defaults = the thesis reading."""

    band: tuple[float, float] = (15.0, 25.0)
    beta_band: tuple[float, float] = (5.0, 15.0)
    band_on_wing_alpha: bool = False
    alpha_offset_deg: float = ALPHA_OFFSET_DEG
    pitch_fo_hold: bool = False
    #: T2 aileron driven by the B-747 inboard/outboard split, T2 rudder scaled onto the B-747
    #: (stored ``control_fit``); False: T2 aileron = inboard aileron, raw T2 rudder.
    fit_lateral_controls: bool = True
    lateral_ratio_band: tuple[float, float] = (2.0, 4.0)


def _stability(b: list[float], ca: float, sa: float) -> list[float]:
    """[CX CY CZ Cl Cm Cn] body -> [CL CD CY Cl Cm Cn] stability (eqs 3.15-3.20), float math."""
    cx, cy, cz, cl, cm, cn = b
    return [cx * sa - cz * ca, -cx * ca - cz * sa, cy, cl * ca + cn * sa, cm, -cl * sa + cn * ca]


def weight(x: float, band: tuple[float, float]) -> float:
    """Pseudo Code #1/#2 weight FF of the B-747 data: 1 below the band, 0 above, linear in it."""
    lo, hi = band
    if x <= lo:
        return 1.0
    if x >= hi:
        return 0.0
    return (hi - x) / (hi - lo)


def to_stability(body: np.ndarray, ca: float, sa: float) -> np.ndarray:
    """Rows of [CX CY CZ Cl Cm Cn] body -> [CL CD CY Cl Cm Cn] stability (eqs 3.15-3.20)."""
    out = np.empty_like(body)
    cx, cz, cl, cn = body[..., 0], body[..., 2], body[..., 3], body[..., 5]
    out[..., 0] = cx * sa - cz * ca
    out[..., 1] = -cx * ca - cz * sa
    out[..., 2] = body[..., 1]
    out[..., 3] = cl * ca + cn * sa
    out[..., 4] = body[..., 4]
    out[..., 5] = -cl * sa + cn * ca
    return out


class _PreLookups:
    """One :class:`PreLookup` per (variable, breakpoint vector), located once per evaluation."""

    def __init__(self) -> None:
        self._by_key: dict[tuple[str, bytes], PreLookup] = {}
        self._by_name: dict[str, list[PreLookup]] = {}

    def get(self, name: str, axis: Axis) -> PreLookup:
        key = (name, axis.breakpoints.tobytes())
        pl = self._by_key.get(key)
        if pl is None:
            pl = self._by_key[key] = PreLookup(axis)
            self._by_name.setdefault(name, []).append(pl)
        return pl

    def set(self, name: str, value: float) -> None:
        """Locate ``value`` on every breakpoint vector of variable ``name``."""
        for pl in self._by_name[name]:
            pl.locate(value)


class _Lookup:
    """A table whose axes read shared pre-lookups of named variables (thesis end of 3.4.3)."""

    def __init__(self, table: Table, variables: tuple[str, ...], registry: _PreLookups) -> None:
        self.table = table
        self.pls = [registry.get(v, a) for v, a in zip(variables, table.axes, strict=True)]
        #: ``get() -> list[float]``: the outputs at the located values (:meth:`Table.kept_lookup`;
        #: do not modify the list: it is kept while the located values do not change)
        self.get = table.kept_lookup(self.pls)

    def __call__(self) -> list[float]:
        return self.get()

    @property
    def used(self) -> bool:
        """Looked up at least once."""
        return self.get.memo[0] is not None


def _stack(name: str, tables: list[Table], policy) -> Table:
    """Tables on identical axes as one table with their outputs side by side."""
    first = tables[0]
    for t in tables[1:]:
        pairs = zip(first.axes, t.axes, strict=True)
        if any(not np.array_equal(a.breakpoints, b.breakpoints) for a, b in pairs):
            raise ValueError(f"cannot stack {t.name} with {first.name}: different breakpoints")
    return Table(name, first.axes, np.concatenate([t.data for t in tables], axis=-1), policy,
                 sum((t.outputs for t in tables), ()))


class EnhancedB747:
    """Enhanced B-747 aerodynamic model; ``coefficients(state) -> AeroTerms`` (stability axes)."""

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
        t2db = AeroDatabase.load(data_dir, "t2")
        self.db = load_enhanced_database(data_dir)
        db = self.db
        share, rudder_fit = (float(x) for x in db.constant("control_fit"))
        if not self.options.fit_lateral_controls:
            share, rudder_fit = 1.0, 1.0
        self.t2 = T2Model(t2db, T2Options(subtract_fo_zero_rate=True),
                          T2SurfaceMap(aileron_inboard_weight=share, aileron_outboard_weight=1.0 - share))
        hold, ext = OutOfRange.HOLD, OutOfRange.EXTRAPOLATE
        reg = self._pl = _PreLookups()
        fit_down, cm_fit = table_of(db, "cl_fit_down"), table_of(db, "cm_fit")
        self._fit_flaps = _Lookup(_stack("fits_flaps", [fit_down, cm_fit], hold), ("alpha", "flaps"), reg)
        self._fit_up = _Lookup(table_of(db, "cl_fit_up", hold), ("alpha", "mach"), reg)
        self._stall_down = _Lookup(table_of(db, "cl_stall_down", hold), ("flaps",), reg)
        self._stall_up = _Lookup(table_of(db, "cl_stall_up", hold), ("mach",), reg)
        self._switch = _Lookup(table_of(db, "flap_switch", hold), ("flaps",), reg)
        self._clb_pre = _Lookup(table_of(db, "clbeta_pre", (hold, ext)), ("x_pre", "beta"), reg)
        self._clb_post = _Lookup(table_of(db, "clbeta_post", (hold, ext)), ("x_post", "beta"), reg)
        # alpha-only data: T2 sideslip slopes (3), roll multipliers (3), roll asymmetry (1)
        alpha_tables = [table_of(db, n) for n in ("t2_beta_slope", "roll_scale", "roll_asym")]
        self._alpha_1d = _Lookup(_stack("alpha_1d", alpha_tables, hold), ("alpha",), reg)
        self._shape = {r: _Lookup(table_of(db, f"shape_{r}", (hold, ext)), ("alpha", f"{r}_hat_s"), reg)
                       for r in "pqr"}
        self._shape_rate_pls = tuple(lk.pls[1] for lk in self._shape.values())
        self._q_slope_ref = db.constant("q_slope_ref")
        self._q_ref = [float(x) for x in self._q_slope_ref]
        self._control_scale = {"rudder": rudder_fit}
        #: (T2 term row, b747.TERM_GROUPS row, T2 scale) of each CONTROL_ROWS group
        self._control_rows = tuple((row, B747_TERM_GROUPS.index(name), self._control_scale.get(name, 1.0))
                                   for name, row in CONTROL_ROWS)
        self._t2_rows_used = (0,) + tuple(row for _, row in CONTROL_ROWS)   # basic and controls
        # T2 basic at zero sideslip on the 1-deg alpha grid (exact: the T2 alpha breakpoints are whole
        # degrees, and linear extrapolation is preserved), sharing the alpha pre-lookup
        bas = t2db.record("C6_bas")
        j0 = int(np.flatnonzero(bas.breakpoints[1] == 0.0)[0])
        t2_alpha = Axis("alpha_deg", bas.breakpoints[0])
        grid = self._alpha_1d.table.axes[0]
        beta0 = resample_linear(t2_alpha, bas.data[:, j0, :], grid.breakpoints)
        self._t2_beta0 = _Lookup(Table("t2_basic_beta0", [grid], beta0, ext, BODY), ("alpha",), reg)
        self._t2_q = _Lookup(self.t2.t_q, ("alpha_q", "q_hat_osc"), reg)
        self._t2_q_raw = _Lookup(self.t2.t_q, ("alpha", "q_hat_osc"), reg)
        self._t2_p = _Lookup(self.t2.t_p, ("alpha", "p_hat_osc"), reg)
        # B-747 pitch-rate derivatives on their own (needed where the B-747 build-up is skipped)
        tables = self.b747.source_tables
        names = {"mach": "mach", "density_altitude_ft": "rho_alt", "cg_percent_mac": "cg"}
        q_tables = {}
        for k in ("dCLqdot#0", "dCLqdot#1", "Cmq"):
            axes = [Axis(v, b) for v, b in zip(tables[k].variables, tables[k].breakpoints, strict=True)]
            q_tables[k] = Table(k, axes, tables[k].data[..., None], hold, (k,))
        self._clq_cg = float(q_tables["dCLqdot#0"].lookup(100.0 * CG_REF_FRAC)[0])   # B-747 at 25 % MAC
        self._b747_q = {k: _Lookup(q_tables[k], tuple(names[v] for v in tables[k].variables), reg)
                        for k in ("dCLqdot#1", "Cmq")}
        clb4 = tables["Clb#4"]
        zero = np.flatnonzero(clb4.breakpoints[0] == 0.0)
        if zero.size != 1 or not np.allclose(clb4.data[zero[0]], 1.0):
            raise ValueError("graph 5.0-9 (Clb#4) is not 1 at zero sideslip; the Pseudo Code #3 slope "
                             "would need its value there")
        self.last_weights = (1.0, 1.0)

    # ------------------------------------------------------------------ helpers
    def _band_alpha(self, alpha_deg: float) -> float:
        o = self.options
        return alpha_deg + (o.alpha_offset_deg if o.band_on_wing_alpha else 0.0)

    def _b747_pitch_derivatives(self, state: AeroState) -> tuple[float, float]:
        """B-747 CL_q (graph 2.0-14 with its CG factor, at 25 % MAC) and Cm_q (4.0-16), per rad."""
        self._pl.set("rho_alt", density_altitude_ft(state.rho))      # mach is located already
        t = self._b747_q
        return self._clq_cg * t["dCLqdot#1"].get()[0], t["Cmq"].get()[0]

    # ------------------------------------------------------------------ evaluation
    def coefficients(self, state: AeroState) -> AeroTerms:
        """Stability-axis CL CD CY Cl Cm Cn with breakdown and OutOfDatabase flags (module doc)."""
        rows, total, flags = self.build_up(state)
        terms = {g: np.array(r) for g, r in zip(GROUPS, rows, strict=True)}
        return AeroTerms(total=np.array(total), terms=terms, flags=flags)

    def breakdown_rows(self, state: AeroState) -> tuple[list[list[float]], list[float], int]:
        """Rows in the :data:`upset_aero.model.GROUPS` order (basic, dynamic, controls, elevator,
        stabilizer, aileron, spoiler, rudder, flaps, gear, other, cg), total and flags, plain floats."""
        rows, total, flags = self.build_up(state)
        basic, dyn, elevator, stabilizer, aileron, spoiler, rudder, flaps, gear, other, cg = rows
        controls = [e + s + a + p + r + f + g for e, s, a, p, r, f, g
                    in zip(elevator, stabilizer, aileron, spoiler, rudder, flaps, gear, strict=True)]
        return ([basic, dyn, controls, elevator, stabilizer, aileron, spoiler, rudder, flaps, gear, other,
                 cg], total, flags)

    def build_up(self, state: AeroState) -> tuple[list[list[float]], list[float], int]:
        """The :data:`GROUPS` rows (stability axes), their total and the flags, in float math."""
        state.validate()
        o = self.options
        a_deg = state.alpha / DEG
        b_deg = state.beta / DEG
        flaps_deg = state.flaps / DEG
        ff = weight(self._band_alpha(a_deg), o.band)
        fb = weight(abs(b_deg), o.beta_band)
        self.last_weights = (ff, fb)
        ca, sa = math.cos(state.alpha), math.sin(state.alpha)
        if ff == 1.0 and fb == 1.0 and self.b747_regime_shortcut:
            return self._b747_regime(state, a_deg, ca, sa)
        t2_rows, t2_flags = self.t2.evaluate(state)
        t2_body = t2_rows.tolist()
        t2_dyn_body = t2_body[1]
        split = self.t2.last_split
        _, p_hat_osc, q_hat_osc, _ = self.t2.nondimensional_rates(split, state.V_tas)
        flags = int(t2_flags)
        t2 = [None] * len(t2_body)                             # eqs 3.15-3.20, the rows read below
        for row in self._t2_rows_used:
            t2[row] = _stability(t2_body[row], ca, sa)
        use_b747 = ff > 0.0
        if use_b747:
            bterm, _, b_flags = self.b747.build_up(state, validate=False)      # b747.TERM_GROUPS order
            v = self.b747.values
            flags |= b_flags & int(B747_FLAGS_KEPT)
        # T2 at zero sideslip for the controls' sideslip effect (only where Pseudo Code #2 needs it)
        t2_zero = None
        if use_b747 and fb < 1.0:
            # the control rows of the call above at beta 0 (its surfaces and weights re-used)
            rows0 = self.t2.zero_sideslip_rows().tolist()
            t2_zero = [None] * len(rows0)
            for row, _, _ in self._control_rows:
                t2_zero[row] = _stability(rows0[row], ca, sa)
        pl = self._pl
        pl.set("alpha", a_deg)
        pl.set("flaps", flaps_deg)
        pl.set("mach", state.mach)
        pl.set("beta", b_deg)

        # ---------------- basic static (thesis 3.4.1)
        dn, up = self._switch.get()
        fit_dn, fit_cm = self._fit_flaps.get()
        fit_cl = dn * fit_dn + up * self._fit_up.get()[0]
        st_dn, st_up = self._stall_down.get(), self._stall_up.get()
        alpha_stall = dn * st_dn[0] + up * st_up[0]
        cl_max = dn * st_dn[1] + up * st_up[1]
        slope_t2_cy, slope_t2_cl, slope_t2_cn, k_clb, k_cnb, k_clp, asym = self._alpha_1d.get()
        b0 = self._t2_beta0.get()                                # T2 basic at beta 0, body axes
        t2_b0_cd = -b0[0] * ca - b0[2] * sa
        t2_b0_cm = b0[4]
        w_t2_beta = ff * (1.0 - fb) + (1.0 - ff)             # weight of the T2 sideslip effect
        basic = [0.0] * 6
        t2_basic = t2[0]
        b_basic = bterm[_B_BASIC] if use_b747 else None
        cl0 = (ff * b_basic[0] if use_b747 else 0.0) + (1.0 - ff) * fit_cl
        if a_deg < alpha_stall:
            pl.set("x_pre", cl0 / cl_max)
            y = self._clb_pre.get()[0]
        else:
            pl.set("x_post", cl0 / cl_max)
            y = self._clb_post.get()[0]
        basic[0] = cl0 + w_t2_beta * cl_max * y
        cd = (1.0 - ff) * t2_basic[1] + ff * (1.0 - fb) * (t2_basic[1] - t2_b0_cd)
        cm = (1.0 - ff) * fit_cm + w_t2_beta * (t2_basic[4] - t2_b0_cm)
        if use_b747:
            cd += ff * (b_basic[1] - (1.0 - fb) * v["dCDbeta"])
            cm += ff * (b_basic[4] - (1.0 - fb) * v["dCmsideslip"])
        basic[1], basic[4] = cd, cm
        lat_raw = (t2_basic[2], t2_basic[3], t2_basic[5])    # CY Cl Cn, raw T2
        lat_t2 = (lat_raw[0], lat_raw[1] * k_clb, lat_raw[2] * k_cnb) if self.roll else lat_raw
        lat = [(1.0 - ff) * x for x in lat_t2]
        if use_b747:
            scaled = self._scaled_lateral(lat_raw, (slope_t2_cy, slope_t2_cl, slope_t2_cn), v, state.gear,
                                          b_basic)
            lat = [x + ff * e for x, e in zip(lat, scaled, strict=True)]
        basic[2], basic[3], basic[5] = lat
        if self.roll and self.aero_asym:
            basic[3] += self.aero_asym * asym

        # ---------------- controls (thesis 3.4.2)
        controls = []
        for row, b_row, scale in self._control_rows:
            t2_row = t2[row]
            k_t2 = (1.0 - ff) * scale
            # one pass per row, the same operations in the same order as T2, + B-747, + sideslip part
            if not use_b747:
                c = [k_t2 * x for x in t2_row]
            elif t2_zero is None:
                c = [k_t2 * x + ff * b for x, b in zip(t2_row, bterm[b_row], strict=True)]
            else:
                k_beta = ff * (1.0 - fb) * scale
                c = [k_t2 * x + ff * b + k_beta * (x - z)
                     for x, b, z in zip(t2_row, bterm[b_row], t2_zero[row], strict=True)]
            controls.append(c)

        # ---------------- dynamic (thesis 3.4.3)
        clq_b, cmq_b = (v["dCLqdot#0"] * v["dCLqdot#1"], v["Cmq"]) if use_b747 else \
            self._b747_pitch_derivatives(state)
        pl.set("q_hat_osc", q_hat_osc)
        q_raw = self._t2_q_raw.get()
        if o.pitch_fo_hold and a_deg > PITCH_FO_ALPHA_MAX:
            pl.set("alpha_q", PITCH_FO_ALPHA_MAX)
            q_used = self._t2_q.get()
        else:
            q_used = q_raw
        ref = self._q_ref
        k_lift, k_pitch = clq_b / ref[0], cmq_b / ref[2]
        dyn_t2_body = [d - q for d, q in zip(t2_dyn_body, q_raw, strict=True)]
        dyn_t2_body[0] += k_lift * q_used[0]
        dyn_t2_body[2] += k_lift * q_used[2]
        dyn_t2_body[4] += k_pitch * q_used[4]
        dyn_t2 = _stability(dyn_t2_body, ca, sa)
        if self.roll:
            pl.set("p_hat_osc", p_hat_osc)
            fo_p = self._t2_p.get()
            dyn_t2[3] += (k_clp - 1.0) * (fo_p[3] * ca + fo_p[5] * sa)
        dyn = [(1.0 - ff) * x for x in dyn_t2]
        if use_b747:
            dyn = [x + ff * b for x, b in zip(dyn, self._b747_dynamic(v, state, a_deg, ca, sa), strict=True)]

        # ---------------- other B-747-only terms, CG
        if use_b747:
            other = [ff * (a + n + g) for a, n, g in zip(bterm[_B_AEROELASTIC], bterm[_B_NZ],
                                                         bterm[_B_GROUND_EFFECT], strict=True)]
        else:
            other = [0.0] * 6
        rows, total = self._with_cg_term(basic, dyn, controls, other)
        return rows, total, flags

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
        lat_raw = (t2_b[1], t2_b[3] * ca + t2_b[5] * sa, -t2_b[3] * sa + t2_b[5] * ca)   # eqs 3.17-3.20
        basic = list(b_basic)                        # CL, CD, Cm: the B-747 data (no T2 sideslip part)
        basic[2], basic[3], basic[5] = self._scaled_lateral(lat_raw, (slope_t2_cy, slope_t2_cl, slope_t2_cn),
                                                            v, state.gear, b_basic)
        if self.roll and self.aero_asym:
            basic[3] += self.aero_asym * asym
        controls = [list(bterm[b_row]) for _, b_row, _ in self._control_rows]
        dyn = self._b747_dynamic(v, state, a_deg, ca, sa)
        if any(pl.below or pl.above for pl in self._shape_rate_pls):
            flags |= _RATE
        other = [a + n + g for a, n, g in zip(bterm[_B_AEROELASTIC], bterm[_B_NZ], bterm[_B_GROUND_EFFECT],
                                              strict=True)]
        rows, total = self._with_cg_term(basic, dyn, controls, other)
        return rows, total, flags

    def _scaled_lateral(self, lat_raw: tuple[float, float, float], slope_t2: tuple[float, float, float],
                        v: dict[str, float], gear: float, b_basic: list[float]) -> list[float]:
        """Pseudo Code #3: the T2 CY, Cl, Cn curves (stability axes) times the ratio of the B-747
        sideslip slope to the T2 one, moving to the B-747 data as |ratio| crosses the
        :attr:`EnhancedOptions.lateral_ratio_band` (module doc)."""
        slope_b = self._b747_beta_slopes(v, gear)
        band = self.options.lateral_ratio_band
        out = []
        for i, key in enumerate((2, 3, 5)):
            ratio = slope_b[i] / slope_t2[i] if slope_t2[i] != 0.0 else math.inf
            lam = weight(abs(ratio), band)               # 1: scaled T2, 0: B-747 data
            out.append(b_basic[key] if lam == 0.0 else lam * lat_raw[i] * ratio + (1.0 - lam) * b_basic[key])
        return out

    def _with_cg_term(self, basic: list[float], dyn: list[float], controls: list[list[float]],
                      other: list[float]) -> tuple[list[list[float]], list[float]]:
        """The :data:`GROUPS` rows and their total, with the eq 3.9 CG term (module doc)."""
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
        as upset_aero.b747 builds them; graph 5.0-9 is 1 at beta 0)."""
        kb = v["KBge"]
        dn, up = v["CLalpha#0"], v["CLalpha#2"]
        cy = (v["dCybsideslip"] * v["dCybaeroelastic"] - 0.002 * gear) * (1.0 + kb * v["FyB"])
        cl = ((dn * v["Clb#1"] + up * v["Clb#3"]) * v["Clb#5"] - 0.0003 * gear) * (1.0 + v["Fbeta"] * kb)
        cn = v["Cnb_alpha"] * v["Cnb_aeroelastic"] * (1.0 + kb * v["Fnbeta"])
        return cy, cl, cn

    def _b747_dynamic(self, v: dict[str, float], st: AeroState, a_deg: float, ca: float,
                      sa: float) -> list[float]:
        """B-747 damping terms extended to large rates with the T2 shapes (stability axes)."""
        ci2v = CBAR_REF / (2.0 * st.V_tas)
        bi2v = B_REF / (2.0 * st.V_tas)
        q_hat = st.q * ci2v
        p_hat = (st.p * ca + st.r * sa) * bi2v                 # eq 3.24
        r_hat = (-st.p * sa + st.r * ca) * bi2v                # eq 3.26
        pl = self._pl
        pl.set("q_hat_s", q_hat)
        pl.set("p_hat_s", p_hat)
        pl.set("r_hat_s", r_hat)
        s_q = self._shape["q"].get()                               # CL CD Cm
        s_p = self._shape["p"].get()                               # CY Cl Cn
        s_r = self._shape["r"].get()
        clq = v["dCLqdot#0"] * v["dCLqdot#1"]
        cyp = v["Cyp#0"] * v["Cyp#1"] + v["Cyp#2"] * v["Cyp#3"]
        cyr = v["Cyr#0"] * v["Cyr#1"]
        clp = v["Clp#0"] * v["Clp#1"]
        clr = v["Clr"] * v["dClraeroelastic"]
        cnp = v["Cnp#0"] * v["Cnp#1"] + v["Cnp#2"] * v["Cnp#3"] + v["Cnp#4"] * v["Cnp#5"]
        cnr = v["Cnr#0"] * v["Cnr#1"] * v["Cnr#2"]
        return [v["dCLalphadot"] * ci2v * st.alpha_dot + clq * s_q[0],
                0.0,                                           # no B-747 CD_q (thesis 3.4.3)
                cyp * s_p[0] + cyr * s_r[0],
                clp * s_p[1] + clr * s_r[1],
                v["dCmrateaoa#0"] * v["dCmrateaoa#1"] * ci2v * st.alpha_dot + v["Cmq"] * s_q[2],
                v["Cnb_rate#0"] * v["Cnb_rate#1"] * st.beta_dot * bi2v + cnp * s_p[2] + cnr * s_r[2]]


def make_variant(variant: str, data_dir: Path, cg_frac_mac: float = CG_REF_FRAC, aero_asym: int = 0,
                 options: EnhancedOptions | None = None) -> EnhancedB747:
    """The ``enhanced`` or ``roll`` variant for :class:`upset_aero.model.AeroModel`."""
    return EnhancedB747(Path(data_dir), variant, cg_frac_mac=cg_frac_mac, aero_asym=aero_asym,
                        options=options)
