"""Solve a POGEMA grid with mapf_sat and replay the plan as actions in the environment.

    pip install ./python pogema
    python python/examples/pogema_replay.py [--agents 8] [--size 12] [--seed 3]

The obstacles, the agents' positions and their targets come from a `pogema`
environment; the plan is optimal in sum of costs. POGEMA moves agents one after
another ("priority" collisions), so an agent may not enter a cell that another leaves
in the same step: the pebble model forbids exactly that, and every step of the plan
is carried out as planned. Exits 0 when every agent reached its target.
"""

import argparse
import sys

import mapf_sat
from pogema import GridConfig, pogema_v0


def plan_actions(paths, moves, makespan):
    """Returns one action list per time step: the index in `moves` of each agent's step."""
    index = {tuple(m): i for i, m in enumerate(moves)}
    actions = []
    for t in range(makespan):
        step = []
        for path in paths:
            (r0, c0), (r1, c1) = path[min(t, len(path) - 1)], path[min(t + 1, len(path) - 1)]
            step.append(index[(r1 - r0, c1 - c0)])
        actions.append(step)
    return actions


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, default=8)
    parser.add_argument("--size", type=int, default=12)
    parser.add_argument("--density", type=float, default=0.3)
    parser.add_argument("--seed", type=int, default=3)
    args = parser.parse_args()

    config = GridConfig(num_agents=args.agents, size=args.size, density=args.density, seed=args.seed,
                        max_episode_steps=256, obs_radius=3, on_target="finish")
    env = pogema_v0(grid_config=config)
    env.reset()
    # POGEMA's (x, y) are (row, col) of its obstacle array: mapf_sat's convention.
    obstacles = env.grid.get_obstacles(ignore_borders=True)  # numpy, 1 = obstacle
    starts = [tuple(p) for p in env.grid.get_agents_xy(ignore_borders=True)]
    goals = [tuple(p) for p in env.grid.get_targets_xy(ignore_borders=True)]
    instance = mapf_sat.Instance(obstacles, starts, goals)

    res = mapf_sat.solve(instance, model="pebble", timeout=60)
    print(f"{instance}: {res.status}, sum of costs {res.sum_of_costs}, makespan {res.makespan}, "
          f"lower bound {res.lower_bound}")
    if res.status != "solved":
        return 1
    assert mapf_sat.validate(instance, res.paths, model="pebble").valid

    for step in plan_actions(res.paths, env.grid_config.MOVES, res.makespan):
        env.step(step)
    arrived = [tuple(p) == g for p, g in zip(env.grid.get_agents_xy(ignore_borders=True), goals)]
    print(f"{sum(arrived)} of {len(arrived)} agents at their targets after {res.makespan} steps")
    return 0 if all(arrived) else 1


if __name__ == "__main__":
    sys.exit(main())
