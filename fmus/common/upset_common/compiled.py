"""Which modules of a package run compiled, and the fallback to their ``.py`` source.

``upset build`` may put Cython extension modules (``<module>.<platform tag>.so``) beside the
``.py`` files of a bundled package (this package's ``facade``; a unit's hot core modules). Python's
own import prefers an extension module but fails when it does not load (a corrupted file, a
missing library); :func:`install_fallback` adds a finder that then loads the ``.py`` beside it
instead and records why. An extension module built for another Python version is not even looked
at (its tag does not match), so the ``.py`` runs.

This module stays pure Python (it is what decides between the two).
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys
from pathlib import Path
from types import ModuleType

#: module name -> the error that kept its extension module from loading
FALLBACK_ERRORS: dict[str, str] = {}


class _ExtensionOrSourceLoader(importlib.abc.Loader):
    """Load the extension module; if it does not load, execute the ``.py`` source beside it."""

    def __init__(self, fullname: str, extension: str, source: str) -> None:
        self.extension = importlib.machinery.ExtensionFileLoader(fullname, extension)
        self.source = importlib.machinery.SourceFileLoader(fullname, source)
        self.use_source = False

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType | None:
        try:
            return self.extension.create_module(spec)
        except ImportError as error:
            FALLBACK_ERRORS[spec.name] = f"{Path(self.extension.path).name}: {error}"
            self.use_source = True
            return None

    def exec_module(self, module: ModuleType) -> None:
        if self.use_source:
            module.__file__ = module.__spec__.origin = self.source.path
            module.__cached__ = None
            self.source.exec_module(module)
        else:
            self.extension.exec_module(module)


class _FallbackFinder(importlib.abc.MetaPathFinder):
    """For the submodules of one package: an extension module with a ``.py`` beside it."""

    def __init__(self, package: str) -> None:
        self.prefix = package + "."

    def find_spec(self, fullname: str, path, target=None) -> importlib.machinery.ModuleSpec | None:
        if not fullname.startswith(self.prefix) or path is None:
            return None
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        if spec is None or not isinstance(spec.loader, importlib.machinery.ExtensionFileLoader):
            return spec
        source = Path(spec.origin).parent / (fullname.rpartition(".")[2] + ".py")
        if not source.is_file():
            return spec
        loader = _ExtensionOrSourceLoader(fullname, spec.origin, str(source))
        return importlib.machinery.ModuleSpec(fullname, loader, origin=spec.origin)


def install_fallback(package: str) -> None:
    """Put the fallback finder for ``package``'s submodules first on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _FallbackFinder) and f.prefix == package + "." for f in sys.meta_path):
        sys.meta_path.insert(0, _FallbackFinder(package))


def is_compiled(module: ModuleType) -> bool:
    """True when ``module`` was loaded from an extension module."""
    origin = getattr(module, "__file__", None) or ""
    return origin.endswith(tuple(importlib.machinery.EXTENSION_SUFFIXES))


def core_report(package: str) -> str:
    """One line for the log: "compiled core" or "pure-Python core", and which modules and why.

    Looks at the package's submodules imported so far (import the package's modules first)."""
    prefix = package + "."
    loaded = sys.modules
    modules = [(name, loaded[name]) for name in sorted(n for n in list(loaded) if n.startswith(prefix))
               if loaded[name] is not None]
    compiled = [name.rpartition(".")[2] for name, mod in modules if is_compiled(mod)]
    source = [name.rpartition(".")[2] for name, mod in modules if not is_compiled(mod)]
    failed = "; ".join(f"{name}: {why}" for name, why in sorted(FALLBACK_ERRORS.items())
                       if name.startswith(prefix))
    if not compiled:
        line = f"{package}: pure-Python core"
    else:
        tag = importlib.machinery.EXTENSION_SUFFIXES[0]
        line = f"{package}: compiled core (extension modules {', '.join(compiled)}; {tag})"
        if source:
            line += f"; pure Python: {', '.join(source)}"
    return line + (f"; extension modules that did not load, their .py used: {failed}" if failed else "")
