"""The worked examples in docs/ really run: every bash line and every '# file:' YAML/Python block, in order.

Bash lines run one by one (``export K=V`` sets the environment of the later lines, ``#`` lines are comments);
a line ending in `` &`` runs in the background, like in a shell, and must exit 0 before the page is done.
"""

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio

REPO = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"```(bash|yaml|python)\n(.*?)```", re.S)


def _args(line: str) -> list[str]:
    args = shlex.split(line)
    args[0] = sys.executable if args[0] == "python" else args[0]
    return args


def run_doc(name: str, cwd: Path, env: dict) -> int:
    """Execute the blocks of ``docs/<name>`` in ``cwd``; returns the number of commands run."""
    ran, background = 0, []
    try:
        for kind, body in BLOCK.findall((REPO / "docs" / name).read_text()):
            lines = body.strip().splitlines()
            if kind != "bash":
                if lines[0].startswith("# file: "):
                    target = cwd / lines[0].removeprefix("# file: ").strip()
                    target.parent.mkdir(parents=True, exist_ok=True)
                    target.write_text(body)
                continue
            for line in lines:
                if not line.strip() or line.startswith("#"):
                    continue
                if line.startswith("export "):
                    key, value = line.removeprefix("export ").split("=", 1)
                    env[key] = value
                    continue
                if line.endswith(" &"):
                    proc = subprocess.Popen(_args(line[:-2]), cwd=cwd, env=dict(env), stdout=subprocess.PIPE,
                                            stderr=subprocess.PIPE, text=True)
                    background.append((line, proc))
                    continue
                done = subprocess.run(_args(line), cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
                assert done.returncode == 0, f"{line}\n{done.stdout}\n{done.stderr}"
                ran += 1
        for line, proc in background:
            out, err = proc.communicate(timeout=120)
            assert proc.returncode == 0, f"{line}\n{out}\n{err}"
            ran += 1
    finally:
        for _, proc in background:
            if proc.poll() is None:
                proc.kill()
                proc.communicate()
    return ran


def _workspace(tmp_path: Path) -> dict:
    shutil.copytree(REPO / "docs" / "examples", tmp_path / "docs" / "examples")
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env['PATH']}"
    return env


def test_adding_a_robot_walkthrough(tmp_path):
    env = _workspace(tmp_path)
    assert run_doc("adding-a-robot.md", tmp_path, env) >= 8
    assert iio.imread(tmp_path / "out" / "tiny_quad_locomotion.png").shape[1] == 960


def test_recipe_walkthrough_runs_the_pipeline_on_a_new_robot(tmp_path):
    env = _workspace(tmp_path)
    run_doc("adding-a-robot.md", tmp_path, env)
    assert run_doc("recipes.md", tmp_path, env) == 4
    report = (tmp_path / "runs" / "tiny_quad" / "report.md").read_text()
    assert "track_teacher" in report and "Table 1" in report
    assert (tmp_path / "out" / "tiny_quad_skill" / "corrected.npz").is_file()


def test_extending_walkthrough(tmp_path):
    env = _workspace(tmp_path)
    env.pop("XMORPH_PLUGINS", None)
    assert run_doc("extending.md", tmp_path, env) == 8
    assert '"val_joint_accel"' in (tmp_path / "runs" / "level_retarget" / "metrics.jsonl").read_text()
    assert (tmp_path / "runs" / "level_teacher" / "checkpoint.pt").is_file()
    assert (tmp_path / "imported" / "walk.npz").is_file()


def test_real_data_walkthrough(tmp_path):
    env = _workspace(tmp_path)
    assert run_doc("real-data.md", tmp_path, env) == 7
    library = json.loads(next((tmp_path / "runs" / "real").glob("library-*/stage.json")).read_text())
    assert library["figures"]["imported_source_clips"] == 2
    assert len(list((tmp_path / "runs" / "real").glob("library-*/source/clips/imported_*.npz"))) == 2


def test_stream_live_walkthrough(tmp_path):
    env = _workspace(tmp_path)
    assert run_doc("stream-live.md", tmp_path, env) == 9
    assert (tmp_path / "runs" / "causal" / "checkpoint.pt").is_file()


def test_scale_out_walkthrough(tmp_path):
    env = _workspace(tmp_path)
    assert run_doc("scale-out.md", tmp_path, env) == 4
    assert (tmp_path / "runs" / "retarget_ddp" / "last.pt").is_file()
    rows = (tmp_path / "runs" / "teacher_mp" / "history.jsonl").read_text().splitlines()
    assert len(rows) == 2 and json.loads(rows[-1])["frames"] == 16 * 24


def test_quick_start(tmp_path):
    env = _workspace(tmp_path)
    for name in ("specs", "recipes"):  # the quick start runs from the repository root
        (tmp_path / name).symlink_to(REPO / name)
    assert run_doc("index.md", tmp_path, env) == 6
    run = tmp_path / "out" / "quickstart" / "run"
    report = json.loads((run / "report.json").read_text())
    assert len(report["stages"]) == 11 and report["media"]["reference_video"]
    causal = report["stages"]["evaluate_causal"]["figures"]
    assert causal["held_out_clips"] == report["stages"]["evaluate"]["figures"]["held_out_clips"]
    assert causal["streamed"]["frames"] == sum(c["frames"] for c in causal["clips"].values()) > 0
    assert all((run / path).is_file() for path in report["media"]["curves"].values())
    assert (tmp_path / "out" / "quickstart" / "skill" / "corrected.npz").is_file()


def test_index_links_every_doc():
    index = (REPO / "docs" / "index.md").read_text()
    missing = [p.name for p in (REPO / "docs").glob("*.md") if p.name != "index.md" and f"]({p.name}" not in index]
    assert not missing, f"docs/index.md does not link {missing}"
