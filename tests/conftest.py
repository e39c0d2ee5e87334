from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
# Byte-for-byte copies of IPC benchmark problems, kept in the repository (tests/data/README.md).
IPC_DIR = TESTS / "data" / "ipc"
ADL_DIR = TESTS / "data" / "adl"


def data_dir(path: Path) -> Path:
    """``path`` if it holds the copied benchmarks; a missing copy fails the test (never a skip)."""
    if not (path / "manifest.csv").is_file():
        pytest.fail(f"test data missing: {path} (see tests/data/README.md; it is part of the "
                    "repository, restore it with git)", pytrace=False)
    return path


@pytest.fixture(scope="session")
def ipc_dir() -> Path:
    """The 98 STRIPS problems of 17 IPC domains (tests/data/ipc)."""
    return data_dir(IPC_DIR)


@pytest.fixture(scope="session")
def adl_dir() -> Path:
    """The 53 ADL problems of 12 IPC domains (tests/data/adl)."""
    return data_dir(ADL_DIR)
