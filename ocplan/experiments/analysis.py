"""The figures of the scalability experiment, from its rows (``results.csv``).

* ``summarize``: per encoding (solved, valid, medians), and the paired
  comparison of the two encodings of the same scenes: per-instance ratios
  oc/hybrid of time and of expanded states, their median and quartiles, how
  often oc is faster, and a Wilcoxon signed-rank test on the log ratios
  (scipy), so that "oc scales better" is a measured, tested statement; when
  one encoding solved scenes the other did not, the same over every scene
  solved in at least one (``censored``: an unsolved solve counts the time its
  limit stopped it).
* ``summary_markdown``: the summary as the ``summary.md`` table.
* ``plot_time_vs_length`` (the paper's figure) and ``plot_paired`` (oc time
  against hybrid time per instance, log axes, the diagonal drawn).

Rows read back from a CSV hold strings; every function here accepts both.
"""
from __future__ import annotations

import math
import statistics
from pathlib import Path
from typing import Any, Iterable, Sequence

ENCODINGS = ("oc", "hybrid")


def _median(values: Sequence[float]) -> float:
    return statistics.median(values) if values else math.nan


def _quartiles(values: Sequence[float]) -> tuple[float, float]:
    if len(values) < 2:
        return (values[0], values[0]) if values else (math.nan, math.nan)
    q = statistics.quantiles(values, n=4, method="inclusive")
    return q[0], q[2]


def _solved(row: dict[str, Any]) -> bool:
    return row["plan_length"] not in ("", None)


def _true(value: Any) -> bool:
    return value in (True, "True")


def _encodings_by_instance(rows: Iterable[dict[str, Any]]) -> list[tuple[dict, dict]]:
    """(oc row, hybrid row) of every instance that has both, by instance."""
    by_instance: dict[int, dict[str, dict]] = {}
    for r in rows:
        by_instance.setdefault(int(r["instance"]), {})[r["encoding"]] = r
    return [(p["oc"], p["hybrid"]) for _, p in sorted(by_instance.items()) if "oc" in p and "hybrid" in p]


def paired_rows(rows: Iterable[dict[str, Any]]) -> list[tuple[dict, dict]]:
    """(oc row, hybrid row) of every instance solved in both encodings, by instance."""
    return [(o, h) for o, h in _encodings_by_instance(rows) if _solved(o) and _solved(h)]


def censored_rows(rows: Iterable[dict[str, Any]]) -> list[tuple[dict, dict]]:
    """(oc row, hybrid row) of every instance solved in at least one encoding,
    the other stopped by its limit (a timeout or the memory limit, not a crash):
    its time is when it stopped, a lower bound of its real time."""
    def stopped(r: dict) -> bool:
        return _solved(r) or (r.get("status") != "crashed" and float(r["total_s"]) > 0)

    return [(o, h) for o, h in _encodings_by_instance(rows)
            if (_solved(o) or _solved(h)) and stopped(o) and stopped(h)]


def paired_ratio(pairs: Sequence[tuple[dict, dict]], column: str) -> dict[str, Any]:
    """Per-instance oc/hybrid ratios of ``column``: median, quartiles, range, and
    the two-sided Wilcoxon signed-rank test of "the ratio is 1" on their logs."""
    ratios = [max(float(o[column]), 1e-9) / max(float(h[column]), 1e-9) for o, h in pairs]
    if not ratios:
        return {"n": 0}
    q1, q3 = _quartiles(ratios)
    out = {"n": len(ratios), "median": round(_median(ratios), 3), "q1": round(q1, 3), "q3": round(q3, 3),
           "min": round(min(ratios), 3), "max": round(max(ratios), 3),
           "oc_lower": sum(r < 1 for r in ratios), "hybrid_lower": sum(r > 1 for r in ratios)}
    logs = [math.log(r) for r in ratios if r != 1]
    if len(logs) >= 6:  # below that the test cannot reach p < 0.05
        from scipy.stats import wilcoxon

        out["wilcoxon_p"] = float(f"{wilcoxon(logs).pvalue:.3g}")
    return out


def summarize(rows: Iterable[dict[str, Any]]) -> dict[str, Any]:
    """Per encoding: solved, valid, optimal, medians; ``paired``: oc against hybrid."""
    rows = list(rows)
    out: dict[str, Any] = {"encodings": {}}
    for enc in ENCODINGS:
        mine = [r for r in rows if r["encoding"] == enc]
        solved = [r for r in mine if _solved(r)]
        times = [float(r["total_s"]) for r in solved]
        out["encodings"][enc] = {
            "instances": len(mine), "solved": len(solved),
            "valid": sum(_true(r["valid"]) for r in solved),
            "optimal": sum(_true(r.get("optimal")) for r in solved),
            "median_total_s": round(_median(times), 4),
            "mean_total_s": round(statistics.fmean(times), 4) if times else math.nan,
            "max_total_s": round(max(times), 4) if times else math.nan,
            "median_plan_length": _median([int(r["plan_length"]) for r in solved]),
            "median_expanded": _median([int(r["expanded"]) for r in solved]),
            "median_instantiate_s": round(_median([float(r["instantiate_s"]) for r in solved]), 4),
            "median_search_s": round(_median([float(r["search_s"]) for r in solved]), 4),
            "operators": _median([int(r["operators"]) for r in mine]),
        }
    pairs = paired_rows(rows)
    if pairs:
        out["paired"] = {
            "instances": len(pairs),
            "oc_faster": sum(float(o["total_s"]) < float(h["total_s"]) for o, h in pairs),
            "median_time_ratio_oc_over_hybrid": round(_median(
                [float(o["total_s"]) / max(float(h["total_s"]), 1e-9) for o, h in pairs]), 3),
            "oc_shorter_plan": sum(int(o["plan_length"]) < int(h["plan_length"]) for o, h in pairs),
            "hybrid_shorter_plan": sum(int(o["plan_length"]) > int(h["plan_length"]) for o, h in pairs),
            "time": paired_ratio(pairs, "total_s"),
            "expanded": paired_ratio(pairs, "expanded"),
        }
    censored = censored_rows(rows)
    if len(censored) > len(pairs):
        # One encoding solved scenes the other did not: comparing only the scenes
        # both solved would drop the clearest differences.
        out["censored"] = {
            "instances": len(censored),
            "oc_only": sum(_solved(o) and not _solved(h) for o, h in censored),
            "hybrid_only": sum(_solved(h) and not _solved(o) for o, h in censored),
            "time": paired_ratio(censored, "total_s"),
        }
    return out


def per_length(rows: Iterable[dict[str, Any]]) -> dict[str, dict[int, list[float]]]:
    table: dict[str, dict[int, list[float]]] = {enc: {} for enc in ENCODINGS}
    for r in rows:
        if _solved(r):
            table[r["encoding"]].setdefault(int(r["plan_length"]), []).append(float(r["total_s"]))
    return table


def _ratio_line(name: str, r: dict[str, Any]) -> str:
    if not r.get("n"):
        return f"- {name}: no pairs"
    test = (f"; Wilcoxon signed-rank p = {r['wilcoxon_p']}" if "wilcoxon_p" in r else "")
    return (f"- {name} ratio oc/hybrid: median {r['median']} (quartiles {r['q1']}-{r['q3']}, range "
            f"{r['min']}-{r['max']}); oc lower on {r['oc_lower']}, hybrid lower on {r['hybrid_lower']} "
            f"of {r['n']}{test}")


def summary_markdown(summary: dict[str, Any], rows, title: str, configuration: str) -> str:
    lines = [f"# Scalability: {title}", "", f"Configuration: {configuration}; wall time "
             f"{summary.get('wall_s')} s ({summary.get('executor', 'local')}, {summary.get('jobs')} job(s)).", "",
             "| encoding | solved | valid | proven optimal | operators | median plan length | median expanded "
             "| median instantiate s | median search s | median total s | mean total s | max total s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for enc, s in summary["encodings"].items():
        lines.append(f"| {enc} | {s['solved']}/{s['instances']} | {s['valid']} | {s['optimal']} | {s['operators']} "
                     f"| {s['median_plan_length']} | {s['median_expanded']} | {s['median_instantiate_s']} "
                     f"| {s['median_search_s']} | {s['median_total_s']} | {s['mean_total_s']} | {s['max_total_s']} |")
    if "paired" in summary:
        p = summary["paired"]
        lines += ["", f"Paired over {p['instances']} instances solved in both encodings (oc plan shorter on "
                      f"{p['oc_shorter_plan']}, hybrid plan shorter on {p['hybrid_shorter_plan']}):", "",
                  _ratio_line("time", p["time"]), _ratio_line("expanded-states", p["expanded"])]
    if "censored" in summary:
        c = summary["censored"]
        lines += ["", f"Over the {c['instances']} instances solved in at least one encoding (oc only: "
                      f"{c['oc_only']}, hybrid only: {c['hybrid_only']}; an unsolved solve counts the time "
                      "at which its limit stopped it):", "", _ratio_line("time", c["time"])]
    table = per_length(rows)
    lengths = sorted(set(table["oc"]) | set(table["hybrid"]))
    lines += ["", "Median total time (s) per plan length (count):", "",
              "| plan length | oc | hybrid |", "|---|---|---|"]
    for n in lengths:
        cells = []
        for enc in ENCODINGS:
            v = table[enc].get(n, [])
            cells.append(f"{_median(v):.3f} ({len(v)})" if v else "-")
        lines.append(f"| {n} | {cells[0]} | {cells[1]} |")
    return "\n".join(lines) + "\n"


def _wilcoxon_text(r: dict[str, Any]) -> str:
    return f", Wilcoxon p = {r['wilcoxon_p']}" if "wilcoxon_p" in r else ""


def summary_table(summary: dict[str, Any]) -> str:
    """The terminal's final table: one line per encoding, then the paired ratios."""
    lines = [f"{'encoding':9} {'solved':>9} {'valid':>6} {'optimal':>8} {'median len':>10} "
             f"{'median s':>9} {'mean s':>8} {'median expanded':>16}"]
    for enc, s in summary["encodings"].items():
        lines.append(f"{enc:9} {s['solved']:>4}/{s['instances']:<4} {s['valid']:>6} {s['optimal']:>8} "
                     f"{s['median_plan_length']:>10} {s['median_total_s']:>9} {s['mean_total_s']:>8} "
                     f"{s['median_expanded']:>16}")
    if "paired" in summary:
        p = summary["paired"]
        for name, r in (("time", p["time"]), ("expanded", p["expanded"])):
            lines.append(f"oc/hybrid {name}: median {r['median']} (quartiles {r['q1']}-{r['q3']}), "
                         f"oc lower on {r['oc_lower']}/{r['n']}{_wilcoxon_text(r)}")
    if "censored" in summary:
        c = summary["censored"]
        r = c["time"]
        lines.append(f"oc/hybrid time, unsolved counted at their limit ({c['instances']} instances; solved by "
                     f"oc only {c['oc_only']}, hybrid only {c['hybrid_only']}): median {r['median']}, "
                     f"oc lower on {r['oc_lower']}/{r['n']}{_wilcoxon_text(r)}")
    return "\n".join(lines)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_time_vs_length(rows: Iterable[dict[str, Any]], path: Path, title: str = "") -> None:
    """The paper's figure: time (log scale) against plan length, oc blue circles, hybrid red crosses."""
    plt = _pyplot()
    table = per_length(rows)
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    styles = {"oc": dict(color="tab:blue", marker="o", mfc="none", label="object-centered (oc)"),
              "hybrid": dict(color="tab:red", marker="x", label="hybrid observer-object")}
    offsets = {"oc": -0.15, "hybrid": 0.15}
    for enc in ENCODINGS:
        xs, ys = [], []
        for n, times in sorted(table[enc].items()):
            xs += [n + offsets[enc]] * len(times)
            ys += times
        style = dict(styles[enc])
        label = style.pop("label")
        ax.plot(xs, ys, linestyle="none", markersize=5, alpha=0.5, label=label, **style)
        med = sorted(table[enc].items())
        ax.plot([n + offsets[enc] for n, _ in med], [_median(t) for _, t in med], color=style["color"],
                linewidth=1.2, alpha=0.8, label="median per length")
    if any(t > 0 for times in table.values() for ts in times.values() for t in ts):
        ax.set_yscale("log")  # (an empty axis cannot be)
    ax.set_xlabel("plan length (steps)")
    ax.set_ylabel("computation time (s)")
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_paired(rows: Iterable[dict[str, Any]], path: Path, title: str = "") -> None:
    """Per instance: hybrid time (x) against oc time (y), log axes; below the
    diagonal oc was faster.  An instance one encoding did not solve is drawn at
    the time its limit stopped it, as a triangle pointing where its real time lies."""
    plt = _pyplot()
    rows = list(rows)
    both = paired_rows(rows)
    one = [(o, h) for o, h in censored_rows(rows) if not (_solved(o) and _solved(h))]
    fig, ax = plt.subplots(figsize=(4.8, 4.6), dpi=120)
    point = lambda pairs: ([float(h["total_s"]) for _, h in pairs], [float(o["total_s"]) for o, _ in pairs])  # noqa: E731
    xs, ys = point(both)
    faster = sum(y < x for x, y in zip(xs, ys))
    ax.scatter(xs, ys, s=12, alpha=0.5, color="tab:purple", edgecolors="none", label="solved in both")
    oc_unsolved = [(o, h) for o, h in one if not _solved(o)]
    hybrid_unsolved = [(o, h) for o, h in one if not _solved(h)]
    for pairs, marker, label in ((oc_unsolved, "^", "oc stopped by its limit"),
                                 (hybrid_unsolved, ">", "hybrid stopped by its limit")):
        if pairs:
            ax.scatter(*point(pairs), s=22, marker=marker, color="tab:orange", label=label)
    everything = xs + ys + [v for pairs in (oc_unsolved, hybrid_unsolved) for part in point(pairs) for v in part]
    everything = [v for v in everything if v > 0]
    if everything:
        lo, hi = min(everything) * 0.8, max(everything) * 1.25
        ax.plot([lo, hi], [lo, hi], color="grey", linewidth=1, linestyle="--")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax.set_xlabel("hybrid encoding: time (s)")
    ax.set_ylabel("object-centered encoding: time (s)")
    caption = f"oc faster on {faster} of {len(both)} solved in both (below the diagonal)"
    if one:
        caption += f"\nsolved by one only: hybrid {len(oc_unsolved)}, oc {len(hybrid_unsolved)}"
        ax.legend(fontsize=7, loc="upper left")
    ax.set_title((title + "\n" if title else "") + caption, fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


__all__ = ["paired_ratio", "paired_rows", "per_length", "plot_paired", "plot_time_vs_length", "summarize",
           "summary_markdown", "summary_table"]
