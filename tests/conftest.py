from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
IPC = ROOT.parent.parent / "shared" / "benchmarks" / "ipc"
if not IPC.is_dir():  # a checkout elsewhere: the benchmarks beside the repository
    IPC = Path("/work/shared/benchmarks/ipc")


@pytest.fixture(scope="session")
def ipc_dir() -> Path:
    if not IPC.is_dir():
        pytest.skip("IPC benchmarks not found")
    return IPC
