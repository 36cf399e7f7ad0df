"""Videos of motion clips: kinematic playback (qpos set per frame, ``mj_kinematics``, no dynamics) to mp4 or gif.

One renderer, two layouts (:func:`render_clips`):

* ``side``: one panel per clip, left to right, each with its own model and root-tracking camera. The robots
  may differ: ``[g1_source, go2_target]`` shows the human-like source next to its retargeted quadruped.
* ``overlay``: ``clips[0]`` drawn solid, the others as translucent ghosts in the same scene (same robot), the
  camera tracking ``clips[0]``: e.g. a tracked rollout against its reference motion.

All clips are resampled to the video's frame rate (default: the lowest clip rate, capped at 30 fps); clips of
different lengths are cut to the shortest, with a warning. Feet in contact (:mod:`xmorph.viz.contact`) are drawn
as green spheres. Shadows, floor reflections and multisampling are off by default: on a CPU (EGL/llvmpipe) each
costs 1.5–3× the frame time. Files are written to a temporary name and renamed at the end.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from scipy.ndimage import gaussian_filter1d  # noqa: E402

from xmorph.errors import XMorphError  # noqa: E402
from xmorph.motion.clip import MotionClip  # noqa: E402
from xmorph.motion.resample import resample  # noqa: E402
from xmorph.motion.rotations import quat_to_euler_zyx  # noqa: E402
from xmorph.sim.model import build_model, standing_qpos  # noqa: E402
from xmorph.viz.contact import foot_contacts  # noqa: E402
from xmorph.viz.render import CONTACT, GREY, PALETTE, _add_sphere, body_parts  # noqa: E402

FPS_CAP = 30.0  # frames/s: the default video rate is the clip's, at most this
CAMERA_SMOOTHING = 0.5  # s: std of the zero-phase Gaussian smoothing the camera's track of the root
CAMERA_DISTANCE = 1.9  # × the robot's standing size (diagonal of its body box), at least 0.4 m
SHADOW_MAP = 1024  # px: shadow-map side with --shadows (MuJoCo's 4096 costs 2.5× the frame time on a CPU)
GHOST_RGBA = (0.55, 0.75, 1.0, 0.35)  # colour of the ghost copies in the ``overlay`` layout
LAYOUTS = ("side", "overlay")
FORMATS = (".mp4", ".gif")


@dataclass
class RenderResult:
    """What :func:`render_clips` did: the file, its frames and the measured speed."""

    out: Path
    frames: int
    fps: float
    width: int
    height: int
    seconds: float
    render_seconds: float
    warnings: list[str]

    @property
    def render_fps(self) -> float:
        """Frames rendered and encoded per second of the frame loop (setup excluded)."""
        return self.frames / self.render_seconds if self.render_seconds > 0 else float("inf")

    def as_dict(self) -> dict:
        return {"out": str(self.out), "frames": self.frames, "fps": self.fps, "width": self.width,
                "height": self.height, "seconds": round(self.seconds, 3),
                "render_seconds": round(self.render_seconds, 3), "render_fps": round(self.render_fps, 2),
                "warnings": self.warnings}


class _Panel:
    """One view: a robot model with clip ``clips[0]`` solid and ``clips[1:]`` as ghosts (same robot)."""

    def __init__(self, spec, clips: list[MotionClip], contact: np.ndarray | None, width: int, height: int,
                 shadows: bool, reflections: bool, multisample: bool, azimuth: float, elevation: float, smoothing: float,
                 ghost_rgba: tuple):
        self.spec = spec
        robot = build_model(spec, scene=True)
        model = self.model = robot.model
        model.vis.global_.offwidth, model.vis.global_.offheight = width, height
        model.vis.quality.offsamples = 4 if multisample else 0
        if shadows:
            model.light_castshadow[:] = 1
            model.vis.quality.shadowsize = SHADOW_MAP
        parts = body_parts(spec, model)
        colours = {p: PALETTE[i % len(PALETTE)] for i, p in enumerate(spec.parts)}
        for g in range(model.ngeom):
            b = int(model.geom_bodyid[g])
            if b:
                model.geom_matid[g] = -1
                model.geom_rgba[g] = (*colours.get(parts.get(b, ""), GREY), 1.0)
        stand = standing_qpos(spec, robot)
        self.qpos = [self._qpos(clip, robot, stand) for clip in clips]
        self.data = [mujoco.MjData(model) for _ in clips]
        self.contact = contact
        self.ghost_rgba = np.asarray(ghost_rgba, dtype=np.float32)
        self.option = mujoco.MjvOption()
        self.option.geomgroup[:] = [1, 1, 1, 0, 0, 0]  # visual geoms only; collision (group 3) hidden
        self.perturb = mujoco.MjvPerturb()
        self.shadows, self.reflections = shadows, reflections
        # feet: site or body ids, to read their world positions from the data
        self.feet = [(mujoco.mjtObj.mjOBJ_SITE, model.site(n).id) if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) < 0
                     else (mujoco.mjtObj.mjOBJ_BODY, model.body(n).id) for n in spec.feet]
        # camera: a fixed distance and angle (relative to the first frame's heading), looking at the smoothed root
        data = self.data[0]
        data.qpos[:] = stand
        mujoco.mj_kinematics(model, data)
        pts = data.xpos[1:]
        size = float(np.linalg.norm(pts.max(0) - pts.min(0)))
        self.sphere_radius = max(0.03, 0.035 * size)
        centre = (pts.min(0) + pts.max(0)) / 2
        if robot.root_qpos is not None:  # follow the root, keeping the body-box centre's height above it
            root = clips[0].root_pos.double().numpy()
            offset = np.array([0.0, 0.0, centre[2] - stand[robot.root_qpos][2]])
            heading = math.degrees(float(quat_to_euler_zyx(clips[0].root_quat[:1].double())[0, 0]))
        else:  # a fixed base: a still camera
            root, offset, heading = np.zeros((len(clips[0]), 3)), centre, 0.0
        sigma = smoothing * clips[0].fps
        self.lookat = (gaussian_filter1d(root, sigma, axis=0, mode="nearest") if sigma > 0 else root) + offset
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.camera.distance = CAMERA_DISTANCE * max(size, 0.4)
        self.camera.azimuth, self.camera.elevation = heading + azimuth, elevation
        self.world_lights = np.flatnonzero(model.light_bodyid == 0)
        self.renderer = mujoco.Renderer(model, height=height, width=width)

    @staticmethod
    def _qpos(clip: MotionClip, robot, stand: np.ndarray) -> np.ndarray:
        qpos = np.tile(stand, (len(clip), 1))
        qpos[:, robot.qpos_index] = clip.joint_pos.double().numpy()
        if robot.root_qpos is not None:
            qpos[:, robot.root_qpos] = np.concatenate([clip.root_pos.double().numpy(), clip.root_quat.double().numpy()], 1)
        return qpos

    def render(self, i: int) -> np.ndarray:
        model = self.model
        for qpos, data in zip(self.qpos, self.data):
            data.qpos[:] = qpos[i]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_camlight(model, data)
        self.camera.lookat[:] = self.lookat[i]
        # world lights follow the camera: a directional light's shadow map covers only the region around it
        self.data[0].light_xpos[self.world_lights, :2] = self.model.light_pos[self.world_lights, :2] + self.lookat[i, :2]
        renderer = self.renderer
        renderer.update_scene(self.data[0], camera=self.camera, scene_option=self.option)
        scene = renderer.scene
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.shadows
        scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = self.reflections
        for data in self.data[1:]:  # ghosts: the robot's geoms at another pose, translucent
            first = scene.ngeom
            mujoco.mjv_addGeoms(model, data, self.option, self.perturb, int(mujoco.mjtCatBit.mjCAT_DYNAMIC), scene)
            for g in range(first, scene.ngeom):
                scene.geoms[g].rgba[:] = self.ghost_rgba
        if self.contact is not None:
            data = self.data[0]
            for k in np.flatnonzero(self.contact[i]):
                kind, idx = self.feet[k]
                pos = data.site_xpos[idx] if kind == mujoco.mjtObj.mjOBJ_SITE else data.xpos[idx]
                _add_sphere(scene, pos, self.sphere_radius, CONTACT)
        return renderer.render()

    def close(self) -> None:
        self.renderer.close()


class ClipVideo:
    """Frames of one or more clips (see the module docstring); a context manager that owns its renderers.

    Use :meth:`frames` to iterate [H, W', 3] uint8 images (W' = width × panels for ``side``) or
    :func:`render_clips` to write a file.
    """

    def __init__(self, clips: list[MotionClip], *, layout: str = "side", specs: list | None = None, width: int = 480,
                 height: int = 360, fps: float | None = None, shadows: bool = False, reflections: bool = False,
                 multisample: bool = False,
                 contacts: bool = True, labels: list[str] | bool = True, azimuth: float = 135.0,
                 elevation: float = -20.0, smoothing: float = CAMERA_SMOOTHING, ghost_rgba: tuple = GHOST_RGBA):
        from xmorph.spec import load_robot

        if not clips:
            raise XMorphError("render: no clip given")
        if layout not in LAYOUTS:
            raise XMorphError(f"render: unknown layout {layout!r} — use one of {', '.join(LAYOUTS)}")
        if not (16 <= width <= 4096 and 16 <= height <= 4096):
            raise XMorphError(f"render: size {width}×{height} is out of range — give 16 … 4096 pixels per side")
        specs = list(specs) if specs is not None else [load_robot(c.robot) for c in clips]
        for clip, spec in zip(clips, specs):
            clip.check_robot(spec)
        if layout == "overlay" and any(s.name != specs[0].name or c.joint_names != clips[0].joint_names
                                       for c, s in zip(clips, specs)):
            robots = ", ".join(sorted({s.name for s in specs}))
            raise XMorphError(f"render: the overlay layout draws ghosts of one robot, got robots {robots} — "
                              "use the side layout for different robots")
        self.warnings: list[str] = []
        self.fps = float(fps) if fps else min(min(c.fps for c in clips), FPS_CAP)
        if not 0 < self.fps <= 1000:
            raise XMorphError(f"render: --fps {fps} is not a frame rate — give 0 < fps ≤ 1000")
        originals = clips
        clips = [c if abs(c.fps - self.fps) < 1e-9 else resample(c, self.fps) for c in clips]
        lengths = [len(c) for c in clips]
        self.num_frames = min(lengths)
        if len(set(lengths)) > 1:
            self.warnings.append(f"clips differ in length at {self.fps:g} fps ({', '.join(map(str, lengths))} frames): "
                                 f"rendering the shortest, {self.num_frames} frames ({(self.num_frames - 1) / self.fps:.2f} s)")
        clips = [c.slice(0, self.num_frames) for c in clips]
        flags = []
        for orig, clip, spec in zip(originals, clips, specs):
            if not contacts or not spec.feet:
                flags.append(None)
                continue
            contact = foot_contacts(orig, spec).contact
            nearest = np.clip(np.round(np.arange(len(clip)) / self.fps * orig.fps).astype(int), 0, len(orig) - 1)
            flags.append(contact[nearest])
        kw = dict(width=width, height=height, shadows=shadows, reflections=reflections, multisample=multisample, azimuth=azimuth,
                  elevation=elevation, smoothing=smoothing, ghost_rgba=ghost_rgba)
        self.panels: list[_Panel] = []
        try:
            if layout == "side":
                self.panels = [_Panel(s, [c], f, **kw) for c, s, f in zip(clips, specs, flags)]
            else:
                self.panels = [_Panel(specs[0], clips, flags[0], **kw)]
        except BaseException:
            self.close()
            raise
        if labels is True:
            labels = [_label(c) for c in clips] if layout == "side" else [
                _label(clips[0]) + "".join(f"  |  ghost: {c.name or c.robot}" for c in clips[1:])]
        self.labels = list(labels) if labels else []
        self.layout, self.width, self.height = layout, width, height

    @property
    def frame_size(self) -> tuple[int, int]:
        """(width, height) of the output frames."""
        return self.width * len(self.panels), self.height

    def frames(self):
        """Yield the video's frames, [H, W', 3] uint8."""
        for i in range(self.num_frames):
            images = [p.render(i) for p in self.panels]
            if self.labels:
                images = [_draw_label(im, text) for im, text in zip(images, self.labels)]
            yield images[0] if len(images) == 1 else np.concatenate(images, axis=1)

    def close(self) -> None:
        for panel in self.panels:
            panel.close()
        self.panels = []

    def __enter__(self) -> "ClipVideo":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def render_clips(clips: list[MotionClip], out: str | Path, *, layout: str = "side", progress: bool = True,
                 **options) -> RenderResult:
    """Render ``clips`` to ``out`` (``.mp4`` or ``.gif``) and return what was written and how fast.

    ``layout``: ``side`` (panels left to right, robots may differ) or ``overlay`` (``clips[0]`` solid, the
    others as translucent ghosts of the same robot). ``options`` go to :class:`ClipVideo`: ``width``,
    ``height`` (per panel, default 480×360), ``fps`` (default the clip's, capped at 30), ``shadows``,
    ``reflections``, ``multisample``, ``contacts`` (green spheres on feet in contact), ``labels``, ``azimuth``/``elevation``
    (deg; azimuth relative to the first frame's heading), ``smoothing`` (s), ``specs`` (default
    ``load_robot(clip.robot)``), ``ghost_rgba``.
    """
    from tqdm import tqdm

    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise XMorphError(f"render: cannot write {out.name!r} — the output must end in .mp4 or .gif")
    start = time.perf_counter()
    with ClipVideo(clips, layout=layout, **options) as video:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(f".{out.stem}.tmp{suffix}")
        try:
            loop = time.perf_counter()
            bar = tqdm(video.frames(), total=video.num_frames, desc=f"render {out.name}", unit="frame",
                       disable=not progress, leave=False)
            _write(tmp, bar, video.fps, suffix)
            loop = time.perf_counter() - loop
            os.replace(tmp, out)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        width, height = video.frame_size
        return RenderResult(out, video.num_frames, video.fps, width, height, time.perf_counter() - start, loop,
                            video.warnings)


def render_clip(clip: MotionClip, out: str | Path, **options) -> RenderResult:
    """Render one clip (see :func:`render_clips`)."""
    return render_clips([clip], out, **options)


def _write(path: Path, frames, fps: float, suffix: str) -> None:
    if suffix == ".mp4":
        import imageio.v2 as iio2

        # macro_block_size=2: yuv420p needs even sides; other sizes are not padded to 16.
        with iio2.get_writer(path, format="FFMPEG", mode="I", fps=fps, codec="libx264", quality=7,
                             pixelformat="yuv420p", macro_block_size=2, ffmpeg_log_level="error") as writer:
            for frame in frames:
                writer.append_data(frame)
    else:
        import imageio.v3 as iio

        iio.imwrite(path, np.stack(list(frames)), extension=".gif", duration=1000.0 / fps, loop=0)


def _label(clip: MotionClip) -> str:
    return f"{clip.robot}: {clip.name}" if clip.name else clip.robot


def _draw_label(image: np.ndarray, text: str) -> np.ndarray:
    """``image`` with ``text`` in its top-left corner (white on a dark outline)."""
    from PIL import Image, ImageDraw, ImageFont

    pil = Image.fromarray(image)
    size = max(10, image.shape[0] // 24)
    try:
        font = ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: a fixed bitmap font
        font = ImageFont.load_default()
    ImageDraw.Draw(pil).text((6, 4), text, fill=(255, 255, 255), font=font, stroke_width=2, stroke_fill=(20, 20, 20))
    return np.asarray(pil)
