"""Modules in the shared ``sys.modules``: those another host's removed copy of a pythonfmu FMU left, and
the host's own copies of the modules an FMU bundles."""

from __future__ import annotations

import os
import sys
import types

from master.instances import (
    bundled_module_names,
    forget_removed_modules,
    identical_copy_loaded,
    own_bundled_modules,
)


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


def test_the_bundled_names_follow_the_resources_listing(tmp_path):
    resources = tmp_path / "resources"
    resources.mkdir()
    (resources / "slavemodule.txt").write_text("demo_unit_fmu")
    (resources / "demo_unit_fmu.py").write_text("")
    assert bundled_module_names(str(tmp_path)) == {"demo_unit_fmu"}
    (resources / "demo_late.py").write_text("")                 # a new entry changes the listing
    os.utime(resources, ns=(0, resources.stat().st_mtime_ns + 1_000_000))
    assert bundled_module_names(str(tmp_path)) == {"demo_unit_fmu", "demo_late"}
    assert bundled_module_names(str(tmp_path / "missing")) == set()


def test_an_instantiation_whose_modules_are_its_own_hides_nothing(tmp_path, monkeypatch):
    resources = tmp_path / "resources"
    (resources / "demo_core").mkdir(parents=True)
    (resources / "slavemodule.txt").write_text("demo_unit_fmu")
    (resources / "demo_unit_fmu.py").write_text("")
    (resources / "demo_core" / "__init__.py").write_text("")
    own = {"demo_core": _module("demo_core", str(resources / "demo_core" / "__init__.py")),
           "demo_core.tables": _module("demo_core.tables", str(resources / "demo_core" / "tables.py")),
           "demo_unit_fmu": _module("demo_unit_fmu", str(resources / "demo_unit_fmu.py"))}
    for name, module in own.items():
        monkeypatch.setitem(sys.modules, name, module)
    with own_bundled_modules(str(tmp_path)) as hidden:
        assert hidden == {}
        assert all(sys.modules[name] is module for name, module in own.items())


def _package(folder, name: str, text: str):
    """A package ``name`` with one module under ``folder`` (an FMU's resources); its __init__ path."""
    (folder / name).mkdir(parents=True)
    (folder / name / "helper.py").write_text(text)
    init = folder / name / "__init__.py"
    init.write_text("")
    return init


def test_a_copy_with_byte_identical_files_is_shared_and_a_changed_or_removed_one_is_not(tmp_path,
                                                                                      monkeypatch):
    first, second = tmp_path / "first" / "resources", tmp_path / "second" / "resources"
    loaded = _package(first, "demo_shared", "def scale(x):\n    return 10.0 * x\n")
    _package(second, "demo_shared", "def scale(x):\n    return 10.0 * x\n")
    (second / "demo_shared" / "__pycache__").mkdir()    # bytecode caches do not count
    (second / "demo_shared" / "__pycache__" / "helper.cpython-311.pyc").write_bytes(b"other")
    package = _module("demo_shared", str(loaded))
    package.__path__ = [str(loaded.parent)]
    monkeypatch.setitem(sys.modules, "demo_shared", package)
    assert identical_copy_loaded("demo_shared", second)
    with own_bundled_modules(str(second.parent)) as hidden:     # no slavemodule.txt: nothing bundled
        assert hidden == {}
    (second / "demo_shared" / "helper.py").write_text("def scale(x):\n    return 100.0 * x\n")
    assert not identical_copy_loaded("demo_shared", second)
    (second / "demo_shared" / "helper.py").write_text("def scale(x):\n    return 10.0 * x\n")
    assert identical_copy_loaded("demo_shared", second)
    (first / "demo_shared" / "helper.py").unlink()              # the first FMU's folder going away
    assert not identical_copy_loaded("demo_shared", second)
    assert not identical_copy_loaded("demo_shared", first)      # its own copy: nothing to share


def test_an_instantiation_keeps_a_byte_identical_copy_and_hides_a_different_one(tmp_path, monkeypatch):
    first, second = tmp_path / "first" / "resources", tmp_path / "second" / "resources"
    (second / "slavemodule.txt").parent.mkdir(parents=True)
    (second / "slavemodule.txt").write_text("demo_unit_fmu")
    loaded_same = _package(first, "demo_same", "A = 1\n")
    _package(second, "demo_same", "A = 1\n")
    loaded_other = _package(first, "demo_other_pkg", "A = 1\n")
    _package(second, "demo_other_pkg", "A = 2\n")
    for name, init in (("demo_same", loaded_same), ("demo_other_pkg", loaded_other)):
        package = _module(name, str(init))
        package.__path__ = [str(init.parent)]
        monkeypatch.setitem(sys.modules, name, package)
        monkeypatch.setitem(sys.modules, f"{name}.helper", _module(f"{name}.helper",
                                                                   str(init.parent / "helper.py")))
    with own_bundled_modules(str(second.parent)) as hidden:
        assert sorted(hidden) == ["demo_other_pkg", "demo_other_pkg.helper"]
        assert "demo_same" in sys.modules and "demo_other_pkg" not in sys.modules
    assert "demo_other_pkg" in sys.modules
