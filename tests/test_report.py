"""``ocplan experiment report``: verdicts by their stated rules, from experiment outputs."""
import json
import math
import subprocess
import sys

import pytest
from click.testing import CliRunner

from ocplan.errors import InputError
from ocplan.experiments.report import (INCONCLUSIVE, NOT_REPRODUCED, PARTLY, REPRODUCED, build_report,
                                      report_command)


def _scalability(folder, median, p, oc_lower=8, n=10):
    folder.mkdir()
    enc = {"instances": n, "solved": n, "valid": n, "optimal": n, "operators": 100, "median_plan_length": 12,
           "median_expanded": 50, "median_total_s": 1.0, "mean_total_s": 1.2}
    ratio = {"n": n, "median": median, "q1": median * 0.8, "q3": median * 1.2, "min": 0.1, "max": 3.0,
             "oc_lower": oc_lower, "hybrid_lower": n - oc_lower}
    if p is not None:
        ratio["wilcoxon_p"] = p
    summary = {"instances": n, "blocks": 4, "seed": 0, "config": "optimal", "time_limit": 60, "wall_s": 9.0,
               "encodings": {"oc": enc, "hybrid": enc},
               "paired": {"instances": n, "oc_shorter_plan": 0, "hybrid_shorter_plan": 0,
                          "time": ratio, "expanded": ratio}}
    (folder / "summary.json").write_text(json.dumps(summary))
    return folder


def _grounding(folder, gmm_perf=0.96, kde_perf=0.82, n_c=0.005, features=None):
    folder.mkdir()
    def method(perf, first_t, last_t):
        return {"last10": {"performance": perf, "instructions": 0.05, "misclassifications": 0.01,
                           "time_first_s": first_t, "time_last_s": last_t},
                "first10": {"performance": 0.5, "instructions": 0.7, "misclassifications": 0.03}}
    batch = {f"{p}/{m}": {"true": t, "false": f} for p in ("on", "under")
             for m, t, f in (("gmm", 0.8, 0.95), ("kde", 0.5, 0.6))}
    summary = {"scenarios": 150, "sequences": 10, "seed": 0,
               "settings": {"predicate_params": {"n_c": n_c}, "gmm_params": {"sigma0": 0.05},
                            **({"features": features} if features else {})},
               "methods": {"gmm": method(gmm_perf, 0.02, 0.01), "kde": method(kde_perf, 0.003, 0.03)},
               "batch": batch}
    (folder / "summary.json").write_text(json.dumps(summary))
    return folder


def _verdicts(text):
    rows = [line.split(" | ") for line in text.splitlines() if line.startswith("| ") and " | " in line]
    return {r[0][2:]: r[-1].rstrip(" |") for r in rows if len(r) == 5 and r[0] != "| claim"}


@pytest.mark.parametrize("median,p,verdict", [(0.5, 0.001, REPRODUCED), (0.5, 0.3, INCONCLUSIVE),
                                              (2.0, 0.001, NOT_REPRODUCED), (2.0, 0.3, INCONCLUSIVE),
                                              (0.9, None, INCONCLUSIVE)])
def test_scales_better_follows_the_stated_rule(tmp_path, median, p, verdict):
    text = build_report([_scalability(tmp_path / "s", median, p)], replay_sample_size=0, base=tmp_path)
    (claim,) = [v for k, v in _verdicts(text).items() if k.startswith("The object-centered encoding")]
    assert claim == verdict
    assert "![paired times](s/paired.png)" in text


def test_scenes_solved_in_one_encoding_only_decide_the_verdict(tmp_path):
    """Recomputed from results.csv: oc solves 1 of 8 scenes, hybrid all; the 1
    scene both solve cannot be tested, the 8 counted at their limit can."""
    folder = _scalability(tmp_path / "s", 0.5, None, n=1)
    cols = ["instance", "encoding", "config", "plan_length", "optimal", "instantiate_s", "search_s", "total_s",
            "expanded", "valid", "status", "seed", "operators"]
    lines = [",".join(cols)]
    for i in range(8):
        oc = "12,True,0.1,8.9,9.0,10,True,solved-optimally" if i == 0 else ",False,0.1,119.9,120.0,0,False,timeout"
        lines += [f"{i},oc,optimal,{oc},{i},100", f"{i},hybrid,optimal,12,True,0.1,9.9,10.0,10,True,solved-optimally,{i},50"]
    (folder / "results.csv").write_text("\n".join(lines) + "\n")
    text = build_report([folder], replay_sample_size=0, base=tmp_path)
    (claim,) = [(k, v) for k, v in _verdicts(text).items() if k.startswith("The object-centered encoding")]
    assert claim[1] == NOT_REPRODUCED
    row = [line for line in text.splitlines() if line.startswith("| The object-centered")][0]
    assert "solved oc 1/8, hybrid 8/8; median time ratio oc/hybrid 12.0" in row
    assert "oc only 0, hybrid only 7" in text


def test_grounding_claims_and_the_sensitivity_table(tmp_path):
    main = _grounding(tmp_path / "g")
    sweep = [_grounding(tmp_path / f"nc{i}", gmm_perf=perf, n_c=nc)
             for i, (perf, nc) in enumerate(((0.9, 0.001), (0.7, 0.05)))]
    sweep.append(_grounding(tmp_path / "ranges", gmm_perf=0.9,
                            features={"frame": "world", "ranges": [2.0] * 3 + [2 * math.pi] * 3 + [1.0] * 3}))
    text = build_report(grounding=main, sensitivity=sweep, base=tmp_path)
    verdicts = _verdicts(text)
    assert verdicts["The GMM's performance index is higher than KDE's (about 0.95 against 0.80)"] == REPRODUCED
    assert verdicts["In the batch test the GMM beats KDE on on, not on, under and not under"] == REPRODUCED
    sensitivity = [v for k, v in verdicts.items() if k.startswith("The GMM's advantage")]
    assert sensitivity == [PARTLY]  # ahead at n_c 0.001, behind at 0.05
    # runs written before --feature-ranges existed used the default ranges
    assert "| 0.05 | 0.05 | 1, 8 pi, 0.5 | 150 x 10 | 0.700 | 0.820 | -0.120 |" in text
    assert "| 0.005 | 0.05 | 2, 2 pi, 1 | 150 x 10 | 0.900 | 0.820 | +0.080 |" in text


def test_inputs_that_are_not_experiment_outputs_are_refused(tmp_path):
    with pytest.raises(InputError, match="summary.json"):
        build_report([tmp_path])
    with pytest.raises(InputError, match="nothing to report"):
        build_report()
    mine = tmp_path / "results.md"
    mine.write_text("my notes\n")
    run = subprocess.run([sys.executable, "-m", "ocplan", "experiment", "report", "--no-paper", "--grounding",
                          str(_grounding(tmp_path / "g")), "--out", str(mine)], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 2 and "not overwritten" in run.stderr and "Traceback" not in run.stderr
    assert mine.read_text() == "my notes\n"
    run = CliRunner().invoke(report_command, ["--no-paper", "--grounding", str(tmp_path / "g"),
                                              "--out", str(tmp_path / "new.md")])
    assert run.exit_code == 0 and (tmp_path / "new.md").read_text().startswith("# The paper's claims")


@pytest.mark.physics
def test_the_paper_example_is_solved_and_replayed(tmp_path):
    from ocplan.library import shipped_domains_dir

    text = build_report(paper_root=shipped_domains_dir(), base=tmp_path)
    verdicts = _verdicts(text)
    assert verdicts["The example task takes 16 steps in both encodings, the shortest possible sequence"] == REPRODUCED
    assert verdicts["The example plans are geometrically and force consistent"] == REPRODUCED


@pytest.mark.physics
def test_plans_are_replayed_from_the_run_or_solved_again(tmp_path):
    import io
    import shutil

    from ocplan.experiments import scalability
    from ocplan.experiments.report import replay_sample

    scalability.run_scalability(2, 2, seed=1, out_dir=tmp_path / "run", jobs=1, plot=False,
                                progress_stream=io.StringIO())
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert replay_sample(tmp_path / "run", 2, summary) == (2, 2)
    copy = tmp_path / "figures-only"
    copy.mkdir()
    for name in ("summary.json", "results.csv"):
        shutil.copy(tmp_path / "run" / name, copy / name)
    assert replay_sample(copy, 3, summary) == (3, 3)
