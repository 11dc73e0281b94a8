"""solve: the CLI's optima, the algorithms' promises, limits and unsolvable instances."""

import json
import subprocess
import time

import pytest

import mapf_sat
from conftest import assert_limit_with_plan

# (map, scen, agents): fixtures the CLI solves in well under a second.
CASES = [
    ("pillar-4-3.map", "pillar-4-3.scen", None),
    ("tiny/pocket.map", "tiny/pocket.scen", None),
    ("empty-8-8.map", "empty-8-8-random-1.scen", 12),
    ("random-32-32-10.map", "random-32-32-10-random-1.scen", 20),
]


def load(fixtures, map_, scen, agents):
    return mapf_sat.Instance.from_movingai(fixtures / map_, fixtures / scen, agents=agents)


@pytest.mark.parametrize("map_,scen,agents", CASES)
def test_optimal_costs_equal_the_clis(fixtures, drive, map_, scen, agents):
    # The SAT search alone on both sides: with the planner either may prove a
    # different optimal plan first.
    args = [drive, "--map", str(fixtures / map_), "--scen", str(fixtures / scen), "-q", "--no-planner"]
    if agents is not None:
        args += ["-k", str(agents)]
    cli = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
    inst = load(fixtures, map_, scen, agents)
    res = mapf_sat.solve(inst, planner=False)
    assert res.status == "solved"
    assert (res.sum_of_costs, res.makespan, res.lower_bound) == (
        cli["sum_of_costs"],
        cli["makespan"],
        cli["lower_bound"],
    )
    assert res.sum_of_costs == res.lower_bound
    # The same JSON as mapf-drive -o, timings and the solver's name aside.
    mine = json.loads(res.to_json())
    assert set(mine) == set(cli)
    for key in ("agents", "sum_of_costs", "makespan", "lower_bound", "algorithm", "model"):
        assert mine[key] == cli[key], key
    assert mapf_sat.validate(inst, res).valid


def optimum(inst):
    res = mapf_sat.solve(inst)
    assert res.status == "solved"
    return res.sum_of_costs


@pytest.mark.parametrize("eps", [0.0, 0.1, 0.5])
def test_bounded_is_within_its_factor(fixtures, eps):
    inst = load(fixtures, "random-32-32-10.map", "random-32-32-10-random-1.scen", 30)
    opt = optimum(inst)
    res = mapf_sat.solve(inst, algorithm="bounded", eps=eps)
    assert res.status == "solved"
    assert res.algorithm == "bounded"
    assert res.lower_bound <= opt <= res.sum_of_costs <= (1 + eps) * res.lower_bound + 1e-9
    assert mapf_sat.validate(inst, res.paths).valid
    assert json.loads(res.to_json())["eps"] == eps


def test_unbounded_is_valid_with_a_lower_bound(fixtures):
    inst = load(fixtures, "random-32-32-10.map", "random-32-32-10-random-1.scen", 30)
    opt = optimum(inst)
    res = mapf_sat.solve(inst, algorithm="unbounded")
    assert res.status == "solved"
    assert res.lower_bound <= opt <= res.sum_of_costs
    v = mapf_sat.validate(inst, res.paths)
    assert v.valid and v.sum_of_costs == res.sum_of_costs



@pytest.mark.parametrize("seed", [7, 2**64 - 1])
def test_a_seed_picks_the_planners_choices(fixtures, seed):
    inst = load(fixtures, "random-32-32-10.map", "random-32-32-10-random-1.scen", 60)
    res = mapf_sat.solve(inst, algorithm="unbounded", seed=seed)
    assert res.status == "solved"
    assert mapf_sat.validate(inst, res.paths).valid


def test_a_seed_is_a_non_negative_64_bit_number(fixtures):
    inst = load(fixtures, "random-32-32-10.map", "random-32-32-10-random-1.scen", 5)
    for seed in (-1, 2**64):
        with pytest.raises(OverflowError):
            mapf_sat.solve(inst, seed=seed)

def test_makespan_is_makespan_optimal(fixtures):
    inst = load(fixtures, "empty-8-8.map", "empty-8-8-random-1.scen", 12)
    res = mapf_sat.solve(inst, algorithm="makespan")
    assert res.status == "solved"
    assert res.makespan == res.lower_bound
    assert res.makespan <= mapf_sat.solve(inst).makespan
    assert mapf_sat.validate(inst, res.paths).valid


def test_pebble_plans_keep_the_pebble_rules(fixtures):
    inst = load(fixtures, "empty-8-8.map", "empty-8-8-random-1.scen", 12)
    res = mapf_sat.solve(inst, model="pebble")
    assert res.status == "solved"
    assert mapf_sat.validate(inst, res.paths, model="pebble").valid
    assert res.sum_of_costs >= optimum(inst)


def test_a_timeout_is_a_limit_result_with_the_best_plan(hard):
    started = time.monotonic()
    res = mapf_sat.solve(hard, timeout=0.5)
    assert time.monotonic() - started < 5
    assert_limit_with_plan(hard, res)
    assert json.loads(res.to_json())["status"] == "limit"
    assert json.loads(res.to_json())["sum_of_costs"] == res.sum_of_costs


def test_a_limit_result_from_max_delta(fixtures):
    inst = load(fixtures, "empty-8-8.map", "empty-8-8-random-1.scen", 12)
    assert mapf_sat.solve(inst, max_delta=100).status == "solved"
    # Two of these 30 agents need a Delta of 1 (test_stats): max_delta=0 stops short.
    inst = load(fixtures, "random-32-32-10.map", "random-32-32-10-random-1.scen", 30)
    res = mapf_sat.solve(inst, max_delta=0, planner=False)
    assert res.status == "limit" and "max_delta=0" in res.reason
    assert not res.paths
    # With the planner its plan may even reach the bound first (then it is solved);
    # a limit's plan, if any, is valid.
    res = mapf_sat.solve(inst, max_delta=0)
    assert res.status in ("limit", "solved")
    if res.status == "solved":
        assert res.sum_of_costs == res.lower_bound == 720
    elif res.paths:
        assert_limit_with_plan(inst, res)
    else:
        assert res.sum_of_costs is None and res.lower_bound >= 720


def test_a_corridor_swap_is_unsolvable_at_once(corridor):
    started = time.monotonic()
    res = mapf_sat.solve(corridor)
    assert time.monotonic() - started < 5
    assert res.status == "unsolvable"
    assert res.reason
    assert res.paths == [] and res.sum_of_costs is None


def test_anytime_gives_a_valid_plan_within_the_timeout(hard):
    started = time.monotonic()
    res = mapf_sat.solve(hard, timeout=1.0, anytime=True)
    assert time.monotonic() - started < 6
    assert res.status in ("limit", "solved")
    v = mapf_sat.validate(hard, res)
    assert v.valid, v.error
    assert v.sum_of_costs == res.sum_of_costs >= res.lower_bound


def test_anytime_without_a_timeout_proves_the_optimum(fixtures):
    inst = load(fixtures, "random-32-32-10.map", "random-32-32-10-random-1.scen", 20)
    res = mapf_sat.solve(inst, anytime=True)
    assert res.status == "solved"
    assert res.sum_of_costs == res.lower_bound == optimum(inst)
    assert mapf_sat.validate(inst, res).valid


def test_an_unreachable_goal_is_unsolvable():
    inst = mapf_sat.Instance(["..@.."], [(0, 0)], [(0, 4)])
    res = mapf_sat.solve(inst)
    assert res.status == "unsolvable"
    assert res.paths == [] and res.lower_bound is None
    assert "(4,0)" in res.reason or "unreachable" in res.reason or res.reason
    with pytest.raises(ValueError):
        res.to_json()


def test_anytime_needs_the_planner():
    inst = mapf_sat.Instance(["..."], [(0, 0)], [(0, 2)])
    with pytest.raises(ValueError):
        mapf_sat.solve(inst, anytime=True, planner=False)


def test_stats(fixtures):
    # Two of these 30 agents need a Delta of 1: one UNSAT and one SAT iteration (the
    # SAT search alone: the planner's plan may reach the bound before the SAT one).
    inst = load(fixtures, "random-32-32-10.map", "random-32-32-10-random-1.scen", 30)
    res = mapf_sat.solve(inst, planner=False)
    s = res.stats
    assert s["solver"] == "embedded" and s["seconds"] >= 0
    assert s["xi0"] == 719 and s["mu0"] == 53 and s["guarantee"] == "sum of costs optimal"
    assert [it["answer"] for it in s["iterations"]] == ["UNSAT", "SAT"]
    assert s["iterations"][-1]["variables"] > 0
    assert s["engine"]["groups"] >= 1
    assert "Result(status=\"solved\"" in repr(res)


@pytest.mark.parametrize("fmt", ["json", "lacam", "eecbs", "tracker"])
def test_write(tmp_path, fixtures, fmt):
    scen = tmp_path / "empty-8-8-random-1.scen"
    scen.write_text((fixtures / "empty-8-8-random-1.scen").read_text())
    (tmp_path / "empty-8-8.map").write_text((fixtures / "empty-8-8.map").read_text())
    inst = mapf_sat.Instance.from_movingai(None, scen, agents=5)
    res = mapf_sat.solve(inst)
    out = tmp_path / f"plan.{fmt}"
    res.write(out, format=fmt)
    text = out.read_text()
    assert text
    if fmt == "json":
        assert text == res.to_json()


def test_solver_processes(fixtures, hard):
    from conftest import has, require

    require("kissat", has("kissat"))
    inst = load(fixtures, "empty-8-8.map", "empty-8-8-random-1.scen", 8)
    res = mapf_sat.solve(inst, solver="kissat")
    assert res.status == "solved" and res.stats["solver"].startswith("kissat")
    assert res.sum_of_costs == optimum(inst)
    res = mapf_sat.solve(inst, solver="kissat -q {}")
    assert res.sum_of_costs == optimum(inst)
    assert_limit_with_plan(hard, mapf_sat.solve(hard, solver="kissat", timeout=1))
