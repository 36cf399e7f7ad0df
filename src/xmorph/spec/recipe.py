"""Recipe: one robot × task family — the task spec, each stage's settings and the run profiles.

A recipe YAML (``recipes/<name>.yaml``)::

    name: go2_locomotion
    extends: base.yaml          # optional: another recipe, deep-merged under this one
    task: go2_locomotion        # a task spec name or path
    track: {...}                # one mapping per stage; each stage validates its own keys
    profiles:                   # named overrides applied on top (``--profile quick``)
      quick: {track: {num_envs: 64}}

Merging: mappings merge key by key (this file wins), everything else is replaced. Stage sections
are validated by the config class the stage registers in :data:`STAGES`; an unknown stage or key is
an error listing the valid ones.
"""

from __future__ import annotations

import copy
import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from xmorph.errors import SpecError, closest
from xmorph.spec.paths import find_spec
from xmorph.spec.task import TaskSpec, load_task
from xmorph.spec.yaml_io import read_yaml

RECIPE_KEYS = ("name", "description", "extends", "task", "profiles", "plugins")

# stage section → "module:callable" that turns (mapping, file, key) into the stage's config object
STAGES: dict[str, str] = {
    "library": "xmorph.pipeline.config:LibraryConfig.from_mapping",
    "metrics": "xmorph.pipeline.config:MetricsConfig.from_mapping",
    "track": "xmorph.track.config:TrackConfig.from_mapping",
    "retarget": "xmorph.retarget.config:RetargetConfig.from_mapping",
    "correct": "xmorph.correct.config:CorrectConfig.from_mapping",
    "causal": "xmorph.causal.config:CausalConfig.from_mapping",
    "downstream": "xmorph.downstream.config:DownstreamCfg.from_mapping",
}


@dataclass
class Recipe:
    """A resolved recipe: ``sections`` holds each stage's raw mapping, ``configs`` its validated config."""

    name: str
    file: Path
    task: TaskSpec
    profile: str | None
    sections: dict[str, dict[str, Any]]
    configs: dict[str, Any] = field(default_factory=dict)
    description: str = ""

    def config(self, stage: str):
        """The validated config of ``stage`` (built on first use)."""
        if stage not in self.configs:
            self.configs[stage] = build_stage_config(stage, self.sections.get(stage, {}), self.file)
        return self.configs[stage]


def deep_merge(base: dict, override: dict) -> dict:
    """``override`` merged into a copy of ``base``: mappings merge recursively, other values replace."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def resolved_mapping(path: Path, seen: tuple[Path, ...] = ()) -> dict:
    """The recipe file's mapping with its ``extends`` chain merged in (profiles not applied)."""
    if path in seen:
        chain = " → ".join(str(p) for p in (*seen, path))
        raise SpecError(str(path), "extends", f"recipes extend each other in a cycle ({chain})", "break the cycle")
    data = read_yaml(path)
    unknown = [k for k in data if k not in RECIPE_KEYS and k not in STAGES]
    if unknown:
        raise SpecError(str(path), str(unknown[0]), "unknown key", closest(str(unknown[0]), [*RECIPE_KEYS, *STAGES]))
    if "plugins" in data:  # user terms/losses/formats: imported now, before any stage section is validated
        from xmorph.plugins import load_plugins

        load_plugins(data["plugins"], path.parent, str(path))
    if "extends" not in data:
        return data
    parent = data["extends"]
    if not isinstance(parent, str):
        raise SpecError(str(path), "extends", f"expected a recipe path or name, got {parent!r}")
    parent_path = find_spec("recipes", parent, str(path), "extends")
    merged = deep_merge(resolved_mapping(parent_path, (*seen, path)), {k: v for k, v in data.items() if k != "extends"})
    return merged


def load_recipe(name_or_path: str | Path, profile: str | None = None, validate: bool = True) -> Recipe:
    """Load a recipe (``extends`` resolved, ``profile`` applied); ``validate`` builds every stage's config now."""
    path = find_spec("recipes", name_or_path)
    data = resolved_mapping(path)
    profiles = data.get("profiles", {}) or {}
    if not isinstance(profiles, dict):
        raise SpecError(str(path), "profiles", f"expected a mapping of profile name → overrides, got {profiles!r}")
    if profile is not None:
        if profile not in profiles:
            raise SpecError(str(path), "profiles", f"no profile {profile!r}", closest(profile, list(profiles)))
        overrides = profiles[profile]
        bad = [k for k in overrides if k not in STAGES]
        if bad:
            raise SpecError(str(path), f"profiles.{profile}.{bad[0]}", "a profile may only override stage sections",
                            closest(str(bad[0]), list(STAGES)))
        data = deep_merge(data, overrides)
    if "task" not in data:
        raise SpecError(str(path), "task", "missing required key", "name the task spec, e.g. task: go2_locomotion")
    task = load_task(data["task"])
    sections = {k: v for k, v in data.items() if k in STAGES}
    for stage, section in sections.items():
        if not isinstance(section, dict):
            raise SpecError(str(path), stage, f"expected a mapping, got {section!r}")
    recipe = Recipe(name=str(data.get("name", path.stem)), file=path, task=task, profile=profile,
                    sections=sections, description=str(data.get("description", "")))
    if validate:
        for stage in sections:
            recipe.config(stage)
    return recipe


def build_stage_config(stage: str, section: dict, file: str | Path):
    """Validate one stage's mapping with the config class that stage registered in :data:`STAGES`."""
    if stage not in STAGES:
        raise SpecError(str(file), stage, "unknown stage", closest(stage, list(STAGES)))
    module, _, attr = STAGES[stage].partition(":")
    target: Any = importlib.import_module(module)
    for part in attr.split("."):
        target = getattr(target, part)
    return target(section, str(file), stage)
