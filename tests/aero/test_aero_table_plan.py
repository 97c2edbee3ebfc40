"""Flat evaluation plan of the table engine (upset_aero.tables.TablePlan) against scipy and Table."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from upset_aero.tables import Axis, OutOfRange, PreLookup, Table, TableError, TablePlan


def _grid(rng: np.random.Generator, ndim: int, name: str) -> list[Axis]:
    return [Axis(f"{name}{k}", np.sort(rng.choice(np.linspace(-10.0, 10.0, 401), int(rng.integers(2, 9)),
                                                  replace=False))) for k in range(ndim)]


def _plan_of(rng: np.random.Generator, policy: OutOfRange):
    """Three tables (1-3 axes, 1-4 outputs) on three variables, outputs in scattered slots."""
    plan = TablePlan(("a", "b", "c"), 20)
    tables = []
    free = list(rng.permutation(20))
    for ndim, n_out in ((1, 2), (2, 4), (3, 1)):
        axes = _grid(rng, ndim, f"t{ndim}_")
        table = Table(f"t{ndim}", axes, rng.normal(size=tuple(len(a) for a in axes) + (n_out,)), policy,
                      [f"o{j}" for j in range(n_out)])
        slots = [int(free.pop()) for _ in range(n_out)]
        variables = list(rng.permutation(3)[:ndim])
        plan.add_group(table, variables, slots, phase=ndim - 1 if ndim < 3 else 0)
        tables.append((table, variables, slots))
    plan.finish()
    return plan, tables


@pytest.mark.parametrize("policy", [OutOfRange.HOLD, OutOfRange.EXTRAPOLATE])
def test_plan_outputs_equal_scipy_and_the_table_lookup_bit_for_bit(policy):
    """Every slot holds the multilinear interpolant (scipy's RegularGridInterpolator, with linear
    extrapolation or the input clipped to the breakpoints) and equals, bit for bit, the corner sums
    of Table.kept_lookup at fresh pre-lookups (the same weights, summed corner by corner)."""
    rng = np.random.default_rng(3)
    plan, tables = _plan_of(rng, policy)
    for point in rng.uniform(-13.0, 13.0, size=(60, 3)):
        for k in range(3):
            plan.variables[k] = float(point[k])
        for phase in range(plan.n_phases):
            plan.run(phase)
        for table, variables, slots in tables:
            x = [float(point[v]) for v in variables]
            got = np.array([plan.values[s] for s in slots])
            fresh = [PreLookup(a) for a in table.axes]
            for pl, xk in zip(fresh, x, strict=True):
                pl.locate(xk)
            assert got.tolist() == table.kept_lookup(fresh)(), table.name
            lo, hi = [a.lower for a in table.axes], [a.upper for a in table.axes]
            at = np.array(x) if policy == OutOfRange.EXTRAPOLATE else np.clip(x, lo, hi)
            ref = RegularGridInterpolator([a.breakpoints for a in table.axes], table.data, method="linear",
                                          bounds_error=False, fill_value=None)(at[None])[0]
            assert np.allclose(got, ref, rtol=1e-12, atol=1e-12), table.name


def test_plan_keeps_a_table_whose_located_values_did_not_change():
    """A table is looked up again only when a variable on its axes changed (its slots are kept)."""
    rng = np.random.default_rng(8)
    plan, tables = _plan_of(rng, OutOfRange.HOLD)
    for phase in range(plan.n_phases):
        plan.run(phase)
    table, variables, slots = tables[0]                  # 1-D table on one variable
    other = next(k for k in range(3) if k not in variables)
    plan.values[slots[0]] = 123.0                        # marks the slot: kept if not looked up
    plan.variables[other] = 4.321
    for phase in range(plan.n_phases):
        plan.run(phase)
    assert plan.values[slots[0]] == 123.0
    plan.variables[variables[0]] = 1.234
    plan.run(0)
    assert plan.values[slots[0]] == table.lookup(1.234)[0]


def test_plan_errors_name_the_table_or_axis():
    plan = TablePlan(("alpha",), 2)
    axis = Axis("alpha", np.array([0.0, 1.0, 2.0]))
    one = Table("one", [axis], np.zeros((3, 1)), OutOfRange.HOLD, ["c"])
    with pytest.raises(TableError, match="table 'one': value slot 5"):
        plan.add_group(one, [0], [5], 0)
    with pytest.raises(TableError, match="table 'one': variable slot 3"):
        plan.add_group(one, [3], [0], 0)
    four = Table("four", [axis] * 4, np.zeros((3, 3, 3, 3, 1)), OutOfRange.HOLD, ["c"])
    with pytest.raises(TableError, match="table 'four': a plan takes 1-3 axes"):
        plan.add_group(four, [0, 0, 0, 0], [0], 0)
    plan.add_group(one, [0], [1], 0)
    plan.finish()
    plan.variables[0] = math.nan
    with pytest.raises(TableError, match="axis 'alpha .alpha.': cannot locate NaN"):
        plan.run(0)
