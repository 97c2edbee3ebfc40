"""Classical washout motion drive algorithm with tilt coordination and pose-scaling limiter.

Structure (Reid & Nahon classical MDA as used at UTIAS, thesis sec. 2.4 and 4.4; equations from
MOTION_ENV_QLC 1.2-1.6).  One call of :meth:`MotionDriveAlgorithm.step` per communication step h:

1. scale and soft-limit the specific-force *deviation from 1 g* and the body rates:
   f_AS = f_0 + K_f lim(f_AA - f_0), omega_AS = K_w lim(omega_AA), f_0 = (0, 0, -g);
2. translational demand in platform axes d = f_AS + L_SI(beta_S) g_I (optionally high-passed in
   body axes, Ko 2012), rotated into the inertial frame a_AI = L_IS(beta_S) d
   (= L_IS f_AS + g_I, the classical form) with the simulator attitude beta_S of the previous
   step, then the third-order high-pass per inertial axis, integrated twice inside the filter
   -> position S_I (the upper-joint centroid excursion);
3. Euler rates beta_A' = T_S(beta_S) omega_AS (optionally body-frame high-passed first) through
   the rotational high-pass of order 1, 2 or 3 -> beta_H;
4. tilt coordination: second-order low-pass of the scaled body specific force, tilt target
   theta = asin(f_x/g), phi = -asin(f_y/(g cos theta)) (the static specific force of a tilted
   cab is (g sin theta, -g sin phi cos theta, ...)), magnitude limit, then rate limit
   |beta_L'| <= 3 deg/s applied exactly per step;
5. pose = (S_I, beta_H + beta_L); inverse kinematics; if a leg would pass |e| = e_lim or could
   not brake before it (v^2 > 2 a_brake (e_lim - |e|)), the limiter (:meth:`_limit_and_commit`)
   scales the high-pass excursion toward neutral by lambda in [0, 1] (bisection; tilt kept, so
   its rate limit holds), then, if braking still fails, moves only a fraction mu of the way from
   the previous excursion to that target (and, as the last resort, holds the tilt too); the
   high-pass filter states are set to (1 - mu) x_prev + mu lambda x_new, whose outputs are
   exactly the excursion commanded (no wind-up, no jump on release);
6. cues felt at the pilot's head from the achieved pose: f_sim = L_SI(beta_S)(a_head - g_I) with
   a_head the backward second difference of the head position (platform acceleration plus the
   rotation-at-offset terms), and platform body rates from the backward difference of beta_S.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from upset_common.frames import body_rates, euler_dcm, transpose

from .constants import DEFAULT_STEP, DEG, LIMITER_BISECTIONS, G
from .filters import ChainFilter, DiscreteChain, first_order, poly_product, second_order
from .hexapod import Hexapod
from .limiter import soft_limit
from .parameters import MdaParameters, load_parameter_set

INPUT_NAMES = ("fx_pilot", "fy_pilot", "fz_pilot", "p", "q", "r", "phi", "theta", "psi")
OUTPUT_NAMES = (
    "plat_x", "plat_y", "plat_z", "plat_phi", "plat_theta", "plat_psi",
    "leg_1", "leg_2", "leg_3", "leg_4", "leg_5", "leg_6",
    "felt_fx", "felt_fy", "felt_fz", "felt_p", "felt_q", "felt_r",
    "pitch_hp", "pitch_tilt", "roll_hp", "roll_tilt", "limit_scale",
)


class MdaInputError(ValueError):
    """A non-finite or otherwise unusable input; the message names the variable."""


@dataclass(frozen=True)
class ContinuousFilters:
    """The continuous filters of a parameter set (for stepping and for frequency-response tests)."""

    translational: tuple[ChainFilter, ChainFilter, ChainFilter]
    rotational: tuple[ChainFilter, ChainFilter, ChainFilter]
    tilt: ChainFilter
    tilt_gain: float
    body_force: tuple[ChainFilter, ChainFilter, ChainFilter]
    body_rate: tuple[ChainFilter, ChainFilter, ChainFilter]


def continuous_filters(params: MdaParameters) -> ContinuousFilters:
    """Build the chain filters of ``params`` (see :mod:`upset_mda.filters`)."""
    tr = params.translational
    translational = tuple(ChainFilter(poly_product(second_order(tr.omega_n[i], tr.zeta[i]),
                                                   first_order(tr.omega_b[i]))) for i in range(3))
    rot = params.rotational
    rotational = []
    for i in range(3):
        if rot.order == 1:
            den = first_order(rot.omega[i])
        elif rot.order == 2:
            den = second_order(rot.omega[i], rot.zeta[i])
        else:
            den = poly_product(second_order(rot.omega[i], rot.zeta[i]), first_order(rot.omega_b[i]))
        rotational.append(ChainFilter(tuple(den)))
    tilt = ChainFilter(second_order(params.tilt.omega, params.tilt.zeta))
    bf = params.body_frame
    return ContinuousFilters(
        translational=translational, rotational=tuple(rotational), tilt=tilt,
        tilt_gain=params.tilt.omega**2,
        body_force=tuple(ChainFilter(first_order(w)) for w in bf.omega_force),
        body_rate=tuple(ChainFilter(first_order(w)) for w in bf.omega_rate),
    )


class MotionDriveAlgorithm:
    """The MDA core: ``step(h, inputs)`` advances one communication step; outputs as attributes."""

    def __init__(self, params: MdaParameters | str = "cw2_like") -> None:
        if isinstance(params, str):
            params = load_parameter_set(params)
        self.params = params
        self.hexapod = Hexapod(params.hexapod, params.usable_extension)
        self.filters = continuous_filters(params)
        sc = params.scaling
        self._force_gain = sc.force_gain
        self._rate_gain = sc.rate_gain
        self._force_limit = sc.force_limit
        self._rate_limit = sc.rate_limit
        self._knee = sc.knee
        self._tilt_rate = params.tilt.rate_limit_deg * DEG
        self._tilt_max = params.tilt.angle_limit_deg * DEG
        self._body_frame = params.body_frame.enabled
        self._brake = params.limiting.brake_acceleration
        self._anti_windup = params.limiting.anti_windup
        self._pilot = params.cockpit.pilot_offset
        self._check_tilt_reachable()
        self._h: float | None = None
        self._chains: list[DiscreteChain] = []
        self._matrix_cache: dict[float, list[tuple[tuple, tuple]]] = {}
        self._discretise(DEFAULT_STEP)
        self.reset()

    # ------------------------------------------------------------------ set-up
    def _check_tilt_reachable(self) -> None:
        """Reject a set whose tilt limit alone would drive a leg beyond the usable travel."""
        a = self._tilt_max
        for phi in (-a, a):
            for theta in (-a, a):
                ext = self.hexapod.extensions(0.0, 0.0, 0.0, phi, theta, 0.0)
                worst = max(range(6), key=lambda i: abs(ext[i]))
                if abs(ext[worst]) > self.hexapod.e_lim:
                    raise ValueError(
                        f"parameter set '{self.params.name}': tilt angle limit "
                        f"{self.params.tilt.angle_limit_deg} deg is not reachable: at roll {phi / DEG:+.1f} "
                        f"pitch {theta / DEG:+.1f} deg leg {worst + 1} extends {ext[worst]:+.3f} m, "
                        f"beyond +-{self.hexapod.e_lim:.3f} m")

    def _discretise(self, h: float) -> None:
        """(Re)discretise every filter at step ``h``, keeping the states; cached per step size."""
        f = self.filters
        if not self._chains:
            continuous = (list(f.translational) + list(f.rotational) + [f.tilt, f.tilt]
                          + list(f.body_force) + list(f.body_rate))
            self._chains = [c.discretise(h) for c in continuous]
            self._trans = self._chains[0:3]
            self._rot = self._chains[3:6]
            self._tilt_lp = self._chains[6:8]
            self._bf_force = self._chains[8:11]
            self._bf_rate = self._chains[11:14]
        matrices = self._matrix_cache.get(h)
        if matrices is None:
            if len(self._matrix_cache) > 64:
                self._matrix_cache.clear()
            matrices = [(d.phi, d.gamma) for d in (c.continuous.discretise(h) for c in self._chains)]
            self._matrix_cache[h] = matrices
        for chain, (phi, gamma) in zip(self._chains, matrices, strict=True):
            chain.phi, chain.gamma, chain.h = phi, gamma, h
        self._h = h

    def reset(self) -> None:
        """Neutral pose, all filter states zero (trimmed 1-g flight produces no motion)."""
        for chain in self._chains:
            chain.reset()
        self.tilt_roll = 0.0
        self.tilt_pitch = 0.0
        self._set_static_pose((0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        self.roll_hp = self.pitch_hp = 0.0
        self.limit_scale = 1.0
        self.limiting_active = 0
        self.time = 0.0

    # ------------------------------------------------------------------ helpers
    def _scaled(self, fx: float, fy: float, fz: float, p: float, q: float,
                r: float) -> tuple[float, float, float, tuple[float, float, float]]:
        """Scaled, soft-limited specific force f_AS (body, m/s2) and rates omega_AS (rad/s)."""
        fg, wg, knee = self._force_gain, self._rate_gain, self._knee
        fl, wl = self._force_limit, self._rate_limit
        fsx = fg[0] * soft_limit(fx, fl[0], knee)
        fsy = fg[1] * soft_limit(fy, fl[1], knee)
        fsz = fg[2] * soft_limit(fz + G, fl[2], knee) - G
        ws = (wg[0] * soft_limit(p, wl[0], knee), wg[1] * soft_limit(q, wl[1], knee),
              wg[2] * soft_limit(r, wl[2], knee))
        return fsx, fsy, fsz, ws

    def _tilt_target(self, lpx: float, lpy: float) -> tuple[float, float]:
        """(roll, pitch) [rad] whose static specific force matches the low-passed (f_x, f_y),
        each magnitude-limited: theta = asin(f_x/g), phi = -asin(f_y/(g cos theta))."""
        smax = math.sin(self._tilt_max)
        pitch = math.asin(_clip(lpx / G, smax))
        roll = -math.asin(_clip(lpy / (G * math.cos(pitch)), smax))
        return roll, pitch

    def initialise(self, fx: float, fy: float, fz: float, p: float = 0.0, q: float = 0.0,
                   r: float = 0.0, phi_a: float = 0.0, theta_a: float = 0.0, psi_a: float = 0.0) -> None:
        """Start at the steady state of the initial inputs (MOTION_ENV_QLC 1.5, no start-up transient).

        Tilt low-pass, tilt angles, body-frame and translational filters take the values a
        constant input would settle to (so trimmed flight at a pitch attitude starts at its static
        tilt with the platform centred); rotational filters start at rest (trim rates are zero).
        Level 1-g flight with zero attitude gives the neutral pose and all states zero.
        """
        self.reset()
        fsx, fsy, fsz, ws = self._scaled(fx, fy, fz, p, q, r)
        w2 = self.filters.tilt_gain
        self._tilt_lp[0].state = [fsx / w2, 0.0]
        self._tilt_lp[1].state = [fsy / w2, 0.0]
        roll, pitch = self._tilt_target(fsx, fsy)
        rm = _body_to_ned(roll, pitch, 0.0)
        d = (fsx + G * rm[6], fsy + G * rm[7], fsz + G * rm[8])
        if self._body_frame:
            for chain, u in zip(self._bf_force, d, strict=True):
                chain.state = [u / chain.d[0]]
            for chain, u in zip(self._bf_rate, ws, strict=True):
                chain.state = [u / chain.d[0]]
            d = (0.0, 0.0, 0.0)
        for i, chain in enumerate(self._trans):
            a = rm[3 * i] * d[0] + rm[3 * i + 1] * d[1] + rm[3 * i + 2] * d[2]
            chain.state = [a / chain.d[0], 0.0, 0.0]
        self.tilt_roll, self.tilt_pitch = roll, pitch
        self._set_static_pose((0.0, 0.0, 0.0, roll, pitch, 0.0))

    def _set_static_pose(self, pose: tuple[float, ...]) -> None:
        """Put the platform at rest in ``pose`` (legs, history of the felt-cue differences)."""
        self.pose = pose
        self._hp_pose = (pose[0], pose[1], pose[2], 0.0, 0.0, pose[5])
        self.legs = self.hexapod.extensions(*pose)
        self._prev_legs = list(self.legs)
        r = _body_to_ned(*pose[3:])
        self._rm = r
        head = self._head_position(pose, r)
        self._head_hist = (head, head)  # head positions at t_{k-1}, t_{k-2}
        self._prev_att = pose[3:]
        self.felt_f = (-G * r[6], -G * r[7], -G * r[8])
        self.felt_w = (0.0, 0.0, 0.0)

    def _head_position(self, pose: tuple[float, ...], r: tuple[float, ...]) -> tuple[float, float, float]:
        """Pilot head position [m, base NED axes] for a pose with body-to-NED matrix ``r``."""
        x, y, z = pose[0], pose[1], pose[2]
        ox, oy, oz = self._pilot
        return (x + r[0] * ox + r[1] * oy + r[2] * oz,
                y + r[3] * ox + r[4] * oy + r[5] * oz,
                z + r[6] * ox + r[7] * oy + r[8] * oz)

    def _feasible(self, legs: list[float], h: float, use_braking: bool) -> bool:
        e_lim = self.hexapod.e_lim
        brake2 = 2.0 * self._brake
        for e, e_prev in zip(legs, self._prev_legs, strict=True):
            ae = abs(e)
            if ae > e_lim:
                return False
            if use_braking:
                v = (e - e_prev) / h
                if v * e > 0.0 and v * v > brake2 * (e_lim - ae):
                    return False
        return True

    # ------------------------------------------------------------------ the step
    def step(self, h: float, fx: float, fy: float, fz: float, p: float, q: float, r: float,
             phi_a: float = 0.0, theta_a: float = 0.0, psi_a: float = 0.0) -> None:
        """Advance by ``h`` [s] with inputs held: specific force at the pilot (body, m/s2), body
        rates (rad/s), aircraft attitude (rad; accepted for the record, the classical structure
        does not use it)."""
        if h != self._h:
            self._discretise(h)
        # 1. scaling and soft limiting of the deviation from 1 g
        fsx, fsy, fsz, ws = self._scaled(fx, fy, fz, p, q, r)
        # simulator attitude of the previous step
        _, _, _, sphi, sthe, spsi = self.pose
        rm = self._rm
        # 2. translational demand in platform axes: d = f_AS + L_SI g_I (L_SI g_I = g * third row of L_IS)
        dx = fsx + G * rm[6]
        dy = fsy + G * rm[7]
        dz = fsz + G * rm[8]
        if self._body_frame:
            bff, bfr = self._bf_force, self._bf_rate
            dx, dy, dz = _highpass(bff[0], dx), _highpass(bff[1], dy), _highpass(bff[2], dz)
            ws = (_highpass(bfr[0], ws[0]), _highpass(bfr[1], ws[1]), _highpass(bfr[2], ws[2]))
        ax = rm[0] * dx + rm[1] * dy + rm[2] * dz
        ay = rm[3] * dx + rm[4] * dy + rm[5] * dz
        az = rm[6] * dx + rm[7] * dy + rm[8] * dz
        tr = self._trans
        rot = self._rot
        prev_states = [tr[0].state, tr[1].state, tr[2].state, rot[0].state, rot[1].state, rot[2].state]
        sx = tr[0].step(ax)[1]
        sy = tr[1].step(ay)[1]
        sz = tr[2].step(az)[1]
        # 3. Euler rates with the simulator attitude, rotational high-pass
        sf, cf = math.sin(sphi), math.cos(sphi)
        ct = math.cos(sthe)
        tt = math.tan(sthe)
        wp, wq, wr = ws
        phid = wp + sf * tt * wq + cf * tt * wr
        thed = cf * wq - sf * wr
        psid = (sf * wq + cf * wr) / ct
        k = rot[0].order - 1
        b_phi = rot[0].step(phid)[k]
        b_the = rot[1].step(thed)[k]
        b_psi = rot[2].step(psid)[k]
        # 4. tilt coordination: low-pass, asin, magnitude limit, exact rate limit
        gain = self.filters.tilt_gain
        lpx = gain * self._tilt_lp[0].step(fsx)[0]
        lpy = gain * self._tilt_lp[1].step(fsy)[0]
        roll_target, pitch_target = self._tilt_target(lpx, lpy)
        dmax = self._tilt_rate * h
        tilt_pitch = self.tilt_pitch + _clip(pitch_target - self.tilt_pitch, dmax)
        tilt_roll = self.tilt_roll + _clip(roll_target - self.tilt_roll, dmax)
        # 5. pose, inverse kinematics, limiting
        self._limit_and_commit(h, (sx, sy, sz, b_phi, b_the, b_psi), tilt_roll, tilt_pitch, prev_states)
        # 6. felt cues from the achieved pose
        self._felt(h)
        self.time += h

    def _limit_and_commit(self, h: float, hp: tuple[float, ...], tilt_roll: float, tilt_pitch: float,
                          prev_states: list[list[float]]) -> None:
        """Pose = tilt + high-pass excursion, limited so every leg stays within travel and can brake.

        lambda: largest scale of the commanded high-pass excursion toward neutral that keeps
        |e_i| <= e_lim (direction preserved).  mu: largest fraction of the step from the previous
        high-pass excursion toward that target that also keeps v_i^2 <= 2 a_brake (e_lim - |e_i|)
        for legs moving outward.  If even mu = 0 fails (the tilt step itself pushes a leg), the tilt
        holds its previous angles (rate 0, within its limit) and the pose stays where it was, which
        is always feasible.  Anti-windup: the high-pass filter states are set to
        (1 - mu) x_prev + mu lambda x_new, whose outputs are exactly the achieved excursion.
        """
        ik = self.hexapod.extensions
        legs = ik(hp[0], hp[1], hp[2], hp[3] + tilt_roll, hp[4] + tilt_pitch, hp[5])
        lam = mu = 1.0
        active = 0
        achieved = hp
        if not self._feasible(legs, h, True):
            active = 1
            def pose_legs(e: tuple[float, ...], roll: float, pitch: float) -> list[float]:
                return ik(e[0], e[1], e[2], e[3] + roll, e[4] + pitch, e[5])
            def scaled(s: float) -> tuple[float, ...]:
                return tuple(s * c for c in hp)
            lam, legs = _bisect(lambda s: pose_legs(scaled(s), tilt_roll, tilt_pitch),
                                lambda e: self._feasible(e, h, False))
            target = scaled(lam)
            prev = self._hp_pose
            def blended(s: float) -> tuple[float, ...]:
                return tuple(a + s * (b - a) for a, b in zip(prev, target, strict=True))
            if not self._feasible(legs, h, True):
                if not self._feasible(pose_legs(prev, tilt_roll, tilt_pitch), h, True):
                    tilt_roll, tilt_pitch = self.tilt_roll, self.tilt_pitch  # hold the tilt
                    active = 2
                mu, legs = _bisect(lambda s: pose_legs(blended(s), tilt_roll, tilt_pitch),
                                   lambda e: self._feasible(e, h, True))
            achieved = blended(mu)
            if self._anti_windup:
                chains = self._trans + self._rot
                for chain, old in zip(chains, prev_states, strict=True):
                    new = chain.state
                    chain.state = [(1.0 - mu) * a + mu * lam * b for a, b in zip(old, new, strict=True)]
        self._hp_pose = achieved
        self.tilt_roll, self.tilt_pitch = tilt_roll, tilt_pitch
        self.roll_hp, self.pitch_hp = achieved[3], achieved[4]
        self.pose = (achieved[0], achieved[1], achieved[2], achieved[3] + tilt_roll, achieved[4] + tilt_pitch,
                     achieved[5])
        self.limit_scale = lam * mu
        self.limiting_active = active
        self.legs = legs
        self._prev_legs = legs

    def _felt(self, h: float) -> None:
        pose = self.pose
        _, _, _, phi, theta, psi = pose
        r = _body_to_ned(phi, theta, psi)
        self._rm = r
        head = self._head_position(pose, r)
        h1, h2 = self._head_hist
        inv_h2 = 1.0 / (h * h)
        ax = (head[0] - 2.0 * h1[0] + h2[0]) * inv_h2
        ay = (head[1] - 2.0 * h1[1] + h2[1]) * inv_h2
        az = (head[2] - 2.0 * h1[2] + h2[2]) * inv_h2 - G  # a - g_I
        self._head_hist = (head, h1)
        self.felt_f = (r[0] * ax + r[3] * ay + r[6] * az,
                       r[1] * ax + r[4] * ay + r[7] * az,
                       r[2] * ax + r[5] * ay + r[8] * az)
        pphi, pthe, ppsi = self._prev_att
        self.felt_w = body_rates(phi, theta, (phi - pphi) / h, (theta - pthe) / h, (psi - ppsi) / h)
        self._prev_att = (phi, theta, psi)

    # ------------------------------------------------------------------ outputs
    def outputs(self) -> tuple[float, ...]:
        """Output values in the order of :data:`OUTPUT_NAMES`."""
        return (*self.pose, *self.legs, *self.felt_f, *self.felt_w,
                self.pitch_hp, self.tilt_pitch, self.roll_hp, self.tilt_roll, self.limit_scale)


def _bisect(legs_at, feasible) -> tuple[float, list[float]]:
    """Largest s in [0, 1] (to 2**-LIMITER_BISECTIONS) with feasible(legs_at(s)), and its legs.

    s = 0 is taken as feasible (the caller guarantees it, or accepts it as the last resort).
    """
    lo, hi = 0.0, 1.0
    best = legs_at(0.0)
    for _ in range(LIMITER_BISECTIONS):
        mid = 0.5 * (lo + hi)
        legs = legs_at(mid)
        if feasible(legs):
            lo, best = mid, legs
        else:
            hi = mid
    return lo, best


def _highpass(chain: DiscreteChain, u: float) -> float:
    """Step a first-order chain with ``u`` held and return its high-pass output at the step end."""
    chain.step(u)
    return chain.highpass(u)


def _clip(x: float, limit: float) -> float:
    return limit if x > limit else (-limit if x < -limit else x)


def _body_to_ned(phi: float, theta: float, psi: float) -> tuple[float, ...]:
    """Row-major body-to-NED matrix L_IS (MOTION_ENV_QLC 1.1) as a flat tuple of plain floats."""
    return transpose(euler_dcm(phi, theta, psi))
