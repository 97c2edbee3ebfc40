# cython: annotation_typing=False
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

from upset_common.frames import Vector, euler_dcm, transpose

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
    """The MDA core: ``step(h, inputs)`` advances one communication step; outputs as attributes.

    The step works on plain floats held in attributes (``washout.pxd`` makes them C fields of an
    extension type when the module is compiled); ``pose``, ``felt_f`` and ``felt_w`` give them as
    tuples.
    """

    def __init__(self, params: MdaParameters | str = "cw2_like") -> None:
        if isinstance(params, str):
            params = load_parameter_set(params)
        self.params = params
        self.hexapod = Hexapod(params.hexapod, params.usable_extension)
        self.filters = continuous_filters(params)
        sc = params.scaling
        self._fg0, self._fg1, self._fg2 = sc.force_gain
        self._wg0, self._wg1, self._wg2 = sc.rate_gain
        self._fl0, self._fl1, self._fl2 = sc.force_limit
        self._wl0, self._wl1, self._wl2 = sc.rate_limit
        self._knee = sc.knee
        self._tilt_rate = params.tilt.rate_limit_deg * DEG
        self._tilt_max = params.tilt.angle_limit_deg * DEG
        self._tilt_gain = self.filters.tilt_gain
        self._body_frame = params.body_frame.enabled
        self._brake = params.limiting.brake_acceleration
        self._anti_windup = params.limiting.anti_windup
        self._ox, self._oy, self._oz = params.cockpit.pilot_offset
        self._check_tilt_reachable()
        self._h = 0.0    # the step the filters are discretised at (0: none yet)
        self._chains = []
        self._matrix_cache = {}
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
            self._tx, self._ty, self._tz = self._trans
            self._rx, self._ry, self._rz = self._rot
            self._lpx, self._lpy = self._tilt_lp
            self._bfx, self._bfy, self._bfz = self._bf_force
            self._bpx, self._bpy, self._bpz = self._bf_rate
            self._rot_k = self._rx.order - 1
        matrices = self._matrix_cache.get(h)
        if matrices is None:
            if len(self._matrix_cache) > 64:
                self._matrix_cache.clear()
            matrices = [(d.phi, d.gamma) for d in (c.continuous.discretise(h) for c in self._chains)]
            self._matrix_cache[h] = matrices
        for chain, (phi, gamma) in zip(self._chains, matrices, strict=True):
            chain.set_matrices(phi, gamma, h)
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

    # ------------------------------------------------------------------ the pose and the cues
    @property
    def pose(self) -> tuple[float, float, float, float, float, float]:
        """Platform pose excursion (x, y, z [m, base NED], phi, theta, psi [rad])."""
        return (self._x, self._y, self._z, self._phi, self._theta, self._psi)

    @property
    def felt_f(self) -> Vector:
        """Specific force felt at the pilot's head [m/s2, platform axes]."""
        return (self._ffx, self._ffy, self._ffz)

    @property
    def felt_w(self) -> Vector:
        """Platform body rates (p, q, r) [rad/s]."""
        return (self._fwp, self._fwq, self._fwr)

    @property
    def _hp_pose(self) -> tuple[float, float, float, float, float, float]:
        """High-pass (limited) part of the pose, the tilt excluded."""
        return (self._hx, self._hy, self._hz, self._hphi, self._htheta, self._hpsi)

    def _set_rotation(self, phi: float, theta: float, psi: float) -> None:
        """The platform's body-to-NED matrix L_IS (MOTION_ENV_QLC 1.1) into ``_r0`` .. ``_r8``,
        row-major: the transpose of ``upset_common.frames.euler_dcm``, same arithmetic."""
        sf, cf = math.sin(phi), math.cos(phi)
        st, ct = math.sin(theta), math.cos(theta)
        sp, cp = math.sin(psi), math.cos(psi)
        self._r0, self._r1, self._r2 = ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp
        self._r3, self._r4, self._r5 = ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp
        self._r6, self._r7, self._r8 = -st, sf * ct, cf * ct

    def _head_position(self) -> None:
        """Pilot head position [m, base NED axes] of the pose and ``_r0`` .. ``_r8`` into
        ``_headx`` .. ``_headz``."""
        ox, oy, oz = self._ox, self._oy, self._oz
        self._headx = self._x + self._r0 * ox + self._r1 * oy + self._r2 * oz
        self._heady = self._y + self._r3 * ox + self._r4 * oy + self._r5 * oz
        self._headz = self._z + self._r6 * ox + self._r7 * oy + self._r8 * oz

    # ------------------------------------------------------------------ helpers
    def _scale_inputs(self, fx: float, fy: float, fz: float, p: float, q: float, r: float) -> None:
        """Scaled, soft-limited specific force f_AS (body, m/s2) into ``_fsx`` .. ``_fsz`` and
        rates omega_AS (rad/s) into ``_wsp`` .. ``_wsr``."""
        knee = self._knee
        g = G
        self._fsx = self._fg0 * soft_limit(fx, self._fl0, knee)
        self._fsy = self._fg1 * soft_limit(fy, self._fl1, knee)
        self._fsz = self._fg2 * soft_limit(fz + g, self._fl2, knee) - g
        self._wsp = self._wg0 * soft_limit(p, self._wl0, knee)
        self._wsq = self._wg1 * soft_limit(q, self._wl1, knee)
        self._wsr = self._wg2 * soft_limit(r, self._wl2, knee)

    def _aim_tilt(self, lpx: float, lpy: float) -> None:
        """(roll, pitch) [rad] whose static specific force matches the low-passed (f_x, f_y),
        each magnitude-limited: theta = asin(f_x/g), phi = -asin(f_y/(g cos theta)); into
        ``_roll_target`` and ``_pitch_target``."""
        g = G
        smax = math.sin(self._tilt_max)
        pitch = math.asin(_clip(lpx / g, smax))
        self._roll_target = -math.asin(_clip(lpy / (g * math.cos(pitch)), smax))
        self._pitch_target = pitch

    def initialise(self, fx: float, fy: float, fz: float, p: float = 0.0, q: float = 0.0,
                   r: float = 0.0, phi_a: float = 0.0, theta_a: float = 0.0, psi_a: float = 0.0) -> None:
        """Start at the steady state of the initial inputs (MOTION_ENV_QLC 1.5, no start-up transient).

        Tilt low-pass, tilt angles, body-frame and translational filters take the values a
        constant input would settle to (so trimmed flight at a pitch attitude starts at its static
        tilt with the platform centred); rotational filters start at rest (trim rates are zero).
        Level 1-g flight with zero attitude gives the neutral pose and all states zero.
        """
        self.reset()
        self._scale_inputs(fx, fy, fz, p, q, r)
        fsx, fsy, fsz = self._fsx, self._fsy, self._fsz
        ws = (self._wsp, self._wsq, self._wsr)
        w2 = self._tilt_gain
        self._lpx.state = [fsx / w2, 0.0]
        self._lpy.state = [fsy / w2, 0.0]
        self._aim_tilt(fsx, fsy)
        roll, pitch = self._roll_target, self._pitch_target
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
        self._x, self._y, self._z, self._phi, self._theta, self._psi = pose
        self._hx, self._hy, self._hz = pose[0], pose[1], pose[2]
        self._hphi, self._htheta, self._hpsi = 0.0, 0.0, pose[5]
        self.legs = self.hexapod.extensions(pose[0], pose[1], pose[2], pose[3], pose[4], pose[5])
        self._prev_legs = list(self.legs)
        self._set_rotation(pose[3], pose[4], pose[5])
        self._head_position()
        self._h1x, self._h1y, self._h1z = self._headx, self._heady, self._headz  # head at t_{k-1}
        self._h2x, self._h2y, self._h2z = self._headx, self._heady, self._headz  # and at t_{k-2}
        self._pphi, self._ptheta, self._ppsi = pose[3], pose[4], pose[5]
        g = G
        self._ffx, self._ffy, self._ffz = -g * self._r6, -g * self._r7, -g * self._r8
        self._fwp = self._fwq = self._fwr = 0.0

    def _feasible(self, legs: list[float], h: float, use_braking: bool) -> bool:
        e_lim = self.hexapod.e_lim
        brake2 = 2.0 * self._brake
        prev_legs = self._prev_legs
        for i in range(6):
            e = legs[i]
            ae = abs(e)
            if ae > e_lim:
                return False
            if use_braking:
                v = (e - prev_legs[i]) / h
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
        g = G
        # 1. scaling and soft limiting of the deviation from 1 g
        self._scale_inputs(fx, fy, fz, p, q, r)
        fsx, fsy = self._fsx, self._fsy
        wp, wq, wr = self._wsp, self._wsq, self._wsr
        # 2. translational demand in platform axes: d = f_AS + L_SI g_I (L_SI g_I = g * third row of
        # L_IS), with the simulator attitude of the previous step
        dx = fsx + g * self._r6
        dy = fsy + g * self._r7
        dz = self._fsz + g * self._r8
        if self._body_frame:
            dx, dy, dz = _highpass(self._bfx, dx), _highpass(self._bfy, dy), _highpass(self._bfz, dz)
            wp, wq, wr = _highpass(self._bpx, wp), _highpass(self._bpy, wq), _highpass(self._bpz, wr)
        ax = self._r0 * dx + self._r1 * dy + self._r2 * dz
        ay = self._r3 * dx + self._r4 * dy + self._r5 * dz
        az = self._r6 * dx + self._r7 * dy + self._r8 * dz
        sx = self._tx.step_output(ax, 1)
        sy = self._ty.step_output(ay, 1)
        sz = self._tz.step_output(az, 1)
        # 3. Euler rates with the simulator attitude, rotational high-pass
        sphi, sthe = self._phi, self._theta
        sf, cf = math.sin(sphi), math.cos(sphi)
        ct = math.cos(sthe)
        tt = math.tan(sthe)
        phid = wp + sf * tt * wq + cf * tt * wr
        thed = cf * wq - sf * wr
        psid = (sf * wq + cf * wr) / ct
        k = self._rot_k
        b_phi = self._rx.step_output(phid, k)
        b_the = self._ry.step_output(thed, k)
        b_psi = self._rz.step_output(psid, k)
        # 4. tilt coordination: low-pass, asin, magnitude limit, exact rate limit
        gain = self._tilt_gain
        lpx = gain * self._lpx.step_output(fsx, 0)
        lpy = gain * self._lpy.step_output(fsy, 0)
        self._aim_tilt(lpx, lpy)
        dmax = self._tilt_rate * h
        tilt_pitch = self.tilt_pitch + _clip(self._pitch_target - self.tilt_pitch, dmax)
        tilt_roll = self.tilt_roll + _clip(self._roll_target - self.tilt_roll, dmax)
        # 5. pose, inverse kinematics, limiting
        legs = self.hexapod.extensions(sx, sy, sz, b_phi + tilt_roll, b_the + tilt_pitch, b_psi)
        if self._feasible(legs, h, True):
            self._commit(sx, sy, sz, b_phi, b_the, b_psi, tilt_roll, tilt_pitch, 1.0, 0, legs)
        else:
            self._limit_and_commit(h, (sx, sy, sz, b_phi, b_the, b_psi), tilt_roll, tilt_pitch, None)
        # 6. felt cues from the achieved pose
        self._felt(h)
        self.time += h

    def _limit_and_commit(self, h: float, hp: tuple[float, ...], tilt_roll: float, tilt_pitch: float,
                          prev_states: list[list[float]] | None) -> None:
        """Pose = tilt + high-pass excursion, limited so every leg stays within travel and can brake.

        lambda: largest scale of the commanded high-pass excursion toward neutral that keeps
        |e_i| <= e_lim (direction preserved).  mu: largest fraction of the step from the previous
        high-pass excursion toward that target that also keeps v_i^2 <= 2 a_brake (e_lim - |e_i|)
        for legs moving outward.  If even mu = 0 fails (the tilt step itself pushes a leg), the tilt
        holds its previous angles (rate 0, within its limit) and the pose stays where it was, which
        is always feasible.  Anti-windup: the high-pass filter states are set to
        (1 - mu) x_prev + mu lambda x_new, whose outputs are exactly the achieved excursion.
        ``prev_states``: the high-pass states before the step (None: the chains' own).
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
                if prev_states is None:
                    prev_states = [chain.previous_state for chain in chains]
                for chain, old in zip(chains, prev_states, strict=True):
                    chain.blend_state(old, mu, lam)
        self._commit(achieved[0], achieved[1], achieved[2], achieved[3], achieved[4], achieved[5],
                     tilt_roll, tilt_pitch, lam * mu, active, legs)

    def _commit(self, x: float, y: float, z: float, phi: float, theta: float, psi: float,
                tilt_roll: float, tilt_pitch: float, scale: float, active: int, legs: list[float]) -> None:
        """Take the achieved high-pass excursion (x, y, z, phi, theta, psi), the tilt, the
        limiter's scale and state and the legs of the pose."""
        self._hx, self._hy, self._hz, self._hphi, self._htheta, self._hpsi = x, y, z, phi, theta, psi
        self.tilt_roll, self.tilt_pitch = tilt_roll, tilt_pitch
        self.roll_hp, self.pitch_hp = phi, theta
        self._x, self._y, self._z = x, y, z
        self._phi, self._theta, self._psi = phi + tilt_roll, theta + tilt_pitch, psi
        self.limit_scale = scale
        self.limiting_active = active
        self.legs = legs
        self._prev_legs = legs

    def _felt(self, h: float) -> None:
        """Felt specific force and platform rates of the achieved pose (backward differences)."""
        phi, theta, psi = self._phi, self._theta, self._psi
        self._set_rotation(phi, theta, psi)
        self._head_position()
        g = G
        inv_h2 = 1.0 / (h * h)
        ax = (self._headx - 2.0 * self._h1x + self._h2x) * inv_h2
        ay = (self._heady - 2.0 * self._h1y + self._h2y) * inv_h2
        az = (self._headz - 2.0 * self._h1z + self._h2z) * inv_h2 - g  # a - g_I
        self._h2x, self._h2y, self._h2z = self._h1x, self._h1y, self._h1z
        self._h1x, self._h1y, self._h1z = self._headx, self._heady, self._headz
        self._ffx = self._r0 * ax + self._r3 * ay + self._r6 * az
        self._ffy = self._r1 * ax + self._r4 * ay + self._r7 * az
        self._ffz = self._r2 * ax + self._r5 * ay + self._r8 * az
        # body rates of the Euler rates (upset_common.frames.body_rates, same arithmetic)
        phi_dot = (phi - self._pphi) / h
        theta_dot = (theta - self._ptheta) / h
        psi_dot = (psi - self._ppsi) / h
        sf, cf = math.sin(phi), math.cos(phi)
        st, ct = math.sin(theta), math.cos(theta)
        self._fwp = phi_dot - st * psi_dot
        self._fwq = cf * theta_dot + sf * ct * psi_dot
        self._fwr = -sf * theta_dot + cf * ct * psi_dot
        self._pphi, self._ptheta, self._ppsi = phi, theta, psi

    # ------------------------------------------------------------------ outputs
    def outputs(self) -> tuple[float, ...]:
        """Output values in the order of :data:`OUTPUT_NAMES`."""
        legs = self.legs
        return (self._x, self._y, self._z, self._phi, self._theta, self._psi,
                legs[0], legs[1], legs[2], legs[3], legs[4], legs[5],
                self._ffx, self._ffy, self._ffz, self._fwp, self._fwq, self._fwr,
                self.pitch_hp, self.tilt_pitch, self.roll_hp, self.tilt_roll, self.limit_scale)

    def write_outputs(self, target: dict) -> None:
        """Put the outputs into ``target`` under the names of :data:`OUTPUT_NAMES` (a facade's
        attribute dictionary), and ``limiting_active``."""
        names = OUTPUT_NAMES
        values = self.outputs()
        for i in range(23):
            target[names[i]] = values[i]
        target["limiting_active"] = self.limiting_active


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
    chain.advance(u)
    return chain.highpass(u)


def _clip(x: float, limit: float) -> float:
    return limit if x > limit else (-limit if x < -limit else x)


def _body_to_ned(phi: float, theta: float, psi: float) -> tuple[float, ...]:
    """Row-major body-to-NED matrix L_IS (MOTION_ENV_QLC 1.1) as a flat tuple of plain floats."""
    return transpose(euler_dcm(phi, theta, psi))
