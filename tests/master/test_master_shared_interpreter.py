"""Modules that another host's removed copy of a pythonfmu FMU left in the shared ``sys.modules``."""

from __future__ import annotations

import sys
import types

from master.instances import forget_removed_modules


def _module(name: str, file: str) -> types.ModuleType:
    module = types.ModuleType(name)
    module.__file__ = file
    return module


def test_modules_of_a_removed_copy_are_forgotten_and_others_kept(tmp_path, monkeypatch):
    ours = tmp_path / "ours"
    (ours / "resources").mkdir(parents=True)
    (ours / "resources" / "slavemodule.txt").write_text("demo_unit_fmu\n")
    (ours / "resources" / "demo_unit_fmu.py").write_text("")
    removed = tmp_path / "removed" / "resources"  # never created: a folder another host deleted
    kept_file = ours / "resources" / "demo_unit_fmu.py"
    for name, file in (("demo_unit_fmu", removed / "demo_unit_fmu.py"),
                       ("demo_core", removed / "demo_core" / "__init__.py"), ("demo_other", kept_file)):
        monkeypatch.setitem(sys.modules, name, _module(name, str(file)))
    assert sorted(forget_removed_modules(str(ours))) == ["demo_core", "demo_unit_fmu"]
    assert "demo_unit_fmu" not in sys.modules and "demo_core" not in sys.modules
    assert sys.modules["demo_other"].__file__ == str(kept_file)


def test_a_slave_module_whose_file_exists_is_kept(tmp_path, monkeypatch):
    (tmp_path / "resources").mkdir()
    (tmp_path / "resources" / "slavemodule.txt").write_text("demo_unit_fmu")
    source = tmp_path / "src" / "demo_unit_fmu.py"
    source.parent.mkdir()
    source.write_text("")
    monkeypatch.setitem(sys.modules, "demo_unit_fmu", _module("demo_unit_fmu", str(source)))
    assert forget_removed_modules(str(tmp_path)) == []
    assert "demo_unit_fmu" in sys.modules
    assert forget_removed_modules(str(tmp_path / "not_pythonfmu")) == []  # no slavemodule.txt
