"""Recipe: one robot × task family — the task spec, each stage's settings and the run profiles.

A recipe YAML (``recipes/<name>.yaml``)::

    name: go2_locomotion
    extends: base.yaml          # optional: another recipe, deep-merged under this one
    task: go2_locomotion        # a task spec name or path
    track: {...}                # one mapping per stage; each stage validates its own keys
    profiles:                   # named overrides applied on top (``--profile quick``)
      quick: {track: {num_envs: 64}}
      demo: {extends: quick, track: {ppo: {iterations: 200}}}   # quick's overrides, then these

A profile may ``extends`` another profile of the same recipe: its overrides are merged on top of the
parent's, and stages that have their own sized presets (``xmorph.retarget.config.PROFILES`` …) use
the first preset they know along the chain (``Recipe.presets``: ``("demo", "quick")`` above).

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
    "restep": "xmorph.correct.restep:RestepConfig.from_mapping",
    "causal": "xmorph.causal.config:CausalConfig.from_mapping",
    "downstream": "xmorph.downstream.config:DownstreamCfg.from_mapping",
    "ablation": "xmorph.track.ablation:AblationConfig.from_mapping",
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
    presets: tuple[str, ...] = ()       # the profile and the profiles it extends, nearest first

    def preset(self, known) -> str | None:
        """The first profile along :attr:`presets` that a stage's own preset table ``known`` has."""
        return next((p for p in self.presets if p in known), None)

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
    chain: tuple[str, ...] = ()
    if profile is not None:
        overrides, chain = _profile_overrides(profiles, profile, str(path))
        data = deep_merge(data, overrides)
    if "task" not in data:
        raise SpecError(str(path), "task", "missing required key", "name the task spec, e.g. task: go2_locomotion")
    task = load_task(data["task"])
    sections = {k: v for k, v in data.items() if k in STAGES}
    for stage, section in sections.items():
        if not isinstance(section, dict):
            raise SpecError(str(path), stage, f"expected a mapping, got {section!r}")
    recipe = Recipe(name=str(data.get("name", path.stem)), file=path, task=task, profile=profile,
                    sections=sections, description=str(data.get("description", "")), presets=chain)
    if validate:
        for stage in sections:
            recipe.config(stage)
    return recipe


def _profile_overrides(profiles: dict, name: str, file: str, seen: tuple[str, ...] = ()) -> tuple[dict, tuple[str, ...]]:
    """Profile ``name``'s stage overrides with its ``extends`` chain merged in, and the chain (nearest first)."""
    if name not in profiles:
        raise SpecError(file, "profiles", f"no profile {name!r}", closest(name, list(profiles)))
    if name in seen:
        raise SpecError(file, f"profiles.{name}.extends", f"profiles extend each other in a cycle "
                        f"({' → '.join((*seen, name))})", "break the cycle")
    layer = profiles[name] or {}
    if not isinstance(layer, dict):
        raise SpecError(file, f"profiles.{name}", f"expected a mapping of stage overrides, got {layer!r}")
    bad = [k for k in layer if k not in STAGES and k != "extends"]
    if bad:
        raise SpecError(file, f"profiles.{name}.{bad[0]}", "a profile may only override stage sections (and extends)",
                        closest(str(bad[0]), [*STAGES, "extends"]))
    own = {k: v for k, v in layer.items() if k != "extends"}
    if "extends" not in layer:
        return own, (name,)
    parent, chain = _profile_overrides(profiles, str(layer["extends"]), file, (*seen, name))
    return deep_merge(parent, own), (name, *chain)


def build_stage_config(stage: str, section: dict, file: str | Path):
    """Validate one stage's mapping with the config class that stage registered in :data:`STAGES`."""
    if stage not in STAGES:
        raise SpecError(str(file), stage, "unknown stage", closest(stage, list(STAGES)))
    module, _, attr = STAGES[stage].partition(":")
    target: Any = importlib.import_module(module)
    for part in attr.split("."):
        target = getattr(target, part)
    return target(section, str(file), stage)
