"""Continuous turbulence: realised RMS and Welch PSD against the MIL-F-8785C spectra, scale
lengths, determinism, onset, direction and scale (core used directly for speed)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.linalg import expm as scipy_expm
from scipy.signal import welch

import upset_atmosphere.turbulence as turbulence_module
from upset_atmosphere.constants import FT, KT
from upset_atmosphere.turbulence import (
    MODEL_DRYDEN,
    MODEL_VON_KARMAN,
    NOISE_BATCH,
    Turbulence,
    TurbulenceParameters,
    TurbulenceSettings,
    build_system,
    discretise_van_loan,
    roll_gust_sigma,
    spatial_psd,
    temporal_psd,
    turbulence_parameters,
    van_loan_matrix,
)

V = 100.0
CASES = [  # (model, height AGL [m])
    (MODEL_DRYDEN, 3000.0), (MODEL_VON_KARMAN, 3000.0), (MODEL_DRYDEN, 150.0), (MODEL_VON_KARMAN, 150.0),
]


def _long_sample(model, height, dt=0.25, n=400_000, seed=11):
    settings = TurbulenceSettings(model=model, intensity=2, seed=seed)
    return settings, Turbulence(settings).sample(n, dt, V, height)


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"model{c[0]}-{c[1]:.0f}m")
def sample(request):
    model, height = request.param
    settings, y = _long_sample(model, height)
    return model, height, settings, y


def test_realised_rms_within_5_percent(sample):
    model, height, settings, y = sample
    p = turbulence_parameters(height, settings)
    rms = np.sqrt(np.mean(y[:, :3] ** 2, axis=0))
    assert rms == pytest.approx([p.sigma_u, p.sigma_v, p.sigma_w], rel=0.05)


def test_welch_psd_within_20_percent_over_a_decade(sample):
    model, height, settings, y = sample
    p = turbulence_parameters(height, settings)
    dt = 0.25
    for k, (component, L, sigma) in enumerate(
            [("u", p.L_u, p.sigma_u), ("v", p.L_v, p.sigma_v), ("w", p.L_w, p.sigma_w)]):
        freq, psd = welch(y[:, k], fs=1 / dt, nperseg=4096)
        # one decade of spatial frequency around the break, L Omega in [0.3, 3]
        f_low = 0.3 * V / (2 * math.pi * L)
        f_high = min(10 * f_low, 0.2 / dt)
        edges = np.geomspace(f_low, f_high, 6)
        for lo, hi in zip(edges[:-1], edges[1:]):
            band = (freq >= lo) & (freq < hi)
            assert band.sum() >= 2, (component, lo, hi)
            measured = psd[band].mean()
            # analytic one-sided temporal PSD per rad/s -> per Hz
            omega = 2 * math.pi * freq[band]
            analytic = (2 * math.pi * temporal_psd(component, omega, L, sigma, model, V)).mean()
            assert measured == pytest.approx(analytic, rel=0.20), (component, lo, hi)


def test_spectra_are_normalised_to_sigma_squared():
    for model in (MODEL_DRYDEN, MODEL_VON_KARMAN):
        for component in "uvw":
            total, _ = quad(lambda x, c=component, m=model: spatial_psd(c, x, 300.0, 2.0, m),
                            0, np.inf, limit=400)
            assert total == pytest.approx(4.0, rel=1e-4)


def test_roll_gust_rms_matches_its_spectrum():
    settings, y = _long_sample(MODEL_DRYDEN, 3000.0)
    p = turbulence_parameters(3000.0, settings)
    sigma_p = roll_gust_sigma(p.sigma_w, p.L_w, settings.wingspan)
    assert np.sqrt(np.mean(y[:, 3] ** 2)) == pytest.approx(sigma_p, rel=0.05)
    # sigma_p from the MIL-F-8785C spectrum integrated numerically
    b, L = settings.wingspan, p.L_w

    def phi_p(Om):
        level = p.sigma_w ** 2 / L * 0.8 * (math.pi * L / (4 * b)) ** (1 / 3)
        return level / (1 + (4 * b * Om / math.pi) ** 2)

    assert math.sqrt(quad(phi_p, 0, np.inf)[0]) == pytest.approx(roll_gust_sigma(p.sigma_w, L, b), rel=1e-6)


def test_pitch_and_yaw_gust_rms_match_the_filtered_spectra():
    settings = TurbulenceSettings(model=MODEL_DRYDEN, intensity=2, seed=5)
    y = Turbulence(settings).sample(200_000, 0.05, V, 3000.0)
    p = turbulence_parameters(3000.0, settings)
    b = settings.wingspan
    tau_q, tau_r = 4 * b / (math.pi * V), 3 * b / (math.pi * V)

    def rate_psd(w, tau, component, L, sigma):
        return (w / V) ** 2 / (1 + (tau * w) ** 2) * temporal_psd(component, w, L, sigma, MODEL_DRYDEN, V)

    var_q = quad(rate_psd, 0, np.inf, args=(tau_q, "w", p.L_w, p.sigma_w), limit=400)[0]
    var_r = quad(rate_psd, 0, np.inf, args=(tau_r, "v", p.L_v, p.sigma_v), limit=400)[0]
    assert np.std(y[:, 4]) == pytest.approx(math.sqrt(var_q), rel=0.05)
    assert np.std(y[:, 5]) == pytest.approx(math.sqrt(var_r), rel=0.05)
    # signs (Etkin): q_g = -dw_g/dx, r_g = +dv_g/dx, so q_g anticorrelates with dw_g/dt
    dw, dv = np.diff(y[:, 2]), np.diff(y[:, 1])
    assert np.corrcoef(dw, y[1:, 4])[0, 1] < -0.3
    assert np.corrcoef(dv, y[1:, 5])[0, 1] > 0.3


def test_variance_is_right_at_a_coarse_step():
    # exact discretisation: a 2 s step (0.4 L/V) still gives the continuous variance
    settings = TurbulenceSettings(model=MODEL_VON_KARMAN, sigma=2.0, seed=8)
    y = Turbulence(settings).sample(100_000, 2.0, V, 3000.0)
    assert np.std(y[:, 0]) == pytest.approx(2.0, rel=0.05)


def _van_loan(model: int, height: float) -> np.ndarray:
    """The distance-domain Van Loan matrix at ``height`` AGL (unit sigmas, the unit's wingspan)."""
    p = turbulence_parameters(height, TurbulenceSettings(model=model, intensity=2))
    lengths = TurbulenceParameters(p.L_u, p.L_v, p.L_w, 1.0, 1.0, 1.0)
    return van_loan_matrix(build_system(model, lengths, 1.0, TurbulenceSettings().wingspan))


@pytest.mark.parametrize("model", [MODEL_DRYDEN, MODEL_VON_KARMAN])
def test_the_noise_root_is_the_symmetric_square_root_of_the_covariance(model):
    M = _van_loan(model, 3000.0)
    n = M.shape[0] // 2
    F = scipy_expm(M * 1.5)
    Q = F[n:, n:].T @ F[:n, n:]
    S = discretise_van_loan(M, 1.5)[1]
    np.testing.assert_allclose(S, S.T, rtol=0, atol=1e-14 * np.abs(S).max())
    np.testing.assert_allclose(S @ S.T, 0.5 * (Q + Q.T), rtol=0, atol=1e-13 * np.abs(Q).max())


def test_the_noise_root_barely_moves_with_a_rounding_level_change():
    # a step distance one ulp or 1e-13 longer stands for the rounding of another BLAS build: the
    # eigenvector factor V sqrt(L) changed by the whole of itself in 9 of these 72 cases (a column's
    # sign, or the columns of two nearly equal eigenvalues mixed), i.e. another gust history
    for model in (MODEL_DRYDEN, MODEL_VON_KARMAN):
        for height in (30.0, 300.0, 1000.0, 3000.0):
            M = _van_loan(model, height)
            for distance in (0.7, 1.5, 2.5):
                S = discretise_van_loan(M, distance)[1]
                for nearby in (np.nextafter(distance, 3.0), distance * (1 + 1e-13), distance * (1 + 1e-9)):
                    change = np.abs(discretise_van_loan(M, nearby)[1] - S).max() / np.abs(S).max()
                    assert change < 1e-6, (model, height, distance, nearby, change)


def test_scale_lengths_and_intensities_mil_f_8785c():
    moderate = TurbulenceSettings(model=MODEL_DRYDEN, intensity=2)
    low = turbulence_parameters(500 * FT, moderate)
    base = 0.177 + 0.000823 * 500
    assert low.L_w == pytest.approx(500 * FT)                      # L_w = h (not h/2: 8785C)
    assert low.L_u == pytest.approx(500 / base ** 1.2 * FT)
    assert low.L_v == low.L_u
    assert low.sigma_w == pytest.approx(0.1 * 30 * KT)             # W20 = 30 kt for moderate
    assert low.sigma_u == pytest.approx(low.sigma_w / base ** 0.4)
    high = turbulence_parameters(10000 * FT, moderate)
    assert high.L_u == high.L_v == high.L_w == pytest.approx(1750 * FT)
    assert high.sigma_w == pytest.approx(np.interp(10000, [7500, 15000], [10.1, 8.0]) * FT)
    vk = turbulence_parameters(10000 * FT, TurbulenceSettings(model=MODEL_VON_KARMAN, intensity=2))
    assert vk.L_w == pytest.approx(2500 * FT)
    # continuous across the 1000-2000 ft blend and clipped at 10 ft
    a = turbulence_parameters(1000 * FT, moderate)
    b = turbulence_parameters(1000 * FT + 1e-6, moderate)
    assert a.L_u == pytest.approx(b.L_u, rel=1e-6) and a.sigma_w == pytest.approx(b.sigma_w, rel=1e-6)
    assert turbulence_parameters(0.0, moderate) == turbulence_parameters(10 * FT, moderate)
    explicit = turbulence_parameters(5000.0, TurbulenceSettings(sigma=3.0))
    assert explicit.sigma_u == explicit.sigma_w == 3.0


def _run(settings, steps=400, dt=0.05, height=300.0):
    turb = Turbulence(settings)
    out = []
    for i in range(steps):
        turb.advance(i * dt, dt, V, height)
        out.append(turb.output(height, V))
    return np.array(out)


def test_same_seed_same_turbulence_different_seed_different():
    settings = TurbulenceSettings(intensity=1, seed=42)
    assert np.array_equal(_run(settings), _run(settings))
    assert not np.allclose(_run(settings), _run(TurbulenceSettings(intensity=1, seed=43)))


def test_direction_mirrors_the_lateral_disturbance():
    plus = _run(TurbulenceSettings(intensity=1, seed=7, direction=1))
    minus = _run(TurbulenceSettings(intensity=1, seed=7, direction=-1))
    lateral = [1, 3, 5]      # v_g, p_g, r_g
    symmetric = [0, 2, 4]    # u_g, w_g, q_g
    assert np.array_equal(minus[:, lateral], -plus[:, lateral])
    assert np.array_equal(minus[:, symmetric], plus[:, symmetric])
    assert np.abs(plus[:, 1]).max() > 0.1


def test_scale_factor_scales_every_component():
    full = _run(TurbulenceSettings(intensity=2, seed=3))
    half = _run(TurbulenceSettings(intensity=2, seed=3, scale=0.5))
    np.testing.assert_allclose(half, 0.5 * full, rtol=1e-12, atol=1e-15)


def _dryden_variance_from_rest(component: str, L: float, sigma: float, d: float) -> float:
    """Variance of a Dryden channel [(m/s)^2] a distance ``d`` [m] after its white noise (intensity pi)
    starts, from rest: pi times the integral of its squared impulse response (frozen field, V = 1)."""
    if component == "u":   # sigma sqrt(2L/pi) / (1 + L s)
        return sigma ** 2 * (1.0 - math.exp(-2.0 * d / L))
    # v, w: sigma sqrt(L/pi) (1 + sqrt(3) L s) / (1 + L s)^2, impulse response
    # sigma sqrt(L/pi) / L^2 (sqrt(3) L + (1 - sqrt(3)) x) exp(-x/L)
    def response(x: float) -> float:
        return sigma * math.sqrt(L / math.pi) / L ** 2 * (math.sqrt(3.0) * L + (1 - math.sqrt(3.0)) * x) \
            * math.exp(-x / L)
    return math.pi * quad(lambda x: response(x) ** 2, 0.0, d)[0]


def test_onset_time_starts_the_turbulence_from_rest():
    out = _run(TurbulenceSettings(intensity=2, seed=3, onset_time=10.0), steps=400, dt=0.05)
    assert np.all(out[:199] == 0.0)        # t < 10 s
    assert np.abs(out[250:, 0]).max() > 0  # after onset
    # from rest, the first sample after onset (one 5 m step) has the variance a Dryden filter
    # reaches in 5 m: about 0.2 sigma, not sigma (400 seeds: the standard deviations within 10 %)
    first = np.array([_run(TurbulenceSettings(intensity=2, seed=seed, onset_time=10.0), steps=201,
                           dt=0.05)[200, :3] for seed in range(400)])
    p = turbulence_parameters(300.0, TurbulenceSettings(intensity=2))
    for column, (component, L, sigma) in enumerate((("u", p.L_u, p.sigma_u), ("v", p.L_v, p.sigma_v),
                                                     ("w", p.L_w, p.sigma_w))):
        expected = math.sqrt(_dryden_variance_from_rest(component, L, sigma, V * 0.05))
        assert expected < 0.25 * sigma
        assert np.std(first[:, column]) == pytest.approx(expected, rel=0.10), component


def test_tiny_airspeed_is_guarded():
    turb = Turbulence(TurbulenceSettings(intensity=3, seed=1))
    for i in range(50):
        turb.advance(i * 0.1, 0.1, 0.0, 100.0)
    assert np.all(np.isfinite(turb.output(100.0, 0.0)))


@pytest.mark.parametrize("kwargs", [dict(scale=-0.1), dict(sigma=-1.0), dict(intensity=4),
                                    dict(direction=0), dict(model=3)])
def test_bad_turbulence_settings_are_rejected(kwargs):
    with pytest.raises(ValueError, match="turbulence"):
        TurbulenceSettings(**kwargs)


def test_fast_sample_path_equals_step_by_step_advance():
    settings = TurbulenceSettings(model=MODEL_VON_KARMAN, intensity=2, seed=21, direction=-1, scale=0.7)
    fast = Turbulence(settings).sample(300, 0.02, V, 400.0)
    slow = _run(settings, steps=300, dt=0.02, height=400.0)
    np.testing.assert_allclose(fast, slow, rtol=1e-9, atol=1e-12)


def _fixed_order_product(matrix: np.ndarray, vector: list[float]) -> list[float]:
    """matrix @ vector row by row, each row summed from j = 0 up (the turbulence's per-step order)."""
    rows = []
    for row in matrix.tolist():
        acc = 0.0
        for m, v in zip(row, vector, strict=True):
            acc += m * v
        rows.append(acc)
    return rows


def test_batched_noise_is_the_generator_stream_drawn_step_by_step():
    """advance draws its noise NOISE_BATCH steps at once; the state is the one of drawing every
    step's noise alone (x_k+1 = Phi x_k + S n_k, n_k = standard_normal(n), the products in the
    fixed order of the class docstring), to the last bit."""
    settings = TurbulenceSettings(model=MODEL_DRYDEN, intensity=2, seed=5)
    turbulence = Turbulence(settings)
    phi, S = turbulence._matrices(V * 0.01, turbulence._height_terms(300.0)[0])
    rng = np.random.Generator(np.random.PCG64(5))
    x = [0.0] * turbulence.state.shape[0]
    for k in range(2 * NOISE_BATCH + 3):
        turbulence.advance(k * 0.01, 0.01, V, 300.0)
        noise = rng.standard_normal(len(x)).tolist()
        x = [a + b for a, b in zip(_fixed_order_product(phi, x), _fixed_order_product(S, noise), strict=True)]
    assert turbulence.state.tolist() == x


def test_fixed_order_products_match_numpy_to_rounding():
    """The per-step loops are numpy's products up to the summation order (BLAS's is the CPU kernel's)."""
    settings = TurbulenceSettings(model=MODEL_VON_KARMAN, intensity=2, seed=3)
    turbulence = Turbulence(settings)
    phi, S = turbulence._matrices(V * 0.01, turbulence._height_terms(300.0)[0])
    rng = np.random.Generator(np.random.PCG64(3))
    x = np.zeros(turbulence.state.shape[0])
    for k in range(300):
        turbulence.advance(k * 0.01, 0.01, V, 300.0)
        x = phi @ x + S @ rng.standard_normal(x.shape[0])
    np.testing.assert_allclose(turbulence.state, x, rtol=1e-12, atol=1e-15)


def test_a_warm_shared_matrix_cache_gives_the_numbers_of_a_cold_one(monkeypatch):
    """The turbulences of a process share their discretisations (keyed by model, wingspan and the
    snapped distance and scale lengths); a run meeting them cached repeats a cold run to the last bit."""
    monkeypatch.setattr(turbulence_module, "_CACHES", {})
    settings = TurbulenceSettings(model=MODEL_DRYDEN, intensity=2, seed=8)
    path = [(70.0 + 15.0 * math.sin(0.01 * k), 400.0 + 80.0 * math.cos(0.013 * k)) for k in range(400)]

    def fly() -> list[tuple]:
        turbulence, rows = Turbulence(settings), []
        for k, (airspeed, height) in enumerate(path):
            turbulence.advance(k * 0.01, 0.01, airspeed, height)
            rows.append(turbulence.output(height, airspeed))
        return rows

    cold = fly()
    (discretisations, _systems), = turbulence_module._CACHES.values()
    assert len(discretisations) > 50  # the path crosses many grid cells
    assert fly() == cold
