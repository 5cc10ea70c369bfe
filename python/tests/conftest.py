"""Shared fixtures of the Python API's tests: the project root, this build's CLI, a scratch dir.

The suite runs from the project root with PYTHONPATH at the build tree's python/ (CTest's
python_api test sets both, and AFFORDFLOW_CLI to the CLI of the same build)."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("AFFORDFLOW_CLI", str(ROOT / "build" / "bin" / "affordflow"))
    assert os.access(path, os.X_OK), f"no affordflow CLI at {path} (set AFFORDFLOW_CLI)"
    return path


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    # Graph paths in the tests are relative to the project root, as in the docs.
    monkeypatch.chdir(ROOT)


def run_cli(cli, *args, check=True):
    p = subprocess.run([cli, *args], capture_output=True, text=True, cwd=ROOT)
    if check and p.returncode != 0:
        raise AssertionError(f"affordflow {' '.join(args)} failed ({p.returncode}):\n{p.stderr}")
    return p


def tree_bytes(directory, skip=("summary.json",)):
    """Every file under `directory` (relative name -> bytes), but the run's timing summary."""
    directory = pathlib.Path(directory)
    out = {}
    for f in sorted(directory.rglob("*")):
        if f.is_file() and f.name not in skip:
            out[str(f.relative_to(directory))] = f.read_bytes()
    return out
