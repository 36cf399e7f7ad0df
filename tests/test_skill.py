"""Text-to-skill retrieval: TF-IDF over clip labels, library index folders, and the CLI's errors."""

import json

import numpy as np
import pytest

from xmorph.cli import main
from xmorph.errors import XMorphError
from xmorph.interfaces.skill import LabelRetriever, tokens
from xmorph.motion import MotionClip
from xmorph.spec import load_robot


def _clip(label, tmp_path, name):
    spec = load_robot("g1")
    n = 5
    clip = MotionClip.from_arrays(np.tile(spec.default_pose, (n, 1)), np.tile([0, 0, 0.75], (n, 1)),
                                  np.tile([1.0, 0, 0, 0], (n, 1)), robot="g1", joint_names=spec.joint_names,
                                  fps=30, name=name, meta={"label": label})
    return clip.save(tmp_path / f"{name}.npz")


def test_tokens_drop_stop_words_keep_numbers():
    assert tokens("Trot forward at 0.8 m/s then turn left") == ["trot", "forward", "0.8", "m", "s", "turn", "left"]


def test_retrieval_ranks_by_shared_rare_words(tmp_path):
    labels = ["walk forward at 0.5 m/s", "wave the right arm while standing", "squat down and stand up",
              "walk forward at 1.0 m/s then turn left"]
    retriever = LabelRetriever([(_clip(t, tmp_path, f"c{i}"), t) for i, t in enumerate(labels)])
    assert retriever.search("wave with the right arm", 1)[0].label == labels[1]
    assert retriever.search("walk and turn left", 1)[0].label == labels[3]
    clip, choice = retriever.generate("squat")
    assert clip.meta["label"] == labels[2] and 0 < choice["score"] <= 1 and len(choice["runners_up"]) == 2
    with pytest.raises(XMorphError, match="shares a word"):
        retriever.generate("backflip")


def test_retriever_reads_library_index_and_labelled_folders(tmp_path):
    lib = tmp_path / "lib"
    (lib / "clips").mkdir(parents=True)
    _clip("raise the left arm", lib / "clips", "a")
    (lib / "index.json").write_text(json.dumps({"clips": [{"file": "clips/a.npz", "label": "raise the left arm"}]}))
    _clip("side-step to the right", tmp_path, "b")
    retriever = LabelRetriever.from_dirs([lib, tmp_path])
    assert {m.label for m in retriever.search("arm", 5)} == {"raise the left arm", "side-step to the right"}
    with pytest.raises(XMorphError, match="no labelled clips"):
        LabelRetriever.from_dirs([tmp_path / "empty"])


def test_skill_cli_needs_a_run(tmp_path, capsys):
    assert main(["skill", "walk", "--run", str(tmp_path), "--out", str(tmp_path / "o")]) == 1
    assert "no pipeline run" in capsys.readouterr().err
