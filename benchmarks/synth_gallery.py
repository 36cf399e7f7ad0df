"""Small GIFs of synthesized gaits and behaviours for docs/motion-library.md.

    .venv/bin/python benchmarks/synth_gallery.py [--out docs/images/motion-library] [--size 200]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import imageio.v3 as iio
import mujoco
import numpy as np

GALLERY = [("g1", "walk", {}), ("g1", "wave_limb", {}), ("go2", "trot", {"turn": 0.8}), ("go2", "raise_limb", {}),
           ("yuna", "tripod", {}), ("yuna", "raise_front_limbs", {}), ("b2_z1", "walk_reach", {}), ("b2_z1", "bound", {})]


def render_clip(spec, clip, size: int, stride: int = 3) -> list[np.ndarray]:
    from xmorph.sim.model import build_model

    robot = build_model(spec)
    model = robot.model
    data = mujoco.MjData(model)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.distance = max(4.0 * spec.nominal_base_height, 1.8)
    camera.azimuth, camera.elevation = 135.0, -20.0
    frames = []
    q, rp, rq = (clip.joint_pos.double().numpy(), clip.root_pos.double().numpy(), clip.root_quat.double().numpy())
    with mujoco.Renderer(model, height=size, width=size) as renderer:
        option = mujoco.MjvOption()
        option.geomgroup[:] = [1, 1, 1, 0, 0, 0]
        for i in range(0, clip.num_frames, stride):
            data.qpos[robot.root_qpos] = np.concatenate([rp[i], rq[i]])
            data.qpos[robot.qpos_index] = q[i]
            mujoco.mj_forward(model, data)
            camera.lookat[:] = [rp[i, 0], rp[i, 1], 0.6 * spec.nominal_base_height]
            renderer.update_scene(data, camera=camera, scene_option=option)
            frames.append(renderer.render().copy())
    return frames


def main(argv=None) -> int:
    from xmorph.motion.synth import synthesize
    from xmorph.spec import load_robot

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/images/motion-library")
    ap.add_argument("--size", type=int, default=160)
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for robot, name, params in GALLERY:
        spec = load_robot(robot)
        res = synthesize(spec, name, seconds=4.0, params=params, seed=1)
        frames = render_clip(spec, res.clip, args.size)
        path = out / f"{robot}_{name}.gif"
        iio.imwrite(path, np.stack(frames), duration=1000 * 3 / 30, loop=0)
        print(f"{path}: {res.clip.meta['label']} ({path.stat().st_size // 1024} KiB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
