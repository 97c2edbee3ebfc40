"""The aero hot path (float math, lookups kept for unchanged inputs) against slow evaluations.

The B-747 table groups, its per-side tables and the enhanced model's lookups are skipped when the
values located on their axes did not change since their last lookup. These tests check that the
kept values always equal a fresh lookup in the generic table engine (:meth:`Table.lookup`, new
pre-lookups), that the order of evaluation does not matter (a model that has seen other states
gives bit-identical outputs), and that the float-math axis transform equals eqs 3.15-3.20 as a
matrix product.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from upset.build import default_data_dir
from upset_aero.database import load_b747_tables
from upset_aero.model import VARIANTS, AeroModel
from upset_aero.state import AeroState
from upset_aero.tables import Axis, OutOfRange, Table
from upset_common.frames import body_to_stability_coefficients, body_to_stability_matrix
from upset_common.physics import RAD_PER_DEG

DATA_DIR = default_data_dir()
have_data = ((DATA_DIR / "b747" / "raw").is_dir()
             and (DATA_DIR / "gtm" / "T2_polynomial_aerodatabase.mat").is_file())
pytestmark = pytest.mark.skipif(not have_data, reason=f"B-747 or T2 source data not found under {DATA_DIR}")
R = math.radians


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    from upset_aero_build.bundle import prebuild

    return prebuild(DATA_DIR, tmp_path_factory.mktemp("fast_path"))[0]


def random_state(rng: np.random.Generator) -> AeroState:
    """A state anywhere in (and a little beyond) the data: stall, cruise, controls, spoilers."""
    V = rng.uniform(40.0, 260.0)
    spoilers = tuple(R(rng.uniform(0.0, 45.0)) if rng.random() < 0.3 else 0.0 for _ in range(12))
    return AeroState(
        alpha=R(rng.uniform(-10.0, 90.0)), beta=R(rng.uniform(-20.0, 20.0)), V_tas=V,
        p=rng.normal(0.0, 0.2), q=rng.normal(0.0, 0.1), r=rng.normal(0.0, 0.1),
        alpha_dot=rng.normal(0.0, 0.1), beta_dot=rng.normal(0.0, 0.05), rho=rng.uniform(0.3, 1.25),
        mach=V / 330.0, altitude=rng.uniform(0.0, 3000.0), nz=rng.uniform(0.0, 2.0),
        elevator=R(rng.uniform(-25.0, 17.0)), stabilizer=R(rng.uniform(-12.0, 3.0)),
        aileron_left_inboard=R(rng.uniform(-20.0, 20.0)), aileron_right_inboard=R(rng.uniform(-20.0, 20.0)),
        aileron_left_outboard=R(rng.uniform(-25.0, 15.0)), aileron_right_outboard=R(rng.uniform(-25.0, 15.0)),
        spoilers=spoilers, rudder=R(rng.uniform(-25.0, 25.0)),
        flaps=R(float(rng.choice([0.0, 10.0, 20.0, 30.0]))), gear=float(rng.choice([0.0, 1.0])))


def trajectory(rng: np.random.Generator, n: int) -> list[AeroState]:
    """Random states, then runs in which only alpha/speed change (flaps, gear, controls fixed):
    the case in which most lookups are kept."""
    states = [random_state(rng) for _ in range(n)]
    for base in states[:n // 4]:
        for k in range(4):
            states.append(replace(base, alpha=base.alpha + R(3.0 * k), V_tas=base.V_tas * (1.0 - 0.02 * k)))
    return states


def outputs(model: AeroModel, state: AeroState) -> tuple:
    res = model.evaluate(state)
    return (res.coefficients.tolist(), res.breakdown.tolist(), res.forces.tolist(), res.moments.tolist(),
            res.flags)


@pytest.mark.parametrize("variant", VARIANTS)
def test_outputs_do_not_depend_on_the_states_evaluated_before(folder, variant):
    """Kept lookups are never stale: evaluating the states in another order, with other states in
    between, gives bit-identical outputs."""
    rng = np.random.default_rng(11)
    states = trajectory(rng, 60)
    forward = AeroModel(variant, folder)
    first = [outputs(forward, st) for st in states]
    other = AeroModel(variant, folder)
    order = rng.permutation(len(states))
    for i in order:
        outputs(other, random_state(rng))          # disturb every kept lookup
        assert outputs(other, states[i]) == first[i], f"state {i}"
    for i, st in enumerate(states):                # and the same model again, same order
        assert outputs(forward, st) == first[i], f"state {i}, second pass"


def _raw_b747_tables(folder, policy):
    tables, _ = load_b747_tables(folder / "b747_d6_30643.npz")
    raw = {}
    for key, t in tables.items():
        pol = [policy if v in ("alpha_wing_deg", "beta_deg") else OutOfRange.HOLD for v in t.variables]
        raw[key] = (Table(key, [Axis(v, bp) for v, bp in zip(t.variables, t.breakpoints, strict=True)],
                          t.data[..., None], pol, (key,)), t.variables)
    return raw


@pytest.mark.parametrize("variant", ["original_hold", "original_extrapolate", "enhanced"])
def test_kept_b747_table_values_equal_fresh_lookups_of_the_source_tables(folder, variant):
    """After every evaluation of a trajectory, every B-747 table value in use (kept or looked up)
    equals a lookup of the table as digitised with the generic engine."""
    model = AeroModel(variant, folder)
    b747 = model.variant_model.b747
    raw = _raw_b747_tables(folder, b747.policy)
    rng = np.random.default_rng(5)
    checked = 0
    for st in trajectory(rng, 24):
        st = replace(st, alpha=min(st.alpha, R(22.0)))   # enhanced: inside the B-747 band
        model.evaluate(st)
        for key, value in b747.values.items():
            table, variables = raw[key]
            x = [b747.variables[b747._variable_of(key, v)] for v in variables]
            assert value == pytest.approx(float(table.lookup(*x)[0]), rel=1e-12, abs=1e-14), key
            checked += 1
    assert checked > 1000


@pytest.mark.parametrize("variant", ["enhanced", "roll"])
def test_kept_enhanced_lookups_equal_fresh_lookups(folder, variant):
    """Every enhanced-model lookup, kept or not, equals the generic engine at the values located
    on its axes (fresh pre-lookups), after each state of a trajectory."""
    model = AeroModel(variant, folder)
    enh = model.variant_model
    lookups = enh.lookups()
    assert len(lookups) >= 15
    rng = np.random.default_rng(9)
    for st in trajectory(rng, 24):
        model.evaluate(st)
        for lk in lookups:
            if not lk.used:               # not used yet
                continue
            got = lk()                    # kept, or looked up again if an axis moved since
            fresh = lk.table.lookup(*[pl.value for pl in lk.pls])
            np.testing.assert_allclose(got, fresh, rtol=1e-13, atol=1e-15, err_msg=lk.table.name)


def test_float_stability_transform_equals_the_matrix_of_eqs_3_15_to_3_20():
    rng = np.random.default_rng(3)
    for _ in range(200):
        alpha = rng.uniform(-math.pi, math.pi)
        body = rng.normal(0.0, 1.0, 6)
        expected = body_to_stability_matrix(alpha) @ body
        got = body_to_stability_coefficients(body.tolist(), math.cos(alpha), math.sin(alpha))
        np.testing.assert_allclose(got, expected, rtol=0.0, atol=1e-15)


@pytest.mark.parametrize("field", ["alpha", "q", "rho", "flaps", "gear", "spoilers"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_validate_names_a_non_finite_field(field, bad):
    st = AeroState(alpha=0.1, beta=0.0, V_tas=100.0)
    value = (0.0,) * 5 + (bad,) + (0.0,) * 6 if field == "spoilers" else bad
    with pytest.raises(ValueError, match="spoiler_6" if field == "spoilers" else field):
        replace(st, **{field: value}).validate()


def test_validate_accepts_huge_finite_values_whose_sum_overflows():
    AeroState(alpha=0.1, beta=0.0, V_tas=100.0, nz=1e308, altitude=1e308).validate()


def corner_sum(table: Table, pls) -> list[float]:
    """The multilinear value of each output written out: the corner weights of Table._cell_weights,
    each output summed over its corners left to right in float math (the order KeptLookup keeps)."""
    cell, weights = table._cell_weights(pls)
    corners = table._corners[cell].tolist()
    out = []
    for j in range(table.n_outputs):
        acc = 0.0
        for w, row in zip(weights, corners, strict=True):
            acc += w * row[j]
        out.append(acc)
    return out


@pytest.mark.parametrize("ndim", [1, 2, 3, 4])
@pytest.mark.parametrize("n_out", [1, 5])
def test_kept_lookup_equals_the_corner_sum_bit_for_bit(ndim, n_out):
    """Table.kept_lookup (the hot-path lookup of the B-747 groups and enhanced tables) returns
    the corner sum written out bit for bit, inside, outside (hold and extrapolate) and after unchanged
    inputs, and a fresh list after a change. ``table(*pls)`` (numpy's dot product, whose summation
    order is the BLAS kernel's) agrees to rounding: 1e-14 of the largest corner value."""
    from upset_aero.tables import PreLookup

    rng = np.random.default_rng(100 * ndim + n_out)
    axes = [Axis(f"x{k}", np.cumsum(rng.uniform(0.5, 2.0, size=3 + k))) for k in range(ndim)]
    data = rng.normal(size=tuple(len(a) for a in axes) + (n_out,))
    for policy in (OutOfRange.HOLD, OutOfRange.EXTRAPOLATE, [OutOfRange.EXTRAPOLATE, OutOfRange.HOLD,
                                                              OutOfRange.CLIP_FLAG, OutOfRange.HOLD][:ndim]):
        table = Table("t", axes, data, policy, [f"c{i}" for i in range(n_out)])
        pls = [PreLookup(a) for a in axes]
        kept = table.kept_lookup(pls)
        previous = None
        for _ in range(200):
            for pl, a in zip(pls, axes, strict=True):
                if rng.random() < 0.7:   # some axes keep their value
                    pl.locate(float(rng.uniform(a.lower - 1.0, a.upper + 1.0)))
            got = kept()
            if ndim <= 3:
                assert got == corner_sum(table, pls)
            np.testing.assert_allclose(got, table(*pls), rtol=0.0, atol=1e-14 * 10 * np.abs(data).max())
            assert kept() is got                       # unchanged inputs: the kept list
            if previous is not None and got != previous:
                assert got is not previous
            previous = got


def test_locate_finds_the_interval_of_bisect_wherever_it_was_before():
    """PreLookup.locate keeps the interval located last when the value is still in it and searches
    otherwise: index, fraction and the outside bits are those of a bisection (the last breakpoint at
    or below the value, clipped to the end intervals), for values stepping slowly, jumping, on
    breakpoints and outside on either side."""
    from bisect import bisect_right

    from upset_aero.tables import PreLookup

    rng = np.random.default_rng(7)
    axis = Axis("x", np.cumsum(rng.uniform(0.5, 2.0, size=9)))
    bp = axis.breakpoints.tolist()
    walked = PreLookup(axis)
    values = (list(np.linspace(axis.lower - 2, axis.upper + 2, 301)) + bp + bp[::-1]
              + list(rng.uniform(axis.lower - 3, axis.upper + 3, size=300)))
    for x in values:
        i = min(max(bisect_right(bp, x) - 1, 0), len(bp) - 2)
        walked.locate(x)
        assert (walked.index, walked.fraction, walked.below, walked.above) == (
            i, (x - bp[i]) / (bp[i + 1] - bp[i]), x < bp[0], x > bp[-1]), x


def test_all_zero_spoilers_give_exactly_zero_spoiler_drag_and_roll(folder):
    """The B-747 spoiler drag and rolling moment skip their sums when every panel is at 0: the
    sums written out (graphs 3.0-12, 3.0-14, 5.0-17 and the flight-spoiler peer value) are 0.0."""
    from upset_aero.b747_build_up import FLIGHT_SPOILER_CD_FULL, GROUP_SHARE, SINGLE_PANELS, SPOILER_MAX_DEG

    model = AeroModel("original_hold", folder)
    b747 = model.variant_model.b747
    rng = np.random.default_rng(3)
    for _ in range(50):
        st = replace(random_state(rng), spoilers=(0.0,) * 12)
        model.evaluate(st)
        v, alpha_w = b747.values, st.alpha / RAD_PER_DEG + b747.alpha_offset_deg
        sp = [s / RAD_PER_DEG for s in st.spoilers]
        fd_kb = v["FD"] * v["KBge"]
        drag = ((v["dCDsp#0"] + v["dCDsp#1"] * (alpha_w - 4.0)) * (sp[5] + sp[6]) / 40.0 * (1.0 + fd_kb)
                + 0.05 * fd_kb * sum(sp) / 540.0
                + FLIGHT_SPOILER_CD_FULL * sum(min(max(sp[i], 0.0), SPOILER_MAX_DEG[i]) / SPOILER_MAX_DEG[i]
                                               for i in (0, 1, 2, 3, 4, 7, 8, 9, 10, 11)) / 10)
        roll = sum((-1.0 if n <= 5 else 1.0)
                   * (v["dClsp1"] if n in SINGLE_PANELS else GROUP_SHARE * v["dClsp2"]) * sp[n - 1] / 45.0
                   for n in (1, 2, 3, 4, 5, 8, 9, 10, 11, 12))
        assert drag == 0.0 and roll == 0.0
        assert model.result.breakdown[6][1] == 0.0 and model.result.breakdown[6][3] == 0.0


def test_t2_zero_sideslip_rows_equal_a_full_evaluation_at_zero_sideslip(folder):
    """T2Model.zero_sideslip_rows (the enhanced controls' sideslip effect, sharing the last call's
    weights) equals evaluate_t2 at beta 0 bit for bit in every static and control row."""
    from upset_aero.database import AeroDatabase
    from upset_aero.t2_build_up import T2Model, T2SurfaceMap, map_b747_surfaces

    mapping = T2SurfaceMap(aileron_inboard_weight=0.7, aileron_outboard_weight=0.3)
    shared, full = (T2Model(AeroDatabase.load(folder, "t2"), mapping=mapping) for _ in range(2))
    rng = np.random.default_rng(21)
    for st in trajectory(rng, 40):
        shared.evaluate(st)
        got = shared.zero_sideslip_rows()
        want, _ = full.evaluate_t2(st.alpha, 0.0, st.V_tas, st.p, st.q, st.r, map_b747_surfaces(st, mapping))
        assert np.isnan(got[1]).all()
        rows = [0, 2, 3, 4, 5, 6, 7, 8, 9]
        assert got[rows].tolist() == want[rows].tolist()


def test_t2_term_sums_of_numpy_equal_the_element_loop_bit_for_bit(folder, monkeypatch):
    """The pure-Python T2 term sums (numpy operations, t2_build_up._sum_terms_numpy) give the bits
    of the element loop that the compiled module runs (_sum_terms, here run uncompiled), in every
    term row of random states and at zero sideslip."""
    from upset_aero import t2_build_up
    from upset_aero.database import AeroDatabase

    models = {flag: t2_build_up.T2Model(AeroDatabase.load(folder, "t2")) for flag in (True, False)}
    rng = np.random.default_rng(5)
    for st in trajectory(rng, 40):
        rows = {}
        for flag, model in models.items():
            monkeypatch.setattr(t2_build_up, "COMPILED", flag)
            full = model.evaluate(st)[0].tolist()
            rows[flag] = (full, model.zero_sideslip_rows()[[0, *range(2, 10)]].tolist())
        assert rows[True] == rows[False]


def b747_regime_states(rng: np.random.Generator, n: int) -> list[AeroState]:
    """Random states with alpha below the blend band and |beta| below 5 deg (FF = fb = 1), rates,
    deflections and alpha inside the T2 dynamic data (from alpha 0: below it the T2 rotary data
    end, which the full evaluation flags and the shortcut, not using them, does not)."""
    return [replace(st, alpha=R(rng.uniform(0.0, 15.0)), beta=R(rng.uniform(-5.0, 5.0)),
                    p=0.1 * st.p, q=0.1 * st.q, r=0.1 * st.r)
            for st in (random_state(rng) for _ in range(n))]


@pytest.mark.parametrize("variant", ["enhanced", "roll"])
def test_b747_regime_shortcut_equals_the_full_blend(folder, variant):
    """Below the band at small sideslip the enhanced model evaluates only the B-747 build-up and
    the T2 basic lateral curves; its coefficients, breakdown, forces, moments and flags equal the
    full evaluation of every term (whose T2 parts are multiplied by zero there), to the rounding
    of the T2 basic lookup."""
    kwargs = {"aero_asym": 1} if variant == "roll" else {}
    short, full = AeroModel(variant, folder, **kwargs), AeroModel(variant, folder, **kwargs)
    full.variant_model.b747_regime_shortcut = False
    rng = np.random.default_rng(17)
    for i, st in enumerate(b747_regime_states(rng, 300)):
        got, want = outputs(short, st), outputs(full, st)
        assert short.variant_model.last_weights == (1.0, 1.0)
        for g, w in zip(got[:4], want[:4], strict=True):
            np.testing.assert_allclose(g, w, rtol=1e-13, atol=1e-16, err_msg=f"state {i}")
        assert got[4] == want[4], f"state {i}: flags"


def test_b747_regime_skips_the_full_t2_build_up(folder, monkeypatch):
    """The shortcut is taken: in the B-747 regime the full T2 build-up is never called."""
    model = AeroModel("enhanced", folder)
    t2 = model.variant_model.t2

    def no_full_build_up(*args, **kwargs):
        raise AssertionError("full T2 build-up called in the B-747 regime")

    monkeypatch.setattr(t2, "evaluate_flat", no_full_build_up)
    for st in b747_regime_states(np.random.default_rng(2), 20):
        model.evaluate(st)
    with pytest.raises(AssertionError, match="full T2"):
        model.evaluate(replace(st, alpha=R(20.0)))             # inside the band it is needed


def test_b747_regime_flags_a_rate_beyond_the_damping_shapes_only(folder):
    """In the B-747 regime the RATE bit means a rate beyond the T2 forced-oscillation shapes that
    extend the B-747 damping; the T2 rotary data, which have no weight there and start at alpha 0,
    are not flagged at small negative alpha."""
    from upset_aero.state import OutOfDatabase

    model = AeroModel("enhanced", folder)
    level = AeroState(alpha=R(-2.0), beta=0.0, V_tas=120.0, p=0.0, q=0.0, r=0.0, alpha_dot=0.0,
                      beta_dot=0.0, rho=1.1, mach=0.36, altitude=1000.0, nz=1.0, elevator=0.0,
                      stabilizer=0.0, aileron_left_inboard=0.0, aileron_left_outboard=0.0,
                      aileron_right_inboard=0.0, aileron_right_outboard=0.0, spoilers=(0.0,) * 12,
                      rudder=0.0, flaps=0.0, gear=0.0)
    assert not model.evaluate(level).flags & OutOfDatabase.RATE
    for alpha in (-2.0, 5.0, 20.0):                  # p_hat 0.5, the shapes end at 0.107
        assert model.evaluate(replace(level, alpha=R(alpha), p=2.0, V_tas=60.0)).flags & OutOfDatabase.RATE


def test_b747_slow_groups_follow_a_changed_cg_flaps_or_spoilers(folder):
    """The B-747 groups on flaps, CG and spoilers only are looked up again when one of those
    changes: a model whose CG is moved after use, then fed states with other flaps and spoilers,
    equals fresh models."""
    from upset_aero.b747_build_up import B747Original

    path = folder / "b747_d6_30643.npz"
    used = B747Original(path, cg_frac_mac=0.25)
    rng = np.random.default_rng(17)
    states = trajectory(rng, 12)
    for st in states:
        used.build_up(st)
    used.cg_frac_mac = 0.4
    fresh = B747Original(path, cg_frac_mac=0.4)
    for st in states[-1:] + states + [replace(st, flaps=R(20.0), spoilers=(R(5.0),) * 12) for st in states]:
        assert used.build_up(st) == fresh.build_up(st)
