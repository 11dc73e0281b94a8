"""Solve a MAPF instance given as a numpy grid, then check and write the plan.

    pip install ./python numpy
    python python/examples/numpy_grid.py

True cells are obstacles (POGEMA's convention); cells are (row, col) as numpy indexes
them. Exits 0 when the plan is valid.
"""

import sys

import numpy as np

import mapf_sat


def main() -> int:
    grid = np.zeros((6, 9), dtype=bool)  # 6 rows, 9 columns
    grid[2, 1:8] = True  # a wall across row 2 ...
    grid[2, 4] = False  # ... with one gap
    starts = [(0, 0), (0, 8), (5, 4)]
    goals = [(5, 8), (5, 0), (0, 4)]
    instance = mapf_sat.Instance(grid, starts, goals)

    res = mapf_sat.solve(instance)  # optimal sum of costs, embedded solver
    print(res)
    for agent, path in enumerate(res.paths):
        print(f"agent {agent}: {path}")
    bounded = mapf_sat.solve(instance, algorithm="bounded", eps=0.2)
    print(f"bounded eps=0.2: {bounded.sum_of_costs} <= 1.2 * {bounded.lower_bound}")

    verdict = mapf_sat.validate(instance, res.paths)
    print(verdict)
    res.write("numpy-grid-plan.json")  # the same JSON as mapf-drive -o
    return 0 if verdict.valid else 1


if __name__ == "__main__":
    sys.exit(main())
