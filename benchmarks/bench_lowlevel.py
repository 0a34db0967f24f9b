"""Low-level search, learned policy and bi-level planning figures on Mini Minecraft (prints them).

    .venv/bin/python benchmarks/bench_lowlevel.py [--tasks 100] [--budget 1000] [--bilevel 20]

1. BFS throughput: expansions per second on Crafting tasks, with and without hindsight recording.
2. Goal-only low-level search (the hidden goal's literals as one subgoal, BFS within the budget)
   over the reference training tasks, without and with the policy threaded through the tasks:
   solved, nodes expanded, wall time, policy size (keys, trajectories, JSON bytes).
3. Bi-level planning + execution with the ground-truth library, the lifted planner and the
   ground-truth goals: solved, nodes, time in the planner vs. the low-level search.
"""

from __future__ import annotations

import argparse
import time

from ada.steps.bilevel import solve_task
from ada.envs.minecraft import MinecraftSimulator, ground_truth_domain, load_benchmark
from ada.envs.minecraft.paths import has_reference_data, shared_data_root
from ada.lowlevel import Policy, PolicyConfig, as_subgoal, bfs, search_subgoal


def train(benchmark: str, n: int):
    return [t for t in load_benchmark(benchmark) if t.split == "train"][:n]


def throughput(tasks, budget: int) -> None:
    for observe in (False, True):
        expanded = 0
        t0 = time.perf_counter()
        for task in tasks:
            sim = MinecraftSimulator(task.problem)
            run = bfs(sim, sim.initial_state(), as_subgoal(task.hidden_goal), budget, observe=observe)
            expanded += run.result.bfs_expanded
        dt = time.perf_counter() - t0
        print(f"  bfs observe={observe!s:5}: {expanded} expansions in {dt:.2f} s = {expanded / dt:,.0f}/s")
    t0 = time.perf_counter()
    expanded = 0
    for task in tasks:
        sim = MinecraftSimulator(task.problem)
        r, _ = search_subgoal(sim, sim.initial_state(), as_subgoal(task.hidden_goal), budget, Policy.empty(),
                              config=PolicyConfig(use_policy=False))
        expanded += r.bfs_expanded
    dt = time.perf_counter() - t0
    print(f"  search_subgoal (BFS + hindsight recording + lifting): {expanded / dt:,.0f} expansions/s")


def goal_only(benchmark: str, n: int, budget: int) -> None:
    tasks = train(benchmark, n)
    for use in (False, True):
        policy = Policy.empty()
        solved = nodes = 0
        methods: dict[str, int] = {}
        t0 = time.perf_counter()
        for task in tasks:
            sim = MinecraftSimulator(task.problem)
            try:
                goal = as_subgoal(task.hidden_goal)
            except ValueError:
                continue
            r, new = search_subgoal(sim, sim.initial_state(), goal, budget, policy)
            if use:
                policy = new
            solved += r.success
            nodes += r.nodes_expanded
            methods[r.method.value] = methods.get(r.method.value, 0) + 1
        dt = time.perf_counter() - t0
        size = f"keys {len(policy)}, trajectories {policy.n_trajectories}, JSON {len(policy.to_json()):,} B" if use else ""
        print(f"  {benchmark:10} policy={use!s:5}: solved {solved}/{len(tasks)}, nodes {nodes:,}, "
              f"{dt:.1f} s, by {methods} {size}")


def bilevel(benchmark: str, n: int, budget: int) -> None:
    from ada.planning.lifted import LiftedPlanner

    domain = ground_truth_domain()
    planner = LiftedPlanner()
    policy = Policy.empty(c.name for c in domain.vocabulary.constants)
    solved = nodes = steps = 0
    t_plan = t_low = 0.0
    t0 = time.perf_counter()
    tasks = train(benchmark, n)
    for task in tasks:
        sim = MinecraftSimulator(task.problem)
        res, policy = solve_task(task, domain, sim, planner, budget=budget, policy=policy, timeout=120)
        solved += res.success
        nodes += res.nodes_expanded
        steps += len(res.steps)
        t_plan += res.timing("plan")
        t_low += res.timing("lowlevel")
    dt = time.perf_counter() - t0
    print(f"  {benchmark:15}: solved {solved}/{len(tasks)}, {steps} high-level steps, nodes {nodes}, "
          f"total {dt:.1f} s (planner {t_plan:.1f} s, low-level {t_low:.2f} s), policy keys {len(policy)}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tasks", type=int, default=100)
    ap.add_argument("--budget", type=int, default=1000)
    ap.add_argument("--bilevel", type=int, default=20)
    args = ap.parse_args()
    if not has_reference_data():
        print(f"shared data not found at {shared_data_root()}")
        return
    print("BFS throughput (10 Crafting tasks, goal-only):")
    throughput(train("crafting", 10), args.budget)
    print(f"Goal-only low-level search, budget {args.budget}:")
    for b in ("mining", "crafting"):
        goal_only(b, args.tasks, args.budget)
    print("Bi-level, ground-truth library and goals, lifted planner:")
    for b in ("mining", "crafting", "crafting-exists", "compositional"):
        bilevel(b, args.bilevel, args.budget)


if __name__ == "__main__":
    main()
