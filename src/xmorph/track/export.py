"""Export a distilled student as a standalone TorchScript file plus its observation layout (JSON).

The robot side needs only ``torch`` (or libtorch in C++)::

    import json, torch
    extra = {"layout.json": ""}
    policy = torch.jit.load("student.pt", _extra_files=extra)      # or read student.layout.json
    layout = json.loads(extra["layout.json"])
    a = policy(obs)          # obs [B, layout["input_dim"]]: the last `history` frames, oldest first
    q_target = default_pose + action_scale * a.clamp(-action_clip, action_clip)   # layout["action"]["target"]

(a recipe with ``env.action_offset: reference`` puts the next reference frame's joints in place of default_pose).

Each frame is the ``policy`` observation terms in ``layout["terms"]`` order (name, slice, units in ``doc``,
``scale`` = 1: the normalisation is inside the model). See :func:`xmorph.track.student.observation_layout`.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import torch


def export_student(run: str | Path, out: str | Path | None = None) -> dict:
    """Write ``out`` (default ``<run>/student.pt``) and ``<out stem>.layout.json``; returns their paths."""
    from xmorph.track.student import load_student

    net, state = load_student(run)
    layout = dict(state["layout"])
    layout["format"] = {"model": "torchscript", "input": [None, layout["input_dim"]], "output": [None, layout["num_actions"]],
                        "dtype": "float32", "iteration": int(state["iteration"])}
    run_dir = Path(run) if Path(run).is_dir() else Path(run).parent
    out = Path(out) if out else run_dir / "student.pt"
    out.parent.mkdir(parents=True, exist_ok=True)
    example = torch.zeros(1, layout["input_dim"])
    text = json.dumps(layout, indent=2)
    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)       # torch ≥ 2.11 flags TorchScript as deprecated
        traced = torch.jit.trace(net.eval(), example, check_inputs=[(torch.randn(4, layout["input_dim"]),)])
        torch.jit.save(traced, str(out), _extra_files={"layout.json": text})
    layout_path = out.with_suffix(".layout.json")
    layout_path.write_text(text)
    return {"model": str(out), "layout": str(layout_path), "input_dim": layout["input_dim"],
            "num_actions": layout["num_actions"], "history": layout["history"]}


def load_exported(path: str | Path) -> tuple[torch.jit.ScriptModule, dict]:
    """(TorchScript module, layout) of an exported student."""
    extra = {"layout.json": ""}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        module = torch.jit.load(str(path), _extra_files=extra)
    return module, json.loads(extra["layout.json"])
