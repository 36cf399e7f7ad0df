"""YAML reading with errors that name the file, the line and the key."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import yaml

from xmorph.errors import SpecError


def read_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping from ``path``; malformed YAML or a non-mapping is a :class:`SpecError`."""
    path = Path(path)
    if not path.is_file():
        raise SpecError(str(path), "", "file not found", "give the path of an existing .yaml file")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise SpecError(str(path), "", f"malformed YAML ({where}{problem})",
                        "fix the syntax (indentation, a missing ':' or an unclosed bracket)") from None
    if not isinstance(data, dict):
        raise SpecError(str(path), "", f"expected a mapping at the top level, got {type(data).__name__}",
                        "write 'key: value' lines")
    return data


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file and a rename, so no half-written file is left."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class Fields:
    """Typed access to one YAML mapping; every problem becomes a :class:`SpecError` naming ``file`` and key.

    Args:
        data: the mapping.
        file: the file it came from.
        prefix: dotted key of this mapping inside the file (``""`` at the top level).
        allowed: the keys this mapping may hold; anything else is an error listing them.
    """

    def __init__(self, data: Any, file: str | Path, prefix: str, allowed: tuple[str, ...]):
        self.file, self.prefix = str(file), prefix
        if not isinstance(data, dict):
            raise SpecError(self.file, prefix, f"expected a mapping, got {data!r}", f"valid keys: {', '.join(allowed)}")
        unknown = [k for k in data if k not in allowed]
        if unknown:
            from xmorph.errors import closest

            raise SpecError(self.file, self.key(str(unknown[0])), "unknown key", closest(str(unknown[0]), list(allowed)))
        self.data = data

    def key(self, name: str) -> str:
        return f"{self.prefix}.{name}" if self.prefix else name

    def error(self, name: str, problem: str, fix: str = "") -> SpecError:
        return SpecError(self.file, self.key(name), problem, fix)

    def has(self, name: str) -> bool:
        return name in self.data

    def get(self, name: str, kind: type | tuple[type, ...], default: Any = ..., fix: str = "") -> Any:
        """Value of ``name`` checked to be of ``kind``; missing without a default is an error."""
        if name not in self.data:
            if default is ...:
                raise self.error(name, "missing required key", fix)
            return default
        value = self.data[name]
        kinds = kind if isinstance(kind, tuple) else (kind,)
        if float in kinds and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds):
            names = " or ".join(k.__name__ for k in kinds)
            raise self.error(name, f"expected {names}, got {value!r}", fix)
        return value

    def number(self, name: str, default: Any = ..., positive: bool = False) -> float:
        value = self.get(name, (float, int), default)
        if value is None:
            return value
        value = float(value)
        if value != value or value in (float("inf"), float("-inf")):
            raise self.error(name, f"got {value}", "give a finite number")
        if positive and value <= 0:
            raise self.error(name, f"must be > 0, got {value}", "give a positive number")
        return value

    def names(self, name: str, default: Any = ...) -> list[str]:
        """A list of strings (a single string is accepted as a one-item list)."""
        value = self.get(name, (list, str), default)
        if isinstance(value, str):
            value = [value]
        bad = [v for v in value if not isinstance(v, str)]
        if bad:
            raise self.error(name, f"expected names (strings), got {bad[0]!r}", "quote the name")
        return list(value)
