"""The worked examples in docs/ really run: every bash line and every '# file:' YAML block, in order."""

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio

REPO = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"```(bash|yaml)\n(.*?)```", re.S)


def run_doc(name: str, cwd: Path, env: dict) -> int:
    """Execute the blocks of ``docs/<name>`` in ``cwd``; returns the number of commands run."""
    ran = 0
    for kind, body in BLOCK.findall((REPO / "docs" / name).read_text()):
        lines = body.strip().splitlines()
        if kind == "yaml":
            if lines[0].startswith("# file: "):
                target = cwd / lines[0].removeprefix("# file: ").strip()
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_text(body)
            continue
        for line in lines:
            if line.startswith("export "):
                key, value = line.removeprefix("export ").split("=", 1)
                env[key] = value
                continue
            args = shlex.split(line)
            args[0] = sys.executable if args[0] == "python" else args[0]
            done = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
            assert done.returncode == 0, f"{line}\n{done.stdout}\n{done.stderr}"
            ran += 1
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
