"""The examples run: the numpy grid and the POGEMA replay (docs/python.md)."""

import importlib.util
import subprocess
import sys
from pathlib import Path

from conftest import require

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(name, tmp_path, *args):
    return subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)


def test_numpy_grid_example(tmp_path):
    require("numpy", importlib.util.find_spec("numpy") is not None)
    out = run("numpy_grid.py", tmp_path)
    assert out.returncode == 0, out.stderr
    assert "Validation(valid=True" in out.stdout
    assert (tmp_path / "numpy-grid-plan.json").is_file()


def test_pogema_example_reaches_every_target(tmp_path):
    require("pogema", importlib.util.find_spec("pogema") is not None)
    for seed in ("3", "7"):
        out = run("pogema_replay.py", tmp_path, "--seed", seed)
        assert out.returncode == 0, out.stdout + out.stderr
        assert "8 of 8 agents at their targets" in out.stdout
