"""``xmorph train correct``, ``xmorph correct`` and ``xmorph eval references`` (the paper's Table 1 ablation).

``add_train_correct`` and ``add_eval_references`` are called by the ``train`` and ``eval`` groups.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from rich.table import Table

from xmorph.commands.output import clip_paths, console, emit
from xmorph.errors import XMorphError

# Paper Table 1 (Go2, 33 clips): raw, corrected and the relative reduction, for the bar.
PAPER_TABLE1 = {
    "root_speed_p95": (0.915, 0.798, None), "foot_slip": (58.76, 42.76, 27.2), "penetration_p95": (11.34, 6.02, 46.9),
    "contact_height_err": (6.45, 3.60, 44.2), "floating_err": (3.09, 1.88, 39.3), "joint_acc_p95": (32.61, 28.08, 13.9),
}
TABLE1_NAMES = {"root_speed_p95": "Root speed p95", "foot_slip": "Foot slip", "penetration_p95": "Penetration p95",
                "contact_height_err": "Contact height err.", "floating_err": "Floating err.",
                "joint_acc_p95": "Joint acc. p95"}


def _task(name: str):
    from xmorph.spec import load_task

    return load_task(name)


def cmd_train_correct(args) -> int:
    from xmorph.correct.config import CorrectConfig
    from xmorph.correct.data import source_gate
    from xmorph.correct.train import load_clip_dir, train_corrector

    task = _task(args.task)
    overrides = {}
    for flag, key in (("epochs", "train.epochs"), ("seed", "train.seed"), ("device", "train.device"),
                      ("batch_size", "train.batch_size"), ("threads", "train.threads")):
        if getattr(args, flag) is not None:
            overrides[key] = getattr(args, flag)
    mapping = {}
    if args.config:
        from xmorph.spec.yaml_io import read_yaml

        mapping = read_yaml(args.config).get("correct", {})
    cfg = CorrectConfig.from_mapping(mapping, args.config or "<command line>", "correct", profile=args.profile,
                                     overrides=overrides)
    clips = load_clip_dir(args.retarget, robot=task.target.name)
    gates = None
    if args.source:
        sources = {c.name: c for c in load_clip_dir(args.source, robot=task.source.name)}
        gates = {c.name: source_gate(sources[c.name], task.source, task.source_contacts, cfg.contact)
                 for c in clips if c.name in sources and sources[c.name].num_frames == c.num_frames
                 and cfg.contact.source_gate}
    if not args.json:
        console.print(f"training the corrector for {task.target.name} on {len(clips)} clips from {args.retarget} "
                      f"(profile {args.profile}, {cfg.train.epochs} epochs) → {args.out}")

    def progress(r):
        if not args.json:
            console.print(f"epoch {r['epoch']:4d}  train {r['train']:.4f}  val {r['val']:.4f}  "
                          f"lr {r['lr']:.2e}  {r['elapsed_s']:.0f}s", highlight=False)

    summary = train_corrector(clips, task.target, cfg, args.out, resume=args.resume, gates=gates, task=task.name,
                              feet=task.target_contacts,
                              progress=progress)
    summary["source_gated_clips"] = len(gates or {})
    emit(summary, args.json)
    if not args.json:
        console.print(f"best validation loss {summary['best_val']:.4f} in {summary['train_seconds']:.0f} s; "
                      f"checkpoints in {args.out}")
    return 0


def cmd_correct(args) -> int:
    from xmorph.correct.feasibility import feasibility_report
    from xmorph.correct.train import correct_clip, load_clip_dir, load_corrector
    from xmorph.spec import load_robot

    model, meta = load_corrector(args.checkpoint)
    spec = load_robot(meta["robot"])
    restep = _restep_config(args)
    clips = load_clip_dir(args.inp, robot=spec.name)
    out = Path(args.out)
    rows = []
    for clip, path in zip(clips, clip_paths(out, clips, [args.inp])):
        fixed = correct_clip((model, meta), clip, spec, restep)
        fixed.save(path)
        row = {"clip": clip.name, "frames": clip.num_frames}
        if restep.enabled:
            row["restep"] = fixed.meta["restep"]
        if args.feasibility:
            row["feasibility"] = feasibility_report(fixed, spec)
        rows.append(row)
    if args.feasibility:
        (out / "feasibility.json").write_text(json.dumps(rows, indent=1, default=float))
    table = Table(title=f"corrected {len(rows)} clips → {out}")
    cols = ("clip", "frames") + (("stepping (%)", "legs held (%)") if restep.enabled else ())
    for col in cols + (("torque max/limit", "unexplained p95 (×mg)", "trackable") if args.feasibility else ()):
        table.add_column(col)
    for r in rows:
        extra = ()
        if restep.enabled:
            extra = (f"{100 * r['restep']['moving_fraction']:.1f}", f"{100 * r['restep']['held_fraction']:.1f}")
        if args.feasibility:
            f = r["feasibility"]
            extra += (f"{f['torque_ratio_max']:.2f}", f"{f['unexplained_force_p95_weight']:.3f}",
                     "yes" if f["trackable"] else "NO: " + "; ".join(f["reasons"]))
        table.add_row(r["clip"], str(r["frames"]), *extra)
    emit({"out": str(out), "clips": rows}, args.json, table)
    return 0


def _restep_config(args):
    """``--recipe R``: R's ``restep:`` section; ``--restep``: on (with R's settings or the defaults)."""
    from dataclasses import replace

    from xmorph.correct.restep import RestepConfig

    cfg = RestepConfig()
    if args.recipe:
        from xmorph.spec.recipe import load_recipe

        cfg = load_recipe(args.recipe).config("restep")
    return replace(cfg, enabled=True) if args.restep else cfg


def compare_references(raw_dir, corrected_dir, spec, params=None) -> dict:
    """Table-1 metrics of the clips in ``raw_dir`` and of their namesakes in ``corrected_dir``: pooled frame by
    frame (``metrics``, ``raw_all``, ``corrected_all``) and per clip (``per_clip``: name → raw / corrected)."""
    from xmorph.correct.train import load_clip_dir
    from xmorph.metrics.reference import ReferenceSamples, reference_samples, summarise_reference

    raw = {c.name: c for c in load_clip_dir(raw_dir, robot=spec.name)}
    fixed = {c.name: c for c in load_clip_dir(corrected_dir, robot=spec.name)}
    names = sorted(set(raw) & set(fixed))
    if not names:
        raise XMorphError(f"no clip names in common between {raw_dir} and {corrected_dir}")
    samples = {side: {n: reference_samples(clips[n], spec, params) for n in names}
               for side, clips in (("raw", raw), ("corrected", fixed))}
    a, b = (summarise_reference(ReferenceSamples.pool(list(samples[side].values()))) for side in ("raw", "corrected"))
    rows = {}
    for key in TABLE1_NAMES:
        change = 100.0 * (a[key] - b[key]) / abs(a[key]) if a[key] and math.isfinite(a[key]) else math.nan
        rows[key] = {"raw": a[key], "corrected": b[key], "reduction_pct": change}
    per_clip = {n: {side: summarise_reference(samples[side][n]) for side in samples} for n in names}
    return {"clips": len(names), "metrics": rows, "raw_all": a, "corrected_all": b, "per_clip": per_clip}


# Per-clip columns of `xmorph eval references --clips`: (key, header, scale of the value printed).
CLIP_COLUMNS = [("foot_slip", "slip (cm/s)", 1.0), ("near_ground_fraction", "feet near floor (%)", 100.0),
                ("contact_fraction", "planted (%)", 100.0),
                ("airborne_fraction", "every foot up (%)", 100.0), ("penetration_p95", "penetration p95 (cm)", 1.0),
                ("contact_height_err", "contact height (cm)", 1.0), ("unbalanced_fraction", "still off balance (%)", 100.0)]


def clip_table(per_clip: dict) -> Table:
    """One row per clip, raw → corrected for each of :data:`CLIP_COLUMNS`; the worst corrected slip first."""
    table = Table(title="per clip, raw → corrected (worst corrected foot slip first)")
    table.add_column("clip")
    table.add_column("frames", justify="right")
    for _, header, _ in CLIP_COLUMNS:
        table.add_column(header, justify="right")
    fmt = lambda v, scale: "–" if not math.isfinite(v) else f"{scale * v:.1f}"
    order = sorted(per_clip, key=lambda n: -per_clip[n]["corrected"]["foot_slip"]
                   if math.isfinite(per_clip[n]["corrected"]["foot_slip"]) else math.inf)
    for name in order:
        raw, fixed = per_clip[name]["raw"], per_clip[name]["corrected"]
        table.add_row(name, str(fixed["frames"]),
                      *[f"{fmt(raw[k], s)} → {fmt(fixed[k], s)}" for k, _, s in CLIP_COLUMNS])
    return table


def paper_bar(rows: dict) -> dict:
    """Per metric: does the corrected set meet the paper's relative reduction and absolute corrected value?"""
    out = {}
    for key, (_, corrected, reduction) in PAPER_TABLE1.items():
        r = rows[key]
        if reduction is None:
            out[key] = {"ok": abs(r["reduction_pct"]) <= 15.0, "rule": "|change| ≤ 15%"}
        else:
            out[key] = {"ok": r["reduction_pct"] >= reduction and r["corrected"] <= corrected,
                        "rule": f"reduction ≥ {reduction}% and corrected ≤ {corrected}"}
    return out


def cmd_eval_references(args) -> int:
    from xmorph.metrics import REFERENCE_UNITS

    task = _task(args.task)
    result = compare_references(args.raw, args.corrected, task.target)
    result["bar"] = paper_bar(result["metrics"])
    result["task"] = task.name
    table = Table(title=f"{task.name}: reference quality on {result['clips']} matched clips (paper Table 1 layout)")
    table.add_column("Method")
    for key in TABLE1_NAMES:
        table.add_column(f"{TABLE1_NAMES[key]} ({REFERENCE_UNITS[key]})", justify="right")
    m = result["metrics"]
    table.add_row("Raw", *[f"{m[k]['raw']:.3f}" for k in TABLE1_NAMES])
    table.add_row("Corrected", *[f"{m[k]['corrected']:.3f}" for k in TABLE1_NAMES])
    table.add_row("Relative change", *[f"{m[k]['reduction_pct']:.1f}%" for k in TABLE1_NAMES])
    table.add_row("Paper bar met", *["yes" if result["bar"][k]["ok"] else "no" for k in TABLE1_NAMES])
    raw, corrected = result["raw_all"], result["corrected_all"]
    table.caption = (f"frames with every foot up (a walk that hovers): raw {raw['airborne_fraction']:.1%}, corrected "
                     f"{corrected['airborne_fraction']:.1%}; still frames off balance (CoM outside the feet down): "
                     f"raw {raw['unbalanced_fraction']:.1%}, corrected {corrected['unbalanced_fraction']:.1%}")
    if args.figure:
        from xmorph.correct.figures import ablation_figure

        result["figure"] = str(ablation_figure(result, args.figure))
    emit(result, args.json, table)
    if args.clips and not args.json:
        console.print(clip_table(result["per_clip"]))
    return 0


def add_train_correct(train_subparsers) -> None:
    p = train_subparsers.add_parser("correct", help="train the physics-aware corrector on raw robot references")
    p.add_argument("--task", required=True, help="task spec (its target robot is corrected)")
    p.add_argument("--retarget", required=True, help="directory of raw robot clips (.npz), e.g. a retarget run")
    p.add_argument("--out", required=True, help="run directory for checkpoints and logs")
    p.add_argument("--profile", default="full", help="quick | full | authors (authors' loss weights)")
    p.add_argument("--config", help="recipe YAML whose correct: section overrides the defaults")
    p.add_argument("--source", help="directory of the source (G1) clips, same names: gates skating/grounding")
    p.add_argument("--resume", action="store_true", help="continue from OUT/last.pt")
    p.add_argument("--epochs", type=int)
    p.add_argument("--batch-size", type=int)
    p.add_argument("--seed", type=int)
    p.add_argument("--threads", type=int)
    p.add_argument("--device")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_train_correct)


def register(sub) -> None:
    p = sub.add_parser("correct", help="correct raw robot references with a trained corrector")
    p.add_argument("--checkpoint", required=True, help="corrector run directory or .pt file")
    p.add_argument("--in", dest="inp", required=True, help="directory of raw clips (.npz)")
    p.add_argument("--out", required=True, help="directory for the corrected clips")
    p.add_argument("--feasibility", action="store_true",
                   help="inverse-dynamics feasibility report per clip (torques vs limits, friction cones)")
    p.add_argument("--restep", action="store_true",
                   help="then re-step the legs with a gait clock under each clip's root (docs/corrector.md)")
    p.add_argument("--recipe", help="recipe whose restep: section sets the re-stepping (on if it says enabled)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_correct)


def add_eval_references(eval_subparsers) -> None:
    p = eval_subparsers.add_parser("references", help="raw vs corrected reference quality (paper Table 1)")
    p.add_argument("--task", required=True)
    p.add_argument("--raw", required=True, help="directory of raw clips")
    p.add_argument("--corrected", required=True, help="directory of corrected clips (same names)")
    p.add_argument("--figure", help="write a bar chart (PNG) of the relative changes")
    p.add_argument("--clips", action="store_true", help="also print one row per clip, raw → corrected (the JSON "
                   "always holds them, as per_clip)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_eval_references)
