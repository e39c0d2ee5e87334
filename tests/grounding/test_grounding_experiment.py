"""The reduced grounding experiment, end to end (the paper's protocol at 30 scenarios)."""
import csv
import time

import pytest
from click.testing import CliRunner

from ocplan.errors import InputError
from ocplan.grounding.commands import experiment_grounding
from ocplan.grounding.experiment import CURVE_FIELDS, run_grounding_experiment

pytestmark = pytest.mark.physics


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("exp")
    t0 = time.perf_counter()
    result = CliRunner().invoke(
        experiment_grounding, ["--scenarios", "30", "--sequences", "2", "--seed", "1", "--out", str(out), "--no-progress"]
    )
    return out, result, time.perf_counter() - t0


def test_reduced_run_finishes_within_a_minute_and_writes_every_file(reduced):
    out, result, seconds = reduced
    assert result.exit_code == 0, result.output
    assert seconds < 60
    for name in ("curves.csv", "curves.png", "confusion.csv", "confusion.md", "models-gmm.json", "models-kde.json"):
        assert (out / name).stat().st_size > 0
    assert "GMM: performance index" in result.output


def test_curves_have_one_row_per_method_and_scenario(reduced):
    out, _, _ = reduced
    rows = list(csv.DictReader((out / "curves.csv").open()))
    assert tuple(rows[0]) == CURVE_FIELDS
    assert len(rows) == 2 * 30
    gmm = [r for r in rows if r["method"] == "gmm"]
    kde = [r for r in rows if r["method"] == "kde"]
    # learning: the first scenario is all instructions, later ones far fewer
    assert float(gmm[0]["instructions_mean"]) == 1.0
    first = sum(float(r["instructions_mean"]) for r in gmm[:5]) / 5
    last = sum(float(r["instructions_mean"]) for r in gmm[-5:]) / 5
    assert last < first - 0.3
    # the GMM ends better than the KDE (the paper's finding)
    perf = lambda rs: sum(float(r["performance_mean"]) for r in rs[-10:]) / 10
    assert perf(gmm) > perf(kde)
    for r in rows:
        assert 0.0 <= float(r["performance_mean"]) <= 1.0
        assert float(r["time_mean_s"]) > 0.0


def test_confusion_table_counts_every_test_sample(reduced):
    out, _, _ = reduced
    rows = list(csv.DictReader((out / "confusion.csv").open()))
    assert {(r["predicate"], r["method"]) for r in rows} == {(p, m) for p in ("on", "under") for m in ("gmm", "kde")}
    totals = {}
    for r in rows:
        n = int(r["predicted_true"]) + int(r["predicted_false"]) + int(r["unclassified"])
        totals.setdefault((r["predicate"], r["method"]), 0)
        totals[(r["predicate"], r["method"])] += n
    # 30 scenes x 42 ordered pairs, 10 % held out, the same split for both methods
    assert set(totals.values()) == {126}
    md = (out / "confusion.md").read_text()
    assert "Unclassified" in md and "**Performance**" in md


def test_bad_arguments_are_input_errors(tmp_path):
    with pytest.raises(InputError):
        run_grounding_experiment(1, 1, out=tmp_path)
    with pytest.raises(InputError, match="unknown method"):
        run_grounding_experiment(5, 1, methods=("svm",), out=tmp_path)
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(InputError, match="not a directory"):
        run_grounding_experiment(5, 1, out=f)


def test_feature_ranges_are_used_recorded_and_checked(tmp_path):
    import json

    wide = run_grounding_experiment(6, 1, seed=1, methods=("gmm",), out=tmp_path / "wide", plot=False,
                                    feature_ranges=(4.0, 32.0, 2.0))
    assert wide.settings["features"]["ranges"] == [4.0] * 3 + [32.0] * 3 + [2.0] * 3
    summary = json.loads((tmp_path / "wide" / "summary.json").read_text())
    assert summary["settings"]["features"]["ranges"][3] == 32.0
    default = run_grounding_experiment(6, 1, seed=1, methods=("gmm",), plot=False)
    # other ranges give other normalised inputs, so other learning curves
    assert wide.curves["gmm"].performance.tolist() != default.curves["gmm"].performance.tolist()
    for bad in ((1.0, 2.0), (1.0, -2.0, 0.5)):
        with pytest.raises(InputError, match="feature ranges"):
            run_grounding_experiment(6, 1, feature_ranges=bad)
    result = CliRunner().invoke(experiment_grounding, ["--scenarios", "6", "--out", str(tmp_path / "x"),
                                                       "--feature-ranges", "1,pi,0.5"])
    assert result.exit_code == 2 and "--feature-ranges" in result.output


def test_an_earlier_run_is_not_overwritten_without_force(reduced):
    out, _, _ = reduced
    before = (out / "curves.csv").read_text()
    with pytest.raises(InputError, match="earlier run"):
        run_grounding_experiment(3, 1, out=out)
    assert (out / "curves.csv").read_text() == before


def test_train_grounding_refuses_an_existing_models_file(tmp_path):
    from ocplan.grounding.train import train_grounding

    path = tmp_path / "m.json"
    path.write_text("precious")
    with pytest.raises(InputError, match="not overwritten"):
        train_grounding("paper", scenes=1, out=path)
    assert path.read_text() == "precious"


def _curve_rows(path):
    with open(path, newline="") as f:
        return [{k: v for k, v in r.items() if not k.startswith("time")} for r in csv.DictReader(f)]


def test_jobs_executors_and_resume_do_not_change_the_curves(reduced, tmp_path):
    out, _, _ = reduced
    expected = _curve_rows(out / "curves.csv")
    run_grounding_experiment(30, 2, 1, tmp_path / "pool", jobs=2, plot=False)
    assert _curve_rows(tmp_path / "pool" / "curves.csv") == expected
    assert not (tmp_path / "pool" / "sequences").exists()
    # an interrupted run: one finished (method, order) run kept, the rest to do
    from ocplan.grounding import experiment

    done = []
    original = experiment.run_sequence

    def interrupted(job):
        if done:
            raise KeyboardInterrupt
        done.append(job)
        return original(job)

    experiment.run_sequence = interrupted
    try:
        with pytest.raises(KeyboardInterrupt):
            run_grounding_experiment(30, 2, 1, tmp_path / "cut", plot=False)
    finally:
        experiment.run_sequence = original
    kept = sorted(p.name for p in (tmp_path / "cut" / "sequences").glob("*-*.json"))
    assert kept == ["gmm-0.json"]
    with pytest.raises(InputError, match="--resume"):
        run_grounding_experiment(30, 2, 1, tmp_path / "cut", plot=False)
    with pytest.raises(InputError, match="other seed"):
        run_grounding_experiment(30, 2, 2, tmp_path / "cut", plot=False, resume=True)
    steps = []
    run_grounding_experiment(30, 2, 1, tmp_path / "cut", plot=False, resume=True, progress=steps.append)
    assert _curve_rows(tmp_path / "cut" / "curves.csv") == expected
    assert sum(steps) == 4 * 30 + 1  # the kept run counts as done


def test_dask_gives_the_same_curves(reduced, tmp_path):
    distributed = pytest.importorskip("distributed")
    out, _, _ = reduced
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        run_grounding_experiment(30, 2, 1, tmp_path, plot=False, executor="dask",
                                 scheduler=cluster.scheduler_address)
    assert _curve_rows(tmp_path / "curves.csv") == _curve_rows(out / "curves.csv")
