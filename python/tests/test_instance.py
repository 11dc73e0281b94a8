"""Instance: (row, col) cells on non-square grids; string, numpy and list grids agree."""

import pytest

import mapf_sat

GRID = [
    ".....",
    ".@@..",
]  # 2 rows, 5 columns


def test_row_col_on_a_non_square_grid():
    inst = mapf_sat.Instance(GRID, starts=[(0, 0), (1, 4)], goals=[(1, 0), (0, 4)])
    assert (inst.height, inst.width, inst.num_agents) == (2, 5, 2)
    assert inst.starts == [(0, 0), (1, 4)] and inst.goals == [(1, 0), (0, 4)]
    assert inst.grid == [".....", ".@@.."]
    res = mapf_sat.solve(inst)
    assert res.status == "solved" and res.sum_of_costs == 2
    assert res.paths == [[(0, 0), (1, 0)], [(1, 4), (0, 4)]]
    # (1, 1) is an obstacle, (0, 1) is not: rows first.
    with pytest.raises(mapf_sat.InputError, match=r"starts\[0\] = \(1, 1\) is an obstacle"):
        mapf_sat.Instance(GRID, [(1, 1)], [(0, 0)])
    mapf_sat.Instance(GRID, [(0, 1)], [(0, 0)])
    with pytest.raises(mapf_sat.InputError, match="outside the grid of 2 rows and 5 columns"):
        mapf_sat.Instance(GRID, [(0, 0)], [(4, 1)])


def test_movingai_x_is_col_and_y_is_row(fixtures):
    # pillar-4-3: width 4, height 3; its scen's agent 1 goes from x=0,y=2 to x=3,y=2.
    inst = mapf_sat.Instance.from_movingai(fixtures / "pillar-4-3.map", fixtures / "pillar-4-3.scen")
    assert (inst.height, inst.width) == (3, 4)
    assert inst.starts == [(0, 0), (2, 0)] and inst.goals == [(0, 3), (2, 3)]
    assert inst.grid[1] == ".@.."
    inst1 = mapf_sat.Instance.from_movingai(str(fixtures / "pillar-4-3.map"), str(fixtures / "pillar-4-3.scen"), agents=1)
    assert inst1.num_agents == 1
    # The map the scen names, found beside it.
    assert mapf_sat.Instance.from_movingai(None, fixtures / "pillar-4-3.scen").grid == inst.grid


def test_string_numpy_and_list_grids_agree():
    np = pytest.importorskip("numpy")
    rows = ["..........", ".@@@@@@...", "...T.W....", "..........", "OOOOOOOO.."]
    obstacles = np.array([[ch not in ".GS" for ch in r] for r in rows])
    assert obstacles.shape == (5, 10)
    starts, goals = [(0, 0), (3, 9), (2, 0)], [(4, 9), (0, 0), (2, 9)]
    by_str = mapf_sat.Instance(rows, starts, goals)
    by_numpy = mapf_sat.Instance(obstacles, np.array(starts), np.array(goals))
    by_list = mapf_sat.Instance(obstacles.tolist(), starts, goals)
    by_ints = mapf_sat.Instance(obstacles.astype(np.int8), starts, goals)
    by_float = mapf_sat.Instance(obstacles.astype(np.float32), [tuple(s) for s in np.array(starts)], goals)
    results = []
    for inst in (by_str, by_numpy, by_list, by_ints, by_float):
        assert inst.grid == by_str.grid and inst.starts == starts and inst.goals == goals
        res = mapf_sat.solve(inst)
        results.append((res.sum_of_costs, res.paths))
    assert all(r == results[0] for r in results)
    with pytest.raises(mapf_sat.InputError, match="2-D"):
        mapf_sat.Instance(np.zeros(5, dtype=bool), [(0, 0)], [(0, 1)])



def test_a_grid_too_large_is_refused_before_its_cells_are_read():
    np = pytest.importorskip("numpy")
    import time

    # A 1 x 3e8 array as a broadcast view: 300 million cells, a few bytes of memory.
    huge = np.broadcast_to(np.zeros(1, dtype=bool), (1, 300_000_000))
    t0 = time.monotonic()
    with pytest.raises(mapf_sat.InputError, match="at most 65536 per side"):
        mapf_sat.Instance(huge, [(0, 0)], [(0, 1)])
    assert time.monotonic() - t0 < 1.0
    with pytest.raises(mapf_sat.InputError, match="more than 65536 cells"):
        mapf_sat.Instance(["." * 70_000], [(0, 0)], [(0, 1)])
    with pytest.raises(mapf_sat.InputError, match="more than 65536 cells"):
        mapf_sat.Instance([[False] * 70_000], [(0, 0)], [(0, 1)])


def test_a_non_contiguous_array_reads_as_its_values():
    np = pytest.importorskip("numpy")
    grid = np.zeros((4, 6), dtype=bool)
    grid[1, 2] = True
    view = grid.T.T[:, ::1]  # a view, as a slice or a transpose gives
    assert mapf_sat.Instance(view, [(0, 0)], [(3, 5)]).grid == mapf_sat.Instance(grid, [(0, 0)], [(3, 5)]).grid
    transposed = np.ascontiguousarray(grid.T).T  # Fortran order
    assert mapf_sat.Instance(transposed, [(0, 0)], [(3, 5)]).grid == mapf_sat.Instance(grid, [(0, 0)], [(3, 5)]).grid

def test_repr():
    inst = mapf_sat.Instance(GRID, [(0, 0)], [(1, 0)])
    assert repr(inst) == "Instance(height=2, width=5, num_agents=1)"
