"""Why the synthesizer keeps its own kinematics: TreeKinematics vs pytorch-kinematics on the same points.

    .venv/bin/python benchmarks/synth_kinematics.py [--robots yuna go2] [--frames 6000] [--repeats 5] [--json]

Times, per call on one torch thread, float64, the robot's feet at random joint angles: TreeKinematics' positions,
its positions + geometric Jacobian (what each IK iteration of :func:`xmorph.motion.synth.ik.solve_ik` calls),
and :class:`xmorph.kinematics.fk.ForwardKinematics` (pytorch-kinematics) positions alone; ``max_diff_m`` is the
largest distance between the two position results.
"""

from __future__ import annotations

import argparse
import json
import time

import torch


def _ms_per_call(fn, repeats: int) -> float:
    fn()
    start = time.perf_counter()
    for _ in range(repeats):
        fn()
    return (time.perf_counter() - start) / repeats * 1e3


def bench(robot: str, frames: int, repeats: int) -> dict:
    from xmorph.kinematics.fk import ForwardKinematics
    from xmorph.motion.synth.kinematics import DTYPE, TreeKinematics
    from xmorph.spec import load_robot

    spec = load_robot(robot)
    feet = list(spec.feet)
    tree, pk = TreeKinematics(spec, feet), ForwardKinematics(spec, frames=feet, dtype=DTYPE)
    q = 0.3 * torch.randn(frames, spec.num_joints, dtype=DTYPE, generator=torch.Generator().manual_seed(0))
    root_pos, root_rot = torch.zeros(frames, 3, dtype=DTYPE), torch.eye(3, dtype=DTYPE).expand(frames, 3, 3)
    root_quat = torch.tensor([1.0, 0.0, 0.0, 0.0], dtype=DTYPE).expand(frames, 4)
    diff = (tree.forward(q, root_pos, root_rot) - pk(q, root_pos, root_quat).pos).norm(dim=-1).max()
    return {"robot": robot, "frames": frames, "points": len(feet),
            "tree_ms": _ms_per_call(lambda: tree.forward(q, root_pos, root_rot), repeats),
            "tree_jacobian_ms": _ms_per_call(lambda: tree.forward(q, root_pos, root_rot, jacobian=True), repeats),
            "pytorch_kinematics_ms": _ms_per_call(lambda: pk(q, root_pos, root_quat), repeats),
            "max_diff_m": float(diff)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["yuna", "go2"])
    parser.add_argument("--frames", type=int, default=6000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows = [bench(robot, args.frames, args.repeats) for robot in args.robots]
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"feet kinematics, {args.frames} frames, float64, 1 thread (ms per call)")
    for col in ("robot", "tree", "tree + Jacobian", "pytorch-kinematics", "max diff (m)"):
        table.add_column(col, justify="right")
    for r in rows:
        table.add_row(r["robot"], f"{r['tree_ms']:.1f}", f"{r['tree_jacobian_ms']:.1f}",
                      f"{r['pytorch_kinematics_ms']:.1f}", f"{r['max_diff_m']:.1e}")
    Console().print(table)


if __name__ == "__main__":
    main()
