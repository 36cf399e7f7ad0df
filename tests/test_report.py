"""The run report's media: learning curves per training stage and the source | raw | corrected video."""

import json
import os

import imageio.v3 as iio

from xmorph.motion.synth import synthesize
from xmorph.pipeline.report import VIDEO_SIZE, write_report
from xmorph.spec import load_robot


def _run(tmp_path):
    """A fake run: two training stages with metric files, retarget/correct outputs of one clip, a stage with none."""
    out = tmp_path / "run"
    dirs = {n: out / f"{n}-0000abcd" for n in ("library", "retarget_train", "retarget", "correct", "track_teacher",
                                                "correct_train")}
    for d in dirs.values():
        d.mkdir(parents=True)
    rows = [{"step": s, "loss_total": 10.0 / s, "val_total": 12.0 / s, "corr_vx": 0.1 * s} for s in (1, 2, 3)]
    rows[1]["val"] = {"nested": 1.0}
    (dirs["retarget_train"] / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    (dirs["track_teacher"] / "history.jsonl").write_text(json.dumps({"iteration": 1, "reward_per_step": 0.1}) + "\n")
    g1 = synthesize(load_robot("g1"), "walk", seconds=2.0).clip
    go2 = synthesize(load_robot("go2"), "walk", seconds=2.0).clip
    g1.save(dirs["retarget"] / "source" / "walk.npz")
    go2.save(dirs["retarget"] / "raw" / "walk.npz")
    go2.save(dirs["correct"] / "corrected" / "walk.npz")
    (dirs["correct"] / "stage.json").write_text("{}")
    (dirs["library"] / "split.json").write_text(json.dumps({"train": [], "held_out": ["walk"]}))
    stages = {n: {"seconds": 1.0, "figures": {}} for n in dirs}
    return out, {"recipe": "r", "task": "go2_locomotion", "profile": "demo", "stages": stages,
                 "dirs": {k: str(v) for k, v in dirs.items()}}


def test_report_links_curves_and_video_and_rebuilds_only_stale_media(tmp_path):
    out, report = _run(tmp_path)
    stale = out / "report" / "retarget_train-old.png"
    stale.parent.mkdir(parents=True)
    stale.write_bytes(b"old run")
    rendering = out / "report" / ".source_raw_corrected-other.tmp.mp4"   # another run sharing OUT, mid-write
    rendering.write_bytes(b"frames")
    write_report(report, out)
    md = (out / "report.md").read_text()
    media = json.loads((out / "report.json").read_text())["media"]
    assert set(media["curves"]) == {"retarget_train", "track_teacher"}
    assert "correct_train" in media["curves_missing"] and "correct_train: no curves (no metrics.jsonl)" in md
    for path in media["curves"].values():
        assert f"]({path})" in md and iio.imread(out / path).ndim == 3
    video = out / media["reference_video"]
    assert media["reference_clip"] == "walk" and f'<video src="{media["reference_video"]}"' in md
    frame = iio.imread(video, index=0)
    assert frame.shape[:2] == (VIDEO_SIZE[1], 3 * VIDEO_SIZE[0])
    assert not stale.exists()  # media of another stage hash are removed
    assert rendering.exists()  # but not a file another run is still writing
    before = {p: p.stat().st_mtime_ns for p in (out / "report").iterdir()}
    write_report(report, out)  # nothing changed: nothing is rebuilt
    assert {p: p.stat().st_mtime_ns for p in (out / "report").iterdir()} == before
    metrics = out / "retarget_train-0000abcd" / "metrics.jsonl"
    os.utime(metrics, ns=(before[out / media["curves"]["retarget_train"]] + 10**9,) * 2)
    write_report(report, out)  # a newer metrics file: its curves are redrawn
    assert (out / media["curves"]["retarget_train"]).stat().st_mtime_ns > before[out / media["curves"]["retarget_train"]]


def test_report_without_media_writes_only_tables(tmp_path):
    out, report = _run(tmp_path)
    errors = {"joint_mae_deg": 6.25, "root_vel_rmse": 0.23, "yaw_rate_rmse": 0.1, "root_height_rmse_cm": 2.8}
    feet = {"near_ground_fraction": 0.61, "penetration_p95": 0.6, "floating_err": 1.43}
    report["stages"]["evaluate_causal"] = {"seconds": 1.0, "figures": {"streamed": errors, "feet": {
        "streamed": feet, "reference": {**feet, "penetration_p95": 0.12}}}}
    write_report(report, out, media=False)
    md = (out / "report.md").read_text()
    assert "## Videos" not in md and not (out / "report").exists()
    assert "| Root height RMSE (cm) | 2.8 |" in md
    assert "| streamed | 0.61 | 0.6 | 1.43 |" in md and "| corrected reference | 0.61 | 0.12 | 1.43 |" in md
