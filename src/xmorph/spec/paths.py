"""Where specs are found: a path, or a name looked up on the spec search path.

Search order for a name such as ``go2``: each directory in ``$XMORPH_SPEC_PATH`` (``os.pathsep``
separated), then ``./specs``, then the specs shipped with xmorph. A directory on the path holds
``robots/<name>.yaml``, ``tasks/<name>.yaml`` (and later ``recipes``).
"""

from __future__ import annotations

import os
from pathlib import Path

from xmorph.errors import SpecError, closest

SHIPPED_SPECS = Path(__file__).resolve().parents[3] / "specs"


def spec_dirs() -> list[Path]:
    """The spec search path, in order, existing directories only."""
    dirs = [Path(p) for p in os.environ.get("XMORPH_SPEC_PATH", "").split(os.pathsep) if p]
    dirs += [Path.cwd() / "specs", SHIPPED_SPECS]
    seen, out = set(), []
    for d in dirs:
        r = d.resolve()
        if r.is_dir() and r not in seen:
            seen.add(r)
            out.append(r)
    return out


def available(kind: str) -> list[str]:
    """Names of the specs of ``kind`` ('robots' or 'tasks') on the search path."""
    names = {p.stem for d in spec_dirs() for p in (d / kind).glob("*.yaml")}
    return sorted(names)


def find_spec(kind: str, name_or_path: str | Path, referrer: str = "", key: str = "") -> Path:
    """Resolve a spec name or a path to an existing YAML file.

    Args:
        kind: 'robots' or 'tasks'.
        name_or_path: ``go2``, ``specs/robots/go2.yaml`` or a path relative to ``referrer``'s folder.
        referrer, key: the file and key that named it, for the error message.
    """
    text = str(name_or_path)
    candidates = [Path(text)]
    if referrer:
        candidates.append(Path(referrer).parent / text)
    if text.endswith((".yaml", ".yml")) or "/" in text:
        for c in candidates:
            if c.is_file():
                return c.resolve()
    else:
        for d in spec_dirs():
            path = d / kind / f"{text}.yaml"
            if path.is_file():
                return path
    raise SpecError(referrer or text, key, f"no {kind[:-1]} spec {text!r}", closest(text, available(kind)))
