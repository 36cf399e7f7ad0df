"""Streaming runtime, wire schema and ZMQ transport (real sockets on 127.0.0.1, every wait bounded)."""

import copy
import threading

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from conftest import load_benchmark
from xmorph.causal import build_student
from xmorph.causal.config import ModelConfig
from xmorph.causal.data import causal_source_features, synthetic_pairs
from xmorph.causal.trainer import fit_stats
from xmorph.interfaces import CausalRetargeter, Frame, MessageError, clip_frames, decode, encode
from xmorph.interfaces.zmq_io import SOURCE_TOPIC, Publisher, collect, replay, run_bridge

ENDPOINT = "tcp://127.0.0.1:*"


pytestmark = pytest.mark.usefixtures("one_thread")  # small models: 1 torch thread (tests/conftest.py)


@pytest.fixture(scope="module")
def toy():
    torch.manual_seed(0)
    pairs, limits = synthetic_pairs(num_clips=2, frames=60)
    src, tgt = fit_stats(pairs, False)
    student = build_student(src.mean.numel(), tgt.mean.numel(),
                            ModelConfig(history=8, conv_channels=16, gru_hidden=32, head_hidden=32)).eval()
    meta = {"fps": 30.0, "source_joints": pairs[0].source.joint_names, "target_joints": pairs[0].target.joint_names,
            "limits": (limits * 10).tolist(), "start_height": 0.4}
    return pairs, student, src, tgt, meta


def make(toy):
    _, student, src, tgt, meta = toy
    return CausalRetargeter(student, src, tgt, meta)


def frame(seq, ts, n=6, value=0.1):
    return Frame("g1_frame", seq, ts, np.array([0.0, 0, 0.75]), np.array([0.0, 0, 0, 1]), np.full(n, value))


@pytest.mark.parametrize("encoding", ["json", "binary"])
def test_schema_roundtrip(encoding):
    f = Frame("robot_ref", 7, 1.25, np.array([1.0, 2, 3]), np.array([0.0, 0, 0.6, 0.8]), np.linspace(-1, 1, 12))
    back = decode(encode(f, encoding))
    assert (back.kind, back.seq, back.timestamp) == ("robot_ref", 7, 1.25)
    np.testing.assert_allclose(back.dof_pos, f.dof_pos, atol=1e-6)
    np.testing.assert_allclose(back.root_rot, f.root_rot, atol=1e-6)


@pytest.mark.parametrize("payload", [b"", b"{", b'{"schema": "xmorph.stream", "version": 2}', b"XM\x01",
                                     b'{"schema": "xmorph.stream", "version": 1, "kind": "g1_frame", "seq": 0}',
                                     b"garbage", encode(frame(0, 0.0), "binary")[:-4],
                                     encode(frame(0, 0.0, value=float("nan")), "json"),
                                     encode(frame(0, 0.0, value=float("nan")), "binary")])
def test_malformed_messages_raise(payload):
    with pytest.raises(MessageError):
        decode(payload)


def stream_and_module(student, src, tgt, meta, clip):
    """(the runtime's frames for ``clip``, the module's whole-clip output [T, C] denormalised)."""
    rt = CausalRetargeter(student, src, tgt, meta)
    outs = [rt.step(f) for f in clip_frames(clip)]
    x = src.normalize(causal_source_features(clip)).float()
    with torch.no_grad():
        td = student.set_recurrent_mode(True)(TensorDict({"source": x[None]}, [1, x.shape[0]]))
    return rt, outs, tgt.denormalize(td["target"][0].double()).numpy()


@pytest.mark.parametrize("recurrence", ["stream", "window"])
def test_runtime_matches_the_module(toy, recurrence):
    pairs, student, src, tgt, meta = toy
    if recurrence == "window":
        torch.manual_seed(0)
        student = build_student(src.mean.numel(), tgt.mean.numel(),
                                ModelConfig(history=8, conv_channels=16, gru_hidden=32, head_hidden=32,
                                            recurrence="window")).eval()
    rt, outs, ref = stream_and_module(student, src, tgt, meta, pairs[0].source)
    got = np.stack([o.dof_pos for o in outs])
    np.testing.assert_allclose(got, ref[:, :4], atol=1e-4)
    assert rt.faults == {} and all(o.is_finite() for o in outs)


def test_runtime_height_channel_sets_the_root_height():
    """With ``target_height`` the published root height is the student's height channel, frame by frame."""
    torch.manual_seed(0)
    pairs, limits = synthetic_pairs(num_clips=2, frames=40)
    src, tgt = fit_stats(pairs, True)
    student = build_student(src.mean.numel(), tgt.mean.numel(),
                            ModelConfig(history=8, conv_channels=16, gru_hidden=32, head_hidden=32,
                                        target_height=True)).eval()
    meta = {"fps": 30.0, "source_joints": pairs[0].source.joint_names, "target_joints": pairs[0].target.joint_names,
            "limits": (limits * 10).tolist(), "start_height": 5.0, "target_height": True}
    _, outs, module = stream_and_module(student, src, tgt, meta, pairs[0].source)
    height = module[:, -1]
    np.testing.assert_allclose([o.root_pos[2] for o in outs], height, atol=1e-4)
    assert abs(outs[-1].root_pos[2] - 5.0) > 1.0       # not the start height the leaky integration would pull to


def test_runtime_faults(toy):
    rt = make(toy)
    assert rt.step(frame(0, 0.0)) is not None
    assert rt.step(frame(1, 1 / 30)) is not None
    assert rt.step(frame(1, 1 / 30)) is None                       # duplicate
    assert rt.step(frame(2, 0.5 / 30)) is None                     # out of order
    assert rt.step(frame(4, 3 / 30)) is not None                   # two dropped
    assert rt.step(frame(5, 4 / 30, value=float("nan"))) is None   # NaN input
    assert rt.step(frame(5, 4 / 30, n=3)) is None                  # wrong dof count
    assert rt.step(frame(0, 0.0)) is not None                      # the source restarted
    assert rt.faults == {"duplicate": 1, "out_of_order": 1, "dropped": 1, "nonfinite_input": 1, "wrong_dof": 1,
                         "restart": 1}
    _, student, src, tgt, meta = toy
    bad = CausalRetargeter(copy.deepcopy(student), src, tgt, meta)
    with torch.no_grad():
        for p in bad.net.head.parameters():
            p.fill_(float("nan"))
    assert bad.step(frame(0, 0.0)) is None and bad.faults["nonfinite_output"] == 1


def _pipeline(rt, source_frames, rate, encoding, inject=None):
    """replay (thread) → bridge (thread) → collector (here); returns (references, bridge stats, replay stats)."""
    src_pub = Publisher(ENDPOINT, SOURCE_TOPIC, encoding)
    from xmorph.interfaces.zmq_io import REF_TOPIC

    ref_pub = Publisher(ENDPOINT, REF_TOPIC, encoding)
    result = {}
    bridge = threading.Thread(target=lambda: result.setdefault("bridge", run_bridge(
        rt, src_pub.endpoint, "", encoding, idle_timeout_s=1.0, first_timeout_s=10.0, wait_output_s=5.0,
        publisher=ref_pub)), daemon=True)

    def source():
        if inject:
            src_pub.wait_for_subscriber(5.0)
            for payload in inject:
                src_pub.send_raw(payload)
        result["replay"] = replay(source_frames, "", rate, encoding, publisher=src_pub)

    feeder = threading.Thread(target=source, daemon=True)
    bridge.start()
    feeder.start()
    refs = collect(ref_pub.endpoint, max_frames=len(source_frames), idle_timeout_s=2.0, first_timeout_s=10.0)
    feeder.join(10)
    bridge.join(10)
    assert not bridge.is_alive() and not feeder.is_alive()
    src_pub.close()
    ref_pub.close()
    return refs, result["bridge"], result["replay"]


@pytest.mark.parametrize("encoding", ["binary", "json"])
def test_zmq_pipeline_unthrottled_with_faults(toy, encoding):
    pairs = toy[0]
    frames = clip_frames(pairs[0].source)
    restart = clip_frames(pairs[1].source)[:20]                     # the source restarts: seq and time from 0
    dup = frames[29]
    stream = frames[:30] + [dup] + frames[30:] + restart
    junk = [b"junk", b'{"schema": "xmorph.stream"}', encode(frame(0, 0.0, value=float("nan")), encoding)]
    rt = make(toy)
    refs, stats, sent = _pipeline(rt, stream, 0.0, encoding, inject=junk)
    assert sent.published == len(stream)
    assert stats.received == len(stream) + len(junk)
    assert stats.malformed == 3 and rt.faults["duplicate"] == 1 and rt.faults["restart"] == 1
    assert len(refs) == len(frames) + len(restart) == stats.published
    assert all(r.is_finite() for r in refs)
    assert [r.seq for r in refs] == [f.seq for f in frames] + [f.seq for f in restart]


def test_zmq_pipeline_30hz_loses_nothing(toy):
    frames = clip_frames(toy[0][0].source)[:30]
    refs, stats, sent = _pipeline(make(toy), frames, 30.0, "binary")
    assert [r.seq for r in refs] == list(range(30)) and stats.faults == {}
    assert 0.8 < sent.elapsed_s < 2.0


def test_causal_accuracy_benchmark_reports_root_height_and_feet(tmp_path, capsys):
    """benchmarks/causal_accuracy.py on a one-step G1 → Go2 run with a height channel: the root z RMSE is the
    runtime's published height against the reference's, and the feet are Table 1's metrics of both sides."""
    import json

    from xmorph.causal.config import CausalConfig
    from xmorph.causal.data import Pair, save_pairs
    from xmorph.causal.evaluate import FEET_KEYS
    from xmorph.causal.trainer import train_causal
    from xmorph.metrics import reference_metrics_batch
    from xmorph.motion.synth import synthesize
    from xmorph.spec import load_robot

    g1, go2 = load_robot("g1"), load_robot("go2")
    pairs = [Pair(f"walk{i}", synthesize(g1, "walk", seconds=2.0, seed=i).clip,
                  synthesize(go2, "walk", seconds=2.0, seed=i).clip) for i in range(2)]
    cfg = CausalConfig.from_mapping({"model": {"history": 8, "conv_channels": 8, "gru_hidden": 16, "head_hidden": 16,
                                               "target_height": True},
                                     "train": {"batch_size": 4, "steps": 1, "rollout": 2, "threads": 1,
                                               "val_fraction": 0.5}})
    train_causal(pairs, tmp_path / "run", cfg, np.asarray(go2.joint_limits), task="go2_locomotion")
    save_pairs(tmp_path / "pairs", pairs)
    bench = load_benchmark("causal_accuracy")
    assert bench.main(["--run", str(tmp_path / "run"), "--source", str(tmp_path / "pairs" / "source"),
                       "--reference", str(tmp_path / "pairs" / "target"), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    rt = CausalRetargeter.from_run(tmp_path / "run")
    z = np.array([rt.step(f).root_pos[2] for f in clip_frames(pairs[0].source)])
    z_ref = pairs[0].target.root_pos[:, 2].double().numpy()
    assert report["clips"]["walk0"]["root_height_rmse_cm"] == pytest.approx(100 * np.sqrt(np.mean((z - z_ref) ** 2)))
    reference = reference_metrics_batch([p.target for p in pairs])
    assert report["feet"]["reference"] == {k: pytest.approx(reference[k]) for k in FEET_KEYS}
    assert 0.0 <= report["feet"]["streamed"]["near_ground_fraction"] <= 1.0
    # --restep: the same stream re-stepped causally (xmorph.causal.restep) plants its feet; the root is kept
    assert bench.main(["--run", str(tmp_path / "run"), "--source", str(tmp_path / "pairs" / "source"),
                       "--reference", str(tmp_path / "pairs" / "target"), "--restep", "--save", str(tmp_path / "out"),
                       "--json"]) == 0
    restepped = json.loads(capsys.readouterr().out)
    from xmorph.motion.clip import MotionClip

    saved = MotionClip.load(tmp_path / "out" / "walk0.npz")                      # the re-stepped stream, as scored
    assert saved.num_frames == pairs[0].source.num_frames and saved.robot == "go2"
    assert restepped["feet"]["streamed"]["foot_slip"] < 0.5 * report["feet"]["streamed"]["foot_slip"]
    assert restepped["pooled"]["root_vel_rmse"] == pytest.approx(report["pooled"]["root_vel_rmse"])


def test_evaluate_streaming_names_a_reference_that_does_not_match_its_source(toy):
    from xmorph.causal.evaluate import evaluate_streaming
    from xmorph.errors import XMorphError

    pair = toy[0][0]
    short = pair.target.slice(0, pair.target.num_frames - 5)
    short.name = "walk_short"
    with pytest.raises(XMorphError, match=r"walk_short: the reference has 55 frames .* source 60"):
        evaluate_streaming(make(toy), [pair.source], [short])
