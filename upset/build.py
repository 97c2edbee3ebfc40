"""Pack every unit in ``fmus/`` into ``build/fmus/<Unit>.fmu`` with pythonfmu.

A unit folder ``fmus/<unit>/`` holds

* ``upset_<unit>_fmu.py``: the facade script (one ``UnitSlave`` subclass);
* ``upset_<unit>/``: the plain-Python core package;
* optionally ``documentation/``: copied into the FMU's documentation folder;
* optionally a ``prebuild(data_dir, build_dir) -> list[Path]`` function in
  ``upset_<unit>_build/bundle.py`` (offline code beside the core, not bundled;
  or ``upset_<unit>/bundle.py``) that writes derived data (e.g. aero tables) and
  returns files or folders to bundle as resources;
* optionally ``upset_<unit>_build/compile_core.py``: the compile step, either a tuple
  ``HOT_MODULES`` of module names of the core (compiled by this module's Cython step) or
  ``compile_unavailable() -> str | None`` and ``compile_staged(package_dir, build_temp) ->
  list[Path]``. After staging
  (imports already renamed) it compiles the staged core's hot modules into extension modules
  beside their ``.py`` files, which stay in the FMU as the fallback. Where it cannot run (no
  compiler, no Cython; or ``UPSET_COMPILE=0``) the FMU carries the pure-Python core.
  ``build/fmus/cores.json`` records per unit which core the build made.

The shared package ``fmus/common/upset_common`` is staged into each FMU under a name made from
its contents, ``upset_common_<digest>`` (:func:`common_package_name`), and every import of it is
rewritten. The FMUs of one build carry the same bytes under the same name, so the one Python
interpreter pythonfmu runs them in imports the package once for all of them (one copy of its code
in the processor's caches); another version (another build, a pure-Python copy, a third-party
package named ``upset_common``) has another name and never shares a module with it. Its hot
modules (:data:`COMMON_HOT_MODULES`, the facade base's get_real / set_real / do_step) import their
siblings relatively, so they are compiled once per source version (cached in
:func:`compile_cache_dir`) and the extension modules are copied into every unit's staged copy,
beside the ``.py`` files (the fallback).

Compiling is the default wherever Cython, setuptools, a C compiler and the Python headers are
present (the ``compile`` extra); ``UPSET_COMPILE=0`` opts out.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.machinery
import importlib.util
import json
import os
import re
import shlex
import shutil
import sys
import sysconfig
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from upset.paths import DATA_DIR_ENV, DEFAULT_BUILD_DIR, FMUS_ROOT, PROJECT_ROOT, default_data_dir

COMMON_PACKAGE = FMUS_ROOT / "common" / "upset_common"
#: Environment variable: "0" builds pure-Python cores even where the core could be compiled.
COMPILE_ENV = "UPSET_COMPILE"
#: Environment variable: the folder of compiled common modules (default: the user's cache folder).
COMPILE_CACHE_ENV = "UPSET_COMPILE_CACHE"
#: Modules of the shared package compiled into every FMU (pure-Python mode: the .py stays beside):
#: the facade base's get_real / set_real / do_step and the axis transforms and quaternions.
COMMON_HOT_MODULES = ("facade", "frames")
#: Linker arguments of every compiled module: no debug symbols (they made each FMU some 4 MB larger).
LINK_ARGS = ("-s",)
#: C compiler arguments of every compiled module: no fused multiply-add (GCC fuses ``a * b + c``
#: by default where the target has FMA, e.g. aarch64, which changes the last bit of a result), so
#: the compiled modules round every operation as the Python source does.
COMPILE_ARGS = ("-ffp-contract=off",)
#: Hex digits of the content digest in the bundled name of the shared package.
COMMON_DIGEST_DIGITS = 12
#: The shared package's name: in the source tree, or bundled in an FMU (:func:`common_package_name`).
COMMON_NAME = re.compile(rf"upset_common(?:_[0-9a-f]{{{COMMON_DIGEST_DIGITS}}})?")
#: The core a build made, per unit (``build/fmus/cores.json``).
COMPILED, PURE_PYTHON = "compiled", "pure-Python"
__all__ = ["COMMON_HOT_MODULES", "COMMON_NAME", "COMPILED", "COMPILE_CACHE_ENV", "COMPILE_ENV",
           "DATA_DIR_ENV", "DEFAULT_BUILD_DIR", "FMUS_ROOT", "PROJECT_ROOT", "PURE_PYTHON", "BuildError",
           "UnitSource", "build_all", "build_unit", "built_common", "built_core", "common_package_name",
           "compile_cache_dir", "compile_unavailable", "compiled_common_modules", "default_data_dir",
           "fmu_path"]


class BuildError(RuntimeError):
    """An FMU could not be built; the message names the unit and the cause."""


@dataclass(frozen=True)
class UnitSource:
    """Where a unit's sources are."""

    name: str
    folder: Path

    @property
    def script(self) -> Path:
        return self.folder / f"upset_{self.name}_fmu.py"

    @property
    def core(self) -> Path:
        return self.folder / f"upset_{self.name}"

    @property
    def documentation(self) -> Path:
        return self.folder / "documentation"


def discover_units(fmus_root: Path = FMUS_ROOT) -> list[UnitSource]:
    """Every folder of ``fmus/`` that has a facade script, sorted by name."""
    units = []
    for folder in sorted(p for p in fmus_root.iterdir() if p.is_dir()):
        unit = UnitSource(folder.name, folder)
        if unit.script.exists():
            units.append(unit)
    return units


def _source_files(unit: UnitSource) -> list[Path]:
    files = [unit.script]
    for root in (unit.core, COMMON_PACKAGE, unit.documentation):
        if root.exists():
            files += sorted(p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts)
    return files


def source_digest(unit: UnitSource, extra: list[Path]) -> str:
    """sha256 over the unit's sources, the shared package and its bundled data (and the compiler
    and linker arguments its compiled modules are built with)."""
    digest = hashlib.sha256(" ".join(COMPILE_ARGS + LINK_ARGS).encode())
    paths = _source_files(unit)
    for item in extra:
        paths += [item] if item.is_file() else sorted(p for p in item.rglob("*") if p.is_file())
    for path in paths:
        digest.update(str(path.relative_to(path.anchor)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _rewrite_common_imports(folder: Path, private_name: str) -> None:
    pattern = re.compile(r"\bupset_common\b")
    for path in folder.rglob("*.py"):
        text = path.read_text()
        if "upset_common" in text:
            path.write_text(pattern.sub(private_name, text))


def common_package_name(compiled_modules: list[Path]) -> str:
    """``upset_common_<digest>``: the shared package's bundled name, a sha256 over its source
    files and the compiled modules copied beside them (the same for every FMU of one build)."""
    digest = hashlib.sha256()
    files = sorted(p for p in COMMON_PACKAGE.rglob("*") if p.is_file() and "__pycache__" not in p.parts)
    for path in files:
        digest.update(str(path.relative_to(COMMON_PACKAGE)).encode())
        digest.update(path.read_bytes())
    for path in compiled_modules:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return f"{COMMON_PACKAGE.name}_{digest.hexdigest()[:COMMON_DIGEST_DIGITS]}"


def _stage(unit: UnitSource, stage_dir: Path, private_common: str) -> tuple[Path, list[Path]]:
    if stage_dir.exists():
        shutil.rmtree(stage_dir)
    stage_dir.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    script = stage_dir / unit.script.name
    shutil.copy2(unit.script, script)
    staged = [stage_dir / unit.core.name, stage_dir / private_common]
    shutil.copytree(unit.core, staged[0], ignore=ignore)
    shutil.copytree(COMMON_PACKAGE, staged[1], ignore=ignore)
    _rewrite_common_imports(stage_dir, private_common)
    return script, staged


def compile_cache_dir() -> Path:
    """Where compiled common modules are kept: ``$UPSET_COMPILE_CACHE``, else
    ``$XDG_CACHE_HOME/upset-sim/compiled`` (``~/.cache/upset-sim/compiled``)."""
    if os.environ.get(COMPILE_CACHE_ENV):
        return Path(os.environ[COMPILE_CACHE_ENV])
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "upset-sim" / "compiled"


def compile_unavailable() -> str | None:
    """Why nothing is compiled here (opted out, no Cython, no C compiler, no Python headers), or None."""
    if os.environ.get(COMPILE_ENV, "1") == "0":
        return f"{COMPILE_ENV}=0"
    for module, extra in (("Cython", "cython"), ("setuptools", "setuptools")):
        if importlib.util.find_spec(module) is None:
            return f"{extra} is not installed (the 'compile' extra)"
    compiler = shlex.split(sysconfig.get_config_var("CC") or "cc")[0]
    if shutil.which(compiler) is None:
        return f"no C compiler '{compiler}' on PATH"
    headers = Path(sysconfig.get_paths()["include"]) / "Python.h"
    if not headers.is_file():
        return f"no Python headers ({headers})"
    return None


def compiled_common_modules() -> list[Path]:
    """The extension modules of :data:`COMMON_HOT_MODULES` for this Python, compiled once per
    source version into :func:`compile_cache_dir` (empty where :func:`compile_unavailable`)."""
    if compile_unavailable() is not None:
        return []
    import Cython

    digest = hashlib.sha256(f"{Cython.__version__}:{sysconfig.get_config_var('SOABI')}:"
                            f"{' '.join(LINK_ARGS)}:{' '.join(COMPILE_ARGS)}".encode())
    for module in COMMON_HOT_MODULES:
        digest.update((COMMON_PACKAGE / f"{module}.py").read_bytes())
        declarations = COMMON_PACKAGE / f"{module}.pxd"   # Cython's augmenting declarations, if any
        digest.update(declarations.read_bytes() if declarations.is_file() else b"")
    folder = compile_cache_dir() / digest.hexdigest()[:24]
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    wanted = [folder / COMMON_PACKAGE.name / f"{module}{suffix}" for module in COMMON_HOT_MODULES]
    if all(path.is_file() for path in wanted):
        return wanted
    scratch = folder.with_name(f".{folder.name}.{os.getpid()}")
    shutil.rmtree(scratch, ignore_errors=True)
    package = scratch / COMMON_PACKAGE.name
    shutil.copytree(COMMON_PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    try:
        _cython_compile(package, COMMON_HOT_MODULES, scratch / "temp")
    except Exception as exc:  # the compiler's and Cython's errors come in many types; name the package
        shutil.rmtree(scratch, ignore_errors=True)
        raise BuildError(f"compiling the shared package {COMMON_PACKAGE.name} failed "
                         f"(set {COMPILE_ENV}=0 for pure-Python FMUs): {exc}") from exc
    folder.mkdir(parents=True, exist_ok=True)
    (folder / COMMON_PACKAGE.name).mkdir(exist_ok=True)
    for path in wanted:
        os.replace(package / path.name, path)   # atomic: parallel builds never see half a file
    shutil.rmtree(scratch, ignore_errors=True)
    return wanted


@contextlib.contextmanager
def _compiler_output_kept() -> Iterator[Path]:
    """The C compiler's output (warnings) goes to a temporary file, not the terminal; the file is
    yielded so that a failure can show its end."""
    with tempfile.TemporaryDirectory(prefix="upset_cc_") as scratch:
        path = Path(scratch) / "compiler.log"
        sys.stdout.flush()
        sys.stderr.flush()
        saved = os.dup(1), os.dup(2)
        with path.open("wb") as log:
            os.dup2(log.fileno(), 1)
            os.dup2(log.fileno(), 2)
            try:
                yield path
            finally:
                sys.stdout.flush()
                sys.stderr.flush()
                os.dup2(saved[0], 1)
                os.dup2(saved[1], 2)
                os.close(saved[0])
                os.close(saved[1])


def _cython_compile(package_dir: Path, modules: tuple[str, ...], build_temp: Path) -> None:
    """Compile ``package_dir/<module>.py`` into an extension module beside it (Cython, pure mode)."""
    from Cython.Build import cythonize
    from setuptools import Distribution, Extension
    from setuptools.command.build_ext import build_ext

    jobs = os.cpu_count() or 1   # Cython's translation and the C compiler: one module per core at once
    extensions = [Extension(f"{package_dir.name}.{m}", [str(package_dir / f"{m}.py")],
                            extra_compile_args=list(COMPILE_ARGS), extra_link_args=list(LINK_ARGS))
                  for m in modules]
    compiled = cythonize(extensions, language_level=3, quiet=True, build_dir=str(build_temp / "c"),
                         nthreads=jobs if jobs > 1 else 0)
    command = build_ext(Distribution({"ext_modules": compiled}))
    command.build_lib = str(package_dir.parent)
    command.build_temp = str(build_temp / "obj")
    command.parallel = jobs
    command.ensure_finalized()
    with _compiler_output_kept() as output:
        try:
            command.run()
        except Exception as exc:
            raise RuntimeError(f"{exc}\n{output.read_text(errors='replace')[-4000:]}") from exc


def _build_hook(unit: UnitSource, name: str) -> Path | None:
    """The unit's offline module ``name``: in ``upset_<unit>_build/``, else in the core package."""
    for hook in (unit.folder / f"upset_{unit.name}_build" / f"{name}.py", unit.core / f"{name}.py"):
        if hook.exists():
            return hook
    return None


def _run_hook(unit: UnitSource, hook: Path, function: str, *args):
    """Call ``function(*args)`` of the hook module with the unit's sources importable
    (``function`` "getattr": the module's attribute ``args[0]``, None if it has none)."""
    spec = importlib.util.spec_from_file_location(f"_{hook.stem}_{unit.name}", hook)
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(unit.folder))
    sys.path.insert(0, str(COMMON_PACKAGE.parent))
    try:
        spec.loader.exec_module(module)
        if function == "getattr":
            return getattr(module, args[0], None)
        return getattr(module, function)(*args)
    finally:
        sys.path.remove(str(unit.folder))
        sys.path.remove(str(COMMON_PACKAGE.parent))


def _prebuild(unit: UnitSource, data_dir: Path | None, build_dir: Path) -> list[Path]:
    hook = _build_hook(unit, "bundle")
    if hook is None:
        return []
    try:
        return [Path(p) for p in _run_hook(unit, hook, "prebuild", data_dir, build_dir)]
    except BuildError:
        raise
    except Exception as exc:  # the unit's importers raise whatever their parsers raise: name the file
        source = _data_file_of(exc, data_dir)
        where = f"source data file {source}" if source else f"its source data in {data_dir}"
        raise BuildError(f"unit '{unit.name}': cannot import {where}: {type(exc).__name__}: {exc}") from None


def _compile_blocker(unit: UnitSource, hook: Path | None) -> str | None:
    """Why this build gives the unit a pure-Python core, or None when it compiles the core."""
    if hook is None:
        return "no compile step for this unit"
    if os.environ.get(COMPILE_ENV, "1") == "0":
        return f"{COMPILE_ENV}=0"
    if _run_hook(unit, hook, "getattr", "compile_unavailable") is None:
        return compile_unavailable()
    return _run_hook(unit, hook, "compile_unavailable")


def _compile(unit: UnitSource, hook: Path, staged_core: Path, build_temp: Path) -> list[Path]:
    """The unit's compile step: its hook's ``compile_staged``, or, for a hook that only names its
    ``HOT_MODULES``, those modules of the staged core compiled by :func:`_cython_compile`."""
    try:
        if _run_hook(unit, hook, "getattr", "compile_staged") is not None:
            return [Path(p) for p in _run_hook(unit, hook, "compile_staged", staged_core, build_temp)]
        modules = tuple(_run_hook(unit, hook, "getattr", "HOT_MODULES"))
        _cython_compile(staged_core, modules, build_temp)
        suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
        return [staged_core / f"{module}{suffix}" for module in modules]
    except Exception as exc:  # the compiler's and Cython's errors come in many types; name the unit
        raise BuildError(f"unit '{unit.name}': compiling {staged_core.name} failed "
                         f"(set {COMPILE_ENV}=0 for a pure-Python core): {exc}") from exc


def _record_core(build_dir: Path, unit: UnitSource, core: str, detail: str, common: str) -> None:
    """Write which core (and which shared package) the unit's FMU carries into
    ``build/fmus/cores.json``."""
    path = build_dir / "fmus" / "cores.json"
    cores = json.loads(path.read_text()) if path.exists() else {}
    cores[unit.name] = {"core": core, "detail": detail, "common": common}
    path.write_text(json.dumps(cores, indent=2, sort_keys=True))


def built_core(unit_name: str, build_dir: Path = DEFAULT_BUILD_DIR) -> dict[str, str]:
    """``{"core": "compiled" | "pure-Python", "detail": ...}`` of the unit's last build."""
    path = build_dir / "fmus" / "cores.json"
    cores = json.loads(path.read_text()) if path.exists() else {}
    entry = cores.get(unit_name, {"core": PURE_PYTHON, "detail": "not recorded"})
    return {"core": entry["core"], "detail": entry["detail"]}


def built_common(unit_name: str, build_dir: Path = DEFAULT_BUILD_DIR) -> str:
    """Which shared package the unit's last build bundled: ``"compiled facade"`` or
    ``"pure-Python common: <why>"``."""
    path = build_dir / "fmus" / "cores.json"
    cores = json.loads(path.read_text()) if path.exists() else {}
    return cores.get(unit_name, {}).get("common", "not recorded")


def _data_file_of(exc: BaseException, data_dir: Path | None) -> Path | None:
    """The source data file an import failed on: the exception's own file name, else the innermost
    frame's local variable naming a file (existing or missing) under ``data_dir``."""
    filename = getattr(exc, "filename", None)
    if filename:
        return Path(filename)
    if data_dir is None:
        return None
    root = Path(data_dir).resolve()
    tb, frames = exc.__traceback__, []
    while tb is not None:
        frames.append(tb.tb_frame)
        tb = tb.tb_next
    for frame in reversed(frames):
        for value in frame.f_locals.values():
            if isinstance(value, str | Path) and len(str(value)) < 4096:
                path = Path(value)
                try:
                    if path.is_absolute() and not path.is_dir() and path.resolve().is_relative_to(root):
                        return path
                except (OSError, ValueError):
                    continue
    return None


def fmu_path(unit: UnitSource, build_dir: Path = DEFAULT_BUILD_DIR) -> Path:
    """Where the unit's FMU is written: ``build/fmus/<ClassName>.fmu``."""
    return build_dir / "fmus" / f"{unit.name.capitalize()}.fmu"


def build_unit(unit: UnitSource, build_dir: Path = DEFAULT_BUILD_DIR,
               data_dir: Path | None = None, force: bool = False) -> Path:
    """Build one unit's FMU; skip when its sources and data have not changed."""
    from pythonfmu.builder import FmuBuilder

    extra = _prebuild(unit, data_dir or default_data_dir(), build_dir)
    compile_hook = _build_hook(unit, "compile_core")
    blocker = _compile_blocker(unit, compile_hook)
    common_modules = compiled_common_modules()
    digest = source_digest(unit, extra + ([compile_hook] if compile_hook else []))
    common_name = common_package_name(common_modules)
    digest += f":{PURE_PYTHON if blocker else COMPILED}:{common_name}"
    target = fmu_path(unit, build_dir)
    stamp = build_dir / "fmus" / f".{unit.name}.sha256"
    if not force and target.exists() and stamp.exists() and stamp.read_text() == digest:
        return target
    script, staged = _stage(unit, build_dir / "stage" / unit.name, common_name)
    for module in common_modules:
        shutil.copy2(module, staged[1] / module.name)
    common = (f"{COMPILED} {', '.join(COMMON_HOT_MODULES)}" if common_modules
              else f"{PURE_PYTHON} common: {compile_unavailable()}")
    target.parent.mkdir(parents=True, exist_ok=True)
    if blocker is None:
        modules = _compile(unit, compile_hook, staged[0], build_dir / "stage" / f"{unit.name}.compile")
        core = (COMPILED, f"{len(modules)} extension modules, {sysconfig.get_config_var('SOABI')} only, "
                ".py fallback beside them")
    else:
        core = (PURE_PYTHON, blocker)
    documentation = unit.documentation if unit.documentation.exists() else None
    try:
        built = FmuBuilder.build_FMU(script, dest=target, project_files=staged + extra,
                                     documentation_folder=documentation)
    except Exception as exc:  # pythonfmu raises bare exceptions; name the unit
        raise BuildError(f"unit '{unit.name}': FMU build failed: {exc}") from exc
    finally:
        sys.modules.pop(script.stem, None)
    drop_untested_binaries(Path(built))
    problems = validation_problems(Path(built))
    if problems:
        raise BuildError(f"unit '{unit.name}': {Path(built).name} fails fmpy validation: "
                         + "; ".join(problems))
    _record_core(build_dir, unit, *core, common)
    stamp.write_text(digest)
    return Path(built)


#: Platforms whose pythonfmu binary ships in the FMU: the ones the test suite runs the FMUs on.
TESTED_PLATFORMS = ("linux64",)


def drop_untested_binaries(fmu: Path) -> None:
    """Rewrite the FMU without the ``binaries/<platform>/`` folders of untested platforms
    (pythonfmu adds win64 next to linux64)."""
    import zipfile

    with zipfile.ZipFile(fmu) as source:
        kept = [info for info in source.infolist()
                if not (info.filename.startswith("binaries/")
                        and info.filename.split("/")[1] not in TESTED_PLATFORMS)]
        if len(kept) == len(source.infolist()):
            return
        contents = [(info, source.read(info)) for info in kept]
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as target:
        for info, data in contents:
            target.writestr(info, data)


def validation_problems(fmu: Path) -> list[str]:
    """fmpy's validation of an FMU (modelDescription against the schema and its rules)."""
    from fmpy.validation import validate_fmu

    return [str(p) for p in validate_fmu(str(fmu))]


def build_all(build_dir: Path = DEFAULT_BUILD_DIR, data_dir: Path | None = None,
              force: bool = False, only: list[str] | None = None) -> dict[str, Path]:
    """Build every unit (or those named in ``only``); returns unit name -> FMU path."""
    built = {}
    for unit in discover_units():
        if only and unit.name not in only:
            continue
        built[unit.name] = build_unit(unit, build_dir, data_dir, force)
    manifest = build_dir / "fmus" / "manifest.json"
    manifest.write_text(json.dumps({k: str(v) for k, v in built.items()}, indent=2))
    return built
