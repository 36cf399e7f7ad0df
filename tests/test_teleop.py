"""Live sim2sim (xmorph teleop): the reference player's stall policy, and the whole loop over real ZMQ sockets
with tiny untrained artifacts (a G1 → Go2 causal student and a Go2 student tracker), in real time."""

import json
import math

import numpy as np
import pytest
import torch

from xmorph.interfaces import Frame
from xmorph.interfaces.teleop import WINDOW, ReferencePlayer, Source, TeleopConfig, parse_stalls, teleop
from xmorph.spec import load_robot

DT, FPS = 0.02, 30.0


pytestmark = pytest.mark.usefixtures("one_thread")  # small models: 1 torch thread (tests/conftest.py)


# ----------------------------------------------------------------------------------------- the player (no sim)
def ref(seq, ts, x=None, yaw=0.0, n=12):
    """A reference frame whose joints all equal its stream time (so interpolation is checkable) moving +x."""
    x = ts if x is None else x
    return Frame("robot_ref", seq, ts, np.array([x, 0.0, 0.3]), np.array([0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]),
                 np.full(n, ts))


def player(**kw):
    args = dict(dt=DT, delay_s=0.1, source_fps=FPS, hold_s=0.5, blend_s=1.0) | kw
    return ReferencePlayer(load_robot("go2"), **args)


def feed(p, t0, t1, wall0, seq0=0):
    """Frames of stream time t0 … t1 (30 Hz) arriving on time (wall = wall0 + stream time − t0); returns the
    last seq and, per control tick, (wall, poses, active)."""
    out, seq = [], seq0
    ts, wall = t0, wall0
    tick = wall0
    while ts <= t1 + 1e-9:
        p.push(ref(seq, ts), wall)
        seq += 1
        ts += 1 / FPS
        wall = wall0 + (ts - t0)
        while tick < wall:
            out.append((tick, *p.window(tick)))
            tick += DT
    return seq, out


def test_player_interpolates_the_stream_delay_behind():
    p = player()
    _, ticks = feed(p, 0.0, 2.0, 100.0)
    wall, poses, active = ticks[-1]
    assert active and p.mode == "live" and len(poses) == WINDOW
    tau = wall - 100.0 - 0.1                                     # stream time = wall − delay
    for k, pose in enumerate(poses):
        np.testing.assert_allclose(pose.q, tau + k * DT, atol=1e-9)  # linear in time: interpolation is exact
    assert all(a for _, _, a in ticks[6:]) and not p.events[1:]      # on-time frames never starve


def test_player_pause_holds_then_continues_without_a_jump():
    p = player()
    seq, ticks = feed(p, 0.0, 1.0, 100.0)
    wall = ticks[-1][0]
    held = []
    for _ in range(15):                                          # a 0.3 s pause (< hold_s): the clock stops
        wall += DT
        held.append(p.window(wall))
    assert p.mode == "hold" and [e["event"] for e in p.events] == ["start", "hold"]
    np.testing.assert_allclose(held[-1][0][1].q, held[-5][0][1].q)  # the last reference is held
    last_q = held[-1][0][1].q[0]
    _, more = feed(p, 1.0 + 1 / FPS, 1.6, wall, seq0=seq)          # frames continue where they stopped
    assert p.mode == "live" and p.events[-1]["event"] == "resume"
    qs = [t[1][1].q[0] for t in more]
    assert qs[0] >= last_q - 1e-9 and max(np.diff(qs)) <= DT + 1e-6   # no jump: at most one step of stream time


def test_player_long_stall_stands_then_resumes_with_a_blend():
    p = player(hold_s=0.2, blend_s=0.4)
    spec = p.spec
    seq, ticks = feed(p, 0.0, 1.0, 100.0)
    wall = ticks[-1][0]
    before = ticks[-1][1][1]
    modes = []
    for _ in range(40):                                          # 0.8 s without a frame
        wall += DT
        poses, active = p.window(wall)
        modes.append((p.mode, active))
    assert [e["event"] for e in p.events] == ["start", "hold", "stand"]
    assert modes[-1] == ("stand", False)
    stand = poses[1]
    np.testing.assert_allclose(stand.q, spec.default_pose, atol=1e-9)           # fully blended to standing
    assert stand.pos[2] == pytest.approx(spec.nominal_base_height)
    assert stand.pos[0] == pytest.approx(before.pos[0], abs=0.05)              # where the reference stopped
    # frames back from a source whose root restarted elsewhere and turned: moved onto the current reference
    p.push(ref(seq, 1.5, x=7.0, yaw=1.0), wall + DT)
    poses, active = p.window(wall + DT)
    assert p.events[-1]["event"] == "resume" and not active
    np.testing.assert_allclose(poses[1].pos[:2], stand.pos[:2], atol=1e-6)
    np.testing.assert_allclose(poses[1].q, stand.q, atol=0.1)                   # the blend starts at standing


def test_player_restarts_on_a_jump_back_in_stream_time():
    p = player()
    seq, ticks = feed(p, 5.0, 6.0, 100.0)
    p.push(ref(0, 0.0), ticks[-1][0] + DT)
    assert p.events[-1]["event"] == "restart" and p.blend_from is not None


def test_parse_stalls():
    assert [(s.at_s, s.for_s) for s in parse_stalls(["5:2", "1:stop"])] == [(1.0, math.inf), (5.0, 2.0)]
    with pytest.raises(Exception, match="AT:FOR"):
        parse_stalls(["5"])


# ----------------------------------------------------------------------------------------- the whole loop
@pytest.fixture(scope="module")
def artifacts(tmp_path_factory):
    """A tiny G1 → Go2 causal run (one training step), a tiny untrained Go2 student run and a 2 s G1 clip."""
    from xmorph.causal.config import CausalConfig
    from xmorph.causal.data import Pair
    from xmorph.causal.trainer import train_causal
    from xmorph.motion.synth import synthesize
    from xmorph.track.config import load_track_config
    from xmorph.track.student import StudentNet, make_student_env, save_student

    torch.manual_seed(0)
    root = tmp_path_factory.mktemp("teleop")
    g1, go2 = load_robot("g1"), load_robot("go2")
    clips = [(synthesize(g1, "walk", seconds=2.0, seed=i).clip, synthesize(go2, "walk", seconds=2.0, seed=i).clip)
             for i in range(2)]
    clips[0][0].save(root / "g1_walk.npz")
    cfg = CausalConfig.from_mapping({"model": {"history": 8, "conv_channels": 8, "gru_hidden": 16, "head_hidden": 16},
                                     "train": {"batch_size": 4, "steps": 1, "rollout": 2, "threads": 1,
                                               "val_fraction": 0.5}})
    train_causal([Pair(f"walk{i}", s, t) for i, (s, t) in enumerate(clips)], root / "causal", cfg,
                 np.asarray(go2.joint_limits), task="go2_locomotion")
    # the authors' soft servos (kp 20): the untrained student sags and falls, which the stall test needs
    track = load_track_config("recipes/go2_locomotion_apex.yaml", overrides={
        "env": {"num_envs": 1, "threads": 1}, "student": {"hidden": [16]},
        "references": {"source": "synthetic", "kinds": ["walk"], "clips_per_kind": 1, "clip_s": 1.0, "held_out": 0.0}})
    env, layout = make_student_env(track, num_envs=1)
    net = StudentNet(layout["input_dim"], layout["num_actions"], [16])
    (root / "student").mkdir()
    save_student(root / "student" / "checkpoint.pt", 0, net, torch.optim.Adam(net.parameters()), env, track, layout, "none")
    return {"clip": root / "g1_walk.npz", "causal": root / "causal", "student": root / "student"}


def test_teleop_replays_a_clip_over_zmq_in_real_time(artifacts):
    from xmorph.interfaces import CausalRetargeter
    from xmorph.interfaces.teleop import load_student_policy

    policy = load_student_policy(artifacts["student"])
    source = Source(f"replay:{artifacts['clip']}")
    assert source.endpoint.startswith("tcp://127.0.0.1:")                       # a real socket
    # the untrained student sags onto its thighs: count no term as a fall here, so the run is one segment
    cfg = TeleopConfig(skip_start_s=0.5, skip_end_s=0.3, hold_s=0.2, blend_s=0.2,
                       ignore_terminations=("root_drift", "undesired_contact", "base_height", "orientation"))
    result = teleop(CausalRetargeter.from_run(artifacts["causal"]), policy, source, cfg)
    assert result["frames_received"] == 61 and result["dropped"] == 0 and result["malformed"] == 0
    # it sleeps to the 50 Hz control rate, never runs ahead of it, and a slower loop (a loaded machine) says so
    assert result["loop_hz"] <= 50.0 * 1.1
    assert result["loop_hz"] >= 50.0 * 0.9 or result["overruns"] > 0
    assert result["realtime_factor"] == pytest.approx(result["loop_hz"] * DT)
    assert result["ticks"] == len(result["clips"][0]) == len(result["clips"][1])
    lat = result["latency"]
    assert all(lat[k]["n"] > 0 and lat[k]["p99_ms"] >= lat[k]["p50_ms"] > 0 for k in lat)
    assert lat["total"]["p50_ms"] >= lat["physics_step"]["p50_ms"]
    pooled = result["metrics"]["pooled"]
    # ~60 measured frames at 50 Hz; a loop that overran (a loaded machine: 29 Hz, 15 frames, seen in session 18)
    # consumes the 2 s stream in fewer, slower ticks
    assert pooled["frames"] > (30 if result["overruns"] == 0 else 0)
    assert all(math.isfinite(pooled[k]) for k in ("joint_mae", "root_vel_rmse", "foot_slip"))
    for seg in result["metrics"]["clips"]:      # each active segment minus the named startup / shutdown buffers
        assert seg["frames"] == round(seg["clip_s"] / 0.02) - round(0.5 / 0.02) - round(0.3 / 0.02)
    events = [e["event"] for e in result["events"]]
    assert events[0] == "start" and events[-1] == "stop" and "stand" in events   # the clip's end: hold, stand, stop


def test_sim_tracker_on_a_clips_windows_is_the_offline_rollout(artifacts):
    """The live world fed a clip one WINDOW at a time (as the loop does) moves exactly as `xmorph eval tracker`'s
    rollout on the whole clip: the reference window gives the student the same observations."""
    from xmorph.interfaces.teleop import Pose, SimTracker, load_student_policy
    from xmorph.motion.synth import synthesize
    from xmorph.track.evaluate import EvalProtocol, rollout

    policy = load_student_policy(artifacts["student"])
    clip = synthesize(load_robot("go2"), "walk", seconds=1.5, seed=1, fps=1 / DT).clip
    offline = rollout(policy, [clip], EvalProtocol(ignore_terminations=("root_drift",)))[0].executed
    poses = [Pose(*(x[i].double().numpy() for x in (clip.joint_pos, clip.root_pos, clip.root_quat)))
             for i in range(len(clip))]
    live = SimTracker(policy, poses[:WINDOW])
    live.place(live.library(poses[:WINDOW]))
    states = [live.state()]
    for t in range(min(len(clip) - WINDOW, len(offline) - 1)):
        fell = live.step(live.act(), live.library(poses[t:t + WINDOW]))
        states.append(live.state())
        if fell:
            break
    n = len(states)
    assert n > 10
    np.testing.assert_allclose(np.stack([s.q for s in states]), offline.joint_pos[:n].double().numpy(), atol=1e-6)
    np.testing.assert_allclose(np.stack([s.pos for s in states]), offline.root_pos[:n].double().numpy(), atol=1e-6)


def test_teleop_command_survives_a_stalling_source(artifacts, capsys, tmp_path):
    from xmorph.cli import main
    from xmorph.motion.clip import MotionClip

    code = main(["teleop", "--robot", "go2", "--source", f"replay:{artifacts['clip']}", "--causal",
                 str(artifacts["causal"]), "--student", str(artifacts["student"]), "--stall", "1.0:1.0", "--hold", "0.2",
                 "--blend", "0.3", "--skip-start", "0.3", "--skip-end", "0.2", "--save", str(tmp_path), "--json"])
    assert code == 0
    result = json.loads(capsys.readouterr().out)
    reference = MotionClip.load(tmp_path / "reference.npz")
    assert len(reference) == len(MotionClip.load(tmp_path / "executed.npz")) == result["ticks"]
    spec = load_robot("go2")       # during the stall the reference reached the standing pose
    assert np.abs(reference.joint_pos.numpy() - spec.default_pose).max(-1).min() < 1e-6
    events = [e["event"] for e in result["events"] if e["event"] != "fall"]
    assert events[:4] == ["start", "hold", "stand", "resume"] and events[-1] == "stop", events
    assert result["falls"] and sum(e["event"] == "fall" for e in result["events"]) == len(result["falls"])
    assert all(f["terms"] for f in result["falls"])     # the untrained student falls, is placed back, goes on
    assert result["frames_received"] == 61 and len(result["metrics"]["clips"]) >= 2   # the stall splits the segment
    assert set(result["latency"]) == {"receive_decode", "causal_retargeter", "reference_assembly", "policy",
                                      "physics_step", "total"}


def test_teleop_restep_plants_the_streamed_feet_and_times_it(artifacts, capsys, tmp_path):
    """--restep re-steps the stream causally (xmorph.causal.restep) and adds its latency row; --restep DIR takes a
    correct stage's settings, and says so when that stage did not re-step."""
    import json as _json

    from xmorph.cli import main

    args = ["teleop", "--robot", "go2", "--source", f"replay:{artifacts['clip']}", "--causal", str(artifacts["causal"]),
            "--student", str(artifacts["student"]), "--skip-start", "0.3", "--skip-end", "0.2", "--json"]
    assert main([*args, "--restep"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["restep"]["enabled"] and result["latency"]["restep"]["n"] > 0
    assert list(result["latency"]) == ["receive_decode", "causal_retargeter", "restep", "reference_assembly",
                                       "policy", "physics_step", "total"]
    (tmp_path / "stage.json").write_text(_json.dumps({"figures": {"restep": {"enabled": False}}}))
    assert main([*args, "--restep", str(tmp_path)]) == 1
    assert "did not re-step its references" in capsys.readouterr().err


def test_teleop_command_checks_the_robot(artifacts):
    from xmorph.cli import main

    assert main(["teleop", "--robot", "yuna", "--source", f"replay:{artifacts['clip']}", "--causal",
                 str(artifacts["causal"]), "--student", str(artifacts["student"])]) == 1


def test_torchscript_student_acts_like_the_in_library_one(artifacts):
    from tensordict import TensorDict

    from xmorph.interfaces.teleop import load_student_policy
    from xmorph.track.export import export_student

    export_student(artifacts["student"])
    lib, ts = load_student_policy(artifacts["student"]), load_student_policy(artifacts["student"], torchscript=True)
    assert isinstance(ts.net, torch.jit.ScriptModule) and ts.layout == lib.layout
    td = TensorDict({"student_obs": torch.randn(3, lib.layout["input_dim"])}, [3])
    torch.testing.assert_close(ts.act(td), lib.act(td))


def test_teleop_latency_benchmark_runs_untrained_trained_size_networks(capsys):
    """benchmarks/teleop_latency.py: the loop over real ZMQ with the default-sized untrained pair, every stage timed
    (with --restep, the causal re-stepping too)."""
    from conftest import load_benchmark

    assert load_benchmark("teleop_latency").main(["--robot", "go2", "--seconds", "2", "--restep", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["robot"] == "go2" and r["weights"] == "untrained" and r["ticks"] > 0 and r["restep"]["enabled"]
    assert set(r["latency"]) == {"receive_decode", "causal_retargeter", "restep", "reference_assembly", "policy",
                                 "physics_step", "total"}
    assert r["realtime_factor"] == pytest.approx(r["loop_hz"] * DT)
