# cython: annotation_typing=False
"""Washout filters as exact zero-order-hold state-space systems stepped with plain floats.

Every linear filter of the MDA is a *chain* filter

    z^(n) = u - (d_0 z + d_1 z' + ... + d_{n-1} z^(n-1)),   D(s) = s^n + d_{n-1} s^(n-1) + ... + d_0

whose state is (z, z', ..., z^(n-1)) (controllable canonical form).  Output number k of the chain,
z^(k), has the transfer function s^k / D(s); k = n (the highest derivative) is the high-pass
output with direct feedthrough, computed as u - d . z.  So one chain gives, e.g.,

* translational washout (MOTION_ENV_QLC 1.3), D = (s^2 + 2 zeta wn s + wn^2)(s + wb), n = 3:
  position X/A = s/D (k = 1), velocity s^2/D (k = 2), high-passed acceleration W_h = s^3/D (k = 3),
  so the double integration is folded into the filter and nothing drifts (1.5);
* rotational washout of order n on the Euler rate: angle = s^(n-1)/D (k = n - 1), rate W_beta = s^n/D;
* tilt low-pass W_L = wL^2/(s^2 + 2 zeta wL s + wL^2): gain wL^2 times output k = 0.

Discretisation: exact ZOH at the communication step h (the co-simulation master holds inputs
constant over a step, so the states at t + h are the continuous filter's states exactly):
Phi = e^(A h), Gamma = int_0^h e^(A s) ds B, from the matrix exponential of the augmented matrix.
"""

from __future__ import annotations

import cmath
import functools
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm


def poly_product(*factors: tuple[float, ...]) -> tuple[float, ...]:
    """Monic polynomial product of factors given highest-power first, returned highest first."""
    result = np.array([1.0])
    for factor in factors:
        result = np.polymul(result, np.asarray(factor, dtype=float))
    return tuple(float(c) for c in result)


def second_order(omega: float, zeta: float) -> tuple[float, float, float]:
    """s^2 + 2 zeta omega s + omega^2 (highest power first)."""
    return (1.0, 2.0 * zeta * omega, omega * omega)


def first_order(omega: float) -> tuple[float, float]:
    """s + omega (highest power first)."""
    return (1.0, omega)


@dataclass(frozen=True)
class ChainFilter:
    """Continuous chain filter with monic denominator ``denominator`` (highest power first)."""

    denominator: tuple[float, ...]

    @property
    def order(self) -> int:
        return len(self.denominator) - 1

    @property
    def d(self) -> tuple[float, ...]:
        """(d_0, ..., d_{n-1}): coefficients of s^0 .. s^(n-1)."""
        return tuple(reversed(self.denominator[1:]))

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """Continuous (A, B) in controllable canonical form."""
        n = self.order
        a = np.zeros((n, n))
        a[:-1, 1:] = np.eye(n - 1)
        a[-1, :] = -np.asarray(self.d)
        b = np.zeros(n)
        b[-1] = 1.0
        return a, b

    def transfer(self, s: complex, k: int) -> complex:
        """Continuous transfer function s^k / D(s) of output k."""
        den = 0j
        for c in self.denominator:
            den = den * s + c
        return s**k / den

    def discretise(self, h: float) -> DiscreteChain:
        """Exact ZOH discretisation at step ``h`` [s]."""
        if not h > 0.0:
            raise ValueError(f"filter step must be positive, got {h!r}")
        phi, gamma = _zoh(tuple(self.denominator), float(h))
        return DiscreteChain(self, h, phi, gamma)


@functools.lru_cache(maxsize=256)
def _zoh(denominator: tuple[float, ...], h: float) -> tuple[tuple, tuple]:
    """(Phi, Gamma) of the controllable canonical form of 1/D(s) held over ``h`` (cached per process:
    a campaign or a trim instantiates the unit many times with the same filters)."""
    n = len(denominator) - 1
    d = tuple(reversed(denominator[1:]))
    aug = np.zeros((n + 1, n + 1))
    aug[:n - 1, 1:n] = np.eye(n - 1) * h
    aug[n - 1, :n] = -np.asarray(d) * h
    aug[n - 1, n] = h
    e = expm(aug)
    return tuple(map(tuple, e[:n, :n].tolist())), tuple(e[:n, n].tolist())


class DiscreteChain:
    """ZOH-discretised chain filter of order 1 to 3; the state (z, z', ...) is held in plain floats.

    :meth:`advance` is the step of the hot path (compiled, ``filters.pxd`` makes the matrices and
    the state C fields); :attr:`state` gives and takes the state as a list.
    """

    def __init__(self, continuous: ChainFilter, h: float, phi: tuple, gamma: tuple) -> None:
        self.continuous = continuous
        self.d = continuous.d
        self.order = continuous.order
        if not 1 <= self.order <= 3:
            raise ValueError(f"chain filter order {self.order} is not 1, 2 or 3")
        self._d0, self._d1, self._d2 = self.d + (0.0,) * (3 - self.order)
        self.set_matrices(phi, gamma, h)
        self.reset()

    def set_matrices(self, phi: tuple, gamma: tuple, h: float) -> None:
        """Use the discrete (Phi, Gamma) of step ``h`` [s], keeping the state."""
        self.phi, self.gamma, self.h = phi, gamma, h
        n = self.order
        flat = [0.0] * 9
        for i in range(n):
            for j in range(n):
                flat[3 * i + j] = float(phi[i][j])
        (self._p00, self._p01, self._p02, self._p10, self._p11, self._p12,
         self._p20, self._p21, self._p22) = flat
        self._g0, self._g1, self._g2 = tuple(float(g) for g in gamma) + (0.0,) * (3 - n)

    def reset(self) -> None:
        self._z0 = self._z1 = self._z2 = 0.0
        self._y0 = self._y1 = self._y2 = 0.0

    @property
    def state(self) -> list[float]:
        """The state (z, z', ...) as a new list."""
        return [self._z0, self._z1, self._z2][:self.order]

    @state.setter
    def state(self, values) -> None:
        z = [float(v) for v in values]
        if len(z) != self.order:
            raise ValueError(f"chain filter of order {self.order} given a state of {len(z)} values")
        self._z0, self._z1, self._z2 = z + [0.0] * (3 - self.order)

    @property
    def previous_state(self) -> list[float]:
        """The state before the last :meth:`advance`, as a new list."""
        return [self._y0, self._y1, self._y2][:self.order]

    def step(self, u: float) -> list[float]:
        """Advance one step with input ``u`` held; returns the new state (z, z', ...)."""
        self.advance(u)
        return self.state

    def advance(self, u: float) -> None:
        """Advance one step with input ``u`` held (the previous state is kept)."""
        z0, z1, z2 = self._z0, self._z1, self._z2
        self._y0, self._y1, self._y2 = z0, z1, z2
        order = self.order
        if order == 3:
            self._z0 = self._p00 * z0 + self._p01 * z1 + self._p02 * z2 + self._g0 * u
            self._z1 = self._p10 * z0 + self._p11 * z1 + self._p12 * z2 + self._g1 * u
            self._z2 = self._p20 * z0 + self._p21 * z1 + self._p22 * z2 + self._g2 * u
        elif order == 2:
            self._z0 = self._p00 * z0 + self._p01 * z1 + self._g0 * u
            self._z1 = self._p10 * z0 + self._p11 * z1 + self._g1 * u
        else:
            self._z0 = self._p00 * z0 + self._g0 * u

    def output(self, k: int) -> float:
        """State component z^(k), k < order."""
        if k == 0:
            return self._z0
        if k == 1:
            return self._z1
        return self._z2

    def step_output(self, u: float, k: int) -> float:
        """:meth:`advance` with ``u`` held, then z^(k) of the new state."""
        self.advance(u)
        return self.output(k)

    def highpass(self, u: float) -> float:
        """Feedthrough output z^(n) = u - d . z at the current state (input ``u`` held)."""
        acc = u
        acc -= self._d0 * self._z0
        if self.order >= 2:
            acc -= self._d1 * self._z1
            if self.order == 3:
                acc -= self._d2 * self._z2
        return acc

    def blend_state(self, previous: list[float], fraction: float, scale: float) -> None:
        """State (1 - fraction) x_prev + fraction scale x (anti-windup back-calculation to an
        achieved pose; ``previous`` the state before the step)."""
        self.state = [(1.0 - fraction) * a + fraction * scale * b
                      for a, b in zip(previous, self.state, strict=True)]

    def frequency_response(self, omega: float, k: int) -> complex:
        """Discrete frequency response of output k at ``omega`` [rad/s], y_j = C x_j + D u_j."""
        n = self.order
        z = cmath.exp(1j * omega * self.h)
        phi = np.asarray(self.phi)
        gamma = np.asarray(self.gamma)
        x = np.linalg.solve(z * np.eye(n) - phi, gamma)
        if k < n:
            return complex(x[k])
        return complex(1.0 - np.dot(np.asarray(self.d), x))
