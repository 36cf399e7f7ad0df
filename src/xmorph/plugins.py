"""User code plugged into xmorph without editing it: tracker terms, retargeter losses, motion formats.

A plugin is a Python file (``my_terms.py``) or an importable module (``my_pkg.terms``). Importing it
registers what it defines in xmorph's registries: ``xmorph.track.terms.reward`` / ``observation`` /
``termination``, ``xmorph.retarget.losses.retarget_loss``, ``xmorph.motion.formats.register_importer`` /
``register_exporter``. Plugins come from

* a recipe's ``plugins:`` list (files relative to that recipe), imported when the recipe is loaded,
  before its stage sections are validated (so ``xmorph spec check`` and ``xmorph run`` see them);
* ``$XMORPH_PLUGINS`` (``os.pathsep``-separated files or modules), imported by the CLI before it
  builds its commands (so format choices list plugin formats).

A plugin is imported once per process. Every loaded plugin is added to ``$XMORPH_PLUGINS``, so worker
processes started with ``spawn`` (TorchRL's multi-process collectors) load it again with
:func:`load_env_plugins`.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import sys
import traceback
from pathlib import Path
from types import ModuleType

from xmorph.errors import SpecError

ENV = "XMORPH_PLUGINS"
_LOADED: dict[str, ModuleType] = {}


def _is_file(entry: str) -> bool:
    return entry.endswith(".py") or "/" in entry or os.sep in entry


def load_plugin(entry: str, base: str | Path | None = None, file: str = f"${ENV}", key: str = "plugins") -> ModuleType:
    """Import one plugin (a ``.py`` path, relative to ``base``, or a module name); returns the module.

    ``file``/``key`` name where the entry came from, for the error raised when the file is missing or
    its import fails (:class:`~xmorph.errors.SpecError`, with the exception and the failing line)."""
    if not isinstance(entry, str) or not entry.strip():
        raise SpecError(file, key, f"expected a plugin file or module name, got {entry!r}",
                        "e.g. plugins: [my_terms.py, my_package.terms]")
    if _is_file(entry):
        path = Path(entry).expanduser()
        path = (Path(base) / path if base is not None and not path.is_absolute() else path).resolve()
        ident = str(path)
        if ident in _LOADED:
            return _LOADED[ident]
        if not path.is_file():
            raise SpecError(file, key, f"plugin file {path} does not exist",
                            "plugin paths are relative to the recipe that lists them")
        name = f"xmorph_plugin_{path.stem}_{hashlib.sha1(ident.encode()).hexdigest()[:8]}"
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        try:
            spec.loader.exec_module(module)
        except Exception as exc:
            del sys.modules[name]
            raise SpecError(file, key, f"plugin {path} failed to import: {_describe(exc, path)}",
                            f"fix the plugin (run 'python {path}' to see the whole traceback)") from exc
    else:
        ident = entry
        if ident in _LOADED:
            return _LOADED[ident]
        try:
            module = importlib.import_module(entry)
        except Exception as exc:
            raise SpecError(file, key, f"plugin module {entry!r} failed to import: {type(exc).__name__}: {exc}",
                            "install it or put its folder on PYTHONPATH, or list a .py file instead") from exc
    _LOADED[ident] = module
    _remember(ident)
    return module


def load_plugins(entries, base: str | Path | None = None, file: str = f"${ENV}", key: str = "plugins") -> list[ModuleType]:
    """Import every entry of a ``plugins:`` list (see :func:`load_plugin`)."""
    if entries is None:
        return []
    if not isinstance(entries, (list, tuple)):
        raise SpecError(file, key, f"expected a list of plugin files or modules, got {entries!r}",
                        "e.g. plugins: [my_terms.py]")
    return [load_plugin(e, base, file, f"{key}[{i}]") for i, e in enumerate(entries)]


def load_env_plugins() -> list[ModuleType]:
    """Import the plugins named in ``$XMORPH_PLUGINS`` (relative files: from the current directory)."""
    return load_plugins([e for e in os.environ.get(ENV, "").split(os.pathsep) if e], Path.cwd())


def loaded() -> list[str]:
    """The plugins imported so far (absolute file paths or module names), in import order."""
    return list(_LOADED)


def _remember(ident: str) -> None:
    entries = [e for e in os.environ.get(ENV, "").split(os.pathsep) if e]
    resolved = {str((Path.cwd() / e).resolve()) if _is_file(e) else e for e in entries}
    if ident not in resolved:
        os.environ[ENV] = os.pathsep.join([*entries, ident])


def _describe(exc: Exception, path: Path) -> str:
    """``Type: message (file:line)`` of the innermost frame of ``exc`` inside the plugin file."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if Path(f.filename).resolve() == path]
    line = exc.lineno if isinstance(exc, SyntaxError) else frames[-1].lineno if frames else None
    where = f" (line {line})" if line else ""
    return f"{type(exc).__name__}: {exc}{where}"
