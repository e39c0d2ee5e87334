"""The paper's grounding experiments (section "State Abstraction"), GMM against KDE.

Online experiment: the same ``scenarios`` random PyBullet scenes are shown in
``sequences`` random orders to a fresh grounder per order; per scenario we record
the performance index (correct inferences / evaluated predicates), the ratio of
instructions (instructions / evaluated), the ratio of misclassifications (wrong
inferences / inferences) and the model time, then average over the orders.

Batch experiment: every (on|under, o1, o2) sample of the scenes, 90 % to train and
10 % to test; a test sample is classified true when P+ >= 0.8, false when
P+ <= 0.2, else unclassified (the paper's "Comparison of predicate evaluation").
"""
from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ocplan.errors import InputError
from ocplan.grounding.features import WORLD_RANGES, FeatureMap, grouped_ranges
from ocplan.grounding.grounder import SymbolGrounder, make_grounder, save_models
from ocplan.grounding.oracle import GeometricOracle
from ocplan.grounding.predicate import PredicateModel
from ocplan.grounding.scenes import scene_stream
from ocplan.scene import Scene

PAPER_PREDICATES = {"on": "pairs", "under": "pairs", "in": "hand"}
METHOD_LABELS = {"gmm": "GMM", "kde": "KDE"}
# Tuned on the paper scenes (see the closing report); every value can be overridden.
DEFAULT_GMM_PARAMS: dict[str, Any] = {"thr_dens": 5e-4, "sigma0": 0.05, "sigma_min": 0.005}
DEFAULT_KDE_PARAMS: dict[str, Any] = {"sigma_min": 0.005}
# n_c calibrated as docs/grounding.md says (only V_z / n_c matters); V_z is the paper's.
DEFAULT_PREDICATE_PARAMS: dict[str, Any] = {"n_c": 0.005, "v_z": 1e-9, "thr_confidence": 0.7, "thr_prob": 0.8}
CURVE_FIELDS = (
    "method",
    "scenario",
    "performance_mean",
    "performance_std",
    "instructions_mean",
    "instructions_std",
    "misclassifications_mean",
    "misclassifications_std",
    "time_mean_s",
    "time_std_s",
)


@dataclass
class MethodCurves:
    """Per-scenario metrics of one method: arrays of shape (sequences, scenarios)."""

    performance: np.ndarray
    instructions: np.ndarray
    misclassifications: np.ndarray
    seconds: np.ndarray
    components: dict[str, int] = field(default_factory=dict)  # last sequence, per model


@dataclass
class Confusion:
    """Test-set counts for one predicate and method: actual true/false x predicted true/false/unclassified."""

    tp: int = 0
    fn: int = 0  # actual true, predicted false
    ut: int = 0  # actual true, unclassified
    fp: int = 0
    tn: int = 0
    uf: int = 0

    @property
    def performance_true(self) -> float:
        total = self.tp + self.fn + self.ut
        return self.tp / total if total else 0.0

    @property
    def performance_false(self) -> float:
        total = self.fp + self.tn + self.uf
        return self.tn / total if total else 0.0


@dataclass
class GroundingExperimentResult:
    scenarios: int
    sequences: int
    seed: int
    curves: dict[str, MethodCurves]
    confusion: dict[tuple[str, str], Confusion]  # (predicate, method)
    files: list[Path]
    settings: dict[str, Any]

    def final(self, method: str, last: int = 10) -> dict[str, float]:
        """Mean over the last ``last`` scenarios (and all sequences) of each metric."""
        c = self.curves[method]
        k = min(last, c.performance.shape[1])
        return {
            "performance": float(np.mean(c.performance[:, -k:])),
            "instructions": float(np.mean(c.instructions[:, -k:])),
            "misclassifications": float(np.mean(c.misclassifications[:, -k:])),
            "time_first_s": float(np.mean(c.seconds[:, :k])),
            "time_last_s": float(np.mean(c.seconds[:, -k:])),
        }

    def summary(self) -> str:
        lines = [f"grounding experiment: {self.scenarios} scenarios x {self.sequences} sequences, seed {self.seed}"]
        for method in self.curves:
            f = self.final(method)
            lines.append(
                f"  {METHOD_LABELS.get(method, method)}: performance index {f['performance']:.3f}, "
                f"instructions {f['instructions']:.3f}, misclassifications {f['misclassifications']:.3f} "
                f"(mean of the last 10 scenarios); time per scenario {1e3 * f['time_first_s']:.2f} ms "
                f"(first 10) -> {1e3 * f['time_last_s']:.2f} ms (last 10)"
            )
            comps = self.curves[method].components
            if comps:
                kind = "Gaussians" if method == "gmm" else "stored samples"
                lines.append(f"    {kind} at the end (last sequence): " + ", ".join(f"{k} {v}" for k, v in comps.items()))
        for (pred, method), c in sorted(self.confusion.items()):
            lines.append(
                f"  batch {pred} {METHOD_LABELS.get(method, method)}: performance {pred} {c.performance_true:.2f}, "
                f"not {pred} {c.performance_false:.2f}"
            )
        lines += [f"  wrote {p}" for p in self.files]
        return "\n".join(lines)


def _grounder(method: str, settings: Mapping[str, Any]) -> SymbolGrounder:
    return make_grounder(
        PAPER_PREDICATES,
        method,
        FeatureMap(**settings["features"]),
        settings[f"{method}_params"],
        **settings["predicate_params"],
    )


def _truth_table(scenes: Sequence[Scene], oracle: GeometricOracle) -> list[dict[tuple[str, str, str], bool]]:
    """The oracle's answer for every query of every scene, computed once."""
    probe = _grounder("gmm", _default_settings())
    tables = []
    for scene in scenes:
        answers = {}
        for name, (atoms, _) in probe.queries(scene).items():
            for atom in atoms:
                answers[atom] = oracle(scene, *atom)
        tables.append(answers)
    return tables


def _default_settings() -> dict[str, Any]:
    return {
        "features": {"frame": "world", "ranges": list(WORLD_RANGES)},
        "gmm_params": dict(DEFAULT_GMM_PARAMS),
        "kde_params": dict(DEFAULT_KDE_PARAMS),
        "predicate_params": dict(DEFAULT_PREDICATE_PARAMS),
    }


def run_grounding_experiment(
    scenarios: int = 150,
    sequences: int = 10,
    seed: int = 0,
    out: str | Path | None = None,
    methods: Sequence[str] = ("gmm", "kde"),
    gmm_params: Mapping[str, Any] | None = None,
    kde_params: Mapping[str, Any] | None = None,
    predicate_params: Mapping[str, Any] | None = None,
    feature_ranges: Sequence[float] | None = None,
    progress: Callable[[int], None] | None = None,
    plot: bool = True,
    force: bool = False,
    executor: str = "local",
    jobs: int = 1,
    scheduler: str | None = None,
    resume: bool = False,
) -> GroundingExperimentResult:
    """Run the online and batch experiments; write the result files into ``out`` when given.

    ``progress(n)`` is called with the number of scenario steps just done
    (total = len(methods) * sequences * scenarios, plus one step for the batch part).
    The (method, order) runs of the online experiment are jobs of ``executor``
    (``ocplan.experiments.executors``: ``jobs`` local processes, or a Dask
    cluster at ``scheduler``); the curves do not depend on where they ran,
    only the time per scenario does.  With ``out``, each finished run is kept
    in ``out/sequences/`` until the end, and ``resume`` reuses them.
    Result files that exist already are not replaced unless ``force``: the run
    stops before it starts, naming the file.
    """
    from ocplan.experiments.executors import check_executor

    _check_arguments(scenarios, sequences, methods)
    check_executor(executor, jobs, scheduler)
    settings = _settings(gmm_params, kde_params, predicate_params, feature_ranges)
    out_dir = _prepare_out_dir(out, methods, force or resume)
    partial_dir = None if out_dir is None else out_dir / "sequences"
    if partial_dir is not None and not resume and partial_dir.exists():
        if not force:
            raise InputError("holds the runs of an interrupted experiment; use --resume to finish it, "
                             "or --force to start again", source=str(partial_dir))
        import shutil

        shutil.rmtree(partial_dir)
    if partial_dir is not None:
        _check_resumable(partial_dir, {"scenarios": scenarios, "seed": seed, "settings": settings}, resume)
    scenes, truths = _labelled_scenes(seed, scenarios)
    curves = _online_experiment(scenes, truths, methods, settings, seed, sequences, progress,
                                executor, jobs, scheduler, partial_dir)
    confusion, trained = _batch_experiment(scenes, truths, methods, settings, seed)
    if progress:
        progress(1)
    result = GroundingExperimentResult(scenarios, sequences, seed, curves, confusion, [], settings)
    if out_dir is not None:
        result.files = _write_results(out_dir, curves, confusion, trained, methods, plot)
        result.files.append(_write_summary(out_dir / "summary.json", result))
    if partial_dir is not None:
        import shutil

        shutil.rmtree(partial_dir, ignore_errors=True)
    return result


def _check_resumable(partial_dir: Path, params: dict[str, Any], resume: bool) -> None:
    """Kept runs are reused only by a run with the same scenes and settings."""
    import json

    run_file = partial_dir / "run.json"
    if resume:
        try:
            earlier = json.loads(run_file.read_text())
        except (OSError, ValueError):
            raise InputError("nothing to resume: no runs of an interrupted experiment",
                             source=str(partial_dir)) from None
        differ = [k for k in params if earlier.get(k) != json.loads(json.dumps(params[k]))]
        if differ:
            raise InputError(f"--resume with other {', '.join(differ)} than the interrupted run",
                             source=str(partial_dir))
        return
    partial_dir.mkdir(parents=True, exist_ok=True)
    run_file.write_text(json.dumps(params) + "\n")


def _check_arguments(scenarios: int, sequences: int, methods: Sequence[str]) -> None:
    if scenarios < 2:
        raise InputError("--scenarios must be at least 2")
    if sequences < 1:
        raise InputError("--sequences must be at least 1")
    for m in methods:
        if m not in METHOD_LABELS:
            raise InputError(f"unknown method {m!r} (expected gmm or kde)")


def _settings(gmm_params: Mapping[str, Any] | None, kde_params: Mapping[str, Any] | None,
              predicate_params: Mapping[str, Any] | None,
              feature_ranges: Sequence[float] | None = None) -> dict[str, Any]:
    """The default settings with the caller's overrides (``feature_ranges``: the
    position, angle and size ranges, or all 9)."""
    settings = _default_settings()
    if feature_ranges is not None:
        ranges = tuple(float(r) for r in feature_ranges)
        if len(ranges) == 3:
            ranges = grouped_ranges(*ranges)
        if len(ranges) != 9 or not all(r > 0 for r in ranges):
            raise InputError("feature ranges must be 3 positive numbers (position, angle, size) or 9")
        settings["features"]["ranges"] = list(ranges)
    settings["gmm_params"].update(gmm_params or {})
    settings["kde_params"].update(kde_params or {})
    settings["predicate_params"].update(predicate_params or {})
    return settings


def _prepare_out_dir(out: str | Path | None, methods: Sequence[str], force: bool) -> Path | None:
    """The output directory, created; refused when it would replace an earlier result."""
    if out is None:
        return None
    out_dir = Path(out)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError("--out exists and is not a directory", source=str(out_dir))
    if not force:
        names = ["curves.csv", "curves.png", "confusion.csv", "confusion.md", "summary.json"]
        names += [f"models-{m}.json" for m in methods]
        for name in names:
            if (out_dir / name).exists():
                raise InputError("exists from an earlier run; not overwritten (use --force)", source=str(out_dir / name))
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError(f"cannot create the output directory: {e.strerror}", source=str(out_dir)) from None
    return out_dir


def _labelled_scenes(seed: int, scenarios: int) -> tuple[list[Scene], list[dict[tuple[str, str, str], bool]]]:
    """The random paper scenes, each with its position in ``meta["index"]``, and the
    oracle's answers to every query of each (indexed alike)."""
    scenes = list(scene_stream("paper", seed, scenarios))
    truths = _truth_table(scenes, GeometricOracle())
    scenes = [Scene(s.objects, dict(s.meta, index=i)) for i, s in enumerate(scenes)]
    return scenes, truths


@dataclass(frozen=True)
class SequenceJob:
    """One method learning from scratch on one order of the scenes: a job of the
    executor (``ocplan.experiments.executors``); it carries the scenes and the
    oracle's answers, so a worker needs nothing else."""
    method: str
    sequence: int
    order: tuple[int, ...]
    settings: Mapping[str, Any]
    scenes: tuple[Scene, ...]
    truths: tuple[Mapping[tuple[str, str, str], bool], ...]


def run_sequence(job: SequenceJob) -> dict[str, Any]:
    """Per-scenario performance, instructions, misclassifications and seconds of
    one sequence, and the component counts of the grounder at its end."""
    truths = job.truths

    def teacher(scene: Scene, predicate: str, a: str, b: str) -> bool:
        return truths[scene.meta["index"]][(predicate, a, b)]

    grounder = _grounder(job.method, job.settings)
    curves: dict[str, list[float]] = {"performance": [], "instructions": [], "misclassifications": [],
                                      "seconds": []}
    for index in job.order:
        r = grounder.observe(job.scenes[index], teacher, truth=teacher)
        curves["performance"].append(r.performance_index)
        curves["instructions"].append(r.instruction_ratio)
        curves["misclassifications"].append(r.misclassification_ratio)
        curves["seconds"].append(r.seconds)
    return {"method": job.method, "sequence": job.sequence, **curves,
            "components": _component_counts(grounder)}


def _online_experiment(scenes: Sequence[Scene], truths: Sequence[Mapping[tuple[str, str, str], bool]],
                       methods: Sequence[str], settings: Mapping[str, Any], seed: int, sequences: int,
                       progress: Callable[[int], None] | None, executor: str = "local", jobs: int = 1,
                       scheduler: str | None = None, partial_dir: Path | None = None) -> dict[str, MethodCurves]:
    """Each method sees the scenes in the same ``sequences`` random orders, a
    fresh grounder per order; the (method, order) runs are independent jobs.
    With ``partial_dir``, each finished run is saved there and a run found there
    is not repeated (``--resume``)."""
    import json

    from ocplan.experiments.executors import Crashed, run_all

    scenarios = len(scenes)
    orders = [tuple(int(i) for i in np.random.default_rng([seed, 1, k]).permutation(scenarios))
              for k in range(sequences)]
    results: dict[tuple[str, int], dict[str, Any]] = {}
    if partial_dir is not None:
        partial_dir.mkdir(parents=True, exist_ok=True)
        for path in sorted(partial_dir.glob("*-*.json")):
            try:
                r = json.loads(path.read_text())
                results[(r["method"], int(r["sequence"]))] = r
            except (OSError, ValueError, KeyError, TypeError):
                continue  # a file cut by the interruption: that run is done again
        for key in results:
            if progress and key[0] in methods and key[1] < sequences:
                progress(scenarios)
    todo = [SequenceJob(m, k, orders[k], settings, tuple(scenes), tuple(truths))
            for m in methods for k in range(sequences) if (m, k) not in results]

    def record(job: SequenceJob, result) -> None:
        if isinstance(result, Crashed):
            raise InputError(f"the {job.method} run on order {job.sequence} crashed its worker: {result.error}")
        results[(job.method, job.sequence)] = result
        if partial_dir is not None:
            (partial_dir / f"{job.method}-{job.sequence}.json").write_text(json.dumps(result))
        if progress:
            progress(scenarios)

    run_all(run_sequence, todo, record, executor=executor, workers=jobs, scheduler=scheduler)
    curves: dict[str, MethodCurves] = {}
    for method in methods:
        runs = [results[(method, k)] for k in range(sequences)]
        arrays = [np.array([r[name] for r in runs], dtype=float)
                  for name in ("performance", "instructions", "misclassifications", "seconds")]
        curves[method] = MethodCurves(*arrays, dict(runs[-1]["components"]))
    return curves


def _component_counts(grounder: SymbolGrounder | None) -> dict[str, int]:
    """Components (Gaussians or stored samples) of each fitted model's positive and negative density."""
    components = {}
    if grounder is not None:
        for name, model in grounder.predicates.items():
            if model.is_fitted():
                components[f"{name}+"] = model.positive_.n_components_
                components[f"{name}-"] = model.negative_.n_components_
    return components


def _write_results(out_dir: Path, curves: Mapping[str, MethodCurves],
                   confusion: Mapping[tuple[str, str], Confusion], trained: Mapping[str, SymbolGrounder],
                   methods: Sequence[str], plot: bool) -> list[Path]:
    """curves.csv, curves.png (with ``plot``), confusion.csv and .md, models-METHOD.json."""
    files = [_write_curves(out_dir / "curves.csv", curves)]
    if plot:
        files.append(_plot_curves(out_dir / "curves.png", curves))
    files += _write_confusion(out_dir, confusion, methods)
    for method, grounder in trained.items():
        path = out_dir / f"models-{method}.json"
        save_models(grounder, path)
        files.append(path)
    return files


def _batch_experiment(scenes, truths, methods, settings, seed):
    """Train on 90 % of all samples, test on 10 %; also return the trained grounders."""
    rng = np.random.default_rng([seed, 2])
    probe = _grounder("gmm", settings)
    samples: dict[str, tuple[list[np.ndarray], list[bool]]] = {}
    for scene in scenes:
        for name, (atoms, X) in probe.queries(scene).items():
            rows, labels = samples.setdefault(name, ([], []))
            rows.extend(X)
            labels.extend(truths[scene.meta["index"]][a] for a in atoms)
    confusion: dict[tuple[str, str], Confusion] = {}
    trained: dict[str, SymbolGrounder] = {}
    for method in methods:
        trained[method] = _grounder(method, settings)
    for name, (rows, labels) in samples.items():
        X, y = np.array(rows), np.array(labels, dtype=bool)
        perm = rng.permutation(len(X))
        n_test = max(1, int(round(0.1 * len(X))))
        test, train = perm[:n_test], perm[n_test:]
        for method in methods:
            model: PredicateModel = trained[method].predicates[name]
            model.partial_fit(X[train], y[train])
            if name not in ("on", "under"):
                continue
            p_true = model.predict_proba(X[test])[:, 1]
            thr = model.thr_prob
            c = Confusion()
            for actual, p in zip(y[test], p_true):
                predicted = "t" if p >= thr else ("f" if p <= 1 - thr else "u")
                if actual:
                    c.tp += predicted == "t"
                    c.fn += predicted == "f"
                    c.ut += predicted == "u"
                else:
                    c.fp += predicted == "t"
                    c.tn += predicted == "f"
                    c.uf += predicted == "u"
            confusion[(name, method)] = c
    return confusion, trained


def _write_curves(path: Path, curves: Mapping[str, MethodCurves]) -> Path:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CURVE_FIELDS)
        for method, c in curves.items():
            for t in range(c.performance.shape[1]):
                row = [method, t + 1]
                for arr in (c.performance, c.instructions, c.misclassifications, c.seconds):
                    row += [f"{np.mean(arr[:, t]):.6g}", f"{np.std(arr[:, t]):.6g}"]
                w.writerow(row)
    return path


def _plot_curves(path: Path, curves: Mapping[str, MethodCurves]) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"gmm": "tab:red", "kde": "tab:blue"}
    panels = [
        ("performance", "A: performance index"),
        ("instructions", "B: ratio of instructions"),
        ("misclassifications", "C: ratio of misclassifications"),
        ("seconds", "D: computation time per scenario (ms)"),
    ]
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for ax, (attr, title) in zip(axes.ravel(), panels):
        for method, c in curves.items():
            data = getattr(c, attr) * (1e3 if attr == "seconds" else 1.0)
            x = np.arange(1, data.shape[1] + 1)
            mean, std = data.mean(axis=0), data.std(axis=0)
            colour = colours.get(method)
            ax.plot(x, mean, color=colour, label=METHOD_LABELS.get(method, method), linewidth=1.2)
            if attr != "seconds":
                ax.fill_between(x, mean - std, mean + std, color=colour, alpha=0.2, linewidth=0)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("scenario")
        ax.grid(alpha=0.3)
        if attr in ("performance", "instructions"):
            ax.set_ylim(-0.02, 1.02)
        elif attr == "misclassifications":  # small ratios: a 0-1 axis would hide their trend
            top = max(float(np.max(getattr(c, attr).mean(axis=0) + getattr(c, attr).std(axis=0))) for c in curves.values())
            ax.set_ylim(0.0, max(0.05, 1.1 * top))
    axes[0, 0].legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _write_summary(path: Path, result: GroundingExperimentResult) -> Path:
    """summary.json: the run's parameters and settings, per method the means of
    the first and the last 10 scenarios, and the batch performance (what
    ``ocplan experiment report`` reads)."""
    import json

    methods = {}
    for method, c in result.curves.items():
        k = min(10, c.performance.shape[1])
        first = {"performance": float(np.mean(c.performance[:, :k])),
                 "instructions": float(np.mean(c.instructions[:, :k])),
                 # scenario 1 has no inference to misclassify: scenarios 2-11, as the README reads them
                 "misclassifications": float(np.mean(c.misclassifications[:, 1:k + 1]))}
        methods[method] = {"last10": result.final(method), "first10": first, "components": c.components}
    batch = {f"{pred}/{method}": {"true": c.performance_true, "false": c.performance_false,
                                  "counts": [c.tp, c.fn, c.ut, c.fp, c.tn, c.uf]}
             for (pred, method), c in sorted(result.confusion.items())}
    data = {"scenarios": result.scenarios, "sequences": result.sequences, "seed": result.seed,
            "settings": result.settings, "methods": methods, "batch": batch}
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")
    return path


def _write_confusion(out_dir: Path, confusion: Mapping[tuple[str, str], Confusion], methods: Sequence[str]) -> list[Path]:
    csv_path = out_dir / "confusion.csv"
    with csv_path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["predicate", "method", "actual", "predicted_true", "predicted_false", "unclassified", "performance"])
        for (pred, method), c in sorted(confusion.items()):
            w.writerow([pred, method, "true", c.tp, c.fn, c.ut, f"{c.performance_true:.4f}"])
            w.writerow([pred, method, "false", c.fp, c.tn, c.uf, f"{c.performance_false:.4f}"])
    md_path = out_dir / "confusion.md"
    labels = [METHOD_LABELS.get(m, m) for m in methods]
    lines = [
        "# Comparison of predicate evaluation",
        "",
        "Columns: the actual value of the test sample; rows: the prediction at the 0.8 probability",
        "threshold (P+ >= 0.8 true, P+ <= 0.2 false, otherwise unclassified).",
        "Performance = correct predictions / test samples of that column.",
        "",
    ]
    for pred in ("on", "under"):
        if not any((pred, m) in confusion for m in methods):
            continue
        cs = [confusion[(pred, m)] for m in methods]
        header = f"| | {' | '.join(f'`{pred}` {l}' for l in labels)} | {' | '.join(f'`not {pred}` {l}' for l in labels)} |"
        lines += [header, "|---" * (1 + 2 * len(methods)) + "|"]
        lines.append(f"| `{pred}` | " + " | ".join(str(c.tp) for c in cs) + " | " + " | ".join(str(c.fp) for c in cs) + " |")
        lines.append(f"| `not {pred}` | " + " | ".join(str(c.fn) for c in cs) + " | " + " | ".join(str(c.tn) for c in cs) + " |")
        lines.append("| Unclassified | " + " | ".join(str(c.ut) for c in cs) + " | " + " | ".join(str(c.uf) for c in cs) + " |")
        lines.append(
            "| **Performance** | "
            + " | ".join(f"{c.performance_true:.2f}" for c in cs)
            + " | "
            + " | ".join(f"{c.performance_false:.2f}" for c in cs)
            + " |"
        )
        lines.append("")
    md_path.write_text("\n".join(lines))
    return [csv_path, md_path]


__all__ = ["GroundingExperimentResult", "PAPER_PREDICATES", "run_grounding_experiment"]
