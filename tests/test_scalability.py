"""The scalability experiment on tiny instances: files, columns, validity, jobs."""
from __future__ import annotations

import csv
import io
import subprocess
import sys

import pytest

from ocplan.errors import InputError
from ocplan.experiments import scalability

STABLE = ("instance", "encoding", "config", "plan_length", "optimal", "expanded", "valid", "status", "seed")


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("scal")
    stream = io.StringIO()
    result = scalability.run_scalability(3, 2, seed=7, out_dir=out, jobs=1, progress_stream=stream)
    return out, result, stream.getvalue()


def test_writes_results_plot_summary_problems_and_plans(small_run):
    out, result, progress = small_run
    rows = _rows(out / "results.csv")
    assert list(rows[0])[:10] == ["instance", "encoding", "config", "plan_length", "optimal", "instantiate_s",
                                  "search_s", "total_s", "expanded", "valid"]
    assert [(r["instance"], r["encoding"]) for r in rows] == [(str(i), e) for i in range(3) for e in ("oc", "hybrid")]
    assert all(r["valid"] == "True" and int(r["plan_length"]) >= 0 for r in rows)
    assert all(float(r["total_s"]) >= float(r["search_s"]) > 0 for r in rows)
    assert (out / "time-vs-length.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "| oc | 3/3 | 3 |" in (out / "summary.md").read_text()
    for r in rows:
        assert (out / "problems" / r["encoding"] / f"stacking-b2-s{r['seed']}.pddl").is_file()
        assert (out / "plans" / r["encoding"] / f"stacking-b2-s{r['seed']}.plan").is_file()
    assert "6/6 solves" in progress


def test_written_plans_validate_with_ocplan_validate(small_run):
    out, _, _ = small_run
    plan = out / "plans" / "hybrid" / "stacking-b2-s8.plan"
    run = subprocess.run([sys.executable, "-m", "ocplan", "validate", str(plan)], capture_output=True, text=True,
                         timeout=60)
    assert run.returncode == 0, run.stdout + run.stderr


def test_jobs_do_not_change_the_results(small_run, tmp_path):
    out, _, _ = small_run
    scalability.run_scalability(3, 2, seed=7, out_dir=tmp_path, jobs=2, plot=False, progress_stream=io.StringIO())
    strip = lambda rows: [{k: r[k] for k in STABLE} for r in rows]  # noqa: E731
    assert strip(_rows(tmp_path / "results.csv")) == strip(_rows(out / "results.csv"))


def test_an_earlier_run_is_not_overwritten(small_run):
    out, _, _ = small_run
    before = (out / "results.csv").read_text()
    with pytest.raises(InputError, match="not overwritten"):
        scalability.run_scalability(3, 2, seed=7, out_dir=out, jobs=1, progress_stream=io.StringIO())
    assert (out / "results.csv").read_text() == before


@pytest.mark.parametrize("kwargs,fragment", [
    ({"instances": 0}, "--instances must be a positive"),
    ({"blocks": 0}, "--blocks must be a positive"),
    ({"blocks": 30}, "at most 26 blocks"),
    ({"jobs": 0}, "--jobs must be a positive"),
    ({"time_limit": -1}, "--time-limit must be a positive"),
    ({"config": "nonsense"}, "unknown configuration"),
    ({"config": "astar:nope"}, "unknown heuristic"),
])
def test_bad_arguments(tmp_path, kwargs, fragment):
    args = dict(instances=1, blocks=2, seed=0, out_dir=tmp_path / "o", jobs=1)
    args.update(kwargs)
    with pytest.raises(InputError, match=fragment):
        scalability.run_scalability(**args)
    assert not (tmp_path / "o").exists()


def test_cli_bad_argument_is_one_line_exit_2(tmp_path):
    run = subprocess.run([sys.executable, "-m", "ocplan", "experiment", "scalability", "--instances", "0",
                          "--out", str(tmp_path / "o")], capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert "--instances must be a positive" in run.stderr


def test_summary_pairs_the_encodings():
    rows = [
        {"instance": 0, "encoding": "oc", "plan_length": 4, "total_s": 1.0, "valid": True, "expanded": 5,
         "instantiate_s": 0.1, "search_s": 0.9, "operators": 10},
        {"instance": 0, "encoding": "hybrid", "plan_length": 6, "total_s": 2.0, "valid": True, "expanded": 9,
         "instantiate_s": 0.1, "search_s": 1.9, "operators": 7},
        {"instance": 1, "encoding": "oc", "plan_length": "", "total_s": 9.0, "valid": False, "expanded": 50,
         "instantiate_s": 0.1, "search_s": 8.9, "operators": 10},
        {"instance": 1, "encoding": "hybrid", "plan_length": 8, "total_s": 3.0, "valid": True, "expanded": 9,
         "instantiate_s": 0.1, "search_s": 2.9, "operators": 7},
    ]
    s = scalability.summarize(rows)
    assert s["encodings"]["oc"]["solved"] == 1 and s["encodings"]["hybrid"]["solved"] == 2
    paired = s["paired"]
    assert {k: paired[k] for k in ("instances", "oc_faster", "median_time_ratio_oc_over_hybrid",
                                   "oc_shorter_plan", "hybrid_shorter_plan")} == {
        "instances": 1, "oc_faster": 1, "median_time_ratio_oc_over_hybrid": 0.5,
        "oc_shorter_plan": 1, "hybrid_shorter_plan": 0}
    assert paired["time"]["median"] == 0.5 and paired["expanded"]["median"] == round(5 / 9, 3)
    assert "wilcoxon_p" not in paired["time"]  # one pair cannot be tested


def test_a_plan_left_by_an_interrupted_run_is_not_overwritten(tmp_path):
    plan = tmp_path / "plans" / "oc" / "stacking-b2-s0.plan"
    plan.parent.mkdir(parents=True)
    plan.write_text("; mine\n")
    with pytest.raises(InputError, match="not overwritten"):
        scalability.run_scalability(1, 2, seed=0, out_dir=tmp_path, jobs=1, progress_stream=io.StringIO())
    assert plan.read_text() == "; mine\n"
    scalability.run_scalability(1, 2, seed=0, out_dir=tmp_path, jobs=1, plot=False, force=True,
                                progress_stream=io.StringIO())
    assert plan.read_text().startswith("; domain:")


def test_summary_reads_rows_from_a_csv(small_run):
    out, result, _ = small_run
    assert not (out / "results.partial.csv").exists()
    assert scalability.summarize(_rows(out / "results.csv"))["encodings"] == result.summary["encodings"]


def test_paired_ratios_and_the_signed_rank_test():
    from ocplan.experiments.analysis import summarize

    rows = []
    for i in range(12):  # oc twice as fast on 10 scenes, slower on 2
        t_oc = 1.0 if i < 10 else 3.0
        for enc, t in (("oc", t_oc), ("hybrid", 2.0)):
            rows.append({"instance": i, "encoding": enc, "plan_length": 6, "total_s": t, "valid": True,
                         "optimal": True, "expanded": 10, "instantiate_s": 0.1, "search_s": t - 0.1,
                         "operators": 5})
    time = summarize(rows)["paired"]["time"]
    assert (time["n"], time["median"], time["oc_lower"], time["hybrid_lower"]) == (12, 0.5, 10, 2)
    assert time["min"] == 0.5 and time["max"] == 1.5 and time["q1"] == 0.5
    from scipy.stats import wilcoxon
    import math

    logs = [math.log(0.5)] * 10 + [math.log(1.5)] * 2
    assert time["wilcoxon_p"] == float(f"{wilcoxon(logs).pvalue:.3g}") < 0.05
    assert summarize(rows)["encodings"]["oc"]["optimal"] == 12


def test_scenes_one_encoding_did_not_solve_count_at_their_limit(tmp_path):
    from ocplan.experiments.analysis import summarize, summary_markdown, summary_table

    rows = []
    for i in range(8):  # hybrid solves all in 10 s; oc solves 2 in 5 s and times out at 60 s on 6
        oc = ({"plan_length": 6, "total_s": 5.0, "status": "solved-optimally"} if i < 2 else
              {"plan_length": "", "total_s": 60.0, "status": "timeout"})
        for enc, r in (("oc", oc), ("hybrid", {"plan_length": 6, "total_s": 10.0, "status": "solved-optimally"})):
            rows.append({"instance": i, "encoding": enc, "valid": bool(r["plan_length"]), "optimal": True,
                         "expanded": 10, "instantiate_s": 0.1, "search_s": 1.0, "operators": 5, **r})
    rows.append({"instance": 8, "encoding": "oc", "plan_length": "", "total_s": 0.0, "status": "crashed",
                 "valid": False, "optimal": False, "expanded": 0, "instantiate_s": 0, "search_s": 0, "operators": 5})
    rows.append({**rows[-2], "instance": 8})
    s = summarize(rows)
    assert s["paired"]["time"]["n"] == 2 and s["paired"]["time"]["median"] == 0.5
    c = s["censored"]  # the crashed scene 8 is left out: its time says nothing
    assert (c["instances"], c["oc_only"], c["hybrid_only"]) == (8, 0, 6)
    assert (c["time"]["median"], c["time"]["oc_lower"], c["time"]["hybrid_lower"]) == (6.0, 2, 6)
    from scipy.stats import wilcoxon
    import math

    logs = [math.log(0.5)] * 2 + [math.log(6.0)] * 6
    assert c["time"]["wilcoxon_p"] == float(f"{wilcoxon(logs).pvalue:.3g}") < 0.05
    assert "oc only: 0, hybrid only: 6" in summary_markdown(s, rows, "t", "optimal")
    assert "hybrid only 6): median 6.0" in summary_table(s)
    from ocplan.experiments.analysis import plot_paired, plot_time_vs_length

    unsolved_oc = [r for r in rows if r["encoding"] == "hybrid" or r["plan_length"] == ""]
    plot_paired(unsolved_oc, tmp_path / "paired.png")  # oc solved none: no pair solved in both
    plot_time_vs_length([r for r in rows if r["plan_length"] == ""], tmp_path / "length.png")  # nothing solved
    assert (tmp_path / "paired.png").stat().st_size > 0 and (tmp_path / "length.png").stat().st_size > 0
    everything_solved = [r for r in rows if r["encoding"] == "hybrid"]
    assert "censored" not in summarize(everything_solved + [dict(r, encoding="oc") for r in everything_solved])


def test_optimal_config_proves_both_encodings_to_the_same_length(tmp_path):
    result = scalability.run_scalability(2, 2, seed=3, out_dir=tmp_path, jobs=1, config="optimal", plot=True,
                                         progress_stream=io.StringIO())
    rows = _rows(tmp_path / "results.csv")
    assert all(r["optimal"] == "True" and r["valid"] == "True" for r in rows)
    by = {(r["instance"], r["encoding"]): int(r["plan_length"]) for r in rows}
    assert all(by[(i, "oc")] == by[(i, "hybrid")] for i in ("0", "1"))
    assert (tmp_path / "paired.png").read_bytes()[:4] == b"\x89PNG"
    assert "proven optimal" in (tmp_path / "summary.md").read_text()
    assert "oc/hybrid time" in scalability.summary_table(result.summary)


def test_an_interrupted_run_resumes_with_only_the_missing_solves(small_run, tmp_path):
    out, _, _ = small_run
    rows = _rows(out / "results.csv")
    run = tmp_path / "run"
    scalability.run_scalability(3, 2, seed=7, out_dir=run, jobs=1, plot=False, progress_stream=io.StringIO())
    # make it look interrupted after four rows, the last one cut short
    (run / "results.csv").unlink()
    with (run / "results.partial.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=scalability.COLUMNS)
        writer.writeheader()
        writer.writerows(rows[:4])
        f.write("2,oc,default,\n")
    with pytest.raises(InputError, match="--resume"):
        scalability.run_scalability(3, 2, seed=7, out_dir=run, jobs=1, progress_stream=io.StringIO())
    with pytest.raises(InputError, match="other settings"):
        scalability.run_scalability(3, 2, seed=8, out_dir=run, jobs=1, resume=True, progress_stream=io.StringIO())
    solved = []
    result = scalability.run_scalability(3, 2, seed=7, out_dir=run, jobs=1, plot=False, resume=True,
                                         on_progress=lambda done, total: solved.append(done),
                                         progress_stream=io.StringIO())
    assert len(solved) == 2 and result.summary["resumed_rows"] == 4
    strip = lambda rows: [{k: r[k] for k in STABLE} for r in rows]  # noqa: E731
    assert strip(_rows(run / "results.csv")) == strip(rows)
    with pytest.raises(InputError, match="nothing to resume"):
        scalability.run_scalability(3, 2, seed=7, out_dir=run, jobs=1, resume=True, progress_stream=io.StringIO())


def test_a_dask_cluster_gives_the_same_rows(small_run, tmp_path):
    distributed = pytest.importorskip("distributed")
    out, _, _ = small_run
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        scalability.run_scalability(3, 2, seed=7, out_dir=tmp_path, plot=False, executor="dask",
                                    scheduler=cluster.scheduler_address, progress_stream=io.StringIO())
    strip = lambda rows: [{k: r[k] for k in STABLE} for r in rows]  # noqa: E731
    assert strip(_rows(tmp_path / "results.csv")) == strip(_rows(out / "results.csv"))
    assert (tmp_path / "plans" / "oc" / "stacking-b2-s7.plan").read_text() == \
        (out / "plans" / "oc" / "stacking-b2-s7.plan").read_text()


def test_executor_options_are_checked_before_anything_runs(tmp_path, monkeypatch):
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    with pytest.raises(InputError, match="unknown executor"):
        scalability.run_scalability(1, 2, out_dir=tmp_path / "a", executor="ray")
    with pytest.raises(InputError, match="--scheduler needs --executor dask"):
        scalability.run_scalability(1, 2, out_dir=tmp_path / "b", scheduler="tcp://x:1")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
