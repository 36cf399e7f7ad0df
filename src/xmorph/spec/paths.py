"""Where specs are found: a path, or a name looked up on the spec search path.

Search order for a name such as ``go2``: each directory in ``$XMORPH_SPEC_PATH`` (``os.pathsep``
separated), then ``./specs``, then the specs shipped with xmorph. A directory on the path holds
``robots/<name>.yaml``, ``tasks/<name>.yaml`` and ``recipes/<name>.yaml``. Recipes are also found in ``./recipes`` and in the
recipes shipped with xmorph (the repository's top-level ``recipes/``).
"""

from __future__ import annotations

import os
from pathlib import Path

from xmorph.errors import SpecError, closest

REPO_ROOT = Path(__file__).resolve().parents[3]
SHIPPED_SPECS = REPO_ROOT / "specs"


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


def kind_dirs(kind: str) -> list[Path]:
    """Folders searched for specs of ``kind`` ('robots', 'tasks' or 'recipes'), in order."""
    dirs = [d / kind for d in spec_dirs()]
    if kind == "recipes":
        dirs[-1:-1] = [Path.cwd() / "recipes"]
        dirs.append(REPO_ROOT / "recipes")
    return [d for d in dirs if d.is_dir()]


def available(kind: str) -> list[str]:
    """Names of the specs of ``kind`` ('robots', 'tasks' or 'recipes') on the search path."""
    return sorted({p.stem for d in kind_dirs(kind) for p in d.glob("*.yaml")})


def find_spec(kind: str, name_or_path: str | Path, referrer: str = "", key: str = "") -> Path:
    """Resolve a spec name or a path to an existing YAML file.

    Args:
        kind: 'robots', 'tasks' or 'recipes'.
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
        for d in kind_dirs(kind):
            path = d / f"{text}.yaml"
            if path.is_file():
                return path
    raise SpecError(referrer or text, key, f"no {kind[:-1]} spec {text!r}", closest(text, available(kind)))
