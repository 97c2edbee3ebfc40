# cython: annotation_typing=False, wraparound=False, cpow=True
"""Continuous turbulence: Dryden and von Karman forming filters, MIL-F-8785C convention.

Convention (stated once, used end to end; MOTION_ENV_QLC.md 2.2): the MIL-F-8785C one-sided
spatial spectra with the scale lengths L_u, L_v, L_w themselves (not the MIL-HDBK-1797 form with
2 L_v, 2 L_w and halved lengths). Low altitude: L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2
(h in ft above ground, h >= 10 ft). Above 2000 ft: L = 1750 ft (Dryden) or 2500 ft (von Karman).

Forming filters are written with unit sigma and driven by white noise of two-sided intensity
pi (the 8785C normalisation: |H(j w)|^2 is the one-sided temporal PSD), so the output variance is
exactly 1 and the physical sigma multiplies the output. Rotational gusts (MIL-F-8785C):

    p_g = sigma_w sqrt(0.8/V) (pi/(4b))^(1/6) / (L_w^(1/3) (1 + (4b/(pi V)) s))
    q_g = -(s/V) / (1 + (4b/(pi V)) s) w_g          (q_g = -dw_g/dx, Etkin)
    r_g = +(s/V) / (1 + (3b/(pi V)) s) v_g          (r_g = +dv_g/dx, Etkin)

p_g, q_g, r_g are the angular velocity of the air: the air-relative body rate is p - p_g.

The combined linear system (all channels, one state vector) is discretised exactly at every step
(zero-order hold of the parameters, Van Loan's matrix exponential for the process-noise
covariance), so the realised variance and spectrum are right at any step size.
Components are in the turbulence frame: x along the azimuth ``axis_azimuth`` in the horizontal
plane (aircraft heading, or mean wind), y to its right, z down (vertical).
"""

from __future__ import annotations

import functools
import math
from array import array
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from upset_atmosphere.constants import (
    B747_WINGSPAN,
    FT,
    HIGH_ALTITUDE_LIMIT_FT,
    HIGH_ALTITUDE_SCALE_FT,
    KT,
    LOW_ALTITUDE_LIMIT_FT,
    MIN_TURBULENCE_AIRSPEED,
    MIN_TURBULENCE_HEIGHT_FT,
    POE_ALTITUDES_FT,
    POE_SIGMA_FTPS,
    VK_A,
    VK_U_DEN,
    VK_U_NUM,
    VK_VW_DEN,
    VK_VW_NUM,
    W20_KT,
)

MODEL_NONE, MODEL_DRYDEN, MODEL_VON_KARMAN = 0, 1, 2
INTENSITY_NONE, INTENSITY_LIGHT, INTENSITY_MODERATE, INTENSITY_SEVERE = 0, 1, 2, 3
#: Noise intensity (two-sided) that gives the 8785C-normalised filters unit variance.
NOISE_INTENSITY = math.pi
#: Logarithmic snapping of flown distance and scale lengths for the matrix cache (0.5 %).
CACHE_RESOLUTION = math.log(1.005)
CACHE_SIZE = 2048
#: Steps of noise drawn from the generator at once.
NOISE_BATCH = 256


@dataclass(frozen=True)
class TurbulenceSettings:
    """Turbulence set-up. ``sigma`` > 0 overrides the intensity level (sigma_w, m/s)."""

    model: int = MODEL_DRYDEN
    intensity: int = INTENSITY_NONE
    sigma: float = 0.0
    scale: float = 1.0
    onset_time: float = 0.0
    direction: int = 1
    seed: int = 0
    wingspan: float = B747_WINGSPAN

    def __post_init__(self) -> None:
        if self.model not in (MODEL_NONE, MODEL_DRYDEN, MODEL_VON_KARMAN):
            raise ValueError(f"turbulence model {self.model} is not 0 (none), 1 (Dryden) or 2 (von Karman)")
        if self.intensity not in (0, 1, 2, 3):
            raise ValueError(f"turbulence intensity {self.intensity} is not 0..3")
        if not (self.sigma >= 0.0 and math.isfinite(self.sigma)):
            raise ValueError(f"turbulence sigma {self.sigma} must be >= 0")
        if not (self.scale >= 0.0 and math.isfinite(self.scale)):
            raise ValueError(f"turbulence scale {self.scale} must be >= 0")
        if self.direction not in (-1, 1):
            raise ValueError(f"turbulence direction {self.direction} is not -1 or +1")
        if not self.wingspan > 0.0:
            raise ValueError(f"wingspan {self.wingspan} must be > 0")

    @property
    def active(self) -> bool:
        """Whether any turbulence is produced."""
        level = self.sigma > 0.0 or self.intensity != INTENSITY_NONE
        return self.model != MODEL_NONE and level and self.scale > 0.0


@dataclass(frozen=True)
class TurbulenceParameters:
    """Scale lengths [m] and intensities [m/s] at one height (before the scale factor)."""

    L_u: float
    L_v: float
    L_w: float
    sigma_u: float
    sigma_v: float
    sigma_w: float


#: (L_u, L_v, L_w [m], sigma_u, sigma_v, sigma_w [m/s]): the fields of TurbulenceParameters
ParameterValues = tuple[float, float, float, float, float, float]


def _low_altitude(h_ft: float, sigma_w: float) -> ParameterValues:
    h_ft = max(h_ft, MIN_TURBULENCE_HEIGHT_FT)
    base = 0.177 + 0.000823 * h_ft
    L_uv = h_ft / base ** 1.2 * FT
    sigma_uv = sigma_w / base ** 0.4
    return L_uv, L_uv, h_ft * FT, sigma_uv, sigma_uv, sigma_w


def _high_altitude(model: int, sigma: float) -> ParameterValues:
    length = HIGH_ALTITUDE_SCALE_FT[model] * FT
    return length, length, length, sigma, sigma, sigma


def poe_sigma(h_ft: float, intensity: int) -> float:
    """Medium/high-altitude sigma [m/s] from the exceedance table (linear in altitude)."""
    return _interp(h_ft, POE_ALTITUDES_FT, POE_SIGMA_FTPS[intensity]) * FT


def _interp(x: float, xp: tuple[float, ...], fp: tuple[float, ...]) -> float:
    """``numpy.interp`` for one float on short tuples (same formula and end clamping, no arrays)."""
    if x <= xp[0]:
        return fp[0]
    last = len(xp) - 1
    if x >= xp[last]:
        return fp[last]
    j = 0  # the last breakpoint at or below x (bisect.bisect_right(xp, x) - 1, without a call)
    upper = xp[1]
    while upper <= x:
        j += 1
        upper = xp[j + 1]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    return slope * (x - xp[j]) + fp[j]


def turbulence_parameters(height: float, settings: TurbulenceSettings) -> TurbulenceParameters:
    """Scale lengths and sigmas at ``height`` [m] above ground (MIL-F-8785C, linear 1000-2000 ft)."""
    return TurbulenceParameters(*turbulence_parameter_values(height, settings))


def turbulence_parameter_values(height: float, settings: TurbulenceSettings) -> ParameterValues:
    """The fields of :func:`turbulence_parameters` as a plain tuple (the per-step form)."""
    model = settings.model if settings.model != MODEL_NONE else MODEL_DRYDEN
    h_ft = height / FT
    if h_ft <= LOW_ALTITUDE_LIMIT_FT:
        return _low_altitude(h_ft, _sigma_low(settings.sigma, settings.intensity))
    if h_ft >= HIGH_ALTITUDE_LIMIT_FT:
        return _high_altitude(model, _sigma_high(h_ft, settings.sigma, settings.intensity))
    low, high = _blend_ends(model, settings.sigma, settings.intensity)
    f = (h_ft - LOW_ALTITUDE_LIMIT_FT) / (HIGH_ALTITUDE_LIMIT_FT - LOW_ALTITUDE_LIMIT_FT)
    return tuple([(1 - f) * a + f * b for a, b in zip(low, high, strict=True)])


def _sigma_low(sigma: float, intensity: int) -> float:
    """sigma_w [m/s] at low altitude: the override, else 0.1 W20 of the intensity level."""
    if sigma > 0.0:
        return sigma
    return 0.0 if intensity == INTENSITY_NONE else 0.1 * W20_KT[intensity] * KT


def _sigma_high(h_ft: float, sigma: float, intensity: int) -> float:
    """sigma [m/s] at medium/high altitude: the override, else the exceedance table's."""
    if sigma > 0.0:
        return sigma
    return 0.0 if intensity == INTENSITY_NONE else poe_sigma(h_ft, intensity)


@functools.lru_cache(maxsize=16)
def _blend_ends(model: int, sigma: float, intensity: int) -> tuple[ParameterValues, ParameterValues]:
    """The 1000 ft and 2000 ft parameters that the 1000-2000 ft blend interpolates between."""
    return (_low_altitude(LOW_ALTITUDE_LIMIT_FT, _sigma_low(sigma, intensity)),
            _high_altitude(model, _sigma_high(HIGH_ALTITUDE_LIMIT_FT, sigma, intensity)))


def roll_gust_sigma(sigma_w: float, L_w: float, wingspan: float) -> float:
    """Standard deviation of p_g [rad/s] of the MIL-F-8785C roll-gust filter (integral of its PSD)."""
    return _roll_gust_sigma(sigma_w, L_w, wingspan, _roll_gust_constant(wingspan))


def _roll_gust_constant(wingspan: float) -> float:
    """The wingspan's factor 0.1 pi^2 (pi / (4 b))^(1/3) of :func:`roll_gust_sigma` (computed once)."""
    return 0.1 * math.pi ** 2 * (math.pi / (4 * wingspan)) ** (1 / 3)


def _roll_gust_sigma(sigma_w: float, L_w: float, wingspan: float, constant: float) -> float:
    """:func:`roll_gust_sigma` with the wingspan's :func:`_roll_gust_constant` (the per-step form)."""
    return sigma_w * math.sqrt(constant / (wingspan * L_w ** (2 / 3)))


# ------------------------------------------------------------------ analytic spectra (for tests/docs)
def spatial_psd(component: str, Omega: np.ndarray, L: float, sigma: float, model: int) -> np.ndarray:
    """One-sided spatial PSD [(m/s)^2/(rad/m)] of component 'u', 'v' or 'w' (MIL-F-8785C)."""
    x = L * np.asarray(Omega, dtype=float)
    if model == MODEL_DRYDEN:
        if component == "u":
            return sigma ** 2 * (2 * L / math.pi) / (1 + x ** 2)
        return sigma ** 2 * (L / math.pi) * (1 + 3 * x ** 2) / (1 + x ** 2) ** 2
    y = (VK_A * x) ** 2
    if component == "u":
        return sigma ** 2 * (2 * L / math.pi) / (1 + y) ** (5 / 6)
    return sigma ** 2 * (L / math.pi) * (1 + 8 / 3 * y) / (1 + y) ** (11 / 6)


def temporal_psd(component: str, omega: np.ndarray, L: float, sigma: float, model: int,
                 airspeed: float) -> np.ndarray:
    """One-sided temporal PSD [(m/s)^2/(rad/s)] at circular frequency omega (frozen field)."""
    return spatial_psd(component, np.asarray(omega) / airspeed, L, sigma, model) / airspeed


# ------------------------------------------------------------------ forming filters
def _poly_in_T(coefficients: tuple[float, ...], T: float) -> list[float]:
    """Polynomial sum c_k (T s)^k as numpy coefficients, highest power first."""
    return [c * T ** k for k, c in enumerate(coefficients)][::-1]


def channel_transfer(component: str, model: int, L: float, airspeed: float) -> tuple[list, list]:
    """Unit-sigma forming filter (num, den) in s of channel 'u', 'v' or 'w' (8785C form)."""
    T = L / airspeed
    if component == "u":
        gain = math.sqrt(2 * T / math.pi)
        if model == MODEL_DRYDEN:
            return [gain], [T, 1.0]
        return [gain * c for c in _poly_in_T(VK_U_NUM, T)], _poly_in_T(VK_U_DEN, T)
    gain = math.sqrt(T / math.pi)
    if model == MODEL_DRYDEN:
        return [gain * math.sqrt(3) * T, gain], [T * T, 2 * T, 1.0]
    return [gain * c for c in _poly_in_T(VK_VW_NUM, T)], _poly_in_T(VK_VW_DEN, T)


def fast_tf2ss(num, den) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``scipy.signal.tf2ss`` for one SISO (num, den) of floats, with the same arithmetic.

    scipy's version normalises through its array-API layer and costs about 55 us a call; the
    turbulence rebuilds three of them at every discretisation-cache miss. Controller canonical
    form as scipy: num and den divided by den[0], A = [-den[1:]; I 0], B = e_1,
    C = num[1:] - num[0] den[1:], D = num[0] (num zero-padded to the length of den). Anything
    unusual (leading zeros, improper or static systems) is handed to scipy.
    """
    d0 = den[0] if len(den) else 0.0
    if d0 == 0.0 or not len(num) or len(num) > len(den) or len(den) == 1 or abs(num[0] / d0) <= 1e-14:
        from scipy.signal import tf2ss  # here only: importing scipy.signal costs about 2 s

        return tf2ss(num, den)
    n = [float(c) / d0 for c in num]
    a = [float(c) / d0 for c in den]
    k = len(a)
    n = [0.0] * (k - len(n)) + n
    A = np.zeros((k - 1, k - 1))
    A[0, :] = [-c for c in a[1:]]
    for i in range(k - 2):
        A[i + 1, i] = 1.0
    B = np.zeros((k - 1, 1))
    B[0, 0] = 1.0
    C = np.array([[n[i + 1] - n[0] * a[i + 1] for i in range(k - 1)]])
    D = np.array([[n[0]]])
    return A, B, C, D


@dataclass
class LinearSystem:
    """dx/dt = A x + G n (n white, intensity pi each), outputs y = C x (unit-sigma channels)."""

    A: np.ndarray
    G: np.ndarray
    C: np.ndarray


def build_system(model: int, params: TurbulenceParameters, airspeed: float, wingspan: float) -> LinearSystem:
    """Combined state space of u, v, w, p (unit sigma) and q/sigma_w, r/sigma_v.

    With ``airspeed = 1`` the independent variable is the distance flown [m] (frozen field).

    Outputs (rows of C): u, v, w, p (each unit variance), q per unit sigma_w, r per unit sigma_v.
    Noise inputs: n_u, n_v, n_w, n_p.
    """
    blocks = []
    for component, L in (("u", params.L_u), ("v", params.L_v), ("w", params.L_w)):
        A, B, C, D = fast_tf2ss(*channel_transfer(component, model, L, airspeed))
        blocks.append((A, B[:, 0], C[0]))
    n_lin = sum(b[0].shape[0] for b in blocks)
    n = n_lin + 3  # + p, q-lag, r-lag
    A = np.zeros((n, n))
    G = np.zeros((n, 4))
    C = np.zeros((6, n))
    offsets = []
    i = 0
    for k, (Ab, Bb, Cb) in enumerate(blocks):
        m = Ab.shape[0]
        A[i:i + m, i:i + m] = Ab
        G[i:i + m, k] = Bb
        C[k, i:i + m] = Cb
        offsets.append((i, m))
        i += m
    tau_p = 4 * wingspan / (math.pi * airspeed)
    tau_q = tau_p
    tau_r = 3 * wingspan / (math.pi * airspeed)
    ip, iq, ir = n_lin, n_lin + 1, n_lin + 2
    # p: unit-variance first-order lag driven by intensity-pi noise.
    A[ip, ip] = -1 / tau_p
    G[ip, 3] = math.sqrt(2 / (math.pi * tau_p))
    C[3, ip] = 1.0
    # q = -(s/V)/(1 + tau_q s) w = -(w - x_q)/(V tau_q), dx_q/dt = (w - x_q)/tau_q.
    (jw, mw), (jv, mv) = offsets[2], offsets[1]
    cw, cv = C[2, jw:jw + mw], C[1, jv:jv + mv]
    A[iq, jw:jw + mw] = cw / tau_q
    A[iq, iq] = -1 / tau_q
    C[4, jw:jw + mw] = -cw / (airspeed * tau_q)
    C[4, iq] = 1 / (airspeed * tau_q)
    # r = +(s/V)/(1 + tau_r s) v.
    A[ir, jv:jv + mv] = cv / tau_r
    A[ir, ir] = -1 / tau_r
    C[5, jv:jv + mv] = cv / (airspeed * tau_r)
    C[5, ir] = -1 / (airspeed * tau_r)
    return LinearSystem(A, G, C)


def _grid_index(value: float) -> int:
    """Index of a positive value on the cache's logarithmic grid (CACHE_RESOLUTION)."""
    return round(math.log(value) / CACHE_RESOLUTION)


def _length_key(values: ParameterValues) -> tuple[int, int, int]:
    """Grid indices of the scale lengths (L_u, L_v, L_w) of :func:`turbulence_parameter_values`."""
    L_u, L_v, L_w = values[0], values[1], values[2]
    k_u = _grid_index(L_u)
    return k_u, k_u if L_v == L_u else _grid_index(L_v), _grid_index(L_w)


def van_loan_matrix(system: LinearSystem) -> np.ndarray:
    """Van Loan's block matrix [[-A, pi G G^T], [0, A^T]] of ``system`` (its exponential over dt
    holds Phi and the noise covariance)."""
    n = system.A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -system.A
    M[:n, n:] = NOISE_INTENSITY * system.G @ system.G.T
    M[n:, n:] = system.A.T
    return M


def discretise(system: LinearSystem, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretisation (Van Loan): transition Phi and the symmetric square root S of the noise
    covariance Q (S S^T = Q)."""
    return discretise_van_loan(van_loan_matrix(system), dt)


def discretise_van_loan(M: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`discretise` from the system's :func:`van_loan_matrix` ``M``."""
    n = M.shape[0] // 2
    F = expm(M * dt)
    phi = F[n:, n:].T
    Q = phi @ F[:n, n:]
    Q = 0.5 * (Q + Q.T)
    values, vectors = np.linalg.eigh(Q)
    # the symmetric square root V sqrt(L) V^T: unique, so a rounding-level change of Q (another BLAS
    # build in expm) changes it as little; V sqrt(L) alone flips the sign of a column, or mixes the
    # columns of near-equal eigenvalues, on such a change: another gust realisation for the seed
    S = (vectors * np.sqrt(np.maximum(values, 0.0))) @ vectors.T   # numpy's clip(values, 0.0, None)
    return phi, S


#: Per (model, wingspan, grid): the discretisations and the snapped systems, shared by every
#: Turbulence of the process (a pure function of the key: campaigns and repeated runs reuse them).
_CACHES: dict[tuple, tuple[dict, dict]] = {}


def _shared_caches(model: int, wingspan: float) -> tuple[dict, dict]:
    """(discretisations by distance and length key, snapped systems by length key) of the process."""
    return _CACHES.setdefault((model, wingspan, CACHE_RESOLUTION), ({}, {}))


def _read_only(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    """The arrays, made read-only (cached entries are shared)."""
    for matrix in arrays:
        matrix.flags.writeable = False
    return arrays


def _sparse_rows(matrix: np.ndarray) -> tuple[array, array, array]:
    """A 2-D array's nonzero elements row by row, each row's from column 0 up: (values, their
    columns, the index in both where each row starts, one more than the rows). A product that
    skips the exact zeros adds the same numbers in the same order as the dense one (adding
    0 x = +-0 to a running sum that starts at +0 leaves it unchanged)."""
    values, columns, starts = array("d"), array("l"), array("l", [0])
    for row in matrix.tolist():
        for j, value in enumerate(row):
            if value != 0.0:
                values.append(value)
                columns.append(j)
        starts.append(len(values))
    return values, columns, starts


def _zeros(n: int) -> array:
    """A flat buffer of ``n`` C doubles, all 0.0."""
    return array("d", bytes(8 * n))


class Turbulence:
    """Seeded, deterministic continuous turbulence (numpy Generator(PCG64)).

    The noise is drawn ``NOISE_BATCH`` steps at a time: row k of one (NOISE_BATCH, n) draw is the
    k-th of NOISE_BATCH draws of n (the generator keeps no state between values), so a step's
    noise is the same as drawn alone.

    The per-step path (``advance``, ``output``) works on buffers of C doubles and writes its matrix
    products x' = Phi x + S n and y = C x as explicit loops in one fixed order (row by row, each
    row's sum from j = 0 up over the matrix's nonzero elements, :func:`_sparse_rows`; Phi x and S n
    summed apart and then added), so its realisation is the same compiled (``turbulence.pxd``) and
    pure, and does not depend on the BLAS build. A cache miss (:func:`build_system`, the Van Loan
    exponential, the covariance's square root) and :meth:`sample` stay numpy.
    """

    def __init__(self, settings: TurbulenceSettings) -> None:
        self.settings = settings
        self._active = settings.active
        self.rng = np.random.Generator(np.random.PCG64(settings.seed))
        self._cache, self._systems = _shared_caches(settings.model, settings.wingspan)
        self._onset_time = settings.onset_time
        self._wingspan = settings.wingspan
        self._roll_constant = _roll_gust_constant(settings.wingspan)
        self._scale = settings.scale
        self._lateral = settings.scale * settings.direction
        n_lin = {MODEL_DRYDEN: 5, MODEL_VON_KARMAN: 8}.get(settings.model, 5)
        self._n = n_lin + 3
        self._x = _zeros(self._n)           # the filter state
        self._next = _zeros(self._n)        # the state being computed
        self._unit = _zeros(6)              # C x of the current state (unit-sigma channels)
        self._unit_current = False
        self._factors = _zeros(6)           # per channel: the factor of :meth:`_set_height`
        self._noise_buffer = array("d")     # NOISE_BATCH rows of n draws, row by row
        self._noise = self._noise_buffer
        self._noise_row = 0
        self._noise_rows = 0
        self._last_height = math.nan
        self._length_u = self._length_v = self._length_w = math.nan
        self._key_u = self._key_v = self._key_w = 0                  # length key at _last_height
        self._selected = False                                       # a discretisation selected
        self._sel_d = self._sel_u = self._sel_v = self._sel_w = 0   # its key
        self._phi = self._S = self._C = self._x                      # nonzero values of the
        self._phi_j = self._S_j = self._C_j = array("l")             # selected matrices, their
        self._phi_r = self._S_r = self._C_r = array("l")             # columns and row starts

    @property
    def state(self) -> np.ndarray:
        """A copy of the filter state (unit-sigma channels and the rotational-gust lags)."""
        return np.frombuffer(self._x, dtype=float).copy()

    def _set_height(self, height: float) -> None:
        """The length key and output factors at ``height`` [m] AGL (kept for the last height asked:
        ``output`` and the following ``advance`` of a communication step use the same one)."""
        if height == self._last_height:
            return
        values = turbulence_parameter_values(height, self.settings)
        L_u, L_v, L_w, sigma_u, sigma_v, sigma_w = values
        if not (L_u == self._length_u and L_v == self._length_v and L_w == self._length_w):
            self._key_u, self._key_v, self._key_w = _length_key(values)
            self._length_u, self._length_v, self._length_w = L_u, L_v, L_w
        k, lateral, factors = self._scale, self._lateral, self._factors
        factors[0] = k * sigma_u
        factors[1] = lateral * sigma_v
        factors[2] = k * sigma_w
        factors[3] = lateral * _roll_gust_sigma(sigma_w, L_w, self._wingspan, self._roll_constant)
        factors[4] = k * sigma_w
        factors[5] = lateral * sigma_v
        self._last_height = height

    def _height_terms(self, height: float) -> tuple[tuple[int, int, int], tuple[float, ...]]:
        """(cache key of the scale lengths, output factors) at ``height`` [m] AGL."""
        self._set_height(height)
        return (self._key_u, self._key_v, self._key_w), tuple([self._factors[i] for i in range(6)])

    def _matrices(self, distance: float, length_key: tuple[int, int, int]) -> tuple[np.ndarray, np.ndarray]:
        """Discrete (Phi, S) for a flown distance V dt [m] and the scale lengths of ``length_key``
        (:func:`_length_key`), selected for the next step (:meth:`_entry`)."""
        key = (_grid_index(distance), *length_key)
        entry = self._entry(key)
        self._select(key, entry)
        return entry[1], entry[2]

    def _entry(self, key: tuple[int, int, int, int]) -> tuple:
        """(C, Phi, S, then :func:`_sparse_rows` of C, Phi and S) of a (distance, L_u, L_v, L_w) grid key.

        Frozen field: the statistics depend on distance and scale lengths only. Distance and
        lengths are snapped to a 0.5 % logarithmic grid so slowly varying airspeed and height reuse
        cached matrices; each cached discretisation is exact for its snapped values, so the
        realised variance stays exact."""
        entry = self._cache.get(key)
        if entry is None:
            C, M = self._snapped_system(key[1:])
            if len(self._cache) >= CACHE_SIZE:
                self._cache.pop(next(iter(self._cache)))
            phi, S = _read_only(*discretise_van_loan(M, math.exp(key[0] * CACHE_RESOLUTION)))
            entry = self._cache[key] = (C, phi, S, *_sparse_rows(C), *_sparse_rows(phi), *_sparse_rows(S))
        return entry

    def _select(self, key: tuple[int, int, int, int], entry: tuple) -> None:
        """Use the discretisation ``entry`` of ``key`` from the next step on."""
        self._sel_d, self._sel_u, self._sel_v, self._sel_w = key
        self._C, self._C_j, self._C_r = entry[3], entry[4], entry[5]
        self._phi, self._phi_j, self._phi_r = entry[6], entry[7], entry[8]
        self._S, self._S_j, self._S_r = entry[9], entry[10], entry[11]
        self._selected = True

    def _snapped_system(self, length_key: tuple[int, int, int]) -> tuple[np.ndarray, np.ndarray]:
        """(output matrix C, Van Loan matrix) of the distance-domain system at the snapped scale
        lengths of ``length_key`` (cached: they do not depend on the distance)."""
        entry = self._systems.get(length_key)
        if entry is None:  # the system depends on the scale lengths only: unit sigmas
            lengths = TurbulenceParameters(*(math.exp(k * CACHE_RESOLUTION) for k in length_key),
                                           1.0, 1.0, 1.0)
            system = build_system(self.settings.model, lengths, 1.0, self.settings.wingspan)
            if len(self._systems) >= CACHE_SIZE:
                self._systems.pop(next(iter(self._systems)))
            entry = self._systems[length_key] = _read_only(system.C, van_loan_matrix(system))
        return entry

    def _refill(self, rows: int) -> None:
        """Keep the unread noise rows and append max(NOISE_BATCH, what ``rows`` lacks) fresh ones."""
        n = self._n
        left = self._noise_buffer[self._noise_row * n:]
        fresh = self.rng.standard_normal((max(NOISE_BATCH, rows - len(left) // n), n))
        left.frombytes(fresh.tobytes())
        self._noise_buffer = self._noise = left
        self._noise_rows = len(left) // n
        self._noise_row = 0

    def _take_noise(self, rows: int) -> np.ndarray:
        """The next ``rows`` (rows, n) standard normal draws of the generator's stream."""
        if self._noise_row + rows > self._noise_rows:
            self._refill(rows)
        n, start = self._n, self._noise_row
        self._noise_row = start + rows
        return np.frombuffer(self._noise_buffer, dtype=float)[start * n:(start + rows) * n].reshape(rows, n)

    def advance(self, time: float, dt: float, airspeed: float, height: float) -> None:
        """Advance the filter state from ``time`` to ``time + dt`` (V_tas [m/s], height AGL [m])."""
        if not self._active or dt <= 0.0:
            return
        start = max(time, self._onset_time)
        span = time + dt - start
        if span <= 0.0:
            return
        airspeed = max(airspeed, MIN_TURBULENCE_AIRSPEED)
        self._set_height(height)
        k_d = _grid_index(airspeed * span)
        if not (self._selected and k_d == self._sel_d and self._key_u == self._sel_u
                and self._key_v == self._sel_v and self._key_w == self._sel_w):
            key = (k_d, self._key_u, self._key_v, self._key_w)
            self._select(key, self._entry(key))
        if self._noise_row >= self._noise_rows:
            self._refill(1)
        self._step_state(self._noise_row * self._n)
        self._noise_row += 1
        self._unit_current = False

    def _step_state(self, noise_offset: int) -> None:
        """x <- Phi x + S n, n the noise row at ``noise_offset`` (fixed-order loops, see the class)."""
        n, x, noise, result = self._n, self._x, self._noise, self._next
        phi, phi_j, phi_r, S, S_j, S_r = self._phi, self._phi_j, self._phi_r, self._S, self._S_j, self._S_r
        for i in range(n):
            acc = 0.0
            for k in range(phi_r[i], phi_r[i + 1]):
                acc += phi[k] * x[phi_j[k]]
            noise_acc = 0.0
            for k in range(S_r[i], S_r[i + 1]):
                noise_acc += S[k] * noise[noise_offset + S_j[k]]
            result[i] = acc + noise_acc
        for i in range(n):
            x[i] = result[i]

    def _update_unit(self) -> None:
        """The unit-sigma channels C x of the current state (fixed-order loops, see the class)."""
        C, C_j, C_r, x, unit = self._C, self._C_j, self._C_r, self._x, self._unit
        for i in range(6):
            acc = 0.0
            for k in range(C_r[i], C_r[i + 1]):
                acc += C[k] * x[C_j[k]]
            unit[i] = acc
        self._unit_current = True

    def output(self, height: float, airspeed: float) -> tuple[float, float, float, float, float, float]:
        """(u_g, v_g, w_g [m/s], p_g, q_g, r_g [rad/s]) in the turbulence frame at ``height`` AGL."""
        if not self._active or not self._selected:
            return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        self._set_height(height)
        if not self._unit_current:
            self._update_unit()
        f, unit = self._factors, self._unit
        return f[0] * unit[0], f[1] * unit[1], f[2] * unit[2], f[3] * unit[3], f[4] * unit[4], f[5] * unit[5]

    def sample(self, n: int, dt: float, airspeed: float, height: float) -> np.ndarray:
        """Fast path for analysis and tests: n steps at fixed airspeed and height.

        Returns an (n, 6) array of (u_g, v_g, w_g, p_g, q_g, r_g) after each step: the numbers
        ``advance`` + ``output`` would give from the same seed up to rounding (numpy's products).
        """
        self._set_height(height)
        airspeed = max(airspeed, MIN_TURBULENCE_AIRSPEED)
        key = (_grid_index(airspeed * dt), self._key_u, self._key_v, self._key_w)
        entry = self._entry(key)
        self._select(key, entry)
        C, phi, S = entry[:3]
        noise = self._take_noise(n) @ S.T
        states = np.empty((n, self._n))
        x = self.state
        for i in range(n):
            x = phi @ x + noise[i]
            states[i] = x
        for i in range(self._n):
            self._x[i] = float(x[i])
        self._unit_current = False
        unit = (states @ C.T).T
        f = self._factors
        return np.column_stack([f[i] * unit[i] for i in range(6)])
