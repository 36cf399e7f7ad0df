"""`xmorph demo --specs-only` (the first half of `make demo`) checks and renders every shipped spec."""

import json

from xmorph.cli import main


def test_demo_specs_only(tmp_path, capsys):
    assert main(["demo", "--specs-only", "--out", str(tmp_path), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["ok"] and {r["name"] for r in summary["robots"]} >= {"g1", "go2", "yuna", "b2", "z1", "b2_z1"}
    assert all(r["fk_error_m"] <= 1e-5 for r in summary["robots"])
    assert len(summary["tasks"]) == 6 and (tmp_path / "go2_locomanip.png").is_file()
    assert json.loads((tmp_path / "summary.json").read_text())["ok"]
