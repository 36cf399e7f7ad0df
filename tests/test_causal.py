"""Causal student: config, batch-vs-streaming equivalence, losses, a training smoke test."""

import math

import numpy as np
import pytest
import torch
from tensordict import TensorDict

from xmorph.causal import CausalConfig, CausalLoss, advance, build_student
from xmorph.causal.config import ModelConfig
from xmorph.causal.data import causal_source_features, load_pairs, save_pairs, synthetic_pairs
from xmorph.causal.losses import joint_limit_loss, smoothness_loss, total_loss
from xmorph.errors import SpecError

pytestmark = pytest.mark.usefixtures("one_thread")  # small models: 1 torch thread (tests/conftest.py)


SMALL = {"history": 8, "conv_channels": 32, "gru_hidden": 48, "head_hidden": 48, "dropout": 0.0}


def test_config_defaults_are_table7():
    cfg = CausalConfig()
    assert (cfg.model.history, cfg.model.prev_outputs, cfg.model.conv_channels, cfg.model.conv_kernel,
            cfg.model.gru_hidden) == (24, 2, 128, 3, 256)
    assert (cfg.loss.joint_imitation, cfg.loss.root_motion, cfg.loss.smoothness, cfg.loss.joint_limits) == \
        (5.0, 1.0, 0.5, 0.01)
    assert (cfg.train.batch_size, cfg.train.lr, cfg.train.weight_decay, cfg.train.epochs) == (256, 5e-4, 1e-4, 50)
    assert CausalConfig.from_dict(cfg.to_dict()) == cfg


def test_config_unknown_key_names_file_and_key():
    with pytest.raises(SpecError) as err:
        CausalConfig.from_mapping({"model": {"gru_hiden": 3}}, "r.yaml", "causal")
    assert err.value.key == "causal.model.gru_hiden" and "gru_hidden" in err.value.fix
    with pytest.raises(SpecError) as err:
        CausalConfig.from_mapping({"modle": {}}, "r.yaml", "causal")
    assert err.value.key == "causal.modle" and err.value.problem == "unknown key" and "valid:" in err.value.fix
    with pytest.raises(SpecError):
        CausalConfig.from_mapping({"train": {"lr": "fast"}}, "r.yaml", "causal")
    with pytest.raises(SpecError) as err:
        CausalConfig.from_mapping({"train": {"time_budget_s": -5}}, "r.yaml", "causal")
    assert err.value.key == "causal.train.time_budget_s" and "0 for no limit" in err.value.fix
    assert CausalConfig.from_mapping({"train": {"lr": 1}}).train.lr == 1.0


@pytest.mark.parametrize("recurrence", ["stream", "window"])
@pytest.mark.parametrize("size", ["small", "paper"])
def test_whole_clip_equals_frame_by_frame(size, recurrence):
    torch.manual_seed(0)
    cfg = ModelConfig(**SMALL, recurrence=recurrence) if size == "small" else ModelConfig(recurrence=recurrence)
    model = build_student(11, 7, cfg).eval()
    b, t = (2, 30) if size == "small" else (1, 40)
    src = torch.randn(b, t, 11)
    with torch.no_grad():
        seq = model.set_recurrent_mode(True)(TensorDict({"source": src}, [b, t]))
        state, outs = TensorDict({}, [b]), []
        for i in range(t):
            td = state.update({"source": src[:, i]})
            model(td)
            outs.append(td["target"])
            state = advance(td)
        # the whole-clip path also continues a stream: the second half from the state after the first
        half = t // 2
        first = model.set_recurrent_mode(True)(TensorDict({"source": src[:, :half]}, [b, half]))
        cont = TensorDict({k: first["next", k][:, -1:].expand(b, t - half, *first["next", k].shape[2:])
                           for k in model.state_keys}, [b, t - half]).update({"source": src[:, half:]})
        second = model.set_recurrent_mode(True)(cont)
    torch.testing.assert_close(seq["target"], torch.stack(outs, 1), atol=1e-5, rtol=1e-5)
    torch.testing.assert_close(torch.cat([first["target"], second["target"]], 1), seq["target"], atol=1e-5, rtol=1e-5)
    torch.testing.assert_close(seq["next", "src_history"][:, -1], state["src_history"])
    torch.testing.assert_close(seq["next", "prev_target"][:, -1], state["prev_target"], atol=1e-5, rtol=1e-5)
    context = cfg.conv_kernel - 1 if recurrence == "stream" else cfg.history - 1
    assert state["src_history"].shape == (b, context, 11)
    if recurrence == "stream":
        assert state["recurrent_state"].shape == (b, 1, cfg.gru_hidden)
        torch.testing.assert_close(seq["next", "recurrent_state"][:, -1], state["recurrent_state"], atol=1e-5, rtol=1e-5)
    else:
        assert "recurrent_state" not in state.keys()


def test_stream_step_is_one_conv_column_and_one_gru_step():
    """The fast runtime step equals the module step; the stream's state does not grow with the history."""
    from xmorph.causal.model import StreamStep

    torch.manual_seed(0)
    for history in (8, 48):
        model = build_student(11, 7, ModelConfig(**{**SMALL, "history": history})).eval()
        net, fast = model.net, StreamStep(model.net)
        assert net.context == 2
        frames, h, prev = torch.randn(3, 3, 11), torch.randn(3, 48), torch.randn(3, 2, 7)
        with torch.inference_mode():
            y, h1 = net.step(frames, h, prev)
            y2, h2 = fast(frames, h, prev)
            _, h_seq = net.gru(net._conv(frames), h[None])
        torch.testing.assert_close(y, y2)
        torch.testing.assert_close(h1, h2)
        torch.testing.assert_close(h1, h_seq[0], atol=1e-6, rtol=1e-5)


def test_training_warm_up_matches_the_stream_warm_start():
    """At a clip start, the trainer's zero-started GRU over the padded history gives the stream's GRU states."""
    from xmorph.causal.trainer import Prepared, WindowSampler

    torch.manual_seed(0)
    net = build_student(5, 3, ModelConfig(**SMALL)).net.eval()
    clip = torch.randn(12, 5)
    sampler = WindowSampler(Prepared(["a"], [clip], [torch.randn(12, 3)]), net.history, net.prev_outputs, 12)
    src, _ = sampler.sample(1, torch.Generator().manual_seed(0))       # the only 12-frame rollout starts at 0
    with torch.no_grad():
        train_h = net.encode_sequence(src)[:, -12:]
        history, h, _ = net.initial_state(clip[:1])
        frames, stream_h = torch.cat([history, clip[:1, None]], 1), []
        for t in range(12):
            frames = torch.cat([frames[:, 1:], clip[None, t:t + 1]], 1) if t else frames
            h = net.cell(frames, h)
            stream_h.append(h)
    torch.testing.assert_close(train_h[0], torch.cat(stream_h), atol=1e-5, rtol=1e-5)


def test_config_recurrence_is_checked():
    assert CausalConfig().model.recurrence == "stream"
    with pytest.raises(SpecError) as err:
        CausalConfig.from_mapping({"model": {"recurrence": "bidirectional"}}, "r.yaml", "causal")
    assert err.value.key == "causal.model.recurrence" and "window" in err.value.fix


@pytest.mark.parametrize("recurrence", ["stream", "window"])
def test_is_init_resets_state(recurrence):
    torch.manual_seed(0)
    model = build_student(5, 3, ModelConfig(**SMALL, recurrence=recurrence)).eval()
    x = torch.randn(1, 5)
    context = 2 if recurrence == "stream" else 7
    with torch.no_grad():
        fresh = model(TensorDict({"source": x}, [1]))["target"]
        stale = TensorDict({"src_history": torch.randn(1, context, 5), "prev_target": torch.randn(1, 2, 3),
                            "recurrent_state": torch.randn(1, 1, 48),
                            "source": x, "is_init": torch.ones(1, 1, dtype=torch.bool)}, [1])
        torch.testing.assert_close(model(stale)["target"], fresh)
        stale["is_init"][:] = False
        assert not torch.allclose(model(stale)["target"], fresh)


def test_first_frame_is_the_same_in_both_readings():
    """The stream's warm start runs the GRU over the still window: the first output equals the windowed model's."""
    torch.manual_seed(0)
    stream = build_student(5, 3, ModelConfig(**SMALL)).eval()
    window = build_student(5, 3, ModelConfig(**SMALL, recurrence="window")).eval()
    window.net.load_state_dict(stream.net.state_dict())
    x = torch.randn(2, 5)
    with torch.no_grad():
        torch.testing.assert_close(stream(TensorDict({"source": x}, [2]))["target"],
                                   window(TensorDict({"source": x}, [2]))["target"], atol=1e-5, rtol=1e-5)


def test_losses():
    t = torch.zeros(2, 5, 6)
    assert smoothness_loss(t + torch.arange(5.0)[:, None], t) > 0
    assert smoothness_loss(t + 3.0, t) == 0                      # a constant offset is not jitter
    limits = torch.tensor([[-1.0, 1.0]])
    assert joint_limit_loss(torch.tensor([[0.85]]), limits, 0.9) == 0
    assert math.isclose(joint_limit_loss(torch.tensor([[1.0]]), limits, 0.9).item(), 0.01, rel_tol=1e-5)
    loss = CausalLoss(2, torch.zeros(6), torch.ones(6), torch.tensor([[-1.0, 1.0]] * 2))
    target = torch.randn(3, 4, 6)
    terms = loss(TensorDict({"pred": target.clone(), "target": target}, [3]))
    assert set(terms.keys()) == {"loss_joint_imitation", "loss_root_motion", "loss_smoothness", "loss_joint_limits"}
    assert terms["loss_joint_imitation"] == 0 and terms["loss_root_motion"] == 0 and terms["loss_smoothness"] == 0
    pred = target.clone()
    pred[..., :2] += 0.1
    pred[..., 2:] += 0.2
    terms = loss(TensorDict({"pred": pred, "target": target}, [3]))
    assert math.isclose(terms["loss_joint_imitation"].item(), 5.0 * 0.01, rel_tol=1e-4)
    assert math.isclose(terms["loss_root_motion"].item(), 1.0 * 0.04, rel_tol=1e-4)
    assert total_loss(terms) > 0


def test_causal_source_features_use_the_past_only():
    pairs, _ = synthetic_pairs(num_clips=1, frames=20)
    clip = pairs[0].source
    full = causal_source_features(clip)
    cut = causal_source_features(clip.slice(0, 10))
    torch.testing.assert_close(full[:10], cut)                   # frame t never needs frame t+1
    assert torch.all(full[0, 6:] == 0)


def test_pairs_roundtrip(tmp_path):
    pairs, _ = synthetic_pairs(num_clips=2, frames=12)
    back = load_pairs(save_pairs(tmp_path, pairs))
    assert [p.name for p in back] == ["clip0", "clip1"]
    torch.testing.assert_close(back[0].target.joint_pos, pairs[0].target.joint_pos)


def test_training_smoke_resume_and_learns(tmp_path):
    from xmorph.causal.trainer import load_student, train_causal

    pairs, limits = synthetic_pairs(num_clips=5, frames=90, delay=2, seed=1)
    cfg = CausalConfig.from_mapping({"model": SMALL, "train": {"batch_size": 16, "steps": 2, "rollout": 4,
                                                               "threads": 1, "val_fraction": 0.2, "log_every": 1}})
    seen = []
    summary = train_causal(pairs, tmp_path, cfg, limits, progress=seen.append)
    assert summary["steps"] == 2 and [r["step"] for r in seen] == [1, 2]
    assert (tmp_path / "checkpoint.pt").exists() and (tmp_path / "metrics.jsonl").exists()
    before = summary["val"]["joint_mae_deg"]
    more = cfg.with_overrides({"train.steps": 150, "train.lr": 3e-3, "train.log_every": 50, "train.val_every": 150})
    summary = train_causal(pairs, tmp_path, more, limits, resume=True)
    assert summary["steps"] == 150
    assert summary["val"]["joint_mae_deg"] < 0.5 * before
    student, meta, _, _, _ = load_student(tmp_path)
    assert meta["target_joints"] == pairs[0].target.joint_names and not student.training
    assert np.allclose(meta["limits"], limits) and student.net.stateful
    state = torch.load(tmp_path / "checkpoint.pt", weights_only=False)   # a checkpoint from before `recurrence`
    del state["config"]["model"]["recurrence"]
    torch.save(state, tmp_path / "old.pt")
    assert not load_student(tmp_path / "old.pt")[0].net.stateful



def test_time_budget_stops_the_causal_training(tmp_path):
    from xmorph.causal.trainer import train_causal

    pairs, limits = synthetic_pairs(num_clips=3, frames=60, seed=2)
    cfg = CausalConfig.from_mapping({"model": SMALL, "train": {"batch_size": 8, "steps": 50, "rollout": 2, "threads": 1,
                                                               "val_fraction": 0.34, "time_budget_s": 1e-9}})
    summary = train_causal(pairs, tmp_path, cfg, limits)
    assert summary["steps"] == 1 and summary["stopped_by"] == "time_budget" and summary["last"]["val"]
    assert torch.load(tmp_path / "checkpoint.pt", weights_only=False)["step"] == 1

def test_train_causal_command(tmp_path, capsys):
    import argparse
    import json

    from xmorph.commands.causal import add_train_causal

    pairs, _ = synthetic_pairs(num_clips=3, frames=40)
    save_pairs(tmp_path / "pairs", pairs)
    parser = argparse.ArgumentParser()
    add_train_causal(parser.add_subparsers())
    small = [f"model.{k}={v}" for k, v in SMALL.items()]
    args = parser.parse_args(["causal", "--corrector", str(tmp_path), "--out", str(tmp_path / "run"), "--steps", "2",
                              "--json", "--set", "train.batch_size=8", "--set", "train.threads=1",
                              *sum([["--set", s] for s in small], [])])
    assert args.func(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["steps"] == 2 and out["pairs"].endswith("pairs")
