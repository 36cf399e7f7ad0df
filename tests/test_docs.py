"""docs/adding-a-robot.md really runs: every bash line and every '# file:' YAML block, in order."""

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


def test_adding_a_robot_walkthrough(tmp_path):
    shutil.copytree(REPO / "docs" / "examples", tmp_path / "docs" / "examples")
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env['PATH']}"
    ran = 0
    for kind, body in BLOCK.findall((REPO / "docs" / "adding-a-robot.md").read_text()):
        lines = body.strip().splitlines()
        if kind == "yaml":
            if lines[0].startswith("# file: "):
                target = tmp_path / lines[0].removeprefix("# file: ").strip()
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
            done = subprocess.run(args, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
            assert done.returncode == 0, f"{line}\n{done.stdout}\n{done.stderr}"
            ran += 1
    assert ran >= 8
    assert iio.imread(tmp_path / "out" / "tiny_quad_locomotion.png").shape[1] == 960
