"""Accuracy and size of grounding-models files (``ocplan ground``'s models).

    python bench/grounding_models.py MODELS [MODELS ...] [--held-out 60] [--generated 100]

For each models file: its size, its number of Gaussians, and how well
``ocplan ground`` (without a teacher: unsure queries decoded) reproduces

* the initial state ``ocplan generate stacking --blocks 4 --orientations all``
  writes for seeds 0..N-1 (the generator's own oc facts), and
* the geometric oracle's facts on held-out simulated stacking scenes (random
  table and block sizes, a hand; ``scene_stream("stacking", 1000, N)``: the
  training command uses seed 0).

Prints one row per file: exact scenes and wrong facts in each set, the mean
number of queries per scene the models were not confident about (decoded from
both directions of each contact; ``--ask-oracle`` would ask them), and the
seconds spent grounding.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from ocplan.generate import oc_init, random_scene, scene_file_content  # noqa: E402
from ocplan.grounding.grounder import load_models  # noqa: E402
from ocplan.grounding.ground import ground_scene, reference_state  # noqa: E402
from ocplan.grounding.oracle import GeometricOracle  # noqa: E402
from ocplan.grounding.scenes import scene_stream  # noqa: E402

HELD_OUT_SEED = 1000


def _wrong(got: list[str], want: list[str]) -> int:
    return len(set(got) ^ set(want))


def evaluate(path: Path, held_out: list, generated: list) -> dict:
    grounder = load_models(path)
    components = sum(m.positive_.n_components_ + m.negative_.n_components_ for m in grounder.predicates.values())
    start = time.perf_counter()
    gen, held = ([ground_scene(scene, grounder) for scene, _ in rows] for rows in (generated, held_out))
    gen_wrong = [_wrong(g.facts, want) for g, (_, want) in zip(gen, generated)]
    held_wrong = [_wrong(g.facts, want) for g, (_, want) in zip(held, held_out)]
    unsure = sum(len(g.unsure) for g in gen + held) / max(1, len(gen) + len(held))
    return {"file": path.name, "bytes": path.stat().st_size, "gaussians": components,
            "generated_exact": sum(w == 0 for w in gen_wrong), "generated_wrong_facts": sum(gen_wrong),
            "held_out_exact": sum(w == 0 for w in held_wrong), "held_out_wrong_facts": sum(held_wrong),
            "unsure": round(unsure, 1), "seconds": round(time.perf_counter() - start, 1)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("models", nargs="+", type=Path)
    ap.add_argument("--held-out", type=int, default=60, help="held-out simulated scenes [60]")
    ap.add_argument("--generated", type=int, default=100, help="generated 4-block scenes [100]")
    args = ap.parse_args(argv)
    oracle = GeometricOracle()
    held_out = [(s, reference_state(s, oracle).facts) for s in scene_stream("stacking", HELD_OUT_SEED, args.held_out)]
    generated = []
    for seed in range(args.generated):
        scene = random_scene(4, seed, "all")
        generated.append((scene_file_content(scene), oc_init(scene)))
    print(f"{'file':32} {'bytes':>10} {'gaussians':>9}  generated exact (wrong facts)  held-out exact (wrong facts)  unsure/scene  s")
    for path in args.models:
        r = evaluate(path, held_out, generated)
        print(f"{r['file']:32} {r['bytes']:>10} {r['gaussians']:>9}  "
              f"{r['generated_exact']:>3}/{args.generated} ({r['generated_wrong_facts']:>4})"
              f"{'':17}{r['held_out_exact']:>3}/{args.held_out} ({r['held_out_wrong_facts']:>4})"
              f"{'':13}{r['unsure']:>6}        {r['seconds']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
