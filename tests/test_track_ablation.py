"""The reference ablation (paper Table 2): seed pairs of teachers on raw vs corrected references, pooled."""

import json
import math

import pytest
import yaml

from xmorph.errors import SpecError, XMorphError
from xmorph.track.ablation import AblationConfig, pool_pairs, run_ablation, side_config
from xmorph.track.evaluate import TABLE2

TINY = {"env": {"num_envs": 4, "threads": 1},
        "ppo": {"steps_per_env": 4, "hidden": [16, 16], "epochs": 1, "minibatches": 1, "save_every": 1,
                "time_limit_s": 600.0, "iterations": 50}}


def _clip(name: str, survived_s: float, slip: float, reasons=()) -> dict:
    """One clip row of a side of a compare_trackers result (10 s clip)."""
    return {"clip": name, "clip_s": 10.0, "survived_s": survived_s, "fell": bool(reasons), "fall_reasons": list(reasons),
            "joint_mae": 5.0, "yaw_rate_rmse": 0.1, "foot_slip": slip, "near_ground_share": 0.8,
            "ref_near_ground_share": 0.6, "root_speed": survived_s / 20.0, "ref_root_speed": 0.5}


def _pair(a: dict, b: dict, falls=(0, 0), clips=3, near=(0.9, 0.8)) -> dict:
    """A compare_trackers result with the given per-side metrics (only what pool_pairs reads)."""
    table = {k: {"uncorrected": a[k], "corrected": b[k], "improvement_pct": 100 * (a[k] - b[k]) / a[k]} for k in TABLE2}
    rows = [_clip(f"clip{i}", 10.0, 20.0) for i in range(clips)]
    return {"robot": "go2", "refs": "held", "randomise": False, "table": table,
            "falls": {"uncorrected": falls[0], "corrected": falls[1]},
            "uncorrected": {"pooled": {"clips": clips, "near_ground_share": near[0], "ref_near_ground_share": 0.6,
                                       "foot_slip_soft": 5.0}, "clips": rows},
            "corrected": {"pooled": {"clips": clips, "near_ground_share": near[1], "ref_near_ground_share": 0.6,
                                     "foot_slip_soft": 4.0}, "clips": rows}}


def test_clip_rows_put_both_teachers_of_a_clip_side_by_side():
    one = dict.fromkeys(TABLE2, 10.0)
    pairs = {2: _pair(one, one, clips=0), 3: _pair(one, one, clips=0)}
    pairs[2]["uncorrected"]["clips"] = [_clip("walk", 3.2, 9.0, reasons=["base_height"]), _clip("stand", 10.0, 2.0)]
    pairs[2]["corrected"]["clips"] = [_clip("walk", 10.0, 19.0), _clip("stand", 10.0, 1.0)]
    pairs[3]["uncorrected"]["clips"] = pairs[3]["corrected"]["clips"] = [_clip("walk", 10.0, 15.0)]
    pooled = pool_pairs(pairs)
    rows = pooled["clips"]
    assert [(r["seed"], r["clip"]) for r in rows] == [(2, "walk"), (2, "stand"), (3, "walk")]
    walk = rows[0]
    assert walk["uncorrected"]["fell"] and walk["uncorrected"]["fall_reasons"] == ["base_height"]
    assert walk["uncorrected"]["survived_s"] == 3.2 and walk["corrected"]["survived_s"] == 10.0
    assert (walk["uncorrected"]["foot_slip"], walk["corrected"]["foot_slip"]) == (9.0, 19.0)
    assert walk["ref_near_ground_share"] == 0.6 and walk["clip_s"] == 10.0
    assert (walk["uncorrected"]["root_speed"], walk["corrected"]["root_speed"], walk["ref_root_speed"]) == (0.16, 0.5, 0.5)
    assert pooled["fall_reasons"] == {"base_height": {"uncorrected": 1, "corrected": 0}}
    from xmorph.commands.track import _reasons
    from xmorph.pipeline.report import ablation_table

    assert _reasons(pooled["fall_reasons"]) == " (base_height 1 / 0)"
    assert "| &nbsp;&nbsp;ended by base_height | 1 | 0 | | | | | |" in ablation_table(pooled)


def test_pool_pairs_means_per_side_and_per_pair_interval():
    one = dict.fromkeys(TABLE2, 10.0)
    pairs = {1: _pair(one, dict.fromkeys(TABLE2, 8.0), falls=(2, 1)),      # pair improvements 20 % and -10 %
             2: _pair(dict.fromkeys(TABLE2, 20.0), dict.fromkeys(TABLE2, 22.0), falls=(0, 3), near=(0.7, 0.6))}
    pooled = pool_pairs(pairs)
    row = pooled["table"]["joint_mae"]
    assert row["uncorrected"] == pytest.approx(15.0) and row["corrected"] == pytest.approx(15.0)
    assert row["improvement_pct"] == pytest.approx(0.0), "the improvement of the means, not the mean improvement"
    assert row["per_pair_pct"] == pytest.approx([20.0, -10.0]) and row["per_pair_mean_pct"] == pytest.approx(5.0)
    assert row["per_pair_ci95_pct"] == pytest.approx(12.706 * 15.0, rel=1e-3)
    assert row["goal_met"] is False and "goal_met" not in pooled["table"]["root_vel_rmse"]
    assert pooled["falls"] == {"uncorrected": 2, "corrected": 4} and pooled["episodes"] == 6 and pooled["seeds"] == [1, 2]
    assert pooled["feet"]["near_ground_share"] == pytest.approx({"uncorrected": 0.8, "corrected": 0.7, "reference": 0.6})
    assert pooled["feet"]["foot_slip_soft"] == pytest.approx({"uncorrected": 5.0, "corrected": 4.0})
    single = pool_pairs({1: pairs[1]})["table"]["foot_slip"]
    assert single["improvement_pct"] == pytest.approx(20.0) and single["goal_met"] is True
    assert math.isnan(single["per_pair_ci95_pct"]), "one pair has no interval"


def test_pool_pairs_pools_the_frames_both_ran_when_every_pair_has_them():
    one, two = dict.fromkeys(TABLE2, 10.0), dict.fromkeys(TABLE2, 5.0)
    pairs = {1: _pair(one, two), 2: _pair(one, two)}
    assert "matched" not in pool_pairs(pairs), "compare.json files from before the matched table"
    pairs[1]["matched"] = {"table": _pair(one, dict.fromkeys(TABLE2, 12.0))["table"], "frames": 100}
    assert "matched" not in pool_pairs(pairs), "only when every pair has it"
    pairs[2]["matched"] = {"table": _pair(one, dict.fromkeys(TABLE2, 8.0))["table"], "frames": 50}
    matched = pool_pairs(pairs)["matched"]
    assert matched["frames"] == 150
    row = matched["table"]["foot_slip"]
    assert row["corrected"] == pytest.approx(10.0) and row["improvement_pct"] == pytest.approx(0.0)
    assert row["per_pair_pct"] == pytest.approx([-20.0, 20.0]) and row["goal_met"] is False
    assert pool_pairs(pairs)["table"]["foot_slip"]["improvement_pct"] == pytest.approx(50.0), "the full table stays"
    from xmorph.pipeline.report import ablation_table

    lines = ablation_table(pool_pairs(pairs))
    assert "frames both ran" in lines[0] and "| +0.0 % |" in next(r for r in lines if r.startswith("| Foot slip (cm/s)"))


def test_common_frames_cuts_each_pair_to_the_shorter_run():
    from xmorph.spec import load_robot
    from xmorph.track.evaluate import Rollout, common_frames, score
    from xmorph.track.reference import synthetic_clip

    spec = load_robot("go2")
    ref = synthetic_clip(spec, "walk", seconds=2.0, fps=50.0, seed=1, name="walk")
    fell = Rollout("walk", ref.slice(0, 40), ref.slice(0, 40), True)
    ran = Rollout("walk", ref, ref, False)
    a, b = common_frames([fell], [ran])
    assert a[0].executed.num_frames == b[0].executed.num_frames == b[0].reference.num_frames == 40
    assert ran.executed.num_frames == ref.num_frames, "the rollouts given are left alone"
    assert score(b, spec)["pooled"]["frames"] == 40
    with pytest.raises(XMorphError, match="different clips"):
        common_frames([fell], [Rollout("trot", ref, ref, False)])


def test_ablation_config_errors_name_the_key():
    assert AblationConfig.from_mapping({"seeds": [1, 2], "iterations": 600}).seeds == [1, 2]
    for bad, key in (({"seeds": []}, "ablation.seeds"), ({"seeds": [1, 1]}, "ablation.seeds"),
                     ({"seeds": ["a"]}, "ablation.seeds"), ({"workers": 0}, "ablation"), ({"seed": [1]}, "ablation.seed")):
        with pytest.raises(SpecError, match=key):
            AblationConfig.from_mapping(bad, "r.yaml")


def test_side_config_fixes_seed_and_budget_and_drops_the_time_limit():
    from xmorph.track.config import load_track_config

    cfg = load_track_config("recipes/go2_locomotion.yaml", profile="quick")
    side = side_config(cfg, 3, 40)
    assert (side.ppo.seed, side.ppo.iterations, side.ppo.time_limit_s) == (3, 40, 0.0)
    assert cfg.ppo.time_limit_s > 0 and cfg.ppo.seed != 3, "the recipe's config is left alone"
    assert side_config(cfg, 3, 0).ppo.iterations == cfg.ppo.iterations
    assert side.plugins == cfg.plugins


def test_optional_stage_runs_only_when_named():
    from xmorph.pipeline import runner

    assert "ablation" not in runner.plan(None, None) and "ablation" not in runner.plan(None, "track_teacher")
    assert runner.plan(["ablation"], None) == ["ablation"]


def _inputs(tmp_path):
    """Two training folders with the same clip names (other motion) and a held-out folder."""
    from xmorph.spec import load_robot
    from xmorph.track.reference import synthetic_clip

    spec = load_robot("go2")
    clips = {}
    for side, seed in (("uncorrected", 1), ("corrected", 2)):
        folder = tmp_path / side
        folder.mkdir()
        for kind in ("walk", "trot"):
            synthetic_clip(spec, kind, seconds=1.5, fps=50.0, seed=seed, name=kind).save(folder / f"{kind}.npz")
        clips[side] = sorted(folder.glob("*.npz"))
    held = tmp_path / "held"
    held.mkdir()
    synthetic_clip(spec, "turn", seconds=1.0, fps=50.0, seed=7, name="turn").save(held / "turn.npz")
    return clips, held


def test_run_ablation_trains_pairs_compares_and_resumes(tmp_path, one_thread, capsys):
    from xmorph.track.config import load_track_config

    clips, held = _inputs(tmp_path)
    cfg = load_track_config("recipes/go2_locomotion.yaml", overrides=TINY)
    ablation = AblationConfig(seeds=[4], iterations=2)
    out = tmp_path / "abl"
    with pytest.raises(XMorphError, match="ablation.ignore_terminations: root_drfit"):   # before any training
        run_ablation(cfg, clips, held, out, AblationConfig(seeds=[4], iterations=2, ignore_terminations=["root_drfit"]),
                     progress=False, log=lambda *_: None)
    assert not out.exists()
    pooled = run_ablation(cfg, clips, held, out, ablation, progress=False, log=lambda *_: None)
    for side in ("uncorrected", "corrected"):
        summary = json.loads((out / "seed4" / side / "summary.json").read_text())
        assert summary["iterations"] == 2, "the ablation's budget, not the recipe's 50 iterations"
    assert pooled["seeds"] == [4] and pooled["episodes"] == 1
    assert math.isfinite(pooled["clips"][0]["corrected"]["root_speed"]) and pooled["clips"][0]["ref_root_speed"] > 0
    compare = json.loads((out / "seed4" / "compare.json").read_text())
    assert compare["uncorrected"]["policy"].endswith("uncorrected") and compare["corrected"]["policy"].endswith("corrected")
    assert pooled["table"]["joint_mae"]["uncorrected"] == compare["table"]["joint_mae"]["uncorrected"] > 0
    shorter = min(compare[side]["pooled"]["frames"] for side in ("uncorrected", "corrected"))
    assert compare["matched"]["frames"] == shorter, "one clip: the frames both teachers ran"
    assert pooled["matched"]["table"]["foot_slip"]["uncorrected"] == compare["matched"]["table"]["foot_slip"]["uncorrected"]
    stamp = (out / "seed4" / "corrected" / "checkpoint.pt").stat().st_mtime_ns
    again = run_ablation(cfg, clips, held, out, ablation, progress=False, log=lambda *_: None)
    assert (out / "seed4" / "corrected" / "checkpoint.pt").stat().st_mtime_ns == stamp, "done teachers are kept"
    assert json.dumps(again, indent=1, default=float) == (out / "ablation.json").read_text()   # NaN ≠ NaN as dicts
    from xmorph.cli import main
    from xmorph.track.ablation import evaluate_ablation

    rerun = evaluate_ablation(out, refs=held)                   # the pairs run again on the same (DR-off) stream
    assert rerun["table"]["joint_mae"]["corrected"] == pytest.approx(pooled["table"]["joint_mae"]["corrected"])
    capsys.readouterr()
    assert main(["eval", "ablation", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["seeds"] == [4]
    assert main(["eval", "ablation", str(out), "--refs", str(held), "--ignore-termination", "root_drift", "--json"]) == 0
    live = json.loads(capsys.readouterr().out)                # the live protocol: a lagging teacher keeps tracking
    assert live["ignore_terminations"] == ["root_drift"] and "root_drift" not in live["fall_reasons"]
    assert main(["eval", "ablation", str(out), "--ignore-termination", "root_drift"]) == 1     # needs --refs
    assert "give --refs" in capsys.readouterr().err
    assert main(["eval", "ablation", str(out), "--clips"]) == 0
    printed = capsys.readouterr().out
    assert "per clip" in printed and compare["corrected"]["clips"][0]["clip"] in printed
    assert main(["eval", "ablation", str(tmp_path / "held")]) == 1
    assert "no finished seed pair" in capsys.readouterr().err


def test_run_ablation_compares_each_pair_before_training_the_next(tmp_path, one_thread, monkeypatch):
    import xmorph.track.ablation as abl
    from xmorph.track.config import load_track_config

    clips, held = _inputs(tmp_path)
    cfg = load_track_config("recipes/go2_locomotion.yaml", overrides=TINY)
    out = tmp_path / "abl"
    train = abl.train_side

    def killed_at_seed_5(side_cfg, files, folder, progress=True):
        if "seed5" in folder:
            raise KeyboardInterrupt                                  # the run is killed when pair 2 starts
        return train(side_cfg, files, folder, progress)

    monkeypatch.setattr(abl, "train_side", killed_at_seed_5)
    with pytest.raises(KeyboardInterrupt):
        run_ablation(cfg, clips, held, out, AblationConfig(seeds=[4, 5], iterations=1), progress=False, log=lambda *_: None)
    assert (out / "seed4" / "compare.json").is_file(), "pair 1 was scored before pair 2 started"
    assert not (out / "seed5").exists() and not (out / "ablation.json").exists()


@pytest.mark.skipif(not __import__("os").environ.get("XMORPH_SLOW"), reason="spawned workers: ~40 s; XMORPH_SLOW=1")
def test_run_ablation_with_two_worker_processes(tmp_path):
    from xmorph.track.config import load_track_config

    clips, held = _inputs(tmp_path)
    cfg = load_track_config("recipes/go2_locomotion.yaml", overrides=TINY)
    pooled = run_ablation(cfg, clips, held, tmp_path / "abl", AblationConfig(seeds=[1, 2], iterations=1, workers=2),
                          progress=False, log=lambda *_: None)
    assert pooled["seeds"] == [1, 2] and len(pooled["table"]["joint_mae"]["per_pair_pct"]) == 2
    assert math.isfinite(pooled["table"]["joint_mae"]["per_pair_ci95_pct"])


def test_recipe_ablation_section_is_validated(tmp_path):
    from xmorph.spec.recipe import load_recipe

    recipe = tmp_path / "r.yaml"
    recipe.write_text(yaml.safe_dump({"name": "r", "task": "go2_locomotion", "ablation": {"seeds": [1, 1]}}))
    with pytest.raises(SpecError, match="ablation.seeds"):
        load_recipe(recipe)


def test_report_renders_the_pooled_table(tmp_path):
    from xmorph.pipeline.report import write_report

    pooled = pool_pairs({1: _pair(dict.fromkeys(TABLE2, 10.0), dict.fromkeys(TABLE2, 7.0), falls=(3, 1))})
    report = {"recipe": "r", "task": "go2_locomotion", "profile": "quick", "out": str(tmp_path), "dirs": {},
              "stages": {"ablation": {"seconds": 1.0, "figures": pooled}}}
    write_report(report, tmp_path, media=False)
    text = (tmp_path / "report.md").read_text()
    assert "## Reference ablation" in text and "| Joint MAE (deg) | 10 | 7 | +30.0 % | +30.0 % | — | +17.4 % | met |" in text
    assert "| Falls (of 3) | 3 | 1 |" in text
    assert "| Feet near the ground (share; reference 0.6) | 0.9 | 0.8 |" in text
    assert "| Foot slip, the authors' soft contact weight (cm/s) | 5 | 4 |" in text
