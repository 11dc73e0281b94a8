"""Shared fixtures of the mapf_sat tests: repository paths, small instances, the CLI."""

import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "fixtures"

# A corridor swap: the goals are reachable, but two agents can never pass each other;
# the constructive planner beside the search proves it "unsolvable" at once.
CORRIDOR = ["......"]
CORRIDOR_STARTS = [(0, 0), (0, 5)]
CORRIDOR_GOALS = [(0, 5), (0, 0)]


# A hard but solvable instance: 200 agents on random-32-32-10. The constructive planner
# finds a plan within milliseconds, but the optimal search runs far longer than any of
# the tests' limits (mapf-drive --agents 200 --timeout 20 stops at the limit, gap ~5%),
# so it stands for "a search that does not end" in the timeout, thread and Ctrl-C tests.
HARD_MAP = FIXTURES / "random-32-32-10.map"
HARD_SCEN = FIXTURES / "random-32-32-10-random-1.scen"
HARD_AGENTS = 200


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
def hard():
    import mapf_sat

    return mapf_sat.Instance.from_movingai(HARD_MAP, HARD_SCEN, agents=HARD_AGENTS)


def assert_limit_with_plan(inst, res):
    """A limit result carries the best plan found: valid, and no cheaper than the bound."""
    import mapf_sat

    assert res.status == "limit", res
    assert res.reason and res.stats["reason"] == res.reason
    assert len(res.paths) == inst.num_agents
    v = mapf_sat.validate(inst, res)
    assert v.valid, v.error
    assert v.sum_of_costs == res.sum_of_costs and v.makespan == res.makespan
    assert res.lower_bound is not None and res.sum_of_costs >= res.lower_bound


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
