"""Click commands of the symbol grounding, registered by ``ocplan/cli.py``:

* ``experiment_grounding`` -> ``ocplan experiment grounding``
* ``ground``               -> ``ocplan ground``
* ``train_grounding``      -> ``ocplan train-grounding``

Each one parses its options and calls a function of this package; errors are
``ocplan.errors.OcplanError``s, printed by the CLI's entry point.
"""
from __future__ import annotations

import sys
from contextlib import contextmanager
from typing import Callable, Iterator

import click


@contextmanager
def _progress(total: int, label: str, enabled: bool = True) -> Iterator[Callable[[int], None]]:
    """A click progress bar on stderr; yields the function that advances it."""
    if not enabled:
        yield lambda n: None
        return
    with click.progressbar(length=total, label=label, file=sys.stderr, show_eta=True) as bar:
        yield bar.update


def _model_options(f):
    """Options for the paper's parameters (defaults: the paper's, n_c and sigma0 tuned)."""
    options = [
        click.option("--thr-dens", type=float, default=None, help="Gaussian generation threshold [5e-4]."),
        click.option("--thr-delta", type=float, default=None, help="Confidence threshold: ask below it [0.7]."),
        click.option("--thr-prob", type=float, default=None, help="Probability threshold of true/false [0.8]."),
        click.option("--v-z", type=float, default=None, help="V_z as a fraction of V_T [1e-9]."),
        click.option("--n-c", type=float, default=None, help="Samples needed for confidence [0.005, calibrated]."),
        click.option("--sigma0", type=float, default=None, help="Std of a new Gaussian, in range units."),
    ]
    for option in reversed(options):
        f = option(f)
    return f


def _params(thr_dens, thr_delta, thr_prob, v_z, n_c, sigma0):
    estimator = {k: v for k, v in (("thr_dens", thr_dens), ("sigma0", sigma0)) if v is not None}
    predicate = {
        k: v
        for k, v in (("thr_confidence", thr_delta), ("thr_prob", thr_prob), ("v_z", v_z), ("n_c", n_c))
        if v is not None
    }
    return estimator, predicate


def _numbers(text: str, option: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise click.BadParameter(f"{text!r} is not a comma-separated list of numbers", param_hint=option) from None


@click.command("grounding")
@click.option("--scenarios", type=click.IntRange(min=2), default=150, show_default=True, help="Number of random scenes.")
@click.option("--sequences", type=click.IntRange(min=1), default=10, show_default=True,
              help="Random orders of the scenes, each learned from scratch.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the scenes and the orders.")
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False), help="Output directory.")
@click.option("--methods", default="gmm,kde", show_default=True, help="Comma-separated: gmm, kde.")
@click.option("--jobs", type=click.IntRange(min=1), default=1, show_default=True,
              help="Local worker processes for the (method, order) runs.")
@click.option("--executor", type=click.Choice(["local", "dask"]), default="local", show_default=True,
              help="local: processes on this machine; dask: a Dask distributed cluster.")
@click.option("--scheduler", default=None,
              help="With --executor dask: the scheduler, tcp://HOST:PORT [default: $DASK_SCHEDULER_ADDRESS].")
@click.option("--resume", is_flag=True, help="Finish an interrupted run in OUT (reuse its finished runs).")
@click.option("--feature-ranges", default=None, metavar="P,A,S",
              help="Ranges r_k of the position, angle and size differences (m, rad, m), which set "
                   "V_T = 1 [1,25.1327 (8 pi),0.5].")
@click.option("--no-progress", is_flag=True, help="No progress bar.")
@click.option("--force", is_flag=True, help="Replace the result files of an earlier run.")
@_model_options
def experiment_grounding(scenarios: int, sequences: int, seed: int, out_dir: str, methods: str, jobs: int,
                         executor: str, scheduler: str | None, resume: bool, feature_ranges: str | None,
                         no_progress: bool, force: bool, **params) -> None:
    """The paper's symbol-grounding experiment: online GMM against KDE.

    Writes OUT/curves.csv and OUT/curves.png (performance index, ratio of
    instructions, ratio of misclassifications, time per scenario; mean and
    standard deviation over the sequences), OUT/confusion.csv and
    OUT/confusion.md (batch experiment, 90 % train / 10 % test) and the batch-trained
    models OUT/models-<method>.json.
    """
    from ocplan.grounding.experiment import run_grounding_experiment

    chosen = tuple(m.strip() for m in methods.split(",") if m.strip())
    ranges = None if feature_ranges is None else _numbers(feature_ranges, "--feature-ranges")
    total = len(chosen) * sequences * scenarios + 1
    with _progress(total, "grounding experiment", not no_progress) as advance:
        estimator, predicate = _params(**params)
        result = run_grounding_experiment(scenarios, sequences, seed, out_dir, chosen, gmm_params=estimator,
                                          predicate_params=predicate, feature_ranges=ranges, progress=advance,
                                          force=force, executor=executor, jobs=jobs, scheduler=scheduler, resume=resume)
    click.echo(result.summary())


@click.command("train-grounding")
@click.option("--kind", type=click.Choice(["stacking", "paper"]), default="stacking", show_default=True,
              help="stacking: blocks with any face down, six face predicates + in (what `ocplan ground` needs); "
                   "paper: the paper's cup/bottle/block scenes, on/under/in.")
@click.option("--scenes", type=click.IntRange(min=1), default=200, show_default=True, help="Number of training scenes.")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--method", type=click.Choice(["gmm", "kde"]), default="gmm", show_default=True)
@click.option("--mode", type=click.Choice(["online", "batch"]), default="online", show_default=True,
              help="online: ask the oracle only when unsure (the paper's loop); batch: learn every label.")
@click.option("--out", "out_file", required=True, type=click.Path(dir_okay=False),
              help="Models file to write (JSON; gzip-compressed if the name ends in .gz).")
@click.option("--max-components", type=click.IntRange(min=1), default=None,
              help="Reduce each trained mixture to at most this many Gaussians (merging the closest; "
                   "GMM only). The shipped models use 16.")
@click.option("--no-progress", is_flag=True, help="No progress bar.")
@click.option("--force", is_flag=True, help="Replace an existing models file.")
@_model_options
def train_grounding(kind: str, scenes: int, seed: int, method: str, mode: str, out_file: str,
                    max_components: int | None, no_progress: bool, force: bool, **params) -> None:
    """Train predicate models on simulated PyBullet scenes, the geometric oracle as teacher."""
    from ocplan.grounding.train import train_grounding as train

    with _progress(scenes, "training", not no_progress) as advance:
        estimator, predicate = _params(**params)
        if method == "kde":
            estimator = {}  # thr_dens and sigma0 are GMM parameters
        result = train(kind, scenes, seed, method, mode, out_file, progress=advance,
                       estimator_params=estimator, predicate_params=predicate, force=force,
                       max_components=max_components)
    click.echo(result.summary())


@click.command("ground")
@click.argument("scene_file", type=click.Path(dir_okay=False))
@click.option("--models", "models_file", type=click.Path(dir_okay=False), default=None,
              help="Models file from `ocplan train-grounding` (kind stacking; default: the models "
                   "shipped with the oc domain).")
@click.option("--out", "out_file", type=click.Path(dir_okay=False), default=None,
              help="Problem file to write (default: print it).")
@click.option("--name", default=None, help="Problem name (default: from the scene file name).")
@click.option("--ask-oracle", is_flag=True,
              help="Answer the queries the models are unsure about with the geometric oracle "
                   "(contacts computed in PyBullet) instead of decoding them from both directions of each contact.")
@click.option("--force", is_flag=True, help="Replace an existing --out file not written by `ocplan ground`.")
def ground(scene_file: str, models_file: str | None, out_file: str | None, name: str | None, ask_oracle: bool,
           force: bool) -> None:
    """Write the object-centered (oc domain) planning problem of a scene.

    The initial state comes from the trained models: (oc F x y) for every face
    of every block and the top of every table part, (in hand ...), (force x F);
    the goal is the tower a-b-...-tabler, aligned.
    """
    from ocplan.grounding.ground import run_ground

    teacher = None
    if ask_oracle:
        from ocplan.grounding.oracle import GeometricOracle

        teacher = GeometricOracle()
    result = run_ground(scene_file, models_file, out_file, name, teacher, force)
    if out_file is None:
        click.echo(result.text, nl=False)
    else:
        click.echo(f"wrote {out_file}", err=True)
    if result.state.unsure:
        how = "asked the geometric oracle" if ask_oracle else "decoded from both directions of each contact"
        click.echo(f"note: {len(result.state.unsure)} queries were not confident; {how} "
                   "(listed in the problem's header)", err=True)
