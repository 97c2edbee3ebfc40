"""When the build can compile the aero core (upset_aero_build.compile_core.compile_unavailable)."""

from __future__ import annotations

import importlib.util
import sysconfig

import pytest

from upset_aero_build import compile_core


def test_missing_cython_is_named(monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "Cython" else real(name, *a))
    assert compile_core.compile_unavailable() == "cython is not installed (the 'compile' extra)"


def test_missing_compiler_is_named(monkeypatch):
    real = sysconfig.get_config_var
    monkeypatch.setattr(sysconfig, "get_config_var",
                        lambda name: "no-such-cc -pthread" if name == "CC" else real(name))
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: object())
    assert compile_core.compile_unavailable() == "no C compiler 'no-such-cc' on PATH"


def test_missing_module_to_compile_is_named(tmp_path):
    pytest.importorskip("Cython")
    (tmp_path / "upset_aero").mkdir()
    with pytest.raises(FileNotFoundError, match=r"upset_aero: no module \['tables'\]"):
        compile_core.compile_modules(tmp_path / "upset_aero", ("tables",), tmp_path / "temp")
