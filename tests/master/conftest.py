"""Fixtures of the master tests: small pythonfmu test units built once per session."""

from __future__ import annotations

from pathlib import Path

import pytest
from master_test_units import ALL_UNITS, build_test_unit

from master.ssp import Component, Connection, System


@pytest.fixture(scope="session")
def test_fmus(tmp_path_factory) -> dict[str, Path]:
    """name -> FMU path for every unit of ``master_test_units`` (built with upset.build)."""
    root = tmp_path_factory.mktemp("master_units")
    return {name: build_test_unit(name, root, root / "build") for name in ALL_UNITS}


@pytest.fixture()
def chain(test_fmus) -> System:
    """src (tsource) -> gain (tgain) -> lag (tlag)."""
    system = System("chain")
    for name, unit in (("src", "tsource"), ("gain", "tgain"), ("lag", "tlag")):
        system.add_component(Component(name, str(test_fmus[unit])))
    system.connections += [Connection("src", "y", "gain", "u"), Connection("gain", "y", "lag", "u")]
    return system


@pytest.fixture()
def failing(test_fmus) -> System:
    """src (tsource) -> bad (tfail, which fails at t = 0.5 s)."""
    system = System("failing")
    system.add_component(Component("src", str(test_fmus["tsource"])))
    system.add_component(Component("bad", str(test_fmus["tfail"])))
    system.connections.append(Connection("src", "y", "bad", "u"))
    return system


@pytest.fixture(scope="session")
def c_lag_fmu(tmp_path_factory) -> Path:
    """The first-order lag compiled from C (not pythonfmu), names u_in / x_out."""
    from c_lag_fmu import build_c_lag

    return build_c_lag(tmp_path_factory.mktemp("c_fmu"))


@pytest.fixture(scope="session")
def c_vendor_fmu(tmp_path_factory) -> Path:
    """The vendor-like FMI 2.0 FMU compiled from C: every variable type, asks to stop, logs with varargs."""
    from c_vendor_fmu import build_c_vendor

    return build_c_vendor(tmp_path_factory.mktemp("c_vendor"))


@pytest.fixture()
def vendor_pair(c_vendor_fmu) -> System:
    """a -> b, both CVendor: every output type of a drives an input of b (Enumeration also an Integer)."""
    system = System("vendor_pair")
    for name in ("a", "b"):
        system.add_component(Component(name, str(c_vendor_fmu)))
    system.connections += [Connection("a", "x", "b", "u"), Connection("a", "flag", "b", "b_in"),
                           Connection("a", "mode", "b", "mode_in"), Connection("a", "mode", "b", "k_in"),
                           Connection("a", "s_out", "b", "s_in")]
    return system


@pytest.fixture(scope="session")
def c_fmi3_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("c_fmi3")


@pytest.fixture(scope="session")
def c_fmi3_fmu(c_fmi3_dir) -> Path:
    """The FMI 3.0 co-simulation FMU compiled from C (Float64, Int32, Boolean, String)."""
    from c_fmi3_fmu import build_c_fmi3

    return build_c_fmi3(c_fmi3_dir)
