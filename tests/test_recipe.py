"""Recipes: extends + deep merge, profiles, and errors that name the file and key."""

import json
from dataclasses import dataclass

import pytest
import yaml

from xmorph.errors import SpecError
from xmorph.spec import recipe as recipe_mod
from xmorph.spec.recipe import deep_merge, load_recipe


@dataclass
class DummyConfig:
    lr: float = 1e-3
    steps: int = 10

    @classmethod
    def from_mapping(cls, mapping, file, key):
        unknown = [k for k in mapping if k not in ("lr", "steps")]
        if unknown:
            raise SpecError(file, f"{key}.{unknown[0]}", "unknown key", "valid: lr, steps")
        return cls(**mapping)


@pytest.fixture
def dummy_stage(monkeypatch):
    monkeypatch.setitem(recipe_mod.STAGES, "dummy", f"{__name__}:DummyConfig.from_mapping")


def _write(tmp_path, name, doc):
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_deep_merge():
    assert deep_merge({"a": {"b": 1, "c": 2}, "d": [1]}, {"a": {"c": 3}, "d": [2]}) == {"a": {"b": 1, "c": 3}, "d": [2]}


def test_extends_and_profiles(tmp_path, dummy_stage):
    _write(tmp_path, "base", {"task": "go2_locomotion", "dummy": {"lr": 0.1, "steps": 5}})
    child = _write(tmp_path, "child", {"extends": "base.yaml", "name": "child", "dummy": {"steps": 7},
                                       "profiles": {"quick": {"dummy": {"steps": 1}}}})
    recipe = load_recipe(child)
    assert recipe.task.name == "go2_locomotion" and recipe.config("dummy") == DummyConfig(lr=0.1, steps=7)
    assert load_recipe(child, "quick").config("dummy").steps == 1


@pytest.mark.parametrize("doc,key,hint", [
    ({"task": "go2_locomotion", "dumy": {}}, "dumy", "dummy"),
    ({"task": "go2_locomotion", "dummy": {"lr": 1, "epochs": 3}}, "dummy.epochs", "lr, steps"),
    ({"dummy": {}}, "task", "missing"),
    ({"task": "go2_locomotion", "extends": "nowhere.yaml"}, "extends", "no recipe"),
])
def test_recipe_errors(tmp_path, dummy_stage, doc, key, hint):
    path = _write(tmp_path, "bad", doc)
    with pytest.raises(SpecError) as info:
        load_recipe(path)
    assert info.value.key == key and hint in str(info.value) and str(path) in str(info.value)


def test_unknown_profile_and_cycle(tmp_path, dummy_stage):
    path = _write(tmp_path, "r", {"task": "go2_locomotion", "profiles": {"quick": {}}})
    with pytest.raises(SpecError, match="quick"):
        load_recipe(path, "fast")
    _write(tmp_path, "a", {"extends": "b.yaml", "task": "go2_locomotion"})
    b = _write(tmp_path, "b", {"extends": "a.yaml"})
    with pytest.raises(SpecError, match="cycle"):
        load_recipe(b)


SHIPPED = ["go2_locomotion", "go2_locomanip", "yuna_locomotion", "yuna_locomanip", "b2_z1_locomotion", "b2_z1_locomanip"]


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_recipes_and_profiles(name):
    for profile in (None, "smoke", "demo", "quick"):
        recipe = load_recipe(name, profile)
        assert recipe.task.name == name and recipe.task.target.name == recipe.config("track").robot
    assert load_recipe(name, "smoke").config("library").source_minutes == 1.0
    assert load_recipe(name, "demo").presets == ("demo", "quick")


def test_profile_extends_merges_the_chain_and_names_presets(tmp_path, dummy_stage):
    profiles = {"quick": {"dummy": {"lr": 0.1, "steps": 5}}, "demo": {"extends": "quick", "dummy": {"steps": 2}},
                "loop": {"extends": "loop2"}, "loop2": {"extends": "loop"}}
    path = _write(tmp_path, "r", {"task": "go2_locomotion", "dummy": {}, "profiles": profiles})
    demo = load_recipe(path, "demo")
    assert demo.config("dummy") == DummyConfig(lr=0.1, steps=2) and demo.presets == ("demo", "quick")
    assert demo.preset({"quick": {}, "full": {}}) == "quick" and demo.preset({"full": {}}) is None
    with pytest.raises(SpecError, match="cycle"):
        load_recipe(path, "loop")


def test_every_shipped_recipe_passes_spec_check(capsys):
    from pathlib import Path

    from xmorph.cli import main

    recipes = Path(__file__).resolve().parents[1] / "recipes"
    assert main(["spec", "check", str(recipes), "--json"]) == 0
    checked = {Path(f["file"]).name for f in json.loads(capsys.readouterr().out)["files"] if f["ok"]}
    assert checked == {p.name for p in recipes.glob("*.yaml")} - {"_base.yaml"}      # _base: only extended
