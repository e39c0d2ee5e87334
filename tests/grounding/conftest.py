"""Shared fixtures of the grounding tests: models trained once per session."""
import pytest


@pytest.fixture(scope="session")
def stacking_models(tmp_path_factory):
    """GMM face models trained online on 100 simulated stacking scenes, saved to a file."""
    from ocplan.grounding.train import train_grounding

    path = tmp_path_factory.mktemp("models") / "stacking-gmm.json"
    result = train_grounding("stacking", scenes=100, seed=0, method="gmm", mode="online", out=path)
    return path, result
