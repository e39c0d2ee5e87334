"""The ground task is identical under every PYTHONHASHSEED (ids never come
from set iteration order)."""
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def run(seed: str, ipc_dir: Path) -> str:
    env = dict(os.environ, PYTHONHASHSEED=seed)
    out = subprocess.run([sys.executable, str(HERE / "task_digest.py"), str(ipc_dir)], env=env,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_same_task_under_different_hash_seeds(ipc_dir):
    first = run("1", ipc_dir)
    assert len(first.splitlines()) >= 7
    assert run("2", ipc_dir) == first
    assert run("12345", ipc_dir) == first
