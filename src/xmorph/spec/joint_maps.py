"""Joint-keyed values in YAML: a mapping from joint names or regular expressions to numbers.

Example (mjlab style)::

    kp: {".*_hip_joint": 20.0, ".*_thigh_joint": 20.0, FL_calf_joint: 25.0}

An exact name wins over a pattern; a joint matched by two patterns, a pattern that matches no joint
and (when ``required``) a joint matched by nothing are errors.
"""

from __future__ import annotations

import re

import numpy as np

from xmorph.errors import SpecError, closest


def resolve_joint_map(value, joint_names: list[str], file: str, key: str, required: bool = True,
                      default: float | None = None) -> np.ndarray:
    """Turn a number or a {name|regex: number} mapping into an array in ``joint_names`` order ([n], float64)."""
    n = len(joint_names)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return np.full(n, float(value))
    if not isinstance(value, dict):
        raise SpecError(file, key, f"expected a number or a mapping joint-name/regex → number, got {value!r}",
                        "e.g. {'.*_hip_joint': 20.0}")
    out = np.full(n, np.nan)
    source: dict[str, str] = {}
    for pattern, number in value.items():
        pattern = str(pattern)
        if isinstance(number, bool) or not isinstance(number, (int, float)) or not np.isfinite(number):
            raise SpecError(file, f"{key}.{pattern}", f"expected a finite number, got {number!r}", "give a number")
        if pattern in joint_names:
            hits = [joint_names.index(pattern)]
        else:
            try:
                regex = re.compile(pattern)
            except re.error as exc:
                raise SpecError(file, f"{key}.{pattern}", f"bad regular expression ({exc})",
                                "use a joint name or a valid regex") from None
            hits = [i for i, name in enumerate(joint_names) if regex.fullmatch(name)]
        if not hits:
            raise SpecError(file, f"{key}.{pattern}", "matches no joint", closest(pattern, joint_names))
        for i in hits:
            exact_here = pattern == joint_names[i]
            if joint_names[i] in source and not exact_here:
                if source[joint_names[i]] == joint_names[i]:
                    continue  # an exact name given elsewhere wins over a pattern
                raise SpecError(file, f"{key}.{pattern}",
                                f"joint {joint_names[i]!r} is also matched by {source[joint_names[i]]!r}",
                                "make the patterns disjoint")
            out[i] = float(number)
            source[joint_names[i]] = pattern
    missing = [joint_names[i] for i in range(n) if np.isnan(out[i])]
    if missing:
        if default is not None:
            out[np.isnan(out)] = default
        elif required:
            raise SpecError(file, key, f"no value for joints {missing}", "add them or a pattern such as '.*'")
    return out
