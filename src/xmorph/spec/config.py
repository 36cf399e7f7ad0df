"""Stage configs from YAML: a mapping applied onto a (nested) dataclass, checked key by key.

Every stage keeps its settings in dataclasses whose defaults are the paper's tables; a recipe section
overrides some of them. :func:`apply_mapping` is the one place that turns a mapping into such a
dataclass: an unknown key is an error listing the valid ones, a value of the wrong type is an error
showing the default, nested dataclass fields take nested mappings.
"""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

from xmorph.errors import SpecError, closest

T = TypeVar("T")


def apply_mapping(obj: T, values: Any, file: str, prefix: str) -> T:
    """A copy of dataclass instance ``obj`` with ``values`` (a mapping, possibly nested) applied.

    Args:
        obj: the defaults (a dataclass instance).
        values: the YAML mapping (``None`` means no change).
        file, prefix: where the mapping came from, for error messages (``prefix`` is its dotted key).
    """
    if values is None:
        return obj
    names = [f.name for f in dataclasses.fields(obj)]
    if not isinstance(values, dict):
        raise SpecError(file, prefix, f"expected a mapping, got {values!r}", f"valid keys: {', '.join(names)}")
    changes = {}
    for key, value in values.items():
        where = f"{prefix}.{key}" if prefix else str(key)
        if key not in names:
            raise SpecError(file, where, "unknown key", closest(str(key), names))
        default = getattr(obj, key)
        if dataclasses.is_dataclass(default):
            changes[key] = apply_mapping(default, value, file, where)
        else:
            changes[key] = checked_value(value, default, file, where)
    return dataclasses.replace(obj, **changes)


def checked_value(value: Any, default: Any, file: str, where: str) -> Any:
    """``value`` converted to the type of ``default`` where that is lossless (int → float, list → tuple)."""
    if default is None:
        return value
    kind = type(default)
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if kind is tuple and isinstance(value, list):
        return tuple(value)
    if isinstance(value, bool) != (kind is bool) or not isinstance(value, kind):
        raise SpecError(file, where, f"expected {kind.__name__}, got {value!r}", f"e.g. {where.split('.')[-1]}: {default!r}")
    return value


def to_mapping(obj: Any) -> dict[str, Any]:
    """Plain-data form of a config dataclass (for checkpoints and run records)."""
    return dataclasses.asdict(obj)
