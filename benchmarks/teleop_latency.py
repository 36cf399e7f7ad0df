"""Live sim2sim rate and per-stage latency on this CPU, without a trained chain.

    .venv/bin/python benchmarks/teleop_latency.py --robot yuna [--seconds 60] [--restep] [--json]

Builds an *untrained* causal retargeter (the default, paper-sized model: one training step) and an untrained
student tracker (the robot's locomotion recipe's network) in a temporary folder, then runs ``xmorph teleop``'s
loop for ``--seconds`` on a synthesized G1 walk replayed over ZMQ at 30 Hz. Latency depends on the sizes of
the networks and the robot model, not on their weights, so this measures what a trained pair costs; the
tracking figures of an untrained student mean nothing and are not printed (``xmorph teleop`` with trained runs
gives them). Prints the latency table (paper Table 15 layout), the loop rate and the real-time factor.
``--restep`` re-steps the stream causally as ``xmorph teleop --restep`` does (its own latency row).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path


def untrained_pair(robot: str, out: Path) -> tuple[Path, Path]:
    """An untrained G1 → ``robot`` causal run and an untrained student run under ``out``: (causal, student)."""
    import numpy as np
    import torch

    from xmorph.causal.config import CausalConfig
    from xmorph.causal.data import Pair
    from xmorph.causal.trainer import train_causal
    from xmorph.motion.synth import synthesize
    from xmorph.spec import load_robot
    from xmorph.track.config import load_track_config
    from xmorph.track.student import StudentNet, make_student_env, save_student

    torch.manual_seed(0)
    g1, spec = load_robot("g1"), load_robot(robot)
    pairs = [Pair(f"walk{i}", synthesize(g1, "walk", seconds=4.0, seed=i).clip,
                  synthesize(spec, "walk", seconds=4.0, seed=i).clip) for i in range(2)]
    cfg = CausalConfig.from_mapping({"train": {"steps": 1, "batch_size": 4, "rollout": 2, "threads": 1,
                                               "val_fraction": 0.5}})
    train_causal(pairs, out / "causal", cfg, np.asarray(spec.joint_limits), task=f"{robot}_locomotion")
    recipe = Path(__file__).resolve().parents[1] / "recipes" / f"{robot}_locomotion.yaml"
    track = load_track_config(recipe, overrides={
        "env": {"num_envs": 1, "threads": 1},
        "references": {"source": "synthetic", "kinds": ["walk"], "clips_per_kind": 1, "clip_s": 1.0, "held_out": 0.0}})
    env, layout = make_student_env(track, num_envs=1)
    net = StudentNet(layout["input_dim"], layout["num_actions"], list(track.student.hidden))
    (out / "student").mkdir()
    save_student(out / "student" / "checkpoint.pt", 0, net, torch.optim.Adam(net.parameters()), env, track, layout,
                 "none")
    return out / "causal", out / "student"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", required=True, help="a robot with a recipes/<robot>_locomotion.yaml (go2, yuna)")
    ap.add_argument("--seconds", type=float, default=60.0, help="wall-clock length of the run")
    ap.add_argument("--restep", action="store_true", help="re-step the stream causally (teleop --restep)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from rich.console import Console

    from xmorph.commands.teleop import latency_table, restep_settings
    from xmorph.interfaces import CausalRetargeter
    from xmorph.interfaces.teleop import Source, TeleopConfig, load_student_policy, teleop
    from xmorph.motion.synth import synthesize
    from xmorph.spec import load_robot

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        causal, student = untrained_pair(args.robot, tmp)
        clip = synthesize(load_robot("g1"), "walk", seconds=args.seconds + 10.0, seed=7).clip.save(tmp / "g1_walk.npz")
        result = teleop(CausalRetargeter.from_run(causal), load_student_policy(student), Source(f"replay:{clip}"),
                        TeleopConfig(duration_s=args.seconds, restep=restep_settings("" if args.restep else None)))
    keep = ("robot", "control_dt_s", "ticks", "wall_s", "loop_hz", "realtime_factor", "overruns", "reference_hz",
            "delay_ms", "latency", "latency_rows", "restep")
    summary = {k: result[k] for k in keep} | {"falls": len(result["falls"]), "weights": "untrained"}
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        Console().print(latency_table(result))
    return 0


if __name__ == "__main__":
    from xmorph.errors import run_script

    run_script(main)                      # bad input (a clip, a recipe): its message, not a traceback
