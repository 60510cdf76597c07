"""The scripts of examples/python run headless (matplotlib's Agg) and write their PNGs; --fast
keeps them short."""
import os
import subprocess
import sys

import pytest

from conftest import ROOT

SCRIPTS = {"fig11_power.py": ["fig11_power.png"], "response_surface.py": ["response_surface.png"]}


def test_every_script_is_listed():
    assert sorted(p.name for p in (ROOT / "examples" / "python").glob("*.py")) == sorted(SCRIPTS)


@pytest.mark.parametrize("script", sorted(SCRIPTS))
def test_script_writes_its_figures(script, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("DISPLAY", None)
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / script), "--fast",
                        "--out", str(tmp_path)], capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    for png in SCRIPTS[script]:
        data = (tmp_path / png).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n", png
        assert len(data) > 10_000, png  # a drawn figure, not an empty canvas
