"""``bench causal``: per-frame latency of the paper-sized student and the end-to-end ZMQ rate.

Latency is one step at batch 1 (24-frame history, 2 previous outputs; G1 29 joints → Go2 12 joints,
33 → 16 channels), ``threads`` torch threads, after warm-up; p50/p99 over ``frames`` steps. Variants:
``eager`` (no_grad), ``inference_mode``, ``jit_trace`` (torch.jit.trace + freeze), ``compile``
(torch.compile, opt-in: minutes to compile on a small CPU) and ``runtime`` (the full
CausalRetargeter.step: online features, network, root integration).
"""

from __future__ import annotations

import threading
import time

import numpy as np
import torch
from torch import nn

from xmorph.causal.config import ModelConfig
from xmorph.causal.model import CausalStudentNet, build_student
from xmorph.motion.dataset import FeatureStats

G1_JOINTS, GO2_JOINTS = 29, 12


class _Step(nn.Module):
    def __init__(self, net: CausalStudentNet):
        super().__init__()
        self.net = net

    def forward(self, frames: torch.Tensor, prev: torch.Tensor) -> torch.Tensor:
        return self.net.decode(self.net.encode(frames), prev)


def _percentiles(times: list[float]) -> dict[str, float]:
    ms = np.asarray(times) * 1e3
    return {"p50_ms": round(float(np.percentile(ms, 50)), 4), "p99_ms": round(float(np.percentile(ms, 99)), 4),
            "mean_ms": round(float(ms.mean()), 4)}


def _time(fn, frames: int, warmup: int) -> dict[str, float]:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return _percentiles(times)


def toy_retargeter(source_joints: int = G1_JOINTS, target_joints: int = GO2_JOINTS, cfg: ModelConfig | None = None):
    """A paper-sized, randomly initialised CausalRetargeter (latency does not depend on the weights)."""
    from xmorph.interfaces.runtime import CausalRetargeter

    torch.manual_seed(0)
    cs, ct = source_joints + 4, target_joints + 4
    student = build_student(cs, ct, cfg or ModelConfig()).eval()
    stats = [FeatureStats(torch.zeros(c, dtype=torch.float64), torch.ones(c, dtype=torch.float64), [str(i) for i in range(c)])
             for c in (cs, ct)]
    meta = {"fps": 30.0, "source_joints": [f"s{i}" for i in range(source_joints)],
            "target_joints": [f"t{i}" for i in range(target_joints)], "start_height": 0.3}
    return CausalRetargeter(student, stats[0], stats[1], meta)


def bench_latency(frames: int = 2000, warmup: int = 200, threads: int = 1, compile: bool = False) -> dict:
    previous = torch.get_num_threads()
    torch.set_num_threads(threads)
    try:
        rt = toy_retargeter()
        net = rt.net
        step = _Step(net).eval()
        x = torch.randn(1, net.history, net.source_dim)
        prev = torch.zeros(1, net.prev_outputs, net.target_dim)
        rows = []
        with torch.no_grad():
            rows.append({"method": "eager", **_time(lambda: step(x, prev), frames, warmup)})
        with torch.inference_mode():
            rows.append({"method": "inference_mode", **_time(lambda: step(x, prev), frames, warmup)})
        with torch.no_grad():
            traced = torch.jit.freeze(torch.jit.trace(step, (x, prev)))
            rows.append({"method": "jit_trace", **_time(lambda: traced(x, prev), frames, warmup)})
            if compile:
                t0 = time.perf_counter()
                compiled = torch.compile(step, dynamic=False)
                compiled(x, prev)
                cost = time.perf_counter() - t0
                timing = _time(lambda: compiled(x, prev), frames, warmup)
                rows.append({"method": "compile", "compile_s": round(cost, 1), **timing})
        from xmorph.interfaces.runtime import clip_frames  # noqa: F401  (import cost outside the timing)
        from xmorph.interfaces.schema import Frame

        rng = np.random.default_rng(0)
        src = [Frame("g1_frame", i, i / 30.0, np.array([i * 0.01, 0.0, 0.75]), np.array([0.0, 0.0, 0.0, 1.0]),
                     rng.normal(0, 0.3, G1_JOINTS)) for i in range(frames + warmup)]
        it = iter(src)
        rows.append({"method": "runtime", **_time(lambda: rt.step(next(it)), frames, warmup)})
    finally:
        torch.set_num_threads(previous)
    base = rows[0]["p50_ms"]
    for r in rows:
        r["speedup_p50_vs_eager"] = round(base / r["p50_ms"], 3) if r["p50_ms"] else None
    params = sum(p.numel() for p in net.parameters())
    return {"model": {"history": net.history, "prev_outputs": net.prev_outputs, "conv_channels": net.conv.out_channels,
                      "gru_hidden": net.gru.hidden_size, "source_dim": net.source_dim, "target_dim": net.target_dim,
                      "parameters": params},
            "batch": 1, "threads": threads, "frames": frames, "rows": rows,
            "goal": {"p50_ms": 0.3, "p99_ms": 1.0}, "paper_ms": 1.3}


def bench_end_to_end(frames: int = 3000, rate: float = 0.0, encoding: str = "binary", duration_s: float | None = None,
                     threads: int = 1) -> dict:
    """replay → ZMQ → CausalRetargeter → ZMQ → subscriber on 127.0.0.1 (threads of this process)."""
    from xmorph.interfaces.schema import Frame
    from xmorph.interfaces.zmq_io import REF_TOPIC, SOURCE_TOPIC, Publisher, collect, replay, run_bridge

    previous = torch.get_num_threads()
    torch.set_num_threads(threads)
    try:
        rt = toy_retargeter()
        if duration_s is not None and rate > 0:
            frames = int(duration_s * rate)
        rng = np.random.default_rng(0)
        src = [Frame("g1_frame", i, i / 30.0, np.array([i * 0.01, 0.0, 0.75]), np.array([0.0, 0.0, 0.0, 1.0]),
                     rng.normal(0, 0.3, G1_JOINTS)) for i in range(frames)]
        src_pub = Publisher("tcp://127.0.0.1:*", SOURCE_TOPIC, encoding)
        ref_pub = Publisher("tcp://127.0.0.1:*", REF_TOPIC, encoding)
        result: dict = {}
        bridge = threading.Thread(target=lambda: result.setdefault("bridge", run_bridge(
            rt, src_pub.endpoint, "", encoding, idle_timeout_s=2.0, wait_output_s=10.0, publisher=ref_pub)), daemon=True)
        feeder = threading.Thread(target=lambda: result.setdefault("replay", replay(src, "", rate, encoding,
                                                                                     publisher=src_pub)), daemon=True)
        bridge.start()
        feeder.start()
        t0 = time.perf_counter()
        refs = collect(ref_pub.endpoint, max_frames=frames, idle_timeout_s=3.0, first_timeout_s=15.0)
        wall = time.perf_counter() - t0
        feeder.join(10)
        bridge.join(10)
        src_pub.close()
        ref_pub.close()
    finally:
        torch.set_num_threads(previous)
    stats = result.get("bridge")
    seqs = [r.seq for r in refs]
    return {"encoding": encoding, "source_rate_hz": rate or "unthrottled", "frames_sent": frames,
            "frames_received": len(refs), "lost": frames - len(refs), "in_order": seqs == sorted(seqs),
            "all_finite": all(r.is_finite() for r in refs),
            "bridge_rate_hz": round(stats.rate_hz, 1) if stats else None,
            "bridge": stats.to_dict() if stats else None, "wall_s": round(wall, 3)}
