"""Shared fixtures of the mapf_sat tests: repository paths, small instances, the CLI."""

import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "fixtures"

# A corridor swap: the goals are reachable, but two agents can never pass each other,
# so the search goes on until a limit (timeouts, Ctrl-C) and never proves "unsolvable".
CORRIDOR = ["......"]
CORRIDOR_STARTS = [(0, 0), (0, 5)]
CORRIDOR_GOALS = [(0, 5), (0, 0)]


def in_ci() -> bool:
    return os.environ.get("CI") == "true"


def require(what: str, found: bool) -> None:
    """Skips the test when `what` is missing, except under CI=true, where it fails."""
    if not found:
        if in_ci():
            pytest.fail(f"{what} is missing under CI=true (scripts/test-python.sh provides it)")
        pytest.skip(f"{what} is missing")


@pytest.fixture
def fixtures() -> Path:
    return FIXTURES


@pytest.fixture
def corridor():
    import mapf_sat

    return mapf_sat.Instance(CORRIDOR, CORRIDOR_STARTS, CORRIDOR_GOALS)


@pytest.fixture
def drive() -> str:
    """The mapf-drive binary: $MAPF_DRIVE, else target/{debug,release}/mapf-drive."""
    candidates = [os.environ.get("MAPF_DRIVE", "")]
    candidates += [str(ROOT / "target" / p / "mapf-drive") for p in ("debug", "release")]
    found = next((c for c in candidates if c and os.access(c, os.X_OK)), None)
    require("the mapf-drive binary (cargo build --bin mapf-drive)", found is not None)
    return found


def has(program: str) -> bool:
    return shutil.which(program) is not None
