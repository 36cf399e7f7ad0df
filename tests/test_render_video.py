"""Videos and plots of clips: mp4/gif come back with the right frames and size, side by side doubles the width,
the ghost overlay and contact highlight draw something, the plot is a real PNG, the CLI exit codes hold."""

import imageio.v3 as iio
import numpy as np
import pytest

from xmorph.cli import main
from xmorph.errors import XMorphError
from xmorph.motion.clip import MotionClip

W, H = 160, 120


def make_clip(name: str, frames: int = 20, fps: float = 20.0, amplitude: float = 0.6, speed: float = 0.3,
              lift: float = 0.0) -> MotionClip:
    """The robot's standing pose, one joint swinging, the root moving forward at ``speed`` (m/s)."""
    from xmorph.spec import load_robot

    spec = load_robot(name)
    t = np.arange(frames) / fps
    q = np.tile(spec.default_pose, (frames, 1))
    q[:, 1] += amplitude * np.sin(2 * np.pi * t)
    root = np.stack([speed * t, 0 * t, np.full(frames, spec.nominal_base_height + lift)], 1)
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (frames, 1))
    return MotionClip.from_arrays(q, root, quat, robot=name, joint_names=spec.joint_names, fps=fps, name=f"{name}_test")


@pytest.fixture(scope="module")
def go2_clip():
    return make_clip("go2")


def _green(image: np.ndarray) -> int:
    """Pixels of the contact spheres' green (0.1, 0.85, 0.2), not the palette's (0.45, 0.75, 0.35)."""
    r, g, b = (image[..., k].astype(int) for k in range(3))
    return int(((g > 120) & (r < 0.35 * g) & (b < 0.45 * g)).sum())


def test_mp4_and_gif_frames(tmp_path, go2_clip):
    from xmorph.viz.video import render_clip

    for suffix in (".mp4", ".gif"):
        out = tmp_path / f"go2{suffix}"
        result = render_clip(go2_clip, out, width=W, height=H, progress=False)
        frames = iio.imread(out)[..., :3]
        assert frames.shape == (20, H, W, 3) and result.frames == 20 and result.fps == 20
        assert frames[0].std() > 10, "the frames are not blank"
        assert np.abs(frames[0].astype(int) - frames[10].astype(int)).mean() > 1, "the robot moves"
        assert result.render_fps > 0
        assert not list(tmp_path.glob(".*tmp*")), "the temporary file was renamed"


def test_fps_subsampling(tmp_path):
    from xmorph.viz.video import render_clip

    clip = make_clip("go2", frames=30, fps=60.0)  # 0.483 s: 15 frames at the default 30 fps, 5 at 10 fps
    assert render_clip(clip, tmp_path / "a.gif", width=W, height=H, progress=False).frames == 15
    assert render_clip(clip, tmp_path / "b.gif", width=W, height=H, fps=10, progress=False).frames == 5


def test_side_by_side_different_robots(tmp_path, go2_clip):
    from xmorph.viz.video import render_clips

    source = make_clip("g1", frames=15)
    result = render_clips([source, go2_clip], tmp_path / "side.mp4", width=W, height=H, progress=False)
    frames = iio.imread(tmp_path / "side.mp4")
    assert frames.shape == (15, H, 2 * W, 3), "two panels, the shorter clip's length"
    assert result.warnings and "shortest" in result.warnings[0]
    assert not np.array_equal(frames[0, :, :W], frames[0, :, W:])


def test_overlay_ghost(tmp_path, go2_clip):
    from xmorph.viz.video import ClipVideo

    ghost = make_clip("go2", amplitude=-0.6)
    with ClipVideo([go2_clip], width=W, height=H, labels=False) as solo, \
            ClipVideo([go2_clip, ghost], layout="overlay", width=W, height=H, labels=False) as overlay:
        a, b = next(solo.frames()), next(overlay.frames())
    assert a.shape == b.shape == (H, W, 3)
    assert np.abs(a.astype(int) - b.astype(int)).mean() > 0.5, "the ghost is drawn"
    with pytest.raises(XMorphError, match="side layout"):
        ClipVideo([go2_clip, make_clip("g1")], layout="overlay")


def test_contact_highlight(go2_clip):
    from xmorph.spec import load_robot
    from xmorph.viz.contact import foot_contacts
    from xmorph.viz.video import ClipVideo

    spec = load_robot("go2")
    still = make_clip("go2", amplitude=0.0, speed=0.0)
    flying = make_clip("go2", amplitude=0.0, speed=0.0, lift=0.2)
    sliding = make_clip("go2", amplitude=0.0, speed=1.0)
    assert foot_contacts(still, spec).contact.all()
    assert not foot_contacts(flying, spec).contact.any()
    assert not foot_contacts(sliding, spec).contact.any()
    contacts = foot_contacts(still, spec)
    np.testing.assert_allclose(contacts.offset, 0.022, atol=2e-3)  # the foot-sphere radius
    np.testing.assert_allclose(contacts.height, 0.0, atol=2e-3)  # standing: the spheres touch the floor
    with ClipVideo([still], width=W, height=H, labels=False) as on, \
            ClipVideo([still], width=W, height=H, labels=False, contacts=False) as off:
        assert _green(next(on.frames())) > 20 > _green(next(off.frames()))


def test_plot_png(tmp_path, go2_clip):
    from xmorph.viz.plot import plot_clip

    out = plot_clip(go2_clip, tmp_path / "go2.png")
    image = iio.imread(out)
    assert image.shape[1] >= 800 and image.shape[0] >= 1000, "one row per part plus root and feet rows"
    assert image[..., :3].std() > 10


def test_cli(tmp_path, go2_clip):
    clip, source = tmp_path / "go2.npz", tmp_path / "g1.npz"
    go2_clip.save(clip)
    make_clip("g1").save(source)
    out = tmp_path / "side.gif"
    size = ["--width", str(W), "--height", str(H)]
    assert main(["render", str(clip), "--with", str(source), "--out", str(out), *size]) == 0
    assert iio.imread(out).shape[1:3] == (H, 2 * W)
    assert main(["render", str(clip), "--out", str(tmp_path / "x.avi")]) == 1
    assert main(["render", str(tmp_path / "missing.npz"), "--out", str(tmp_path / "x.mp4")]) == 1
    assert main(["render", str(clip), "--with", str(source), "--layout", "overlay", "--out", str(tmp_path / "o.mp4")]) == 1
    assert main(["plot", str(clip), "--out", str(tmp_path / "p.png")]) == 0 and (tmp_path / "p.png").stat().st_size > 10_000
    assert main(["plot", str(clip), "--out", str(tmp_path / "p.jpg")]) == 1
