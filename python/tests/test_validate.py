"""validate accepts solved plans and rejects broken ones; encode's DIMACS is exact."""

import re

import pytest

import mapf_sat


@pytest.fixture
def solved(fixtures):
    inst = mapf_sat.Instance.from_movingai(fixtures / "empty-8-8.map", fixtures / "empty-8-8-random-1.scen", agents=10)
    return inst, mapf_sat.solve(inst)


def test_accepts_solved_plans(solved):
    inst, res = solved
    v = mapf_sat.validate(inst, res.paths)
    assert v.valid and bool(v) and v.error is None
    assert (v.sum_of_costs, v.makespan) == (res.sum_of_costs, res.makespan)
    assert mapf_sat.validate(inst, res).valid
    # Waiting at the goal afterwards changes nothing.
    padded = [p + [p[-1]] * 3 for p in res.paths]
    assert mapf_sat.validate(inst, padded).sum_of_costs == res.sum_of_costs


def broken(paths, agent, fix):
    paths = [list(p) for p in paths]
    paths[agent] = fix(paths[agent])
    return paths


def test_rejects_broken_plans(solved):
    inst, res = solved
    p = res.paths
    cases = {
        "jump": broken(p, 0, lambda q: [q[0]] + q[2:]),
        "wrong goal": broken(p, 1, lambda q: q[:-1]),
        "wrong start": broken(p, 2, lambda q: q[1:]),
        "too few agents": p[:-1],
        "outside": broken(p, 0, lambda q: q[:1] + [(-1, q[0][1])] + q[1:]),
        "collision": broken(p, 1, lambda q: [p[0][0]] + q),
    }
    for name, paths in cases.items():
        v = mapf_sat.validate(inst, paths)
        assert not v.valid and not v and v.error, name
        assert v.sum_of_costs is None
        assert "valid=False" in repr(v)
    assert "outside the map" in mapf_sat.validate(inst, cases["outside"]).error


def test_obstacles_and_swaps():
    inst = mapf_sat.Instance(["...", ".@."], [(0, 0), (0, 1)], [(0, 1), (0, 0)])
    assert "blocked" in mapf_sat.validate(inst, [[(0, 0), (1, 1), (0, 1)], [(0, 1), (0, 0)]]).error
    swap = [[(0, 0), (0, 1)], [(0, 1), (0, 0)]]
    assert not mapf_sat.validate(inst, swap).valid
    # Following is allowed by the standard model, not by pebble.
    inst = mapf_sat.Instance(["...."], [(0, 1), (0, 0)], [(0, 2), (0, 1)])
    follow = [[(0, 1), (0, 2)], [(0, 0), (0, 1)]]
    assert mapf_sat.validate(inst, follow).valid
    assert not mapf_sat.validate(inst, follow, model="pebble").valid


def header_counts(text):
    (p,) = [line for line in text.splitlines() if line.startswith("p ")]
    _, kind, variables, clauses = p.split()
    assert kind == "cnf"
    return int(variables), int(clauses)


@pytest.mark.parametrize(
    "kwargs",
    [{}, {"delta": 2}, {"algorithm": "bounded", "eps": 0.2, "delta": 1}, {"algorithm": "unbounded", "delta": 1},
     {"algorithm": "makespan", "delta": 1}, {"model": "pebble", "delta": 1}],
)
def test_encode_header_matches_its_clauses(solved, kwargs):
    inst, _ = solved
    text = mapf_sat.encode(inst, **kwargs)
    variables, clauses = header_counts(text)
    body = [line for line in text.splitlines() if line and not line.startswith(("c", "p"))]
    assert len(body) == clauses
    used = set()
    for line in body:
        lits = [int(x) for x in line.split()]
        assert lits[-1] == 0
        used.update(abs(x) for x in lits[:-1])
    assert used == set(range(1, variables + 1))
    assert re.search(r"^c .*mapf_sat\.encode", text, re.M)


def test_encode_grows_with_delta(fixtures):
    # The formula grows with Delta.
    inst = mapf_sat.Instance.from_movingai(fixtures / "pillar-4-3.map", fixtures / "pillar-4-3.scen")
    sizes = [header_counts(mapf_sat.encode(inst, delta=d)) for d in range(3)]
    assert sizes == sorted(sizes)
