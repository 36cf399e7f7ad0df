"""Video render speed (frames/s) of xmorph.viz.video on this machine: go2 and g1, two sizes, three quality modes.

    .venv/bin/python benchmarks/render_speed.py [--frames 60] [--robots go2 g1] [--no-encode] [--json]

``render`` times the frame loop alone (qpos → mj_kinematics → MuJoCo scene → pixels, plus the label);
``+ mp4`` times :func:`render_clip` writing an H.264 mp4 (frame loop and encoding, setup excluded).
Modes: ``fast`` (the default: no shadows, reflections or multisampling), ``shadows`` (--shadows),
``full`` (shadows, floor reflections and 4× multisampling: the look of ``xmorph spec show``).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

import xmorph  # noqa: F401  (sets MUJOCO_GL=egl before mujoco is imported)

SIZES = [(320, 240), (480, 360)]
MODES = {"fast": {}, "shadows": {"shadows": True},
         "full": {"shadows": True, "reflections": True, "multisample": True}}


def synthetic_clip(robot: str, frames: int, fps: float = 30.0):
    """The robot's standing pose with every joint swinging a little, walking forward at 0.5 m/s."""
    from xmorph.motion.clip import MotionClip
    from xmorph.spec import load_robot

    spec = load_robot(robot)
    t = np.arange(frames) / fps
    phase = np.linspace(0, np.pi, spec.num_joints)
    q = spec.default_pose + 0.2 * np.sin(2 * np.pi * 1.5 * t[:, None] + phase)
    root = np.stack([0.5 * t, 0 * t, np.full(frames, spec.nominal_base_height)], 1)
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (frames, 1))
    return MotionClip.from_arrays(q, root, quat, robot=robot, joint_names=spec.joint_names, fps=fps, name="bench")


def bench(robots: list[str], frames: int, encode: bool) -> list[dict]:
    from xmorph.viz.video import ClipVideo, render_clip

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for robot in robots:
            clip = synthetic_clip(robot, frames)
            for width, height in SIZES:
                for mode, options in MODES.items():
                    with ClipVideo([clip], width=width, height=height, **options) as video:
                        frames_iter = video.frames()
                        next(frames_iter)  # warm-up: first frame uploads meshes and textures
                        start = time.perf_counter()
                        count = sum(1 for _ in frames_iter)
                        render_fps = count / (time.perf_counter() - start)
                    row = {"robot": robot, "width": width, "height": height, "mode": mode,
                           "render_fps": round(render_fps, 1)}
                    if encode:
                        result = render_clip(clip, Path(tmp) / "bench.mp4", width=width, height=height,
                                             progress=False, **options)
                        row["mp4_fps"] = round(result.render_fps, 1)
                    rows.append(row)
                    print(f"{robot:5} {width}×{height}  {mode:8} render {row['render_fps']:7.1f} frames/s"
                          + (f"   + mp4 {row['mp4_fps']:7.1f} frames/s" if encode else ""), flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["go2", "g1"])
    parser.add_argument("--frames", type=int, default=60)
    parser.add_argument("--no-encode", action="store_true", help="skip the mp4 column")
    parser.add_argument("--json", action="store_true", help="print one JSON object at the end")
    args = parser.parse_args()
    rows = bench(args.robots, args.frames, not args.no_encode)
    if args.json:
        print(json.dumps({"frames": args.frames, "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
