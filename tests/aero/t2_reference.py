"""The tests' oracle for the T2 build-up: INVENTORY 5.1-5.2 written literally, one lookup per term.

:class:`T2Reference` evaluates the same tables as :class:`upset_aero.t2_build_up.T2Model` (it
takes them from it) term by term with its own pre-lookups, without the slabs; the tests check
that the two agree (tests/aero/test_aero_t2_model.py).
"""

from __future__ import annotations

import numpy as np

from upset_aero.dynamic import OMEGA_HAT_MAX, kalviste_split
from upset_aero.state import OutOfDatabase
from upset_aero.t2_build_up import (
    ELEVATOR_ARMS,
    ELEVATOR_SEGMENT_SHARE,
    FLAP_RANGE,
    MIRROR,
    RUDDER_LOWER,
    RUDDER_UPPER,
    SPOILER_INBOARD,
    SPOILER_OUTBOARD,
    T2Model,
    T2Surfaces,
)
from upset_aero.tables import PreLookup
from upset_common.physics import DEG_PER_RAD


class T2Reference(T2Model):
    """The T2 build-up written literally after INVENTORY 5.1-5.2 (module doc); ``evaluate`` returns
    the body-axis term rows (``TERM_ROWS``) and the out-of-database bits, as T2Model's."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.pl_alpha_p = PreLookup(self.t_p.axes[0])
        self.pl_alpha_q = PreLookup(self.t_q.axes[0])
        self.pl_alpha_r = PreLookup(self.t_r.axes[0])
        self.pl_alpha_w = PreLookup(self.t_w.axes[0])
        self.rows = np.zeros((10, 6))
        self._rudder_out = False

    def evaluate_t2(self, alpha: float, beta: float, V: float, p: float, q: float, r: float,
                    s: T2Surfaces) -> tuple[np.ndarray, int]:
        """Build-up for T2 surface deflections [deg]; alpha, beta [rad], V [m/s], p q r [rad/s]."""
        a_deg = alpha * DEG_PER_RAD
        b_deg = beta * DEG_PER_RAD
        rows = self.rows
        flags = 0
        pa, pb, pbm = self.pl_alpha, self.pl_beta, self.pl_beta_mirror
        pa.locate(a_deg)
        pb.locate(b_deg)
        pbm.locate(-b_deg)
        if pa.below:
            flags |= OutOfDatabase.ALPHA_LOW
        elif pa.above:
            flags |= OutOfDatabase.ALPHA_HIGH
        if pb.below or pb.above:
            flags |= OutOfDatabase.BETA
        rows[0] = self.t_basic(pa, pb)
        deflection_out = False
        # stabilizer and elevator segments (INVENTORY 5.1)
        t_ele = self.t_ele
        self.pl_stab.locate(s.stabilizer)
        deflection_out |= self.pl_stab.below or self.pl_stab.above
        e0 = t_ele(pa, pb, self.pl_stab, self.pl_elev_zero)
        rows[3] = e0
        elev = np.zeros(6)
        cache: dict[float, np.ndarray] = {}
        for arm, d in zip(ELEVATOR_ARMS, s.elevator, strict=True):
            seg = cache.get(d)
            if seg is None:
                self.pl_elev.locate(d)
                deflection_out |= self.pl_elev.below or self.pl_elev.above
                seg = ELEVATOR_SEGMENT_SHARE * (t_ele(pa, pb, self.pl_stab, self.pl_elev) - e0)
                cache[d] = seg
            elev += seg
            elev[3] += arm * seg[2]
            elev[5] -= arm * seg[0]
        rows[2] = elev
        # ailerons: right table, left mirrored
        t_ail, pl_ail = self.t_ail, self.pl_ail
        pl_ail.locate(s.aileron_right)
        deflection_out |= pl_ail.below or pl_ail.above
        ail = t_ail(pa, pb, pl_ail)
        pl_ail.locate(s.aileron_left)
        deflection_out |= pl_ail.below or pl_ail.above
        rows[4] = ail + MIRROR * t_ail(pa, pbm, pl_ail)
        # spoilers: right-wing table, left mirrored, inboard/outboard split gains
        t_spo, pl_spo = self.t_spo, self.pl_spo
        spo_right = np.zeros(6)
        spo_left = np.zeros(6)
        for gain, d_right, d_left in ((SPOILER_INBOARD, s.spoiler_right_inboard, s.spoiler_left_inboard),
                                      (SPOILER_OUTBOARD, s.spoiler_right_outboard, s.spoiler_left_outboard)):
            if d_right != 0.0:
                pl_spo.locate(d_right)
                deflection_out |= pl_spo.below or pl_spo.above
                spo_right += gain * t_spo(pa, pb, pl_spo)
            if d_left != 0.0:
                pl_spo.locate(d_left)
                deflection_out |= pl_spo.below or pl_spo.above
                spo_left += gain * t_spo(pa, pbm, pl_spo)
        rows[5] = spo_right + MIRROR * spo_left
        # rudder: negative-only table, mirrored for positive deflection (INVENTORY 5.1)
        if s.rudder_upper == s.rudder_lower:
            rows[6] = (RUDDER_UPPER + RUDDER_LOWER) * self._rudder(s.rudder_upper)
            deflection_out |= self._rudder_out
        else:
            upper = RUDDER_UPPER * self._rudder(s.rudder_upper)
            deflection_out |= self._rudder_out
            rows[6] = upper + RUDDER_LOWER * self._rudder(s.rudder_lower)
            deflection_out |= self._rudder_out
        # flaps: per-degree derivatives per segment
        rows[7] = np.dot(s.flaps, self.flap_derivatives)
        # gear
        self.pl_gear.locate(s.gear)
        deflection_out |= self.pl_gear.below or self.pl_gear.above
        rows[8] = self.t_gear(pa, self.pl_gear)
        rows[9] = 0.0
        if deflection_out:
            flags |= OutOfDatabase.CONTROL
        if any(f < FLAP_RANGE[0] or f > FLAP_RANGE[1] for f in s.flaps):
            flags |= OutOfDatabase.FLAPS
        rows[1], dyn_flags = self._dynamic(alpha, beta, a_deg, b_deg, V, p, q, r)
        flags |= dyn_flags
        self.flags = flags
        return rows, flags

    def _rudder(self, delta: float) -> np.ndarray:
        """One rudder's table value, negative-only table mirrored for delta >= 0 (INVENTORY 5.1)."""
        pl = self.pl_rud
        if delta >= 0.0:  # s = -1: lookup at -beta and -|delta|, lateral signs flipped
            pl.locate(-delta)
            value = MIRROR * self.t_rud(self.pl_alpha, self.pl_beta_mirror, pl)
        else:
            pl.locate(delta)
            value = self.t_rud(self.pl_alpha, self.pl_beta, pl)
        self._rudder_out = pl.below or pl.above
        return value

    def _dynamic(self, alpha: float, beta: float, a_deg: float, b_deg: float, V: float,
                 p: float, q: float, r: float) -> tuple[np.ndarray, int]:
        """Hybrid Kalviste dynamic term (INVENTORY 5.2), body axes."""
        split = kalviste_split(p, q, r, alpha, beta)
        self.last_split = split
        w_hat, p_hat, q_hat, r_hat = self.nondimensional_rates(split, V)
        flags = 0
        if w_hat > OMEGA_HAT_MAX:
            w_hat = OMEGA_HAT_MAX
            flags |= OutOfDatabase.RATE
        elif w_hat < -OMEGA_HAT_MAX:
            w_hat = -OMEGA_HAT_MAX
            flags |= OutOfDatabase.RATE
        alpha_out = False
        rates_out = False
        total = np.zeros(6)
        for table, pl_a, pl_rate, rate in ((self.t_p, self.pl_alpha_p, self.pl_phat, p_hat),
                                           (self.t_q, self.pl_alpha_q, self.pl_qhat, q_hat),
                                           (self.t_r, self.pl_alpha_r, self.pl_rhat, r_hat)):
            pl_a.locate(a_deg)
            pl_rate.locate(rate)
            alpha_out |= pl_a.below or pl_a.above
            rates_out |= pl_rate.below or pl_rate.above
            total += table(pl_a, pl_rate)
        self.pl_alpha_w.locate(a_deg)
        self.pl_what.locate(w_hat)
        self.pl_beta_w.locate(b_deg)
        alpha_out |= (self.pl_alpha_w.below or self.pl_alpha_w.above
                      or self.pl_beta_w.below or self.pl_beta_w.above)
        total += self.t_w(self.pl_alpha_w, self.pl_what, self.pl_beta_w)
        if alpha_out or rates_out:  # beyond the dynamic data (rate, or alpha/beta of a dynamic table)
            flags |= OutOfDatabase.RATE
        return total, flags
