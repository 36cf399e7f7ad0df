"""The pipeline runner: stage order, caching by hash, resume of an interrupted stage, --stages/--from, report."""

import json

import pytest
import yaml

from xmorph.errors import XMorphError
from xmorph.pipeline import runner, stages
from xmorph.pipeline.stages import Stage

CALLS = []


def _stage(name, needs=(), sections=(), fail_once=None):
    def run(ctx):
        CALLS.append((name, ctx.resume))
        (ctx.out / "artifact.txt").write_text(name)
        if fail_once is not None and not fail_once:
            fail_once.append(1)
            raise KeyboardInterrupt  # a kill in the middle of the stage
        for n in needs:
            assert (ctx.inputs[n] / "artifact.txt").read_text() == n
        return {"value": len(CALLS)}
    return Stage(name, run, tuple(needs), tuple(sections), f"fake {name}")


@pytest.fixture
def fake_pipeline(monkeypatch, tmp_path):
    CALLS.clear()
    flag = []
    fake = [_stage("a", sections=("library",)), _stage("b", ("a",), fail_once=flag), _stage("c", ("b",))]
    monkeypatch.setattr(stages, "STAGES", fake)
    monkeypatch.setattr(runner, "STAGES", fake)
    recipe = tmp_path / "r.yaml"
    recipe.write_text(yaml.safe_dump({"name": "r", "task": "go2_locomotion", "library": {"source_minutes": 1.0}}))
    return recipe


def _run_to_the_end(recipe, out):
    """Run the fake pipeline, and again after stage b's one kill: every stage done."""
    for _ in range(2):
        try:
            runner.run_pipeline(str(recipe), out=out, log=lambda *_: None)
        except KeyboardInterrupt:
            pass
    return out


def test_run_cache_resume_and_report(fake_pipeline, tmp_path):
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        runner.run_pipeline(str(fake_pipeline), out=out, log=lambda *_: None)
    assert CALLS == [("a", False), ("b", False)]
    report = runner.run_pipeline(str(fake_pipeline), out=out, log=lambda *_: None)
    assert CALLS[2:] == [("b", True), ("c", False)], "a is cached, b resumes, c runs"
    assert set(report["stages"]) == {"a", "b", "c"} and (out / "report.md").is_file()
    assert json.loads((out / "report.json").read_text())["recipe"] == "r"
    runner.run_pipeline(str(fake_pipeline), out=out, log=lambda *_: None)
    assert len(CALLS) == 4, "everything cached"


def test_changed_config_reruns_only_affected_stages(fake_pipeline, tmp_path):
    out = _run_to_the_end(fake_pipeline, tmp_path / "run")
    before = len(CALLS)
    fake_pipeline.write_text(yaml.safe_dump({"name": "r", "task": "go2_locomotion", "library": {"source_minutes": 2.0}}))
    runner.run_pipeline(str(fake_pipeline), out=out, log=lambda *_: None)
    assert [c[0] for c in CALLS[before:]] == ["a", "b", "c"], "a's section changed: a and everything after re-key"


def test_hash_sees_a_written_value_equal_to_the_default(tmp_path):
    """`epochs: 100` is CorrectConfig's default, but under the quick preset (30 epochs) it changes the training."""
    from xmorph.spec.recipe import load_recipe

    hashes = []
    for i, correct in enumerate([{}, {"train": {"epochs": 100}}]):
        path = tmp_path / f"r{i}.yaml"
        path.write_text(yaml.safe_dump({"name": "r", "task": "go2_locomotion", "correct": correct}))
        recipe, upstream = load_recipe(str(path), None), {}
        for name in ("library", "retarget_train", "retarget", "correct_train"):
            upstream[name] = runner.stage_hash(recipe, stages.get_stage(name), upstream)
        hashes.append(upstream)
    assert hashes[0]["retarget_train"] == hashes[1]["retarget_train"]
    assert hashes[0]["correct_train"] != hashes[1]["correct_train"]


def test_restep_keys_the_correct_stage_not_the_corrector_training(tmp_path):
    from xmorph.spec.recipe import load_recipe

    hashes = []
    for i, restep in enumerate([{}, {"enabled": True}]):
        path = tmp_path / f"r{i}.yaml"
        path.write_text(yaml.safe_dump({"name": "r", "task": "yuna_locomotion", "restep": restep}))
        recipe, upstream = load_recipe(str(path), None), {}
        for name in ("library", "retarget_train", "retarget", "correct_train", "correct"):
            upstream[name] = runner.stage_hash(recipe, stages.get_stage(name), upstream)
        hashes.append(upstream)
    assert hashes[0]["correct_train"] == hashes[1]["correct_train"]
    assert hashes[0]["correct"] != hashes[1]["correct"]


def test_stages_selection_needs_upstream(fake_pipeline, tmp_path):
    with pytest.raises(XMorphError, match="needs"):
        runner.run_pipeline(str(fake_pipeline), out=tmp_path / "x", stages=["c"], log=lambda *_: None)
    with pytest.raises(XMorphError, match="unknown stage"):
        runner.plan(["nope"], None)
    assert runner.plan(None, "b") == ["b", "c"]


def test_from_reruns_the_stage_and_everything_after_it(fake_pipeline, tmp_path):
    out = _run_to_the_end(fake_pipeline, tmp_path / "run")
    before = len(CALLS)
    runner.run_pipeline(str(fake_pipeline), out=out, from_stage="b", log=lambda *_: None)
    assert CALLS[before:] == [("b", False), ("c", False)], "a cached; b and c afresh, not resumed"


def test_dry_run_says_what_would_run_and_runs_nothing(fake_pipeline, tmp_path):
    out = tmp_path / "run"
    states = lambda **kw: [r["state"] for r in runner.dry_run(str(fake_pipeline), out=out, **kw)]
    assert states() == ["run", "run", "run"] and not out.exists()
    with pytest.raises(KeyboardInterrupt):
        runner.run_pipeline(str(fake_pipeline), out=out, log=lambda *_: None)   # a done, b killed midway
    calls = len(CALLS)
    assert states() == ["cached", "resume", "run"]
    assert states(stages=["c"]) == ["cached", "skip", "needs b"]
    assert states(from_stage="a") == ["rerun", "rerun", "run"]
    assert len(CALLS) == calls, "a dry run runs no stage"


def test_real_stage_list_is_ordered():
    names = [s.name for s in stages.STAGES]
    for i, s in enumerate(stages.STAGES):
        assert all(names.index(n) < i for n in s.needs), s.name


def test_library_stage_holds_out_source_clips_that_training_stages_skip(tmp_path):
    from xmorph.spec.recipe import load_recipe

    recipe = tmp_path / "r.yaml"
    recipe.write_text(yaml.safe_dump({"name": "r", "task": "go2_locomotion",
                                      "library": {"source_minutes": 0.5, "target_minutes": 0.1, "held_out": 0.3}}))
    lib = tmp_path / "library"
    ctx = stages.StageContext(recipe=load_recipe(recipe), out=lib, inputs={}, resume=False)
    figures = stages.run_library(ctx)
    split = json.loads((lib / stages.SPLIT).read_text())
    names = {c.name for c in stages._clips(lib / "source" / "clips")}
    assert set(split["train"]) | set(split["held_out"]) == names and not set(split["train"]) & set(split["held_out"])
    assert figures["held_out_source_clips"] == len(split["held_out"]) >= 1
    downstream = stages.StageContext(recipe=ctx.recipe, out=tmp_path / "x", inputs={"library": lib}, resume=False)
    trained_on = {c.name for c in stages._clips(lib / "source" / "clips", stages._split(downstream, "train"))}
    assert trained_on == set(split["train"]) and stages._held_out(downstream) == split["held_out"]


def test_library_held_out_must_be_a_fraction(tmp_path):
    from xmorph.errors import SpecError
    from xmorph.spec.recipe import load_recipe

    recipe = tmp_path / "r.yaml"
    recipe.write_text(yaml.safe_dump({"name": "r", "task": "go2_locomotion", "library": {"held_out": 1.5}}))
    with pytest.raises(SpecError, match="library.held_out"):
        load_recipe(recipe)


def test_cli_dry_run_prints_the_stage_folders(tmp_path, capsys):
    from xmorph.cli import main

    assert main(["run", "go2_locomotion", "--profile", "smoke", "--out", str(tmp_path / "run"), "--dry-run", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["stages"]
    assert [r["stage"] for r in rows][:2] == ["library", "retarget_train"] and rows[0]["state"] == "run"
    assert rows[-1]["stage"] == "ablation" and rows[-1]["state"] == "skip", "ablation runs only when named"
    assert not (tmp_path / "run").exists()
