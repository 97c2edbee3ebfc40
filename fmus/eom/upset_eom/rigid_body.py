"""Rigid-body 6-DOF equations of motion on a flat non-rotating earth (thesis eqs 3.1-3.6).

State (13 plain floats, SI):
    position NED [m]; ground velocity in body axes (u_g, v_g, w_g) [m/s];
    attitude quaternion (q0, q1, q2, q3), scalar first, rotating NED into body axes;
    body rates (p, q, r) [rad/s].

Translational equations 3.1-3.3 are integrated for the *ground* velocity (the
thesis writes them for the airspeed "assuming the atmosphere is at rest"). The
air-relative velocity is ground velocity minus the wind rotated into body axes,
which is exactly what appendix eqs A.1-A.3 express (there the wind rate terms
appear because the airspeed is the state); integrating the ground velocity
makes wind and wind gradients act without differentiating the wind.

Inputs (forces and moments about the CG in body axes, wind in NED) are held
constant over a call to :meth:`RigidBodyEom.step` (zero-order hold); the step is
split into ``substeps`` classical fourth-order Runge-Kutta steps and the
quaternion is normalised after each substep. All outputs are computed from the
state at the end of the step and the held inputs. The hot path uses plain
floats (faster than small numpy arrays).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from math import hypot as _hypot  # Python's (see _update_outputs)

from upset_common.frames import (
    Vector,  # the hints say Vector, not tuple[float, ...], which Cython would compile to a C tuple
    body_velocity,
    ned_to_body,
    quaternion_from_euler,
    quaternion_to_euler,
)
from upset_eom.constants import (
    DEFAULT_PILOT_POSITION,
    DEFAULT_SUBSTEPS,
    GRAVITY,
    MIN_AIRSPEED_FOR_ANGLES,
)
from upset_eom.inertia import InertiaConstants, MassProperties

#: Names of the 13 state variables, in state-vector order (used in error messages).
STATE_NAMES: tuple[str, ...] = (
    "pos_north", "pos_east", "pos_down",
    "u_ground", "v_ground", "w_ground",
    "quat_0", "quat_1", "quat_2", "quat_3",
    "p", "q", "r",
)


class EomError(ValueError):
    """Bad parameter, bad input or a non-finite state; the message names the variable."""


@dataclass(frozen=True)
class InitialCondition:
    """Initial state in the user's terms (NED position, air data, Euler angles, rates).

    ``altitude`` is height above the flat ground [m] (pos_down = -altitude);
    ``V_tas`` [m/s], ``alpha`` and ``beta`` [rad] are air-relative; Euler angles
    3-2-1 [rad]; body rates [rad/s].
    """

    north: float = 0.0
    east: float = 0.0
    altitude: float = 0.0
    V_tas: float = 0.0
    alpha: float = 0.0
    beta: float = 0.0
    phi: float = 0.0
    theta: float = 0.0
    psi: float = 0.0
    p: float = 0.0
    q: float = 0.0
    r: float = 0.0


class EomOutputs:
    """Outputs of the unit at the current time (attribute names = ICD variable names).

    A view of the core's output values (``RigidBodyEom.values``): it always shows the latest step.
    """

    NAMES: tuple[str, ...] = (
        "pos_north", "pos_east", "pos_down", "altitude",
        "vel_north", "vel_east", "vel_down",
        "u", "v", "w", "V_tas", "alpha", "beta", "alpha_dot", "beta_dot",
        "p", "q", "r", "p_dot", "q_dot", "r_dot",
        "phi", "theta", "psi", "gamma",
        "nx", "ny", "nz",
        "fx_cg", "fy_cg", "fz_cg",
        "fx_pilot", "fy_pilot", "fz_pilot",
        "quat_0", "quat_1", "quat_2", "quat_3",
    )
    __slots__ = ("_values",)

    def __init__(self, values: dict | None = None) -> None:
        object.__setattr__(self, "_values", dict.fromkeys(self.NAMES, 0.0) if values is None else values)

    def __getattr__(self, name: str) -> float:
        if name in EomOutputs.NAMES:
            return self._values[name]
        raise AttributeError(f"eom has no output '{name}'")

    def as_dict(self) -> dict[str, float]:
        values = self._values
        return {name: values[name] for name in self.NAMES}


#: The inputs ``RigidBodyEom.step_from`` reads (ICD names): body forces [N] and moments [N.m] about
#: the CG of the aero and propulsion units, and the total wind [m/s, NED].
FORCE_INPUTS: tuple[str, ...] = ("aero_fx", "aero_fy", "aero_fz", "prop_fx", "prop_fy", "prop_fz")
MOMENT_INPUTS: tuple[str, ...] = ("aero_mx", "aero_my", "aero_mz", "prop_mx", "prop_my", "prop_mz")
WIND_INPUTS: tuple[str, ...] = ("wind_north", "wind_east", "wind_down")


class RigidBodyEom:
    """The 6-DOF airplane: parameters, 13-float state, RK4 stepping and the output set.

    Compiled (``rigid_body.pxd``), the state, the held inputs and the inertia constants are C
    doubles and a step is C float math; the outputs are written into the dict ``values`` (given to
    the constructor, e.g. a facade's attribute dict, or a new one), viewed by ``outputs``.
    """

    def __init__(
        self,
        mass_properties: MassProperties,
        initial: InitialCondition,
        wind_ned: Vector = (0.0, 0.0, 0.0),
        pilot_position: Vector = DEFAULT_PILOT_POSITION,
        substeps: int = DEFAULT_SUBSTEPS,
        start_time: float = 0.0,
        gravity: float = GRAVITY,
        force: Vector = (0.0, 0.0, 0.0),
        moment: Vector = (0.0, 0.0, 0.0),
        values: dict | None = None,
    ) -> None:
        """Validate the parameters and set the initial state.

        ``wind_ned`` [m/s] is the wind at the initial time: the initial ground velocity is
        the air velocity of ``initial`` plus this wind, so the initial airspeed is exact.
        ``force`` [N] and ``moment`` [N.m] (body, CG) only set the initial outputs
        (accelerations, load factors, specific force). ``values``: the dict the outputs are
        written into (ICD names, plus the flag ``below_ground``); a new one if None.
        """
        try:
            mass_properties.validate()
        except ValueError as exc:
            raise EomError(str(exc)) from exc
        if int(substeps) != substeps or substeps < 1:
            raise EomError(f"parameter 'substeps' = {substeps} must be an integer >= 1")
        for name, value in zip(("pilot_x", "pilot_y", "pilot_z"), pilot_position, strict=True):
            _require_finite("parameter", name, value)
        for name, value in zip(("wind_north", "wind_east", "wind_down"), wind_ned, strict=True):
            _require_finite("input", name, value)
        for name, value in zip(("fx", "fy", "fz", "mx", "my", "mz"), (*force, *moment), strict=True):
            _require_finite("input", name, value)
        for name, value in vars(initial).items():
            _require_finite("parameter", "init_" + name, value)
        if initial.V_tas < 0.0:
            raise EomError(f"parameter 'init_V_tas' = {initial.V_tas:g} m/s must be >= 0")

        self.mass_properties = mass_properties
        self.inertia_constants = InertiaConstants.from_mass_properties(mass_properties)
        c = self.inertia_constants
        self._c1, self._c2, self._c3, self._c4 = c.C1, c.C2, c.C3, c.C4
        self._c5, self._c6, self._c7 = c.C5, c.C6, c.C7
        self._c8, self._c9, self._c10, self._c11 = c.C8, c.C9, c.C10, c.C11
        self._inv_mass = 1.0 / mass_properties.mass
        self.gravity = float(gravity)
        self._rx, self._ry, self._rz = (float(x) for x in pilot_position)
        self.substeps = int(substeps)
        self.time = float(start_time)
        self._fx, self._fy, self._fz = (float(x) for x in force)
        self._L, self._M, self._N = (float(x) for x in moment)
        self._wn, self._we, self._wd = (float(x) for x in wind_ned)
        self._set_state(self._initial_state(initial, self.wind_ned))
        self.values = {} if values is None else values
        self.outputs = EomOutputs(self.values)
        self._update_outputs()

    # ------------------------------------------------------------------ state and held inputs
    @property
    def state(self) -> list[float]:
        """The 13 state floats in :data:`STATE_NAMES` order (a copy)."""
        return [self._n, self._e, self._d, self._ug, self._vg, self._wg,
                self._q0, self._q1, self._q2, self._q3, self._p, self._q, self._r]

    def _set_state(self, s: list[float]) -> None:
        (self._n, self._e, self._d, self._ug, self._vg, self._wg,
         self._q0, self._q1, self._q2, self._q3, self._p, self._q, self._r) = s

    @property
    def pilot_position(self) -> Vector:
        """Pilot station from the CG, body axes [m]."""
        return (self._rx, self._ry, self._rz)

    @property
    def force(self) -> Vector:
        """Force held over the last step, body axes [N]."""
        return (self._fx, self._fy, self._fz)

    @property
    def moment(self) -> Vector:
        """Moment about the CG held over the last step, body axes [N.m]."""
        return (self._L, self._M, self._N)

    @property
    def wind_ned(self) -> Vector:
        """Wind held over the last step, NED [m/s]."""
        return (self._wn, self._we, self._wd)

    # ------------------------------------------------------------------ initial state
    @staticmethod
    def _initial_state(ic: InitialCondition, wind_ned: Vector) -> list[float]:
        """Ground velocity = air velocity (from V_tas, alpha, beta) + wind in body axes."""
        q0, q1, q2, q3 = quaternion = quaternion_from_euler(ic.phi, ic.theta, ic.psi)
        u_air, v_air, w_air = body_velocity(ic.V_tas, ic.alpha, ic.beta)
        wx, wy, wz = ned_to_body(quaternion, *wind_ned)
        return [ic.north, ic.east, -ic.altitude,
                u_air + wx, v_air + wy, w_air + wz,
                q0, q1, q2, q3, ic.p, ic.q, ic.r]

    # ------------------------------------------------------------------ dynamics
    def derivatives(self, s, ax: float, ay: float, az: float, L: float, M: float, N: float):
        """Time derivative of the state ``s`` (13 floats) for specific force (ax, ay, az) = F/m
        [m/s^2, body] and moments (L, M, N) [N.m, body, about the CG]. Eqs 3.1-3.6."""
        return self._rates(s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10], s[11], s[12],
                           ax, ay, az, L, M, N)

    def _rates(self, u: float, v: float, w: float, q0: float, q1: float, q2: float, q3: float,
               p: float, q: float, r: float, ax: float, ay: float, az: float,
               L: float, M: float, N: float):
        """:meth:`derivatives` of the state's velocity, attitude and rates (the position does not
        enter). The direction cosines, their transpose and the quaternion rate are those of
        ``upset_common.frames`` (quaternion_dcm, rotate_transposed, quaternion_rate) written out in
        the same order of operations, so that this runs as C (tests/eom/test_eom_rotation.py
        checks them equal)."""
        g = self.gravity
        # L_BE (NED -> body) of the quaternion, row-major
        m0 = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
        m1 = 2.0 * (q1 * q2 + q0 * q3)
        m2 = 2.0 * (q1 * q3 - q0 * q2)            # l13 = -sin(theta)
        m3 = 2.0 * (q1 * q2 - q0 * q3)
        m4 = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
        m5 = 2.0 * (q2 * q3 + q0 * q1)            # l23 = sin(phi) cos(theta)
        m6 = 2.0 * (q1 * q3 + q0 * q2)
        m7 = 2.0 * (q2 * q3 - q0 * q1)
        m8 = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3  # l33 = cos(phi) cos(theta)
        return (
            m0 * u + m3 * v + m6 * w,               # north_dot (L_EB v)
            m1 * u + m4 * v + m7 * w,               # east_dot
            m2 * u + m5 * v + m8 * w,               # down_dot
            ax + g * m2 - q * w + r * v,            # eq. 3.1
            ay + g * m5 - r * u + p * w,            # eq. 3.2
            az + g * m8 - p * v + q * u,            # eq. 3.3
            0.5 * (-q1 * p - q2 * q - q3 * r),      # quaternion rate
            0.5 * (q0 * p + q2 * r - q3 * q),
            0.5 * (q0 * q - q1 * r + q3 * p),
            0.5 * (q0 * r + q1 * q - q2 * p),
            self._c1 * p * q + self._c2 * q * r + self._c3 * L + self._c4 * N,          # eq. 3.4
            self._c5 * p * r + self._c6 * (p * p - r * r) + self._c7 * M,               # eq. 3.5
            self._c8 * q * r + self._c9 * p * q + self._c10 * L + self._c11 * N,        # eq. 3.6
        )

    def step(self, dt: float, force: Vector, moment: Vector,
             wind_ned: Vector) -> EomOutputs:
        """Advance by ``dt`` [s] with force [N], moment [N.m] (body, CG) and wind [m/s, NED]
        held constant; returns the outputs at the end of the step."""
        fx, fy, fz = force
        L, M, N = moment
        wn, we, wd = wind_ned
        self.advance(dt, fx, fy, fz, L, M, N, wn, we, wd)
        return self.outputs

    def step_from(self, time: float, dt: float, inputs: dict) -> None:
        """Advance from ``time`` by ``dt`` [s] with the inputs held, read from the dict ``inputs``
        by their ICD names (:data:`FORCE_INPUTS`, :data:`MOMENT_INPUTS`, :data:`WIND_INPUTS`): the
        force and moment are the aero plus the propulsion ones. Outputs go to ``values``."""
        self.time = time
        self.advance(dt, inputs["aero_fx"] + inputs["prop_fx"], inputs["aero_fy"] + inputs["prop_fy"],
                     inputs["aero_fz"] + inputs["prop_fz"], inputs["aero_mx"] + inputs["prop_mx"],
                     inputs["aero_my"] + inputs["prop_my"], inputs["aero_mz"] + inputs["prop_mz"],
                     inputs["wind_north"], inputs["wind_east"], inputs["wind_down"])

    def advance(self, dt: float, fx: float, fy: float, fz: float, L: float, M: float, N: float,
                wn: float, we: float, wd: float) -> None:
        """Advance by ``dt`` [s] with force (fx, fy, fz) [N], moment (L, M, N) [N.m] (body, CG) and
        wind (wn, we, wd) [m/s, NED] held constant: ``substeps`` classic RK4 steps, the quaternion
        normalised after each; the outputs at the end of the step go to ``values``."""
        if not math.isfinite(fx + fy + fz + L + M + N + (wn + we + wd)):
            self._reject_inputs((fx, fy, fz), (L, M, N), (wn, we, wd))
        if not (dt > 0.0 and math.isfinite(dt)):
            raise EomError(f"step size {dt} s must be finite and > 0")
        self._fx, self._fy, self._fz = fx, fy, fz
        self._L, self._M, self._N = L, M, N
        self._wn, self._we, self._wd = wn, we, wd
        inv_m = self._inv_mass
        ax = fx * inv_m
        ay = fy * inv_m
        az = fz * inv_m
        h = dt / self.substeps
        half = 0.5 * h
        sixth = h / 6.0
        n, e, d = self._n, self._e, self._d
        ug, vg, wg = self._ug, self._vg, self._wg
        q0, q1, q2, q3 = self._q0, self._q1, self._q2, self._q3
        p, q, r = self._p, self._q, self._r
        for _substep in range(self.substeps):
            # classic RK4 over the 13 state floats (the position does not enter the rates)
            a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12 = self._rates(
                ug, vg, wg, q0, q1, q2, q3, p, q, r, ax, ay, az, L, M, N)
            b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12 = self._rates(
                ug + half * a3, vg + half * a4, wg + half * a5, q0 + half * a6, q1 + half * a7,
                q2 + half * a8, q3 + half * a9, p + half * a10, q + half * a11, r + half * a12,
                ax, ay, az, L, M, N)
            c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, c12 = self._rates(
                ug + half * b3, vg + half * b4, wg + half * b5, q0 + half * b6, q1 + half * b7,
                q2 + half * b8, q3 + half * b9, p + half * b10, q + half * b11, r + half * b12,
                ax, ay, az, L, M, N)
            d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11, d12 = self._rates(
                ug + h * c3, vg + h * c4, wg + h * c5, q0 + h * c6, q1 + h * c7,
                q2 + h * c8, q3 + h * c9, p + h * c10, q + h * c11, r + h * c12,
                ax, ay, az, L, M, N)
            n = n + sixth * (a0 + 2.0 * (b0 + c0) + d0)
            e = e + sixth * (a1 + 2.0 * (b1 + c1) + d1)
            d = d + sixth * (a2 + 2.0 * (b2 + c2) + d2)
            ug = ug + sixth * (a3 + 2.0 * (b3 + c3) + d3)
            vg = vg + sixth * (a4 + 2.0 * (b4 + c4) + d4)
            wg = wg + sixth * (a5 + 2.0 * (b5 + c5) + d5)
            q0 = q0 + sixth * (a6 + 2.0 * (b6 + c6) + d6)
            q1 = q1 + sixth * (a7 + 2.0 * (b7 + c7) + d7)
            q2 = q2 + sixth * (a8 + 2.0 * (b8 + c8) + d8)
            q3 = q3 + sixth * (a9 + 2.0 * (b9 + c9) + d9)
            p = p + sixth * (a10 + 2.0 * (b10 + c10) + d10)
            q = q + sixth * (a11 + 2.0 * (b11 + c11) + d11)
            r = r + sixth * (a12 + 2.0 * (b12 + c12) + d12)
            if not math.isfinite(n + e + d + ug + vg + wg + q0 + q1 + q2 + q3 + p + q + r):
                self._reject_state([n, e, d, ug, vg, wg, q0, q1, q2, q3, p, q, r], self.time + dt)
            inv_norm = 1.0 / math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
            q0 *= inv_norm
            q1 *= inv_norm
            q2 *= inv_norm
            q3 *= inv_norm
        self._n, self._e, self._d = n, e, d
        self._ug, self._vg, self._wg = ug, vg, wg
        self._q0, self._q1, self._q2, self._q3 = q0, q1, q2, q3
        self._p, self._q, self._r = p, q, r
        self.time += dt
        self._update_outputs()

    # ------------------------------------------------------------------ outputs
    def _update_outputs(self) -> None:
        """All outputs from the current state and the held inputs, into ``values``."""
        ug, vg, wg = self._ug, self._vg, self._wg
        q0, q1, q2, q3 = self._q0, self._q1, self._q2, self._q3
        p, q, r = self._p, self._q, self._r
        inv_m = self._inv_mass
        ax = self._fx * inv_m
        ay = self._fy * inv_m
        az = self._fz * inv_m
        vn, ve, vd, udot_g, vdot_g, wdot_g, _q0_dot, _q1_dot, _q2_dot, _q3_dot, p_dot, q_dot, r_dot = (
            self._rates(
                ug, vg, wg, q0, q1, q2, q3, p, q, r, ax, ay, az, self._L, self._M, self._N))

        # Air-relative velocity (eqs A.1-A.3): ground velocity minus the body-axis wind
        # (frames.ned_to_body: L_BE of the quaternion times the NED wind, written out).
        wn, we, wd = self._wn, self._we, self._wd
        wx = ((q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3) * wn + 2.0 * (q1 * q2 + q0 * q3) * we
              + 2.0 * (q1 * q3 - q0 * q2) * wd)
        wy = (2.0 * (q1 * q2 - q0 * q3) * wn + (q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3) * we
              + 2.0 * (q2 * q3 + q0 * q1) * wd)
        wz = (2.0 * (q1 * q3 + q0 * q2) * wn + 2.0 * (q2 * q3 - q0 * q1) * we
              + (q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3) * wd)
        u = ug - wx
        v = vg - wy
        w = wg - wz
        # d/dt of the body-axis wind for a wind held constant in NED: -omega x W_b.
        udot = udot_g + (q * wz - r * wy)
        vdot = vdot_g + (r * wx - p * wz)
        wdot = wdot_g + (p * wy - q * wx)
        uw2 = u * u + w * w
        V = math.sqrt(uw2 + v * v)
        if V > MIN_AIRSPEED_FOR_ANGLES:
            alpha = math.atan2(w, u)
            beta = math.asin(max(-1.0, min(1.0, v / V)))
            V_dot = (u * udot + v * vdot + w * wdot) / V
            alpha_dot = (u * wdot - w * udot) / uw2 if uw2 > 0.0 else 0.0
            uw = math.sqrt(uw2)
            beta_dot = (vdot * V - v * V_dot) / (V * uw) if uw > 0.0 else 0.0
        else:
            alpha = beta = alpha_dot = beta_dot = 0.0

        phi, theta, psi = quaternion_to_euler((q0, q1, q2, q3))
        g = self.gravity
        # Specific force at the CG (f = a - g = F/m) and at the pilot station:
        # f_P = f_CG + omega_dot x r_P + omega x (omega x r_P).
        rx, ry, rz = self._rx, self._ry, self._rz
        wxr_x = q * rz - r * ry
        wxr_y = r * rx - p * rz
        wxr_z = p * ry - q * rx

        o = self.values
        o["pos_north"] = self._n
        o["pos_east"] = self._e
        o["pos_down"] = self._d
        o["altitude"] = -self._d
        o["vel_north"] = vn
        o["vel_east"] = ve
        o["vel_down"] = vd
        o["u"] = u
        o["v"] = v
        o["w"] = w
        o["V_tas"] = V
        o["alpha"] = alpha
        o["beta"] = beta
        o["alpha_dot"] = alpha_dot
        o["beta_dot"] = beta_dot
        o["p"] = p
        o["q"] = q
        o["r"] = r
        o["p_dot"] = p_dot
        o["q_dot"] = q_dot
        o["r_dot"] = r_dot
        o["phi"] = phi
        o["theta"] = theta
        o["psi"] = psi
        # Python's hypot, compiled too: the C library's may differ in the last bit
        o["gamma"] = math.atan2(-vd, _hypot(vn, ve))
        o["nx"] = ax / g
        o["ny"] = ay / g
        o["nz"] = 0.0 - az / g
        o["fx_cg"] = ax
        o["fy_cg"] = ay
        o["fz_cg"] = az
        o["fx_pilot"] = ax + (q_dot * rz - r_dot * ry) + (q * wxr_z - r * wxr_y)
        o["fy_pilot"] = ay + (r_dot * rx - p_dot * rz) + (r * wxr_x - p * wxr_z)
        o["fz_pilot"] = az + (p_dot * ry - q_dot * rx) + (p * wxr_y - q * wxr_x)
        o["quat_0"] = q0
        o["quat_1"] = q1
        o["quat_2"] = q2
        o["quat_3"] = q3
        o["below_ground"] = 1 if self._d > 0.0 else 0

    # ------------------------------------------------------------------ errors
    @staticmethod
    def _reject_inputs(force, moment, wind_ned) -> None:
        """Raise naming the first non-finite input."""
        names = ("fx", "fy", "fz", "mx", "my", "mz", "wind_north", "wind_east", "wind_down")
        for name, value in zip(names, (*force, *moment, *wind_ned), strict=True):
            _require_finite("input", name, value)
        # all finite (their sum overflowed): let the state check catch any overflow

    @staticmethod
    def _reject_state(s, time: float) -> None:
        bad = [name for name, value in zip(STATE_NAMES, s, strict=True) if not math.isfinite(value)]
        raise EomError(f"state {', '.join(repr(b) for b in bad)} became non-finite at "
                       f"t = {time:g} s (inputs too large for the step?)")


def _require_finite(kind: str, name: str, value: float) -> None:
    if not math.isfinite(value):
        raise EomError(f"{kind} '{name}' = {value} is not finite")
