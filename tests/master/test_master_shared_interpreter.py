"""Modules in the shared ``sys.modules``: those another host's removed copy of a pythonfmu FMU left, and
the host's own copies of the modules an FMU bundles."""

from __future__ import annotations

import sys
import types

from master.instances import bundled_module_names, forget_removed_modules, own_bundled_modules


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


def test_an_instantiation_hides_the_hosts_copies_of_the_bundled_modules_then_puts_them_back(
        tmp_path, monkeypatch):
    resources = tmp_path / "resources"
    (resources / "demo_core").mkdir(parents=True)
    (resources / "slavemodule.txt").write_text("demo_unit_fmu")
    (resources / "demo_unit_fmu.py").write_text("")
    (resources / "demo_core" / "__init__.py").write_text("")
    (resources / "pythonfmu").mkdir()
    (resources / "pythonfmu" / "__init__.py").write_text("")   # the shared runtime: never hidden
    (resources / "demo_fast.cpython-311-x86_64-linux-gnu.so").write_text("")
    assert bundled_module_names(str(tmp_path)) == {"demo_core", "demo_fast", "demo_unit_fmu"}
    host = {name: _module(name, str(tmp_path / "src" / f"{name}.py"))
            for name in ("demo_core", "demo_core.tables", "demo_fast", "demo_other")}
    own = _module("demo_core.own", str(resources / "demo_core" / "own.py"))
    for name, module in {**host, "demo_core.own": own}.items():
        monkeypatch.setitem(sys.modules, name, module)
    with own_bundled_modules(str(tmp_path)) as hidden:
        assert sorted(hidden) == ["demo_core", "demo_core.tables", "demo_fast"]
        assert "demo_core" not in sys.modules and sys.modules["demo_core.own"] is own
        assert sys.modules["demo_other"] is host["demo_other"]   # not bundled: untouched
        sys.modules["demo_core"] = _module("demo_core", str(resources / "demo_core" / "__init__.py"))
    assert all(sys.modules[name] is module for name, module in host.items())   # the host's again
    with own_bundled_modules(str(tmp_path / "not_pythonfmu")) as hidden:
        assert hidden == {}
