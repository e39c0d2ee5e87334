"""SymbolGrounder: scene -> predicate truth values, asking a teacher when unsure, learning the answers.

A grounder holds one ``PredicateModel`` per predicate and a ``FeatureMap``.  For a
scene it evaluates every (predicate, o1, o2) query: confident answers are
inferences; unconfident ones are instructions, answered by the teacher (a
callable ``teacher(scene, predicate, o1, o2) -> bool``) and learned.  Within one
scene all queries are answered from the models as they were when the scene
arrived; the instructed answers are learned afterwards, in query order.

Models save to JSON (``save_models``/``load_models``) with the feature map and the
estimator kind, so a loaded grounder evaluates exactly as the saved one did.
"""
from __future__ import annotations

import functools
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

import numpy as np

from ocplan.errors import InputError
from ocplan.grounding.features import FeatureMap, scene_states
from ocplan.grounding.kde import KDEModel
from ocplan.grounding.online_gmm import OnlineGMM
from ocplan.grounding.predicate import ASK, FALSE, TRUE, PredicateModel
from ocplan.grounding.relations import AIR, HAND
from ocplan.scene import Scene

MODELS_FORMAT = "ocplan-grounding-models"
METHODS = {"gmm": OnlineGMM, "kde": KDEModel}
PAIR_RULES = ("pairs", "hand")

Atom = tuple[str, str, str]  # (predicate, o1, o2)
Teacher = Callable[[Scene, str, str, str], bool]


@dataclass(frozen=True)
class PredicateSpec:
    """Which ordered pairs a predicate is evaluated on.

    ``pairs``: every ordered pair of distinct physical objects (air excluded);
    ``hand``: (hand, o) for every other object o.
    """

    name: str
    rule: str = "pairs"

    def pairs(self, names: Iterable[str]) -> list[tuple[str, str]]:
        names = [n for n in names if n != AIR]
        if self.rule == "hand":
            return [(HAND, n) for n in names if n != HAND] if HAND in names else []
        return [(a, b) for a in names for b in names if a != b]


@dataclass
class ObserveResult:
    """What happened while grounding one scene."""

    evaluated: int = 0
    instructions: int = 0
    misclassified: int = 0
    seconds: float = 0.0
    # predicate -> {"tp", "fp", "tn", "fn", "asked"}
    per_predicate: dict[str, dict[str, int]] = field(default_factory=dict)

    @property
    def inferences(self) -> int:
        return self.evaluated - self.instructions

    @property
    def performance_index(self) -> float:
        """Correct inferences / evaluated predicates (instructions do not count as correct)."""
        return (self.inferences - self.misclassified) / self.evaluated if self.evaluated else 0.0

    @property
    def instruction_ratio(self) -> float:
        return self.instructions / self.evaluated if self.evaluated else 0.0

    @property
    def misclassification_ratio(self) -> float:
        """Wrong inferences / inferences; 0 when every query was instructed."""
        return self.misclassified / self.inferences if self.inferences else 0.0


@dataclass(frozen=True)
class Estimate:
    atom: Atom
    p_true: float
    confidence: float
    decision: int  # TRUE, FALSE or ASK
    posterior: float  # n+ / (n+ + n-), the fallback when nobody can answer an ASK


class SymbolGrounder:
    """Maps scenes to predicate truth values with one PredicateModel per predicate."""

    def __init__(
        self,
        predicates: Mapping[str, PredicateModel],
        features: FeatureMap,
        specs: Mapping[str, PredicateSpec] | None = None,
        method: str = "gmm",
        estimator_params: Mapping[str, Any] | None = None,
    ):
        self.predicates = dict(predicates)
        self.features = features
        self.specs = dict(specs) if specs else {name: PredicateSpec(name) for name in self.predicates}
        self.method = method
        self.estimator_params = dict(estimator_params or {})

    # ------------------------------------------------------------ evaluation
    def queries(self, scene: Scene) -> dict[str, tuple[list[Atom], np.ndarray]]:
        """Per predicate: its atoms for this scene and their feature rows."""
        states = scene_states(scene)
        out = {}
        for name, spec in self.specs.items():
            pairs = spec.pairs(states)
            if not pairs:
                continue
            first = np.array([states[a] for a, _ in pairs])
            second = np.array([states[b] for _, b in pairs])
            out[name] = ([(name, a, b) for a, b in pairs], self.features.pair_features(first, second))
        return out

    def _estimate(self, name: str, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        model = self.predicates[name]
        if not model.is_fitted():
            c = model.prior_()
            p = np.full(len(X), c)
            d = np.zeros(len(X))
            return p, d, np.full(len(X), ASK, dtype=np.int8)
        p, d = model.probability_and_confidence(X)
        return p, d, model.decide_from(p, d)

    def evaluate(self, scene: Scene) -> list[Estimate]:
        """P+, confidence and decision for every query of the scene (no learning)."""
        result = []
        for name, (atoms, X) in self.queries(scene).items():
            p, d, dec = self._estimate(name, X)
            model = self.predicates[name]
            post = model.posterior(X) if model.is_fitted() else p
            result += [
                Estimate(a, float(pi), float(di), int(ci), float(qi)) for a, pi, di, ci, qi in zip(atoms, p, d, dec, post)
            ]
        return result

    def probabilities(self, scene: Scene) -> dict[Atom, float]:
        return {e.atom: e.p_true for e in self.evaluate(scene)}

    def abstract(self, scene: Scene, teacher: Teacher | None = None) -> frozenset[Atom]:
        """The true atoms of the scene (see ``abstract_with_unsure``)."""
        return self.abstract_with_unsure(scene, teacher)[0]

    def abstract_with_unsure(self, scene: Scene, teacher: Teacher | None = None) -> tuple[frozenset[Atom], list[Estimate]]:
        """The true atoms of the scene, and the estimates that were not confident.

        Unconfident queries go to the teacher when one is given (without learning);
        otherwise they are decided by the posterior n+/(n+ + n-) >= 0.5 (P+ itself
        is shrunk towards the prior where experience is thin).  They are returned
        as the second value.
        """
        true_atoms = set()
        unsure = []
        for e in self.evaluate(scene):
            if e.decision == TRUE:
                true_atoms.add(e.atom)
            elif e.decision == ASK:
                unsure.append(e)
                value = teacher(scene, *e.atom) if teacher is not None else e.posterior >= 0.5
                if value:
                    true_atoms.add(e.atom)
        return frozenset(true_atoms), unsure

    # -------------------------------------------------------------- learning
    def teach(self, scene: Scene, atom: Atom, truth: bool) -> None:
        """Learn one labelled atom of a scene."""
        name = atom[0]
        queries = self.queries(scene)
        if name not in queries or atom not in queries[name][0]:
            raise InputError(f"atom {atom!r} is not a query of this scene")
        atoms, X = queries[name]
        row = atoms.index(atom)
        self.predicates[name].partial_fit(X[row : row + 1], [bool(truth)])

    def observe(self, scene: Scene, teacher: Teacher, truth: Teacher | None = None, learn: bool = True) -> ObserveResult:
        """Ground one scene the paper's way: infer when confident, else ask and learn.

        The teacher is called only for instructions.  ``truth``, when given, scores
        the inferences (misclassifications, confusion counts); without it they are
        not scored.  ``seconds`` is the time spent in the models (features,
        estimates, updates), not in the teacher.
        """
        result = ObserveResult()
        start = time.perf_counter()
        queries = self.queries(scene)
        spent = time.perf_counter() - start
        for name, (atoms, X) in queries.items():
            t0 = time.perf_counter()
            p, d, decision = self._estimate(name, X)
            spent += time.perf_counter() - t0
            stats = result.per_predicate.setdefault(name, {"tp": 0, "fp": 0, "tn": 0, "fn": 0, "asked": 0})
            asked_rows, asked_labels = [], []
            for i, atom in enumerate(atoms):
                result.evaluated += 1
                if decision[i] == ASK:
                    result.instructions += 1
                    stats["asked"] += 1
                    asked_rows.append(i)
                    asked_labels.append(bool(teacher(scene, *atom)))
                    continue
                if truth is None:
                    continue
                actual = bool(truth(scene, *atom))
                predicted = decision[i] == TRUE
                key = ("t" if predicted == actual else "f") + ("p" if predicted else "n")
                stats[key] += 1
                if predicted != actual:
                    result.misclassified += 1
            if learn and asked_rows:
                t0 = time.perf_counter()
                self.predicates[name].partial_fit(X[asked_rows], np.array(asked_labels, dtype=bool))
                spent += time.perf_counter() - t0
        result.seconds = spent
        return result

    # ----------------------------------------------------------- persistence
    def to_dict(self) -> dict[str, Any]:
        return {
            "format": MODELS_FORMAT,
            "version": 1,
            "method": self.method,
            "estimator_params": self.estimator_params,
            "feature_map": self.features.to_dict(),
            "predicates": {
                name: {"rule": self.specs[name].rule, "model": model.to_dict()} for name, model in self.predicates.items()
            },
        }


def make_grounder(
    predicates: Mapping[str, str],
    method: str = "gmm",
    features: FeatureMap | None = None,
    estimator_params: Mapping[str, Any] | None = None,
    **predicate_params: Any,
) -> SymbolGrounder:
    """A fresh grounder: ``predicates`` maps each predicate name to its pair rule ("pairs" or "hand")."""
    if method not in METHODS:
        raise InputError(f"unknown grounding method {method!r} (expected one of {', '.join(METHODS)})")
    for name, rule in predicates.items():
        if rule not in PAIR_RULES:
            raise InputError(f"predicate {name!r}: unknown pair rule {rule!r}")
    params = dict(estimator_params or {})
    check_settings(method, params, predicate_params)
    factory = functools.partial(METHODS[method], **params)
    models = {name: PredicateModel(model_factory=factory, **predicate_params) for name in predicates}
    specs = {name: PredicateSpec(name, rule) for name, rule in predicates.items()}
    return SymbolGrounder(models, features or FeatureMap(), specs, method, params)


def check_settings(method: str, estimator_params: Mapping[str, Any], predicate_params: Mapping[str, Any]) -> None:
    """Raise InputError for a parameter the estimators would refuse (unknown or out of range)."""
    try:
        probe = METHODS[method](**estimator_params)
        probe.partial_fit(np.zeros((1, 9)))
        PredicateModel(**predicate_params)._validate_params()
    except (TypeError, ValueError) as e:
        raise InputError(f"bad grounding parameter: {e}") from None


def save_models(grounder: SymbolGrounder, path: str | Path) -> None:
    """Write the grounder's models as JSON, gzip-compressed if ``path`` ends in ``.gz``."""
    data = (json.dumps(grounder.to_dict(), separators=(",", ":"), allow_nan=False) + "\n").encode()
    if str(path).endswith(".gz"):
        import gzip

        data = gzip.compress(data, compresslevel=9, mtime=0)  # mtime 0: the same models, the same bytes
    try:
        Path(path).write_bytes(data)
    except OSError as e:
        raise InputError(f"cannot write models file: {e.strerror}", source=str(path)) from None


def grounder_from_dict(data: Any, source: str = "<models>") -> SymbolGrounder:
    if not isinstance(data, dict) or data.get("format") != MODELS_FORMAT:
        found = data.get("format") if isinstance(data, dict) else None
        hint = f" (this file's format is {found!r})" if found else ""
        raise InputError(f"not an ocplan grounding-models file (expected \"format\": \"{MODELS_FORMAT}\"){hint}", source=source)
    if data.get("version") != 1:
        raise InputError(f"unsupported models file version {data.get('version')!r}", source=source)
    method = data.get("method")
    if method not in METHODS:
        raise InputError(f"unknown grounding method {method!r}", source=source)
    try:
        params = dict(data.get("estimator_params") or {})
        cls = METHODS[method]
        factory = functools.partial(cls, **params)
        features = FeatureMap.from_dict(data["feature_map"])
        models, specs = {}, {}
        for name, entry in data["predicates"].items():
            models[name] = PredicateModel.from_dict(entry["model"], factory, cls)
            specs[name] = PredicateSpec(name, entry.get("rule", "pairs"))
            if specs[name].rule not in PAIR_RULES:
                raise ValueError(f"predicate {name!r}: unknown pair rule")
    except (KeyError, TypeError, ValueError, AttributeError, np.linalg.LinAlgError) as e:
        raise InputError(f"corrupt grounding-models file: {e}", source=source) from None
    return SymbolGrounder(models, features, specs, method, params)


def load_models(path: str | Path) -> SymbolGrounder:
    """Read a models file written by ``save_models``; any other file is an InputError."""
    from ocplan.files import read_json

    return grounder_from_dict(read_json(path, "models"), str(path))


__all__ = [
    "ASK",
    "FALSE",
    "TRUE",
    "Atom",
    "Estimate",
    "ObserveResult",
    "PredicateSpec",
    "SymbolGrounder",
    "grounder_from_dict",
    "load_models",
    "make_grounder",
    "save_models",
]
