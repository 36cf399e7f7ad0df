"""Student distillation (DAgger + DistillLoss), TorchScript export, tracking evaluation (Table 2) and the CLI."""

import json

import pytest
import torch

from xmorph.spec import load_robot
from xmorph.track.config import load_track_config

TINY = {"env": {"num_envs": 6, "threads": 1},
        "references": {"source": "synthetic", "kinds": ["walk", "trot", "turn"], "clips_per_kind": 1, "clip_s": 2.0,
                       "held_out": 0.0},
        "ppo": {"steps_per_env": 4, "hidden": [32, 32], "epochs": 1, "minibatches": 2, "save_every": 1},
        "student": {"steps_per_env": 4, "hidden": [32, 32], "epochs": 1, "minibatches": 2, "beta_iterations": 2,
                    "history": 3, "save_every": 1}}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    torch.set_num_threads(1)
    from xmorph.track.ppo import train_teacher
    from xmorph.track.student import train_student

    root = tmp_path_factory.mktemp("track_student")
    cfg = load_track_config("recipes/go2_locomotion.yaml", overrides=TINY)
    train_teacher(cfg, root / "teacher", iterations=1, progress=False)
    r = train_student(cfg, root / "teacher", root / "student", iterations=2, progress=False)
    return {"root": root, "cfg": cfg, "student": r}


def test_student_two_iterations_dagger_and_resume(runs):
    from xmorph.track.student import train_student

    root, r = runs["root"], runs["student"]
    assert r["iterations"] == 2
    rows = [json.loads(x) for x in (root / "student" / "history.jsonl").read_text().splitlines()]
    assert [row["iteration"] for row in rows] == [1, 2]
    assert rows[0]["beta"] == 1.0 and rows[0]["teacher_share"] == 1.0      # iteration 1: teacher rollouts only
    assert rows[1]["beta"] == 0.5 and 0.0 < rows[1]["teacher_share"] < 1.0  # then mixed per world and step
    assert all(row["loss_distill"] >= 0 and row["loss_distill"] == row["loss_distill"] for row in rows)
    state = torch.load(root / "student" / "checkpoint.pt", weights_only=False)
    assert state["kind"] == "student" and state["iteration"] == 2 and state["layout"]["history"] == 3
    assert state["env"]["steps_done"] >= 8
    r2 = train_student(runs["cfg"], root / "teacher", root / "student", iterations=3, resume=True, progress=False)
    assert r2["iterations"] == 3 and r2["last"]["beta"] == 0.0 and r2["last"]["teacher_share"] == 0.0
    assert len((root / "student" / "history.jsonl").read_text().splitlines()) == 3


def test_student_refuses_a_teacher_of_other_action_semantics(runs, tmp_path):
    import dataclasses

    from xmorph.errors import XMorphError
    from xmorph.track.student import train_student

    cfg = runs["cfg"]
    residual = dataclasses.replace(cfg, env=dataclasses.replace(cfg.env, action_offset="reference"))
    with pytest.raises(XMorphError, match="action_offset 'default'.*'reference'.*set track.env.action_offset: default"):
        train_student(residual, runs["root"] / "teacher", tmp_path / "student", iterations=1, progress=False)
    assert not (tmp_path / "student" / "checkpoint.pt").exists()


def test_layout_matches_the_env_observation(runs):
    from xmorph.track.student import make_student_env

    lay = json.loads((runs["root"] / "student" / "layout.json").read_text())
    env, _ = make_student_env(runs["cfg"], lay, num_envs=2)
    td = env.reset()
    assert td["student_obs"].shape == (2, lay["input_dim"]) and lay["input_dim"] == 3 * lay["frame_dim"]
    assert td["observation"].shape[-1] == lay["frame_dim"] == lay["terms"][-1]["stop"]
    names = [t["name"] for t in lay["terms"]]
    assert names[:2] == ["base_ang_vel", "projected_gravity"] and "ref_joint_pos" in names
    assert len(lay["action"]["default_pose"]) == lay["num_actions"] == 12
    assert lay["action"]["offset"] == "default" and lay["action"]["target"].startswith("q* = default_pose + ")


def test_student_observation_noise_history_and_partial_reset():
    from tensordict import TensorDict

    from xmorph.track.student import StudentObservation

    tr = StudentObservation(torch.tensor([0.0, 0.5]), history=3, enabled=True, seed=0)
    obs = torch.tensor([[1.0, 1.0], [2.0, 2.0]])
    out = tr._reset(None, TensorDict({"observation": obs}, [2]))["student_obs"].view(2, 3, 2)
    assert torch.equal(out[:, :, 0], obs[:, :1].expand(2, 3))                  # no noise on dim 0
    assert ((out[:, :, 1] - obs[:, 1:]).abs() <= 0.5).all()                     # uniform noise ≤ amplitude
    assert (out[0, 0] == out[0, 2]).all()                                       # the buffer holds the first frame
    nxt = tr._call(TensorDict({"observation": obs + 10}, [2]))["student_obs"].view(2, 3, 2)
    assert torch.equal(nxt[:, 2, 0], obs[:, 0] + 10) and torch.equal(nxt[:, :2, 0], out[:, 1:, 0])   # oldest first
    mask = TensorDict({"_reset": torch.tensor([[True], [False]])}, [2])
    again = tr._reset(mask, TensorDict({"observation": obs + 100}, [2]))["student_obs"].view(2, 3, 2)
    assert torch.equal(again[0, :, 0], torch.full((3,), 101.0)) and torch.equal(again[1], nxt[1])


def test_distill_loss_module():
    from tensordict import TensorDict
    from tensordict.nn import TensorDictModule

    from xmorph.track.student import DistillLoss, StudentNet, student_module

    net = StudentNet(4, 2, [8])
    teacher = TensorDictModule(lambda o, p: torch.cat([o, p], -1)[:, :2] * 0 + 1.0, in_keys=["observation", "privileged"],
                               out_keys=["teacher_action"])
    loss = DistillLoss(student_module(net), teacher)
    td = TensorDict({"student_obs": torch.randn(5, 4), "observation": torch.randn(5, 3), "privileged": torch.randn(5, 1)}, [5])
    out = loss(td)
    expected = (net(td["student_obs"]) - 1.0).square().sum(-1).mean()
    assert torch.allclose(out["loss_distill"], expected) and "teacher_action" not in td.keys()
    out["loss_distill"].backward()
    assert net.net[-1].weight.grad is not None
    td["teacher_action"] = net(td["student_obs"]).detach()                      # labels in the data are used as is
    assert float(loss(td)["loss_distill"].detach()) == pytest.approx(0.0, abs=1e-12)


def test_export_torchscript_equals_library_model(runs, tmp_path):
    from xmorph.track.export import export_student, load_exported
    from xmorph.track.student import load_student, make_student_env

    res = export_student(runs["root"] / "student", tmp_path / "deploy" / "go2_student.pt")
    module, layout = load_exported(res["model"])
    assert json.loads((tmp_path / "deploy" / "go2_student.layout.json").read_text()) == layout
    net, state = load_student(runs["root"] / "student")
    env, _ = make_student_env(state["cfg"], state["layout"], num_envs=3)
    x = torch.cat([env.reset()["student_obs"], torch.randn(5, layout["input_dim"]) * 3])
    with torch.no_grad():
        assert torch.equal(module(x), net(x))
    assert layout["format"]["model"] == "torchscript" and layout["input_dim"] == x.shape[-1]


def test_eval_tracker_metrics_video_and_compare(runs, tmp_path, capsys):
    from xmorph.spec import load_robot
    from xmorph.track.evaluate import TABLE2, EvalProtocol, compare_trackers, evaluate_tracker
    from xmorph.track.reference import synthetic_clip

    spec = load_robot("go2")
    refs = tmp_path / "refs"
    refs.mkdir()
    for kind in ("walk", "turn"):
        synthetic_clip(spec, kind, seconds=1.5, fps=50.0, seed=5, name=f"held_{kind}").save(refs / f"{kind}.npz")
    run = runs["root"] / "student"
    r = evaluate_tracker(run, refs, video=tmp_path / "bw.gif", video_size=(96, 64))
    assert r["kind"] == "student" and r["prior"] == 0.0 and len(r["clips"]) == 2
    assert {row["clip"] for row in r["clips"]} == {"held_walk", "held_turn"}
    for row in r["clips"]:
        assert row["frames"] >= 2 and all(row[k] >= 0 for k in TABLE2)
        assert row["fell"] or row["survived_s"] == pytest.approx(1.5, abs=0.03)
    assert r["pooled"]["clips"] == 2 and all(r["pooled"][k] >= 0 for k in TABLE2)
    assert (tmp_path / "bw.gif").stat().st_size > 0 and set(r["video"]["clips"]) == {"worst", "best"}
    c = compare_trackers(run, run, refs, EvalProtocol(randomise=True))     # same tracker: 0 % improvement
    assert c["table"]["joint_mae"]["improvement_pct"] == pytest.approx(0.0, abs=1e-9)
    assert c["table"]["joint_mae"]["paper_improvement_pct"] == 17.4 and "goal_met" in c["table"]["foot_slip"]
    assert c["matched"]["frames"] == c["corrected"]["pooled"]["frames"], "the same tracker runs as long both times"
    assert c["matched"]["table"]["foot_slip"]["improvement_pct"] == pytest.approx(0.0, abs=1e-9)
    from xmorph.cli import main

    capsys.readouterr()
    assert main(["eval", "tracker", "--compare", str(run), str(run), "--refs", str(refs), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["matched"]["frames"] == out["uncorrected"]["pooled"]["frames"] > 0
    assert out["uncorrected"]["joints"] == out["corrected"]["joints"], "the same tracker, the same joint errors"
    assert main(["eval", "tracker", "--compare", str(run), str(run), "--refs", str(refs), "--joints"]) == 0
    assert "per joint" in capsys.readouterr().out


def test_eval_ignore_terminations_keeps_a_lagging_tracker_running(runs, tmp_path):
    from xmorph.errors import SpecError, XMorphError
    from xmorph.motion.clip import MotionClip
    from xmorph.track.ablation import AblationConfig
    from xmorph.track.evaluate import EvalProtocol, evaluate_tracker
    from xmorph.track.reference import synthetic_clip

    spec = load_robot("go2")
    walk = synthetic_clip(spec, "walk", seconds=1.5, fps=50.0, seed=5)
    t = torch.arange(walk.num_frames, dtype=torch.float64) / walk.fps
    root = torch.as_tensor(walk.root_pos).clone()
    root[:, 0] += 4.0 * t                                     # the reference runs away at 4 m/s: 1 m ahead at 0.25 s
    refs = tmp_path / "refs"
    refs.mkdir()
    MotionClip.from_arrays(walk.joint_pos, root, walk.root_quat, robot="go2", joint_names=list(spec.joint_names),
                           fps=walk.fps, name="runaway").save(refs / "runaway.npz")
    upright = ("undesired_contact", "base_height", "orientation")  # the untrained student sags: only drift counts
    lag = evaluate_tracker(runs["root"] / "student", refs, EvalProtocol(ignore_terminations=upright))["clips"][0]
    assert lag["fell"] and lag["fall_reasons"] == ["root_drift"] and lag["survived_s"] < 0.8
    kept = evaluate_tracker(runs["root"] / "student", refs, EvalProtocol(ignore_terminations=upright + ("root_drift",)))
    assert kept["ignore_terminations"] == [*upright, "root_drift"]
    assert not kept["clips"][0]["fell"] and kept["clips"][0]["survived_s"] == pytest.approx(1.5, abs=0.03)
    with pytest.raises(XMorphError, match="--ignore-termination root_drfit.*root_drift"):
        evaluate_tracker(runs["root"] / "student", refs, EvalProtocol(ignore_terminations=("root_drfit",)))
    with pytest.raises(XMorphError, match="negative"):
        EvalProtocol(window_s=-2.0)
    with pytest.raises(SpecError, match="ablation.ignore_terminations"):
        AblationConfig.from_mapping({"ignore_terminations": "root_drift"}, "r.yaml")


def test_cli(runs, tmp_path, capsys):
    from xmorph.cli import build_parser, main
    from xmorph.commands import track

    a = build_parser().parse_args(["train", "tracker", "--stage", "student", "--teacher", "runs/t", "--recipe", "go2_locomotion"])
    assert a.func is track.cmd_train_tracker and a.teacher == "runs/t"
    assert main(["train", "tracker", "--stage", "student", "--recipe", "go2_locomotion"]) == 1   # no --teacher
    assert "needs --teacher" in capsys.readouterr().err
    assert main(["eval", "tracker", "--policy", str(runs["root"] / "student"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["kind"] == "student" and out["pooled"]["clips"] == 3     # walk, trot, turn: the tiny recipe holds none out
    assert set(out["joints"]) == set(load_robot("go2").joint_names)
    assert all(e["mae"] >= abs(e["bias"]) - 1e-9 for e in out["joints"].values())
    assert main(["eval", "tracker", "--policy", str(runs["root"] / "student"), "--joints"]) == 0
    assert "FL_calf_joint" in capsys.readouterr().out.split("per joint")[1]


def test_student_config_errors():
    from xmorph.errors import SpecError
    from xmorph.track.config import track_config

    base = {"robot": "go2", "observations": {"policy": {"projected_gravity": None}}}
    assert track_config(base).student.history == 1
    with pytest.raises(SpecError, match="track.student.histroy.*history"):
        track_config({**base, "student": {"histroy": 5}}, "r.yaml")
    with pytest.raises(SpecError, match="history"):
        track_config({**base, "student": {"history": 0}}, "r.yaml")


def test_old_checkpoint_configs_get_new_fields():
    from xmorph.track.student import _upgrade

    cfg = load_track_config("recipes/go2_locomotion.yaml", overrides=TINY)
    del cfg.student.__dict__["buffer_iterations"]
    del cfg.__dict__["student"]
    cfg = _upgrade(cfg)
    assert cfg.student.buffer_iterations == 4 and cfg.student.history == 1


def test_eval_windows_cut_clips_into_episodes():
    from xmorph.spec import load_robot
    from xmorph.track.evaluate import windows
    from xmorph.track.reference import synthetic_clip

    clip = synthetic_clip(load_robot("go2"), "walk", 25.0, 50.0, name="walk").slice(0, 1250)
    w = windows([clip], 10.0)
    assert [c.name for c in w] == ["walk@0s", "walk@10s", "walk@20s"] and [c.num_frames for c in w] == [500, 500, 250]
    assert torch.equal(w[1].joint_pos[0], clip.joint_pos[500])
    assert [c.num_frames for c in windows([clip.slice(0, 1100)], 10.0)] == [500, 500]    # a 2 s tail is dropped


def test_eval_refs_synth_seed_draws_unseen_clips_and_rejects_misuse():
    import dataclasses

    from xmorph.errors import XMorphError
    from xmorph.spec import load_robot
    from xmorph.track.evaluate import load_refs

    spec = load_robot("go2")
    cfg = load_track_config("recipes/go2_locomotion.yaml", overrides={"references": {"minutes": 0.2, "clip_s": 2.0}})
    own, _ = load_refs(None, dataclasses.replace(cfg, references=dataclasses.replace(cfg.references, held_out=0.0)),
                       spec)
    fresh, what = load_refs("synth:777", cfg, spec)
    assert "seed 777" in what and len(fresh) == len(own)
    moving = [c for c in fresh if c.name.startswith(("trot", "walk", "side_step", "turn"))]  # commands are drawn
    assert moving and not any(torch.equal(a.joint_pos, b.joint_pos) for a in moving for b in own
                              if a.num_frames == b.num_frames)
    with pytest.raises(XMorphError, match="integer seed"):
        load_refs("synth:abc", cfg, spec)
    with pytest.raises(XMorphError, match="recipe's own seed"):
        load_refs(f"synth:{cfg.references.seed}", cfg, spec)
    tiny = load_track_config("recipes/go2_locomotion.yaml", overrides=TINY)
    with pytest.raises(XMorphError, match="not 'synth'"):
        load_refs("synth:777", tiny, spec)


def test_eval_warns_when_recipe_changes_the_trained_physics(tmp_path, caplog):
    from xmorph.track.evaluate import load_policy

    trained = tmp_path / "go2_jd.yaml"
    trained.write_text("name: go2_jd\nextends: go2_locomotion\ntrack:\n  env: {joint_damping: 0.0}\n")
    ckpt = tmp_path / "checkpoint.pt"
    torch.save({"actor": {}, "recipe": str(trained)}, ckpt)
    with caplog.at_level("WARNING", logger="xmorph.eval"):
        assert load_policy(ckpt).cfg.env.joint_damping == 0.0                  # its own recipe: no warning
        assert not caplog.records
        assert load_policy(ckpt, "go2_locomotion").cfg.env.joint_damping is None
    assert "env.joint_damping 0.0 → None" in caplog.text and str(trained) in caplog.text


def test_servo_sag_benchmark_on_a_stand(tmp_path, capsys):
    """benchmarks/servo_sag.py: the reference's own joints as servo targets leave a standing Yuna below its
    reference (gravity against kp 100), every joint reported."""
    import json

    from conftest import load_benchmark
    from xmorph.motion.synth import synthesize
    from xmorph.spec import load_robot

    spec = load_robot("yuna")
    clip = synthesize(spec, "stand", seconds=2.0, seed=0, fps=1 / (spec.sim_dt * spec.decimation)).clip
    path = clip.save(tmp_path / "stand.npz")
    assert load_benchmark("servo_sag").main(["--recipe", "yuna_locomotion", "--clip", str(path), "--seconds", "1",
                                             "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["kp"] == 100.0 and set(r["joint_error_deg"]) == set(spec.joint_names)
    assert r["base_height_below_reference_cm"] > 0.5
