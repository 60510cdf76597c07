"""Shared fixtures of the Python tests: the ddmr executable (DDMR_EXE, set by CTest) and the
source tree. The tests run with Debian's /usr/bin/python3 and PYTHONPATH=build/python."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="module")
def exe():
    path = os.environ.get("DDMR_EXE", str(ROOT / "build" / "apps" / "ddmr" / "ddmr"))
    assert os.path.exists(path), f"no ddmr executable at {path} (set DDMR_EXE)"
    return path


def run_cli(exe, *args, check=True):
    """Runs `ddmr ARGS...` from the source tree; returns the CompletedProcess."""
    p = subprocess.run([exe, *map(str, args)], cwd=ROOT, capture_output=True, text=True)
    if check:
        assert p.returncode == 0, p.stderr
    return p
