"""``bench causal``: per-frame latency of the paper-sized student and the end-to-end ZMQ rate.

Latency is one streaming step at batch 1 (G1 29 joints → Go2 12 joints, 33 → 16 channels; stream
recurrence: one conv column on the newest 3 frames, one GRU cell step, the head on [GRU state | 2
previous outputs]), ``threads`` torch threads, after warm-up; p50/p99 over ``frames`` steps. Variants:
``eager`` (no_grad), ``inference_mode``, ``stream_step`` (:class:`~xmorph.causal.model.StreamStep`, the
runtime's module-free path), ``jit_trace`` (torch.jit.trace + freeze), ``jit_script`` (torch.jit.script +
freeze), ``compile`` (torch.compile, opt-in: slow to compile on a small CPU), ``window_inference_mode
(before)`` (the earlier design, the GRU over the whole 24-frame window every frame) and ``runtime`` (the
full CausalRetargeter.step: online features, network, root integration).
"""

from __future__ import annotations

import threading
import time
from dataclasses import replace

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from xmorph.causal.config import ModelConfig
from xmorph.causal.model import CausalStudentNet, StreamStep, build_student
from xmorph.motion.dataset import FeatureStats

G1_JOINTS, GO2_JOINTS = 29, 12
PACE_S = 0.002   # the paced runtime row: one frame every 2 ms (500 Hz)


class _Step(nn.Module):
    """One streaming step of the student: (frames [1, context + 1, C_s], GRU state, prev) → (y, GRU state)."""

    def __init__(self, net: CausalStudentNet):
        super().__init__()
        self.net = net

    def forward(self, frames: torch.Tensor, h: torch.Tensor, prev: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.net.step(frames, h, prev)


class _ScriptStep(nn.Module):
    """The stream step written for ``torch.jit.script`` (the same computation as :class:`StreamStep`)."""

    def __init__(self, net: CausalStudentNet):
        super().__init__()
        first, _, last = net.head
        with torch.no_grad():
            self.register_buffer("conv_w", net._conv_matrix().clone())
        self.conv_b, self.gru, self.first, self.last = net.conv.bias, net.gru, first, last

    def forward(self, frames: torch.Tensor, h: torch.Tensor, prev: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        col = F.gelu(F.linear(frames.flatten(1), self.conv_w, self.conv_b))
        h = torch.gru_cell(col, h, self.gru.weight_ih_l0, self.gru.weight_hh_l0, self.gru.bias_ih_l0, self.gru.bias_hh_l0)
        z = F.gelu(self.first(torch.cat([h, prev.flatten(1)], dim=1)))
        return self.last(z), h


def _percentiles(times: list[float], cpu: list[float] | None = None) -> dict[str, float]:
    ms = np.asarray(times) * 1e3
    out = {"p50_ms": round(float(np.percentile(ms, 50)), 4), "p99_ms": round(float(np.percentile(ms, 99)), 4),
           "mean_ms": round(float(ms.mean()), 4)}
    if cpu is not None:  # this thread's CPU time: the tail without the preemptions of a shared machine
        out["p99_cpu_ms"] = round(float(np.percentile(np.asarray(cpu) * 1e3, 99)), 4)
    return out


def _time(fn, frames: int, warmup: int, pace_s: float = 0.0) -> dict[str, float]:
    """Percentiles of ``fn``'s wall and CPU time; ``pace_s``: sleep this long after each call (not timed)."""
    for _ in range(warmup):
        fn()
    times, cpu = [], []
    clock, thread_clock, sleep = time.perf_counter, time.thread_time, time.sleep
    for _ in range(frames):
        c0, t0 = thread_clock(), clock()
        fn()
        t1, c1 = clock(), thread_clock()
        times.append(t1 - t0)
        cpu.append(c1 - c0)
        if pace_s:
            sleep(pace_s)
    return _percentiles(times, cpu)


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
        x = torch.randn(1, net.context + 1, net.source_dim)
        h = torch.zeros(1, net.gru.hidden_size)
        prev = torch.zeros(1, net.prev_outputs, net.target_dim)
        rows = []
        with torch.no_grad():
            rows.append({"method": "eager", **_time(lambda: step(x, h, prev), frames, warmup)})
        with torch.inference_mode():
            rows.append({"method": "inference_mode", **_time(lambda: step(x, h, prev), frames, warmup)})
        with torch.inference_mode():
            fast = StreamStep(net)
            rows.append({"method": "stream_step", **_time(lambda: fast(x, h, prev), frames, warmup)})
        with torch.no_grad():
            traced = torch.jit.freeze(torch.jit.trace(step, (x, h, prev)))
            rows.append({"method": "jit_trace", **_time(lambda: traced(x, h, prev), frames, warmup)})
            scripted = torch.jit.freeze(torch.jit.script(_ScriptStep(net).eval()))
            rows.append({"method": "jit_script", **_time(lambda: scripted(x, h, prev), frames, warmup)})
            if compile:
                t0 = time.perf_counter()
                compiled = torch.compile(step, dynamic=False)
                compiled(x, h, prev)
                cost = time.perf_counter() - t0
                timing = _time(lambda: compiled(x, h, prev), frames, warmup)
                rows.append({"method": "compile", "compile_s": round(cost, 1), **timing})
        # the earlier design for reference: the GRU restarted over the whole 24-frame window every frame
        torch.manual_seed(0)
        window = _Step(build_student(net.source_dim, net.target_dim, replace(net.cfg, recurrence="window")).net).eval()
        xw = torch.randn(1, window.net.context + 1, net.source_dim)
        with torch.inference_mode():
            rows.append({"method": "window_inference_mode (before)", **_time(lambda: window(xw, None, prev), frames, warmup)})
        from xmorph.interfaces.runtime import clip_frames  # noqa: F401  (import cost outside the timing)
        from xmorph.interfaces.schema import Frame

        rng = np.random.default_rng(0)
        src = [Frame("g1_frame", i, i / 30.0, np.array([i * 0.01, 0.0, 0.75]), np.array([0.0, 0.0, 0.0, 1.0]),
                     rng.normal(0, 0.3, G1_JOINTS)) for i in range(frames + warmup)]
        it = iter(src)
        rows.append({"method": "runtime", **_time(lambda: rt.step(next(it)), frames, warmup)})
        # a live stream sleeps between frames: caches go cold, but the scheduler's wake-up credit keeps the tail short
        rt.reset()
        paced = min(frames, 1000)
        it = iter(src[:paced + warmup])
        rows.append({"method": f"runtime_paced_{1 / PACE_S:.0f}hz",
                     **_time(lambda: rt.step(next(it)), paced, warmup, pace_s=PACE_S)})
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


def _bridge_process(queue, source: str, encoding: str, threads: int) -> None:
    """The bridge as its own process (``xmorph stream run``'s topology): reports its endpoint, then its stats."""
    from xmorph.interfaces.zmq_io import REF_TOPIC, Publisher, run_bridge

    torch.set_num_threads(threads)
    rt = toy_retargeter()
    pub = Publisher("tcp://127.0.0.1:*", REF_TOPIC, encoding)
    queue.put(pub.endpoint)
    try:
        stats = run_bridge(rt, source, "", encoding, idle_timeout_s=2.0, wait_output_s=20.0, publisher=pub)
        queue.put(stats.to_dict())
    finally:
        pub.close()


def _get(queue, proc, timeout_s: float):
    """The next item from the bridge process (an error if it died or went silent)."""
    import queue as queues

    deadline = time.monotonic() + timeout_s
    while True:
        try:
            return queue.get(timeout=0.5)
        except queues.Empty:
            if not proc.is_alive() or time.monotonic() > deadline:
                raise RuntimeError(f"the bridge process {'died' if not proc.is_alive() else 'went silent'} "
                                   f"(exit code {proc.exitcode})") from None


def bench_end_to_end(frames: int = 3000, rate: float = 0.0, encoding: str = "binary", duration_s: float | None = None,
                     threads: int = 1, process: bool = True) -> dict:
    """replay → ZMQ → CausalRetargeter → ZMQ → subscriber on 127.0.0.1.

    ``process`` (default): the bridge runs in its own process, as ``xmorph stream replay`` / ``stream run``
    do; the replay and the subscriber are threads of this process. Otherwise all three are threads of
    this process and share one GIL (the unthrottled replay then slows the bridge down).
    """
    from xmorph.interfaces.schema import Frame
    from xmorph.interfaces.zmq_io import REF_TOPIC, SOURCE_TOPIC, Publisher, collect, replay, run_bridge

    previous = torch.get_num_threads()
    torch.set_num_threads(threads)
    proc = None
    try:
        if duration_s is not None and rate > 0:
            frames = int(duration_s * rate)
        rng = np.random.default_rng(0)
        src = [Frame("g1_frame", i, i / 30.0, np.array([i * 0.01, 0.0, 0.75]), np.array([0.0, 0.0, 0.0, 1.0]),
                     rng.normal(0, 0.3, G1_JOINTS)) for i in range(frames)]
        src_pub = Publisher("tcp://127.0.0.1:*", SOURCE_TOPIC, encoding)
        result: dict = {}
        if process:
            import multiprocessing as mp

            ctx = mp.get_context("spawn")
            queue = ctx.Queue()
            proc = ctx.Process(target=_bridge_process, args=(queue, src_pub.endpoint, encoding, threads), daemon=True)
            proc.start()
            ref_endpoint, ref_pub = _get(queue, proc, 120.0), None
        else:
            rt = toy_retargeter()
            ref_pub = Publisher("tcp://127.0.0.1:*", REF_TOPIC, encoding)
            ref_endpoint = ref_pub.endpoint
            bridge = threading.Thread(target=lambda: result.setdefault("bridge", run_bridge(
                rt, src_pub.endpoint, "", encoding, idle_timeout_s=2.0, wait_output_s=10.0, publisher=ref_pub)),
                daemon=True)
            bridge.start()
        feeder = threading.Thread(target=lambda: result.setdefault("replay", replay(src, "", rate, encoding,
                                                                                     publisher=src_pub)), daemon=True)
        feeder.start()
        t0 = time.perf_counter()
        refs = collect(ref_endpoint, max_frames=frames, idle_timeout_s=3.0, first_timeout_s=30.0)
        wall = time.perf_counter() - t0
        feeder.join(10)
        if process:
            stats = _get(queue, proc, 30.0)
            proc.join(10)
        else:
            bridge.join(10)
            stats = result["bridge"].to_dict() if "bridge" in result else None
            ref_pub.close()
        src_pub.close()
    finally:
        torch.set_num_threads(previous)
        if proc is not None and proc.is_alive():
            proc.kill()
    seqs = [r.seq for r in refs]
    return {"encoding": encoding, "source_rate_hz": rate or "unthrottled", "bridge_process": process,
            "frames_sent": frames, "frames_received": len(refs), "lost": frames - len(refs),
            "in_order": seqs == sorted(seqs), "all_finite": all(r.is_finite() for r in refs),
            "bridge_rate_hz": stats["rate_hz"] if stats else None, "bridge": stats, "wall_s": round(wall, 3)}
