"""Every error path: InputError (ValueError) with file:line, OSError naming the path,
ValueError for unknown keyword values, SolverError (RuntimeError) for a failing solver."""

import errno

import pytest

import mapf_sat

GRID = ["....", "...."]


def test_exception_classes():
    assert issubclass(mapf_sat.InputError, ValueError)
    assert issubclass(mapf_sat.SolverError, RuntimeError)
    assert mapf_sat.InputError.__module__ == "mapf_sat"


@pytest.mark.parametrize(
    "map_,scen,where",
    [
        ("bad/ragged-row.map", "bad/two-agents.scen", "ragged-row.map:6: map row has"),
        ("bad/bad-cell.map", "bad/two-agents.scen", "bad-cell.map:"),
        ("bad/missing-rows.map", "bad/two-agents.scen", "missing-rows.map:"),
        ("bad/base.map", "bad/start-blocked.scen", "start-blocked.scen:3: start (1,1) is a blocked cell"),
        ("bad/base.map", "bad/duplicate-goal.scen", "duplicate-goal.scen:3: goal"),
        ("bad/base.map", "bad/eight-fields.scen", "eight-fields.scen:2: expected 9 tab-separated fields"),
        ("bad/base.map", "bad/no-version.scen", "no-version.scen:1:"),
        ("bad/base.map", "bad/goal-outside.scen", "goal-outside.scen:"),
        (None, "bad/map-not-found.scen", "map-not-found.scen:2: map"),
    ],
)
def test_bad_files_name_file_and_line(fixtures, map_, scen, where):
    with pytest.raises(mapf_sat.InputError) as e:
        mapf_sat.Instance.from_movingai(map_ and fixtures / map_, fixtures / scen)
    assert where in str(e.value)
    assert isinstance(e.value, ValueError)


def test_too_many_agents(fixtures):
    with pytest.raises(mapf_sat.InputError, match="agents=5 asks for more agents than the 2"):
        mapf_sat.Instance.from_movingai(fixtures / "pillar-4-3.map", fixtures / "pillar-4-3.scen", agents=5)


@pytest.mark.parametrize("which", ["map", "scen"])
def test_a_missing_file_is_an_oserror_naming_it(fixtures, tmp_path, which):
    missing = tmp_path / f"missing.{which}"
    paths = {"map": fixtures / "pillar-4-3.map", "scen": fixtures / "pillar-4-3.scen", which: missing}
    with pytest.raises(FileNotFoundError) as e:
        mapf_sat.Instance.from_movingai(paths["map"], paths["scen"])
    assert e.value.errno == errno.ENOENT
    assert e.value.filename == str(missing)
    assert str(missing) in str(e.value)


@pytest.mark.parametrize(
    "grid,starts,goals,message",
    [
        (["....", "..."], [(0, 0)], [(0, 1)], "grid row 1 has 3 cells, but row 0 has 4"),
        ([], [(0, 0)], [(0, 1)], "grid has no rows"),
        ([""], [(0, 0)], [(0, 1)], "grid row 0 is empty"),
        ("....", [(0, 0)], [(0, 1)], "found a str"),
        (42, [(0, 0)], [(0, 1)], "expected a list of row strings"),
        ([[False, "x"]], [(0, 0)], [(0, 1)], r"grid\[0\]\[1\]: expected a bool"),
        (GRID, [(0, 0), (1, 1)], [(0, 1)], "2 starts but 1 goals"),
        (GRID, [], [], "no agents"),
        (GRID, [(0, 0)], [(2, 0)], r"goals\[0\] = \(2, 0\) is outside the grid"),
        (GRID, [(-1, 0)], [(1, 0)], r"starts\[0\] = \(-1, 0\) is outside"),
        (["..@."], [(0, 0)], [(0, 2)], r"goals\[0\] = \(0, 2\) is an obstacle"),
        (GRID, [(0, 0), (0, 0)], [(0, 1), (0, 2)], r"starts\[1\] = \(0, 0\) is also starts\[0\]"),
        (GRID, [(0, 0), (0, 3)], [(1, 1), (1, 1)], r"goals\[1\] = \(1, 1\) is also goals\[0\]"),
        (GRID, [(0, 0, 0)], [(0, 1)], r"starts\[0\]: expected a \(row, col\) pair"),
        (GRID, ["ab"], [(0, 1)], r"starts\[0\]: expected a \(row, col\) pair"),
        (GRID, 5, [(0, 1)], "starts: expected a sequence"),
    ],
)
def test_bad_grids_starts_and_goals(grid, starts, goals, message):
    with pytest.raises(mapf_sat.InputError, match=message):
        mapf_sat.Instance(grid, starts, goals)


@pytest.fixture
def inst():
    return mapf_sat.Instance(GRID, [(0, 0)], [(1, 3)])


@pytest.mark.parametrize(
    "call,message",
    [
        (lambda i: mapf_sat.solve(i, algorithm="fastest"), 'algorithm="fastest": expected one of "optimal"'),
        (lambda i: mapf_sat.solve(i, model="chess"), 'model="chess": expected one of "standard", "pebble"'),
        (lambda i: mapf_sat.solve(i, eps=0.1), 'eps applies to algorithm="bounded"'),
        (lambda i: mapf_sat.solve(i, algorithm="bounded", eps=-1.0), "eps=-1"),
        (lambda i: mapf_sat.solve(i, timeout=0), "timeout=0"),
        (lambda i: mapf_sat.solve(i, timeout=float("nan")), "timeout=NaN"),
        (lambda i: mapf_sat.encode(i, algorithm="x"), 'algorithm="x"'),
        (lambda i: mapf_sat.encode(i, model="x"), 'model="x"'),
        (lambda i: mapf_sat.validate(i, [[(0, 0)]], model="x"), 'model="x"'),
        (lambda i: mapf_sat.solve(i).write("/tmp/never-written.json", format="yaml"), 'format="yaml"'),
    ],
)
def test_unknown_keyword_values_are_valueerrors(inst, call, message):
    with pytest.raises(ValueError, match=message):
        call(inst)


def test_validate_needs_pairs(inst):
    with pytest.raises(mapf_sat.InputError, match=r"paths\[0\]\[1\]: expected a \(row, col\) pair"):
        mapf_sat.validate(inst, [[(0, 0), 7]])
    with pytest.raises(mapf_sat.InputError, match="paths: expected"):
        mapf_sat.validate(inst, 3)


def test_a_tracker_file_needs_a_scen_name(inst, tmp_path):
    with pytest.raises(mapf_sat.InputError):
        mapf_sat.solve(inst).write(tmp_path / "x.csv", format="tracker")
    assert not (tmp_path / "x.csv").exists()


def test_write_to_a_missing_folder_is_an_oserror(inst, tmp_path):
    with pytest.raises(OSError):
        mapf_sat.solve(inst).write(tmp_path / "no" / "such" / "plan.json")


def test_a_missing_solver_is_a_solvererror(inst):
    with pytest.raises(mapf_sat.SolverError, match="no-such-solver"):
        mapf_sat.solve(inst, solver="no-such-solver-xyz {}")


def test_a_failing_solver_is_a_solvererror(inst, fixtures):
    # One agent: the constructive planner's plan meets the lower bound, so no formula is
    # solved and the solver never runs.
    assert mapf_sat.solve(inst, solver="false {}").status == "solved"
    # These 30 agents need a formula (two of them a Delta of 1).
    inst = mapf_sat.Instance.from_movingai(
        fixtures / "random-32-32-10.map", fixtures / "random-32-32-10-random-1.scen", agents=30
    )
    # `false` exits 1 and prints no status line: a failure, never UNSAT.
    with pytest.raises(mapf_sat.SolverError, match="exit code 1"):
        mapf_sat.solve(inst, solver="false {}")
    # A solver that prints garbage.
    with pytest.raises(mapf_sat.SolverError, match="no status line"):
        mapf_sat.solve(inst, solver="echo garbage")


def test_encode_of_an_unsolvable_instance():
    with pytest.raises(ValueError, match="no plan exists"):
        mapf_sat.encode(mapf_sat.Instance([".@."], [(0, 0)], [(0, 2)]))


@pytest.mark.parametrize("timeout", [1e20, 2**70, float("inf"), 1e-12, -1.0])
def test_an_out_of_range_timeout_is_a_valueerror_not_a_panic(inst, timeout):
    with pytest.raises(ValueError, match="timeout=.*expected a number of seconds from 1e-9 to 1e9"):
        mapf_sat.solve(inst, timeout=timeout)


def test_a_huge_eps_is_said_in_a_few_digits(inst):
    with pytest.raises(ValueError) as e:
        mapf_sat.solve(inst, algorithm="bounded", eps=1e300)
    assert "eps=1e300" in str(e.value) and len(str(e.value)) < 100, str(e.value)


def test_write_to_a_missing_folder_names_the_path_and_its_errno(inst, tmp_path):
    target = tmp_path / "no" / "such" / "plan.json"
    with pytest.raises(FileNotFoundError) as e:
        mapf_sat.solve(inst).write(target)
    assert e.value.errno == errno.ENOENT
    assert e.value.filename == str(target)
    assert ".mapf-sat-" not in str(e.value)


def test_write_to_a_directory_is_an_isadirectoryerror(inst, tmp_path):
    with pytest.raises(IsADirectoryError) as e:
        mapf_sat.solve(inst).write(tmp_path)
    assert e.value.filename == str(tmp_path)


def test_a_timeout_is_named_by_its_keyword(hard):
    res = mapf_sat.solve(hard, timeout=0.5)
    assert res.status == "limit"
    assert res.reason == "time limit reached (timeout=0.5 s)", res.reason
    res = mapf_sat.solve(hard, max_delta=0, planner=False)
    assert "max_delta=" in res.reason and "--" not in res.reason, res.reason
