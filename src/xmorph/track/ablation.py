"""The paper's reference ablation (§4, Table 2): trackers trained on uncorrected vs corrected references.

Per seed S, two privileged teachers with the same recipe, seed and PPO iteration budget — no wall-time limit,
so a loaded machine cannot give one side more training: ``seed<S>/uncorrected`` learns the raw references of
the training clips, ``seed<S>/corrected`` the same clips corrected. Once both are done (while the next pair
trains) they run on one held-out reference stream (:func:`xmorph.track.evaluate.compare_trackers`, written to
``seed<S>/compare.json``) and, after the last pair, :func:`pool_pairs`
pools the pairs into ``ablation.json``. A killed run resumes: finished teachers and comparisons are kept,
an unfinished teacher continues from its checkpoint.

One seed pair says little: PPO seeds alone move these metrics by ±20 % (NOTES.md, "Tracking"), so the
pooled table gives the per-pair improvements and their 95 % t-interval beside the improvement of the means.
"""

from __future__ import annotations

import copy
import json
import math
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

from xmorph.errors import SpecError, XMorphError
from xmorph.spec.config import apply_mapping
from xmorph.spec.yaml_io import write_text_atomic
from xmorph.track.evaluate import TABLE2, WHOLE_CLIPS, EvalProtocol, compare_trackers, improvement_rows, kept_terminations

SIDES = ("uncorrected", "corrected")
SUMMARY = "summary.json"     # in a teacher's folder once it finished its iterations
COMPARE = "compare.json"     # in seed<S>/ once the pair was evaluated
RESULT = "ablation.json"


@dataclass
class AblationConfig:
    """The ``ablation:`` section of a recipe: which seed pairs to train and how to run them."""

    seeds: list = field(default_factory=lambda: [1])   # one pair of teachers per PPO seed
    iterations: int = 0            # PPO iterations per teacher (0: the recipe's track.ppo.iterations)
    workers: int = 1               # teachers trained at once, one process each (≤ the machine's cores)
    window_s: float = 0.0          # evaluation episodes of this length (0: whole clips)
    randomise: bool = False        # evaluate with the recipe's domain randomisation on
    ignore_terminations: list = field(default_factory=list)   # terms that end no evaluation episode (root_drift:
                                                               # the live sim2sim protocol, xmorph.track.evaluate)

    @classmethod
    def from_mapping(cls, mapping, file: str = "<recipe>", key: str = "ablation") -> "AblationConfig":
        return apply_mapping(cls(), mapping, file, key).check(file, key)

    def check(self, file: str, key: str = "ablation") -> "AblationConfig":
        if not self.seeds or not all(isinstance(s, int) and not isinstance(s, bool) for s in self.seeds):
            raise SpecError(file, f"{key}.seeds", f"expected a non-empty list of integer seeds, got {self.seeds!r}",
                            "e.g. seeds: [1, 2, 3]")
        if len(set(self.seeds)) != len(self.seeds):
            raise SpecError(file, f"{key}.seeds", f"seeds repeat: {self.seeds}", "list each seed once")
        if not (isinstance(self.ignore_terminations, (list, tuple))
                and all(isinstance(t, str) for t in self.ignore_terminations)):
            raise SpecError(file, f"{key}.ignore_terminations", f"expected a list of termination names, got "
                            f"{self.ignore_terminations!r}", "e.g. ignore_terminations: [root_drift]")
        if self.iterations < 0 or self.workers < 1 or self.window_s < 0:
            raise SpecError(file, key, f"iterations {self.iterations}, workers {self.workers}, window_s "
                            f"{self.window_s}: need iterations ≥ 0, workers ≥ 1, window_s ≥ 0",
                            "e.g. ablation: {seeds: [1, 2, 3], iterations: 600, workers: 2}")
        return self

    @property
    def protocol(self) -> EvalProtocol:
        """How the stage compares each pair (whole clips or windows, randomisation, terms ending nothing)."""
        return EvalProtocol(randomise=self.randomise, window_s=self.window_s,
                            ignore_terminations=tuple(self.ignore_terminations))


def side_config(track_cfg, seed: int, iterations: int):
    """``track_cfg`` with PPO seed ``seed``, ``iterations`` iterations (0: unchanged) and no wall-time limit."""
    cfg = copy.deepcopy(track_cfg)
    cfg.ppo.seed = seed
    cfg.ppo.iterations = iterations or cfg.ppo.iterations
    cfg.ppo.time_limit_s = 0.0
    return cfg


def train_side(cfg, clip_files: list[str], out: str, progress: bool = True) -> dict:
    """Train (or finish) one teacher on ``clip_files``; writes ``out/summary.json`` when done. Top-level so
    that worker processes can run it."""
    from xmorph.motion.clip import MotionClip
    from xmorph.track.ppo import train_teacher

    summary = train_teacher(cfg, out, resume=True, clips=[MotionClip.load(f) for f in clip_files], progress=progress)
    record = {k: v for k, v in summary.items() if isinstance(v, (int, float, str))}
    write_text_atomic(Path(out) / SUMMARY, json.dumps(record, indent=1))
    return record


def _finished(pair: Path, side: str) -> bool:
    return (pair / side / SUMMARY).is_file()


def _compare(pair: Path, refs, protocol: EvalProtocol) -> dict:
    """:func:`compare_trackers` of the seed pair in folder ``pair`` on ``refs``."""
    return compare_trackers(pair / "uncorrected", pair / "corrected", refs, protocol)


def run_ablation(track_cfg, train_clips: dict[str, list[Path]], held_refs: Path, out: Path, cfg: AblationConfig,
                 progress: bool = True, log=print) -> dict:
    """Train the seed pairs that are not done, evaluate the pairs not yet compared, pool them.

    Args:
        track_cfg: the recipe's :class:`~xmorph.track.config.TrackConfig`.
        train_clips: ``{"uncorrected": [npz paths], "corrected": [npz paths]}``, the same clips on both sides.
        held_refs: the folder of reference clips both teachers are evaluated on (each in the env of the
            config its checkpoint holds).
    Returns the pooled result (:func:`pool_pairs`), also written to ``out/ablation.json``.
    """
    out = Path(out)
    kept_terminations(track_cfg.terminations, cfg.ignore_terminations,    # a misspelt name fails before training
                      "ablation.ignore_terminations:")
    jobs = [(side_config(track_cfg, s, cfg.iterations), [str(p) for p in train_clips[side]],
             str(out / f"seed{s}" / side)) for s in cfg.seeds for side in SIDES if not _finished(out / f"seed{s}", side)]

    def compare_finished_pairs() -> None:     # each pair as soon as both its teachers are done: a kill keeps it
        for s in cfg.seeds:
            pair = out / f"seed{s}"
            if all(_finished(pair, side) for side in SIDES) and not (pair / COMPARE).is_file():
                result = _compare(pair, held_refs, cfg.protocol)
                write_text_atomic(pair / COMPARE, json.dumps(result, indent=1, default=float))
                log(f"ablation: seed {s} compared ({pair / COMPARE})")

    if jobs:
        log(f"ablation: training {len(jobs)} teacher(s), {cfg.workers} at a time")
    if cfg.workers == 1:
        for job in jobs:
            train_side(*job, progress=progress)
            compare_finished_pairs()
    elif jobs:
        with ProcessPoolExecutor(max_workers=cfg.workers, mp_context=get_context("spawn")) as pool:
            for job, done in zip(jobs, pool.map(train_side, *zip(*jobs), [progress] * len(jobs))):
                log(f"ablation: {job[2]} done, {done.get('iterations')} iterations")
                compare_finished_pairs()
    compare_finished_pairs()
    pairs = {s: json.loads((out / f"seed{s}" / COMPARE).read_text()) for s in cfg.seeds}
    pooled = pool_pairs(pairs)
    write_text_atomic(out / RESULT, json.dumps(pooled, indent=1, default=float))
    return pooled


def evaluate_ablation(folder: str | Path, refs=None, protocol: EvalProtocol = WHOLE_CLIPS) -> dict:
    """Pool the finished seed pairs of an ablation folder (``OUT/ablation-<hash>``).

    Without ``refs`` from their ``compare.json``; with ``refs`` (e.g. the raw held-out references: another
    stream) every pair is run on those first, under ``protocol``. Returns :func:`pool_pairs`' result."""
    folder = Path(folder)
    if refs is None and protocol != WHOLE_CLIPS:
        raise XMorphError(f"{folder}: --randomise, --window and --ignore-termination re-run the pairs: give --refs "
                          f"too (e.g. --refs {folder / 'held_out_refs'}, the references the stage compared them on)")
    seeds = sorted(int(p.name[len("seed"):]) for p in folder.glob("seed*") if all(_finished(p, side) for side in SIDES))
    if not seeds:
        raise XMorphError(f"{folder}: no finished seed pair (seed<S>/uncorrected and seed<S>/corrected with "
                          f"{SUMMARY}) — run `xmorph run RECIPE --stages …,ablation` first")
    pairs = {}
    for s in seeds:
        pair = folder / f"seed{s}"
        if refs is None:
            if not (pair / COMPARE).is_file():
                raise XMorphError(f"{pair}: no {COMPARE} yet — give --refs, or let the ablation stage finish")
            pairs[s] = json.loads((pair / COMPARE).read_text())
        else:
            pairs[s] = _compare(pair, refs, protocol)
    return pool_pairs(pairs)


def pool_pairs(pairs: dict) -> dict:
    """Pool seed pairs of :func:`compare_trackers` results (``{seed: result}``).

    Per Table 2 metric: each side's mean over the pairs, the relative improvement of those means
    ((A − B) / A, %), each pair's own improvement and their mean with its 95 % t-interval half-width;
    ``goal_met`` (joint MAE, yaw rate, foot slip) compares the improvement of the means with the paper's.
    Falls and clips are summed over the pairs. ``feet``: each side's mean ``near_ground_share`` (and the
    reference's) and ``foot_slip_soft`` (:mod:`xmorph.metrics.tracking`), which say how to read the foot slip.
    ``matched`` (when every pair has one): the same table over the frames both teachers of a pair ran."""
    from xmorph.metrics.stats import mean_ci

    if not pairs:
        raise ValueError("pool_pairs: no pair to pool")
    table = _pool_table([p["table"] for p in pairs.values()])

    def side_mean(side, key):                      # older compare.json files lack the foot keys: NaN
        return mean_ci([p[side]["pooled"].get(key, math.nan) for p in pairs.values()])[0]

    feet = {"near_ground_share": {side: side_mean(side, "near_ground_share") for side in SIDES},
            "foot_slip_soft": {side: side_mean(side, "foot_slip_soft") for side in SIDES}}
    feet["near_ground_share"]["reference"] = side_mean(SIDES[1], "ref_near_ground_share")
    first = next(iter(pairs.values()))
    # the frames both teachers of a pair ran (compare.json files written before it lack it)
    matched = ({"matched": {"table": _pool_table([p["matched"]["table"] for p in pairs.values()]),
                            "frames": sum(p["matched"]["frames"] for p in pairs.values())}}
               if all("matched" in p for p in pairs.values()) else {})
    falls = {side: sum(p["falls"][side] for p in pairs.values()) for side in SIDES}
    clips = sum(p[SIDES[0]]["pooled"]["clips"] for p in pairs.values())
    rows = clip_rows(pairs)
    return {"robot": first["robot"], "refs": first["refs"], "randomise": first["randomise"],
            "window_s": first.get("window_s", 0.0), "ignore_terminations": first.get("ignore_terminations", []),
            "seeds": [int(s) for s in pairs], "table": table, "falls": falls, "fall_reasons": fall_reasons(rows),
            "episodes": clips, "feet": feet, **matched, "clips": rows}


CLIP_KEYS = ("joint_mae", "yaw_rate_rmse", "foot_slip", "foot_slip_touching", "near_ground_share",
             "root_speed")                                    # per side in clip_rows
REF_CLIP_KEYS = ("ref_near_ground_share", "ref_root_speed")   # the reference's, once per row in clip_rows


def clip_rows(pairs: dict) -> list[dict]:
    """One row per seed pair and held-out clip: where each side's teacher stopped and why, and its
    :data:`CLIP_KEYS` on that clip (``{side: {...}}``), with the reference's :data:`REF_CLIP_KEYS`.

    These rows are what a pooled figure hides: a teacher that falls early is scored on the easy start of
    the clip only, so whether one side's slip is lower because it steps or because it stopped shows here."""
    rows = []
    for seed, pair in pairs.items():
        by_side = [pair[side]["clips"] for side in SIDES]
        for per_side in zip(*by_side):
            row = {"seed": int(seed), "clip": per_side[0]["clip"], "clip_s": per_side[0]["clip_s"],
                   **{k: per_side[1].get(k, math.nan) for k in REF_CLIP_KEYS}}
            for side, c in zip(SIDES, per_side):
                row[side] = {"survived_s": c["survived_s"], "fell": c["fell"], "fall_reasons": c["fall_reasons"],
                             **{k: c.get(k, math.nan) for k in CLIP_KEYS}}
            rows.append(row)
    return rows


def fall_reasons(rows: list[dict]) -> dict:
    """``{termination: {side: episodes}}`` over :func:`clip_rows`, terminations sorted by name, both sides always
    present (an episode that two terms ended counts for both): a teacher that falls behind (``root_drift``) and
    one that falls over fail differently."""
    ended = [(side, r) for row in rows for side in SIDES if row[side]["fell"] for r in row[side]["fall_reasons"]]
    return {name: {side: ended.count((side, name)) for side in SIDES} for name in sorted({r for _, r in ended})}


def _pool_table(tables: list[dict]) -> dict:
    """:func:`~xmorph.track.evaluate.improvement_rows` of each side's mean over the pairs' ``tables``, with
    each pair's own improvement (``per_pair_pct``) and their mean and 95 % t-interval half-width."""
    from xmorph.metrics.stats import mean_ci

    means = {side: {k: mean_ci([t[k][side] for t in tables])[0] for k in TABLE2} for side in SIDES}
    out = improvement_rows(means["uncorrected"], means["corrected"])
    for k in TABLE2:
        per_pair = [t[k]["improvement_pct"] for t in tables]
        mean_pair, half = mean_ci(per_pair)
        out[k] |= {"per_pair_pct": per_pair, "per_pair_mean_pct": mean_pair, "per_pair_ci95_pct": half}
    return out


__all__ = ["AblationConfig", "CLIP_KEYS", "REF_CLIP_KEYS", "SIDES", "clip_rows", "evaluate_ablation", "fall_reasons",
           "pool_pairs", "run_ablation", "side_config", "train_side"]
