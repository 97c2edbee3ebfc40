"""Dynamic (rate) terms of the aero unit: the Hybrid Kalviste split and the enhanced damping terms.

* :func:`kalviste_split` (thesis eqs 3.21-3.23, GTM_DesignSim's case logic, gtm/INVENTORY.md 5.2):
  body rates -> oscillatory parts and a steady rotation about the velocity vector, made
  nondimensional by :func:`nondimensional_rates`; the T2 build-up (:mod:`.t2_build_up`) looks up
  its forced-oscillation and rotary-balance tables with them.
* :class:`EnhancedDynamic` (thesis 3.4.3): the dynamic term of the enhanced model,
  ``FF D_B747 + (1 - FF) D_T2`` (Pseudo Code #1). D_B747 is the B-747 damping build-up in
  stability rates (eqs 3.24-3.26) with each rate term extended to large rates by the T2
  forced-oscillation shape (``derivative x shape(alpha, rate)``: Pseudo Code #3 with beta replaced
  by q, p, r, eqs 3.27-3.29). D_T2 is the T2 Hybrid Kalviste term with its pitch
  forced-oscillation part scaled by B-747 CL_q / T2 CL_q(25 deg) (Cm likewise) for continuity
  (fig 3.13). Footnote 12: beyond alpha 50 (pitch) and 60 (yaw) the T2 forced-oscillation tables
  extrapolate linearly, as in the thesis; ``pitch_fo_hold`` holds the pitch data at alpha 50.
"""

from __future__ import annotations

import math
from array import array
from typing import NamedTuple

from upset_common.frames import body_to_stability_rates
from upset_common.physics import KNOT

from . import pseudo_codes
from .b747_build_up import B_REF, CBAR_REF, CG_REF_FRAC, TABLE_KEYS, density_altitude_ft
from .database import AeroDatabase
from .state import AeroState, to_stability_rows
from .tables import Axis, OutOfRange, PreLookups, SharedLookup, Table, locate_group

#: GTM_DesignSim clips TAS to [1, 10000] kt [m/s] before making rates nondimensional.
TAS_MIN = 1.0 * KNOT
TAS_MAX = 10000.0 * KNOT
_TAS_MIN, _TAS_MAX = TAS_MIN, TAS_MAX     # typed copies (C doubles when compiled, dynamic.pxd)
#: Rotary-balance rate clip (GTM_DesignSim "Rotary Blended" block), INVENTORY 5.2 step 4.
OMEGA_HAT_MAX = 0.5
#: Pitch forced-oscillation data end [deg] (gtm/INVENTORY.md 4, dC3_q), footnote 12.
PITCH_FO_ALPHA_MAX = 50.0
#: Slots in the B-747 value buffer (B747Original.value_buffer: b747_build_up.TABLE_KEYS order, the
#: build-up's ``S_<key>``) of the damping tables (C integers when compiled, dynamic.pxd).
(_S_dCLalphadot, _S_dCLqdot_0, _S_dCLqdot_1, _S_Cyp_0, _S_Cyp_1, _S_Cyp_2, _S_Cyp_3, _S_Cyr_0, _S_Cyr_1,
 _S_Clp_0, _S_Clp_1, _S_Clr, _S_dClraeroelastic, _S_dCmrateaoa_0, _S_dCmrateaoa_1, _S_Cmq, _S_Cnb_rate_0,
 _S_Cnb_rate_1, _S_Cnp_0, _S_Cnp_1, _S_Cnp_2, _S_Cnp_3, _S_Cnp_4, _S_Cnp_5, _S_Cnr_0, _S_Cnr_1, _S_Cnr_2) = (
    TABLE_KEYS.index(k) for k in (
        "dCLalphadot", "dCLqdot#0", "dCLqdot#1", "Cyp#0", "Cyp#1", "Cyp#2", "Cyp#3", "Cyr#0", "Cyr#1",
        "Clp#0", "Clp#1", "Clr", "dClraeroelastic", "dCmrateaoa#0", "dCmrateaoa#1", "Cmq", "Cnb_rate#0",
        "Cnb_rate#1", "Cnp#0", "Cnp#1", "Cnp#2", "Cnp#3", "Cnp#4", "Cnp#5", "Cnr#0", "Cnr#1", "Cnr#2"))


class KalvisteSplit(NamedTuple):
    """Result of the Hybrid Kalviste split [rad/s]; case 1 (p_osc=0), 2 (r_osc=0) or 3 (omega=0)."""

    omega: float
    p_osc: float
    q_osc: float
    r_osc: float
    case: int


def kalviste_split(p: float, q: float, r: float, alpha: float, beta: float) -> KalvisteSplit:
    """Split body rates into oscillatory parts and a steady rotation about the velocity vector.

    Thesis eqs 3.21-3.23 with the case logic of GTM_DesignSim (INVENTORY 5.2):
    candidate A (thesis case 1, p_osc = 0) is tried first, candidate B (thesis
    case 2, r_osc = 0) second and wins if both are accepted; if neither is
    accepted (e.g. p and r of opposite signs, thesis case 3) omega = 0.
    Angles in rad, rates in rad/s.
    """
    omega, p_osc, q_osc, r_osc, case = kalviste_parts(p, q, r, alpha, beta)
    return KalvisteSplit(omega, p_osc, q_osc, r_osc, case)


def kalviste_parts(p: float, q: float, r: float, alpha: float,
                   beta: float) -> tuple[float, float, float, float, int]:
    """:func:`kalviste_split` as a plain tuple (omega, p_osc, q_osc, r_osc, case): a C tuple of
    doubles when compiled (dynamic.pxd), for the build-up's hot path."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    omega = 0.0
    case = 3
    p_osc, r_osc = p, r
    cacb = ca * cb
    if cacb != 0.0 and p != 0.0:
        omega_a = p / cacb
        r_a = r - omega_a * sa * cb
        if abs(r_a) <= abs(r) and r_a * r >= 0.0:
            omega, p_osc, r_osc, case = omega_a, 0.0, r_a, 1
    sacb = sa * cb
    if sacb != 0.0 and r != 0.0:
        omega_b = r / sacb
        p_b = p - omega_b * cacb
        if abs(p_b) <= abs(p) and p_b * p >= 0.0:
            omega, p_osc, r_osc, case = omega_b, p_b, 0.0, 2
    q_osc = q - omega * sb
    return omega, p_osc, q_osc, r_osc, case


def nondimensional_rates(split: KalvisteSplit, V: float, span: float,
                         chord: float) -> tuple[float, float, float, float]:
    """(Omega^, p^, q^, r^) = (Omega, p_osc, r_osc) b/2V and q_osc c/2V of a split; span, chord [m],
    TAS ``V`` [m/s] clipped to [TAS_MIN, TAS_MAX] as GTM_DesignSim."""
    return nondimensional_parts(split.omega, split.p_osc, split.q_osc, split.r_osc, V, span, chord)


def nondimensional_parts(omega: float, p_osc: float, q_osc: float, r_osc: float, V: float, span: float,
                         chord: float) -> tuple[float, float, float, float]:
    """:func:`nondimensional_rates` of the split's parts (a C tuple of doubles when compiled)."""
    V = min(max(V, _TAS_MIN), _TAS_MAX)
    half_b = 0.5 * span / V
    return (omega * half_b, p_osc * half_b, q_osc * 0.5 * chord / V, r_osc * half_b)


class EnhancedDynamic:
    """The dynamic term of the enhanced model (module doc), stability axes.

    Its lookups read the enhanced model's shared pre-lookups (``registry``): the variant locates
    ``alpha`` and ``mach`` before calling :meth:`term_into`. ``db`` holds the enhanced tables, ``t2``
    is the T2 build-up (:class:`~upset_aero.t2_build_up.T2Model`), ``b747_tables`` the B-747
    source tables (:attr:`~upset_aero.b747_build_up.B747Original.source_tables`).
    """

    def __init__(self, registry: PreLookups, db: AeroDatabase, t2, b747_tables: dict, roll: bool,
                 pitch_fo_hold: bool) -> None:
        self.roll = roll
        self.pitch_fo_hold = pitch_fo_hold
        self._pl = reg = registry
        ext = (OutOfRange.HOLD, OutOfRange.EXTRAPOLATE)
        self.shape = {r: SharedLookup(db.table(f"shape_{r}", ext), ("alpha", f"{r}_hat_s"), reg)
                      for r in "pqr"}
        self._shape_rate_pls = tuple(lk.pls[1] for lk in self.shape.values())
        self._q_ref = [float(x) for x in db.constant("q_slope_ref")]
        self._t2_q = SharedLookup(t2.t_q, ("alpha_q", "q_hat_osc"), reg)
        self._t2_q_raw = SharedLookup(t2.t_q, ("alpha", "q_hat_osc"), reg)
        self._t2_p = SharedLookup(t2.t_p, ("alpha", "p_hat_osc"), reg)
        # B-747 pitch-rate derivatives on their own (needed where the B-747 build-up is skipped)
        names = {"mach": "mach", "density_altitude_ft": "rho_alt", "cg_percent_mac": "cg"}
        q_tables = {}
        for k in ("dCLqdot#0", "dCLqdot#1", "Cmq"):
            source = b747_tables[k]
            axes = [Axis(v, b) for v, b in zip(source.variables, source.breakpoints, strict=True)]
            q_tables[k] = Table(k, axes, source.data[..., None], OutOfRange.HOLD, (k,))
        self._clq_cg = float(q_tables["dCLqdot#0"].lookup(100.0 * CG_REF_FRAC)[0])   # B-747 at 25 % MAC
        self.b747_q = {k: SharedLookup(q_tables[k], tuple(names[v] for v in b747_tables[k].variables), reg)
                       for k in ("dCLqdot#1", "Cmq")}
        # the lookups' kept forms (typed when compiled: dynamic.pxd)
        self._shape_q, self._shape_p, self._shape_r = (self.shape[r].kept for r in "qpr")
        self._t2_q_kept, self._t2_q_raw_kept, self._t2_p_kept = (
            lk.kept for lk in (self._t2_q, self._t2_q_raw, self._t2_p))
        self._clq_kept, self._cmq_kept = self.b747_q["dCLqdot#1"].kept, self.b747_q["Cmq"].kept
        self._q_lift_ref, self._q_pitch_ref = self._q_ref[0], self._q_ref[2]
        #: scratch rows of 6 (float64): the T2 Kalviste row less its pitch part (body axes), D_T2 and
        #: D_B747 (stability axes)
        self._body, self._t2_row, self._b747_row = (array("d", bytes(8 * 6)) for _ in range(3))
        #: the pre-lookups of each variable the term locates (PreLookups.group)
        (self._rho_alt_pls, self._q_hat_osc_pls, self._alpha_q_pls, self._p_hat_osc_pls, self._q_hat_s_pls,
         self._p_hat_s_pls, self._r_hat_s_pls) = (reg.group(n) for n in (
             "rho_alt", "q_hat_osc", "alpha_q", "p_hat_osc", "q_hat_s", "p_hat_s", "r_hat_s"))

    def lookups(self) -> list[SharedLookup]:
        """Every table lookup of the dynamic term."""
        return [*self.shape.values(), self._t2_q, self._t2_q_raw, self._t2_p, *self.b747_q.values()]

    def rate_beyond_shapes(self) -> bool:
        """The last :meth:`b747_term_into` located a rate beyond the T2 forced-oscillation shapes."""
        for pl in self._shape_rate_pls:       # noqa: SIM110 (a loop over typed pre-lookups when compiled)
            if pl.below or pl.above:
                return True
        return False

    def term_into(self, out, o, ff: float, st: AeroState, a_deg: float, ca: float, sa: float, v, t2_flat,
                  t2_at, p_hat_osc: float, q_hat_osc: float, k_clp: float) -> None:
        """``FF D_B747 + (1 - FF) D_T2`` (Pseudo Code #1) into ``out[o:o + 6]`` (a float64 buffer);
        ``v`` the B-747 value buffer of this state
        (:attr:`~upset_aero.b747_build_up.B747Original.value_buffer`; None where the B-747 build-up
        was skipped: FF = 0), ``t2_flat[t2_at:t2_at + 6]`` the T2 Hybrid Kalviste row in body axes,
        ``k_clp`` the roll variant's Cl_p multiplier."""
        if v is not None:
            clq_b, cmq_b = _b747_pitch_of_values(v)
        else:
            clq_b, cmq_b = self.b747_pitch_derivatives(st)
        t2 = self._t2_row
        self.t2_term_into(t2, t2_flat, t2_at, a_deg, ca, sa, clq_b, cmq_b, p_hat_osc, q_hat_osc, k_clp)
        if v is None:
            for j in range(6):
                out[o + j] = pseudo_codes.pseudo_code_1_scalar(ff, 0.0, t2[j])
            return
        b747 = self._b747_row
        self.b747_term_into(b747, 0, v, st, ca, sa)
        for j in range(6):
            out[o + j] = pseudo_codes.pseudo_code_1_scalar(ff, b747[j], t2[j])

    def b747_pitch_derivatives(self, state: AeroState) -> tuple[float, float]:
        """B-747 CL_q (graph 2.0-14 with its CG factor, at 25 % MAC) and Cm_q (4.0-16), per rad."""
        locate_group(self._rho_alt_pls, density_altitude_ft(state.rho))      # mach is located already
        self._clq_kept.update()
        self._cmq_kept.update()
        return self._clq_cg * self._clq_kept.vals[0], self._cmq_kept.vals[0]

    def t2_term_into(self, out, t2_flat, t2_at, a_deg: float, ca: float, sa: float, clq_b: float,
                     cmq_b: float, p_hat_osc: float, q_hat_osc: float, k_clp: float) -> None:
        """D_T2 into ``out[0:6]`` (stability axes): the T2 Kalviste term ``t2_flat[t2_at:t2_at + 6]``
        (body axes) with its pitch forced-oscillation part scaled by the B-747 CL_q, Cm_q over T2's
        at 25 deg (fig 3.13), and the roll variant's Cl_p multiplier."""
        locate_group(self._q_hat_osc_pls, q_hat_osc)
        self._t2_q_raw_kept.update()
        q_raw = self._t2_q_raw_kept.vals
        if self.pitch_fo_hold and a_deg > PITCH_FO_ALPHA_MAX:
            locate_group(self._alpha_q_pls, PITCH_FO_ALPHA_MAX)
            self._t2_q_kept.update()
            q_used = self._t2_q_kept.vals
        else:
            q_used = q_raw
        k_lift, k_pitch = clq_b / self._q_lift_ref, cmq_b / self._q_pitch_ref
        body = self._body
        for j in range(6):
            body[j] = t2_flat[t2_at + j] - q_raw[j]
        body[0] += k_lift * q_used[0]
        body[2] += k_lift * q_used[2]
        body[4] += k_pitch * q_used[4]
        to_stability_rows(body, 0, out, 0, 1, ca, sa)                 # eqs 3.15-3.20
        if self.roll:
            locate_group(self._p_hat_osc_pls, p_hat_osc)
            self._t2_p_kept.update()
            fo_p = self._t2_p_kept.vals
            out[3] += (k_clp - 1.0) * (fo_p[3] * ca + fo_p[5] * sa)    # its Cl in stability axes (3.18)

    def b747_term_into(self, out, o, v, st: AeroState, ca: float, sa: float) -> None:
        """D_B747 into ``out[o:o + 6]``: the B-747 damping terms (eqs 3.24-3.26) extended to large
        rates with the T2 shapes (eqs 3.27-3.29), stability axes; ``v`` the B-747 value buffer of
        this state."""
        v_tas = st.V_tas
        ci2v = CBAR_REF / (2.0 * v_tas)
        bi2v = B_REF / (2.0 * v_tas)
        q_hat = st.q * ci2v
        p_s, r_s = body_to_stability_rates(st.p, st.r, ca, sa)
        p_hat = p_s * bi2v                                     # eq 3.24
        r_hat = r_s * bi2v                                     # eq 3.26
        locate_group(self._q_hat_s_pls, q_hat)
        locate_group(self._p_hat_s_pls, p_hat)
        locate_group(self._r_hat_s_pls, r_hat)
        for lk in (self._shape_q, self._shape_p, self._shape_r):
            lk.update()
        s_q = self._shape_q.vals                               # CL CD Cm
        s_p = self._shape_p.vals                               # CY Cl Cn
        s_r = self._shape_r.vals
        _b747_damping_into(out, o, v, ci2v, bi2v, st.alpha_dot, st.beta_dot, s_q, s_p, s_r)


def _b747_pitch_of_values(v) -> tuple[float, float]:
    """B-747 CL_q (graph 2.0-14 with its CG factor) and Cm_q (4.0-16), per rad, from its value buffer."""
    return v[_S_dCLqdot_0] * v[_S_dCLqdot_1], v[_S_Cmq]


def _b747_damping_into(out, o, v, ci2v: float, bi2v: float, alpha_dot: float, beta_dot: float, s_q, s_p,
                       s_r) -> None:
    """D_B747 (stability axes) into ``out[o:o + 6]`` from the B-747 value buffer ``v``, ``ci2v`` = c/2V
    and ``bi2v`` = b/2V [s], the alpha and beta rates [rad/s] and the T2 shapes ``s_q`` (CL CD Cm),
    ``s_p``, ``s_r`` (CY Cl Cn) at this state's rates (eqs 3.24-3.29)."""
    clq = v[_S_dCLqdot_0] * v[_S_dCLqdot_1]
    cyp = v[_S_Cyp_0] * v[_S_Cyp_1] + v[_S_Cyp_2] * v[_S_Cyp_3]
    cyr = v[_S_Cyr_0] * v[_S_Cyr_1]
    clp = v[_S_Clp_0] * v[_S_Clp_1]
    clr = v[_S_Clr] * v[_S_dClraeroelastic]
    cnp = v[_S_Cnp_0] * v[_S_Cnp_1] + v[_S_Cnp_2] * v[_S_Cnp_3] + v[_S_Cnp_4] * v[_S_Cnp_5]
    cnr = v[_S_Cnr_0] * v[_S_Cnr_1] * v[_S_Cnr_2]
    out[o] = v[_S_dCLalphadot] * ci2v * alpha_dot + clq * s_q[0]
    out[o + 1] = 0.0                                       # no B-747 CD_q (thesis 3.4.3)
    out[o + 2] = cyp * s_p[0] + cyr * s_r[0]
    out[o + 3] = clp * s_p[1] + clr * s_r[1]
    out[o + 4] = v[_S_dCmrateaoa_0] * v[_S_dCmrateaoa_1] * ci2v * alpha_dot + v[_S_Cmq] * s_q[2]
    out[o + 5] = v[_S_Cnb_rate_0] * v[_S_Cnb_rate_1] * beta_dot * bi2v + cnp * s_p[2] + cnr * s_r[2]
