"""``ocplan experiment report``: the paper's claims against what ocplan measured.

The document is generated, not written: every figure in it comes from an
experiment's output folder (``summary.json`` of ``ocplan experiment
scalability`` and ``ocplan experiment grounding``) or from a run the report
makes itself (the paper's 16-step example: ``--optimal`` in both encodings and
the PyBullet replay of both plans, and a replay of a sample of the plans each
scalability run wrote).  Each claim gets a verdict by a fixed rule, stated in
the table: reproduced, partly, or not reproduced.
"""
from __future__ import annotations

import datetime
import json
import math
import random
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import click

from ocplan.errors import InputError

REPRODUCED, PARTLY, NOT_REPRODUCED = "reproduced", "partly", "**not reproduced**"
INCONCLUSIVE = "inconclusive"
#: Significance level of the paired test behind "scales better".
ALPHA = 0.05
#: The paper's values (read off its Fig. 7 and Table II) for the comparison columns.
PAPER_GROUNDING = {"gmm": {"performance": "~0.95"}, "kde": {"performance": "~0.80"}}
PAPER_BATCH = {"on/gmm": (0.67, 0.97), "on/kde": (0.39, 0.60), "under/gmm": (0.95, 0.90),
               "under/kde": (0.72, 0.32)}


@dataclass
class Claim:
    claim: str
    where: str
    measured: str
    how: str
    verdict: str


def _read_summary(folder: Path, kind: str) -> dict[str, Any]:
    path = folder / "summary.json"
    from ocplan.files import read_json

    if not path.is_file():
        raise InputError(f"no summary.json: not the output of `ocplan experiment {kind}` "
                         "(or a run from before summary.json was written)", source=str(folder))
    return read_json(path, f"{kind} summary")


# --------------------------------------------------------------------------- the paper's example

def paper_example(root: Path) -> tuple[list[Claim], list[str]]:
    """Solve both paper-16 problems with --optimal and replay both plans in PyBullet."""
    from ocplan.api import solve
    from ocplan.validate import validate_solution

    rows, lengths, replays = [], {}, {}
    for enc in ("oc", "hybrid"):
        problem = root / enc / "paper-16.pddl"
        result = solve(problem, optimal=True)
        lengths[enc] = (len(result.plan) if result.plan else None, result.optimal)
        report = validate_solution(result, physics=True) if result.plan else None
        replays[enc] = report is not None and report.valid
        rows.append(f"| {enc} | {lengths[enc][0]} | {'yes' if result.optimal else 'no'} | "
                    f"{result.statistics.get('total_s', 0):.1f} | {'valid' if replays[enc] else 'INVALID'} |")
    both16 = all(n == 16 and opt for n, opt in lengths.values())
    claims = [
        Claim("The example task takes 16 steps in both encodings, the shortest possible sequence",
              "Experiments: task planning, table of the example plans",
              f"oc {lengths['oc'][0]} steps, hybrid {lengths['hybrid'][0]} steps, both proven optimal"
              if both16 else f"oc {lengths['oc']}, hybrid {lengths['hybrid']} (length, proven)",
              "`ocplan solve --optimal domains/{oc,hybrid}/paper-16.pddl`",
              REPRODUCED if both16 else NOT_REPRODUCED),
        Claim("The example plans are geometrically and force consistent", "Experiments: geometric and force consistency",
              f"PyBullet replay: oc {'valid' if replays['oc'] else 'invalid'}, "
              f"hybrid {'valid' if replays['hybrid'] else 'invalid'}",
              "`ocplan solve --optimal --validate --physics`",
              REPRODUCED if all(replays.values()) else NOT_REPRODUCED),
    ]
    lines = ["## The paper's 16-step example", "",
             "| encoding | plan length | proven optimal | seconds | PyBullet replay |", "|---|---|---|---|---|",
             *rows, ""]
    return claims, lines


# --------------------------------------------------------------------------- scalability

def replay_sample(folder: Path, sample: int, summary: dict[str, Any], seed: int = 0) -> tuple[int, int]:
    """Replay ``sample`` plans of a scalability run in PyBullet: (valid, replayed).

    The run's own plans when its folder still holds them (``plans/``); else
    (a copy with the figures only) the sampled instances are generated again
    from their seeds and solved with the run's configuration, which gives the
    same plans (the search is deterministic)."""
    from ocplan.validate.command import run_validate

    plans = sorted((folder / "plans").glob("*/*.plan"))
    if plans:
        chosen = random.Random(seed).sample(plans, min(sample, len(plans)))
        return sum(run_validate(str(plan), physics=True).valid for plan in chosen), len(chosen)
    import csv
    import tempfile

    from ocplan import generate
    from ocplan.api import solve
    from ocplan.experiments.scalability import config_spec
    from ocplan.validate import validate_solution

    search, heuristic = config_spec(summary["config"])

    with (folder / "results.csv").open(newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["plan_length"]]
    chosen = random.Random(seed).sample(rows, min(sample, len(rows)))
    valid = 0
    with tempfile.TemporaryDirectory() as tmp:
        for row in chosen:
            inst = generate.generate_stacking(int(summary["blocks"]), int(row["seed"]), row["encoding"], Path(tmp),
                                              "observer", force=True)
            result = solve(inst.problem_files[row["encoding"]], search=search, heuristic=heuristic,
                           optimal=summary["config"] == "optimal")
            valid += bool(result.plan) and validate_solution(result, physics=True).valid
    return valid, len(chosen)


def _scalability_summary(folder: Path) -> dict[str, Any]:
    """The run's summary.json, its figures recomputed from results.csv when the
    folder has it (so a run summarised by an older ocplan gets today's analysis)."""
    import csv

    from ocplan.experiments.analysis import summarize

    s = _read_summary(folder, "scalability")
    results = folder / "results.csv"
    if results.is_file():
        with results.open(newline="") as f:
            s.update(summarize(csv.DictReader(f)))
    return s


def scalability_section(folder: Path, sample: int, base: Path) -> tuple[list[Claim], list[str]]:
    s = _scalability_summary(folder)
    enc = s["encodings"]
    label = f"{s['instances']} instances, {s['blocks']} blocks, config {s['config']}"
    claims: list[Claim] = []
    lines = [f"## Scalability: {label}", "", f"From `{folder}` (`ocplan experiment scalability --instances "
             f"{s['instances']} --blocks {s['blocks']} --seed {s['seed']} --config {s['config']}`; wall "
             f"{s.get('wall_s')} s).", "",
             "| encoding | solved | valid | proven optimal | ground operators | median plan length "
             "| median expanded | median total s | mean total s |", "|---|---|---|---|---|---|---|---|---|"]
    for name in ("oc", "hybrid"):
        e = {k: "-" if isinstance(v, float) and math.isnan(v) else v for k, v in enc[name].items()}  # none solved
        lines.append(f"| {name} | {e['solved']}/{e['instances']} | {e['valid']} | {e['optimal']} | {e['operators']} "
                     f"| {e['median_plan_length']} | {e['median_expanded']} | {e['median_total_s']} "
                     f"| {e['mean_total_s']} |")
    p, c = s.get("paired"), s.get("censored")
    if p or c:
        # the test runs over every scene solved in at least one encoding (see the rule above)
        t = (c or p)["time"]
        pv = t.get("wilcoxon_p")
        test = f"Wilcoxon p = {pv}" if pv is not None else "too few pairs for the test"
        if pv is not None and pv < ALPHA:
            verdict = REPRODUCED if t["median"] < 1 else NOT_REPRODUCED
        else:
            verdict = INCONCLUSIVE
        coverage = (f"solved oc {enc['oc']['solved']}/{enc['oc']['instances']}, hybrid "
                    f"{enc['hybrid']['solved']}/{enc['hybrid']['instances']}; " if c else "")
        expanded = f"; expanded ratio {p['expanded']['median']} (scenes solved in both)" if p else ""
        claims.append(Claim(
            f"The object-centered encoding scales better than the hybrid one ({s['blocks']} blocks, "
            f"{s['config']} search)", "Experiments: scalability, figure of time against plan length",
            f"{coverage}median time ratio oc/hybrid {t['median']} (quartiles {t['q1']}-{t['q3']}), oc faster on "
            f"{t['oc_lower']}/{t['n']}, {test}{expanded}",
            f"`ocplan experiment scalability --config {s['config']} --blocks {s['blocks']}`", verdict))
    if c:
        t = c["time"]
        lines += ["", f"Over the {c['instances']} scenes solved in at least one encoding (oc only {c['oc_only']}, "
                      f"hybrid only {c['hybrid_only']}; an unsolved solve counts the time at which its limit "
                      f"stopped it, a lower bound): time ratio oc/hybrid median {t['median']} (quartiles "
                      f"{t['q1']}-{t['q3']}), oc faster on {t['oc_lower']}; Wilcoxon signed-rank test: "
                      f"{'p = ' + str(t['wilcoxon_p']) if 'wilcoxon_p' in t else 'too few pairs'}."]
    if p:
        t, x = p["time"], p["expanded"]
        pv = t.get("wilcoxon_p")
        same = p["instances"] - p["oc_shorter_plan"] - p["hybrid_shorter_plan"]
        lines += ["", f"Paired over {p['instances']} scenes solved in both encodings: time ratio oc/hybrid "
                      f"median {t['median']} (quartiles {t['q1']}-{t['q3']}, range {t['min']}-{t['max']}), oc "
                      f"faster on {t['oc_lower']}; expanded-states ratio median {x['median']} (quartiles "
                      f"{x['q1']}-{x['q3']}); Wilcoxon signed-rank test on the log time ratios: "
                      f"{'p = ' + str(pv) if pv is not None else 'too few pairs'}. "
                      f"Plan lengths equal on {same} scenes, oc shorter on {p['oc_shorter_plan']}, hybrid "
                      f"shorter on {p['hybrid_shorter_plan']}."]
    if p or c:
        lines += ["", f"![time against plan length]({_rel(folder / 'time-vs-length.png', base)}) "
                  f"![paired times]({_rel(folder / 'paired.png', base)})", ""]
    all_valid = all(enc[n]["valid"] == enc[n]["solved"] for n in ("oc", "hybrid"))
    if sample:
        valid, replayed = replay_sample(folder, sample, s)
        claims.append(Claim(f"All generated plans are geometrically and force consistent ({label})",
                            "Experiments: geometric and force consistency", f"symbolic: {'all' if all_valid else 'NOT all'} plans valid; PyBullet "
                                        f"replay of {replayed} sampled plans: {valid} valid",
                            "`ocplan validate --physics` on the run's plans",
                            REPRODUCED if all_valid and valid == replayed else NOT_REPRODUCED))
    return claims, lines


def _rel(path: Path, base: Path) -> str:
    """``path`` as a link from a document in ``base``."""
    import os

    return Path(os.path.relpath(path.resolve(), base.resolve())).as_posix()


# --------------------------------------------------------------------------- grounding

def grounding_section(folder: Path, base: Path) -> tuple[list[Claim], list[str]]:
    s = _read_summary(folder, "grounding")
    m = s["methods"]
    if not {"gmm", "kde"} <= set(m):
        raise InputError("the grounding run must include both methods (gmm and kde)", source=str(folder))
    g, k = m["gmm"], m["kde"]
    cmd = f"`ocplan experiment grounding --scenarios {s['scenarios']} --sequences {s['sequences']} --seed {s['seed']}`"
    gl, kl, gf, kf = g["last10"], k["last10"], g["first10"], k["first10"]
    claims = [
        Claim("The GMM's performance index is higher than KDE's (about 0.95 against 0.80)", "Experiments: state abstraction, figure panel A",
              f"last 10 scenarios: GMM {gl['performance']:.3f}, KDE {kl['performance']:.3f}", cmd,
              REPRODUCED if gl["performance"] > kl["performance"] else NOT_REPRODUCED),
        Claim("Instructions decrease as learning proceeds, fewer for the GMM", "Experiments: state abstraction, panel B",
              f"first 10 -> last 10: GMM {gf['instructions']:.3f} -> {gl['instructions']:.3f}, "
              f"KDE {kf['instructions']:.3f} -> {kl['instructions']:.3f}", cmd,
              _both(gl["instructions"] < gf["instructions"] and kl["instructions"] < kf["instructions"],
                    gl["instructions"] < kl["instructions"])),
        Claim("Misclassifications decrease, fewer for the GMM", "Experiments: state abstraction, panel C",
              f"scenarios 2-11 -> last 10: GMM {gf['misclassifications']:.3f} -> {gl['misclassifications']:.3f}, "
              f"KDE {kf['misclassifications']:.3f} -> {kl['misclassifications']:.3f}", cmd,
              _both(gl["misclassifications"] <= gf["misclassifications"],
                    gl["misclassifications"] < kl["misclassifications"])),
        Claim("GMM time per scenario reaches a steady state; KDE's grows with the samples", "Experiments: state abstraction, panel D",
              f"first 10 -> last 10: GMM {1e3 * gl['time_first_s']:.1f} -> {1e3 * gl['time_last_s']:.1f} ms, "
              f"KDE {1e3 * kl['time_first_s']:.1f} -> {1e3 * kl['time_last_s']:.1f} ms", cmd,
              _both(gl["time_last_s"] <= 1.5 * gl["time_first_s"], kl["time_last_s"] > 2 * kl["time_first_s"])),
    ]
    batch = s["batch"]
    rows, wins, total = [], 0, 0
    for pred in ("on", "under"):
        for side, i in ((pred, 0), (f"not {pred}", 1)):
            gv = batch[f"{pred}/gmm"]["true" if i == 0 else "false"]
            kv = batch[f"{pred}/kde"]["true" if i == 0 else "false"]
            pg, pk = PAPER_BATCH[f"{pred}/gmm"][i], PAPER_BATCH[f"{pred}/kde"][i]
            rows.append(f"| `{side}` | {gv:.2f} | {kv:.2f} | {pg:.2f} | {pk:.2f} |")
            wins += gv > kv
            total += 1
    claims.append(Claim("In the batch test the GMM beats KDE on on, not on, under and not under", "Experiments: state abstraction, table 'Comparison of predicate evaluation'",
                        f"GMM better in {wins} of {total} columns", cmd + " (batch part)",
                        REPRODUCED if wins == total else (PARTLY if wins else NOT_REPRODUCED)))
    lines = ["## Symbol grounding: online GMM against KDE", "", f"From `{folder}` ({cmd}).", "",
             "| | GMM | KDE | paper GMM | paper KDE |", "|---|---|---|---|---|",
             f"| performance index, last 10 | {gl['performance']:.3f} | {kl['performance']:.3f} | ~0.95 | ~0.80 |",
             f"| ratio of instructions, first 10 -> last 10 | {gf['instructions']:.3f} -> {gl['instructions']:.3f} "
             f"| {kf['instructions']:.3f} -> {kl['instructions']:.3f} | falling | falling |",
             f"| ratio of misclassifications, scenarios 2-11 -> last 10 | {gf['misclassifications']:.3f} -> "
             f"{gl['misclassifications']:.3f} | {kf['misclassifications']:.3f} -> {kl['misclassifications']:.3f} "
             f"| falling | |",
             f"| ms per scenario, first 10 -> last 10 | {1e3 * gl['time_first_s']:.1f} -> {1e3 * gl['time_last_s']:.1f} "
             f"| {1e3 * kl['time_first_s']:.1f} -> {1e3 * kl['time_last_s']:.1f} | steady | growing |", "",
             f"![curves]({_rel(folder / 'curves.png', base)})", "",
             "Batch test (performance = correct / test samples of the column):", "",
             "| column | GMM | KDE | paper GMM | paper KDE |", "|---|---|---|---|---|", *rows, ""]
    return claims, lines


def _both(first: bool, second: bool) -> str:
    return REPRODUCED if first and second else (PARTLY if first or second else NOT_REPRODUCED)


def sensitivity_section(folders: Sequence[Path]) -> tuple[list[Claim], list[str]]:
    """Grounding runs that differ in a value the paper does not give (n_c, sigma0,
    the feature ranges): how the GMM-KDE gap depends on it."""
    rows, gaps = [], []
    for folder in folders:
        s = _read_summary(folder, "grounding")
        pred, gmm = s["settings"]["predicate_params"], s["settings"]["gmm_params"]
        g, k = s["methods"]["gmm"]["last10"], s["methods"].get("kde", {}).get("last10")
        gap = g["performance"] - k["performance"] if k else None
        gaps.append(gap)
        kde = (f"{k['performance']:.3f} | {gap:+.3f} | {g['instructions']:.3f} | {k['instructions']:.3f}" if k
               else f"- | - | {g['instructions']:.3f} | -")
        rows.append(f"| {pred['n_c']} | {gmm['sigma0']} | {_ranges_label(s['settings'].get('features', {}))} | "
                    f"{s['scenarios']} x {s['sequences']} | {g['performance']:.3f} | {kde} |")
    known = [gap for gap in gaps if gap is not None]
    holds = sum(gap > 0 for gap in known)
    claims = [Claim("The GMM's advantage does not hinge on the values the paper leaves open "
                    "(n_c, sigma0, feature ranges)",
                    "ocplan's choice", f"GMM ahead in {holds} of {len(known)} settings "
                                       f"(gap {min(known):+.3f} to {max(known):+.3f})" if known else "no KDE runs",
                    "`ocplan experiment grounding --n-c X --sigma0 Y --feature-ranges P,A,S`",
                    REPRODUCED if known and holds == len(known) else (PARTLY if holds else NOT_REPRODUCED))]
    lines = ["## Sensitivity to the values ocplan chose", "",
             "The paper gives no n_c (only V_z / n_c matters), no sigma0 and no feature ranges r_k; ocplan's "
             "defaults (n_c = 0.005, sigma0 = 0.05, ranges 1 m for positions, 8 pi for angles, 0.5 m for sizes) "
             "were tuned on scenes like the experiment's. Each row is one grounding run "
             "(ranges: position, angle, size):", "",
             "| n_c | sigma0 | ranges | scenarios x orders | GMM perf. | KDE perf. | gap | GMM instr. | KDE instr. |",
             "|---|---|---|---|---|---|---|---|---|", *rows, ""]
    return claims, lines


def _ranges_label(features: Mapping[str, Any]) -> str:
    """'1, 8 pi, 0.5' for the world ranges (runs before the option was added have none: the defaults)."""
    from ocplan.grounding.features import WORLD_RANGES

    ranges = features.get("ranges", WORLD_RANGES)
    groups = [ranges[0], ranges[3], ranges[6]]
    if list(ranges) != [g for g in groups for _ in range(3)]:
        return ", ".join(f"{r:g}" for r in ranges)
    turns = round(groups[1] / math.pi * 4) / 4  # 8 pi given as 25.132741 is 8 pi
    angle_text = f"{turns:g} pi" if abs(groups[1] - turns * math.pi) < 1e-5 else f"{groups[1]:g}"
    return f"{groups[0]:g}, {angle_text}, {groups[2]:g}"


# --------------------------------------------------------------------------- the document

def build_report(scalability: Sequence[Path] = (), grounding: Path | None = None,
                 sensitivity: Sequence[Path] = (), paper_root: Path | None = None,
                 replay_sample_size: int = 5, command: str = "ocplan experiment report",
                 base: Path | None = None) -> str:
    """The markdown document (see the module); links relative to ``base``
    (the folder the document goes to)."""
    base = Path(base) if base is not None else Path(".")
    claims: list[Claim] = []
    body: list[str] = []
    if paper_root is not None:
        c, lines = paper_example(paper_root)
        claims += c
        body += lines
    for folder in scalability:
        c, lines = scalability_section(Path(folder), replay_sample_size, base)
        claims += c
        body += lines
    if grounding is not None:
        c, lines = grounding_section(Path(grounding), base)
        claims += c
        body += lines
    if sensitivity:
        c, lines = sensitivity_section([Path(f) for f in sensitivity])
        claims += c
        body += lines
    if not claims:
        raise InputError("nothing to report: give --scalability, --grounding or --sensitivity folders, or --paper")
    head = ["# The paper's claims, measured", "",
            f"Generated by `{command}` on {datetime.date.today().isoformat()}; do not edit by hand, rerun the "
            "command. Verdicts follow fixed rules: \"scales better\" is reproduced when the median oc/hybrid "
            f"time ratio is below 1 and the Wilcoxon signed-rank test gives p < {ALPHA}, not reproduced when the "
            f"test gives p < {ALPHA} the other way, inconclusive without significance (the pairs are the scenes "
            "solved in at least one encoding; an unsolved solve counts the time at which its limit stopped it); a two-part claim is "
            "partly reproduced when one part holds. Times come from a shared 2-core machine under load; "
            "expanded states do not depend on it.", "",
            "| claim | paper | ocplan measured | how | verdict |", "|---|---|---|---|---|"]
    head += [f"| {c.claim} | {c.where} | {c.measured} | {c.how} | {c.verdict} |" for c in claims]
    return "\n".join(head + [""] + body)


def write_report(out: Path, text: str, force: bool) -> None:
    marker = "# The paper's claims, measured"
    if out.exists() and not force:
        try:
            ours = out.read_text().startswith(marker)
        except OSError:
            ours = False
        if not ours:
            raise InputError("exists and was not written by `ocplan experiment report`; not overwritten "
                             "(use --force)", source=str(out))
    try:
        out.write_text(text + "\n")
    except OSError as e:
        raise InputError(f"cannot write: {e.strerror}", source=str(out)) from None




# --------------------------------------------------------------------------- command

@click.command("report")
@click.option("--scalability", "scalability", multiple=True, type=click.Path(file_okay=False, exists=True),
              help="Output folder of `ocplan experiment scalability` (repeat for several runs).")
@click.option("--grounding", type=click.Path(file_okay=False, exists=True), default=None,
              help="Output folder of `ocplan experiment grounding`.")
@click.option("--sensitivity", multiple=True, type=click.Path(file_okay=False, exists=True),
              help="Output folders of grounding runs with other n_c / sigma0 (repeat).")
@click.option("--paper/--no-paper", default=True, show_default=True,
              help="Solve and replay the paper's 16-step example (about 20 s).")
@click.option("--replay", type=click.IntRange(min=0), default=5, show_default=True,
              help="Plans of each scalability run to replay in PyBullet.")
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="The markdown file to write.")
@click.option("--force", is_flag=True, help="Replace a file not written by this command.")
def report_command(scalability, grounding, sensitivity, paper, replay, out, force) -> None:
    """The paper's claims against what ocplan measured, as one markdown document."""
    import shlex
    import sys

    from ocplan.library import shipped_domains_dir

    out_path = Path(out)
    root = shipped_domains_dir() if paper else None
    command = "ocplan experiment report " + " ".join(shlex.quote(a) for a in sys.argv[3:])
    text = build_report([Path(f) for f in scalability], Path(grounding) if grounding else None,
                        [Path(f) for f in sensitivity], root, replay, command, out_path.parent)
    write_report(out_path, text, force)
    click.echo(f"wrote {out_path}")


__all__ = ["INCONCLUSIVE", "Claim", "build_report", "report_command", "write_report"]
