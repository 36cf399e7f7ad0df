"""``xmorph spec check``: validate robot and task YAML files, collecting one result per file."""

from __future__ import annotations

from pathlib import Path

from xmorph.errors import SpecError, SpecErrors


def expand(paths: list[str]) -> list[Path]:
    """Files as given, folders searched recursively for ``*.yaml`` (``assets`` folders and partial recipes
    named ``_*.yaml``, which only other recipes extend, skipped)."""
    out = []
    for p in map(Path, paths):
        if p.is_dir():
            out += sorted(f for f in p.rglob("*.yaml") if "assets" not in f.parts and not f.name.startswith("_"))
        else:
            out.append(p)
    return out


def check_file(path: Path) -> dict:
    """{'file', 'kind', 'ok', 'errors': [str], 'warnings': [str]} for one spec file."""
    from xmorph.spec.robot import load_robot
    from xmorph.spec.task import load_task, spec_kind

    result = {"file": str(path), "kind": "?", "ok": True, "errors": [], "warnings": []}
    try:
        result["kind"] = spec_kind(path)
        if result["kind"] == "robot":
            result["warnings"] = list(load_robot(path).warnings)
        elif result["kind"] == "task":
            load_task(path)
        else:
            from xmorph.spec.recipe import load_recipe, resolved_mapping

            load_recipe(path)
            for profile in resolved_mapping(path).get("profiles", {}) or {}:  # every profile (own or inherited)
                load_recipe(path, profile)
    except SpecErrors as exc:
        result["errors"] = [str(e) for e in exc.errors]
    except SpecError as exc:
        result["errors"] = [str(exc)]
    result["ok"] = not result["errors"]
    return result


def check_files(paths: list[str]) -> list[dict]:
    files = expand(paths)
    if not files:
        raise SpecError(", ".join(paths), "", "no YAML files found", "give spec files or folders holding them")
    return [check_file(f) for f in files]
