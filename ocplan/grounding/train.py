"""``ocplan train-grounding``: train predicate models on simulated scenes with the geometric oracle.

Scene kinds:

* ``stacking`` (default): blocks a-d in stacks on the table parts, any face down,
  sometimes a hand; predicates: the six faces (on, under, left, right, front,
  back) for every ordered pair and ``in`` for the hand, with the features taken
  in the first object's own frame.  These are the models ``ocplan ground`` needs.
* ``paper``: the paper's grounding scenes (cup, bottle, block, hand); predicates
  on, under and in, world-frame differences, as in the paper's experiment.

Modes: ``online`` is the paper's loop (infer when confident, otherwise ask the
oracle and learn the answer); ``batch`` learns every query's label.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from ocplan.errors import InputError
from ocplan.grounding.experiment import DEFAULT_GMM_PARAMS, DEFAULT_KDE_PARAMS, DEFAULT_PREDICATE_PARAMS, PAPER_PREDICATES
from ocplan.grounding.features import OBJECT_RANGES, WORLD_RANGES, FeatureMap
from ocplan.grounding.grounder import SymbolGrounder, make_grounder, save_models
from ocplan.grounding.oracle import GeometricOracle
from ocplan.grounding.relations import FACES
from ocplan.grounding.scenes import scene_stream

KINDS = ("stacking", "paper")
MODES = ("online", "batch")
STACKING_PREDICATES = {**{face: "pairs" for face in FACES}, "in": "hand"}
# Tuned on generated stacking scenes (object-frame features, 0.25 m position range).
STACKING_GMM_PARAMS = {"sigma0": 0.1}


@dataclass
class TrainResult:
    grounder: SymbolGrounder
    scenes: int
    queries: int
    instructions: int
    misclassified: int
    out: Path | None

    def summary(self) -> str:
        inferred = self.queries - self.instructions
        lines = [
            f"trained {self.grounder.method} models ({', '.join(self.grounder.predicates)}) on {self.scenes} scenes: "
            f"{self.queries} queries, {self.instructions} taught, {inferred} inferred, {self.misclassified} inferred wrongly"
        ]
        for name, model in self.grounder.predicates.items():
            if model.is_fitted():
                lines.append(
                    f"  {name}: {model.n_positive_} positive / {model.n_negative_} negative samples, "
                    f"{model.positive_.n_components_} + {model.negative_.n_components_} components"
                )
        if self.out is not None:
            lines.append(f"  wrote {self.out}")
        return "\n".join(lines)


def new_grounder(kind: str, method: str = "gmm", estimator_params: Mapping[str, Any] | None = None,
                 predicate_params: Mapping[str, Any] | None = None) -> SymbolGrounder:
    """An untrained grounder with the predicates and features of a scene kind."""
    if kind not in KINDS:
        raise InputError(f"unknown scene kind {kind!r} (expected one of {', '.join(KINDS)})")
    if method not in ("gmm", "kde"):
        raise InputError(f"unknown method {method!r} (expected gmm or kde)")
    params = dict(DEFAULT_GMM_PARAMS if method == "gmm" else DEFAULT_KDE_PARAMS)
    if kind == "stacking" and method == "gmm":
        params.update(STACKING_GMM_PARAMS)
    params.update(estimator_params or {})
    pred = dict(DEFAULT_PREDICATE_PARAMS)
    pred.update(predicate_params or {})
    if kind == "stacking":
        return make_grounder(STACKING_PREDICATES, method, FeatureMap("object", OBJECT_RANGES), params, **pred)
    return make_grounder(PAPER_PREDICATES, method, FeatureMap("world", WORLD_RANGES), params, **pred)


def train_grounding(
    kind: str = "stacking",
    scenes: int = 300,
    seed: int = 0,
    method: str = "gmm",
    mode: str = "online",
    out: str | Path | None = None,
    progress: Callable[[int], None] | None = None,
    estimator_params: Mapping[str, Any] | None = None,
    predicate_params: Mapping[str, Any] | None = None,
    force: bool = False,
    max_components: int | None = None,
) -> TrainResult:
    """Train models on ``scenes`` random scenes of ``kind``; save them to ``out``
    when given (gzip-compressed if it ends in ``.gz``).  With
    ``max_components``, each trained mixture is then reduced to at most that
    many Gaussians (``reduce_models``).

    An existing ``out`` is not replaced unless ``force``."""
    if mode not in MODES:
        raise InputError(f"unknown mode {mode!r} (expected one of {', '.join(MODES)})")
    if scenes < 1:
        raise InputError("--scenes must be at least 1")
    if max_components is not None and (method != "gmm" or max_components < 1):
        raise InputError("--max-components needs --method gmm and a positive number")
    out_path = Path(out) if out is not None else None
    if out_path is not None and out_path.is_dir():
        raise InputError("--out is a directory; give a file name", source=str(out_path))
    if out_path is not None and out_path.exists() and not force:
        raise InputError("exists; not overwritten (use --force to replace it)", source=str(out_path))
    grounder = new_grounder(kind, method, estimator_params, predicate_params)
    oracle = GeometricOracle()
    queries = instructions = wrong = 0
    for scene in scene_stream(kind, seed, scenes):
        if mode == "online":
            r = grounder.observe(scene, oracle, truth=oracle)
            queries += r.evaluated
            instructions += r.instructions
            wrong += r.misclassified
        else:
            for name, (atoms, X) in grounder.queries(scene).items():
                labels = [oracle(scene, *a) for a in atoms]
                grounder.predicates[name].partial_fit(X, labels)
                queries += len(atoms)
                instructions += len(atoms)
        if progress:
            progress(1)
    if max_components is not None:
        reduce_models(grounder, max_components)
    if out_path is not None:
        save_models(grounder, out_path)
    return TrainResult(grounder, scenes, queries, instructions, wrong, out_path)


def reduce_models(grounder: SymbolGrounder, max_components: int, digits: int = 7) -> None:
    """Reduce every GMM of the grounder to at most ``max_components`` Gaussians
    (``OnlineGMM.reduced``) and round their statistics to ``digits``
    significant digits, in place (so the models saved are the models in memory).

    Online learning leaves each face model's negative side with about 900
    Gaussians, most of one sample each: 10 MB of models after 200 scenes.
    Measured with bench/grounding_models.py (100 generated scenes, 60 held-out
    simulated scenes): all 100 generated scenes ground exactly at every size
    tried (8 to 900 Gaussians); held-out, 54/60 scenes exact and 21 wrong facts
    unreduced, 54/60 and 21 with 200, 53/60 and 25 with 100, 54/60 and 24 with
    16.  What reduction costs is confidence: the models are unsure of 27
    queries per scene unreduced, 30 with 200, 45 with 100, 93 with 16 (each one
    asked of the teacher with ``--ask-oracle``).  Rounding to 7 digits changes
    no decision.  ``domains/oc`` ships the models reduced to 200 (0.5 MB
    compressed), which ground four times faster."""
    for model in grounder.predicates.values():
        for side in ("positive_", "negative_"):
            estimator = getattr(model, side, None)
            if estimator is None or not estimator.n_components_:
                continue
            if estimator.n_components_ > max_components:
                estimator = estimator.reduced(max_components)
                setattr(model, side, estimator)
            estimator._set_components(*(_round(a, digits) for a in
                                        (estimator.counts_, estimator.means_, estimator.covariances_)))


def _round(values: np.ndarray, digits: int) -> np.ndarray:
    """``values`` to ``digits`` significant digits (as ``'%.{digits}g'`` prints them)."""
    return np.vectorize(lambda v: float(f"{v:.{digits}g}"), otypes=[float])(values)
