"""Mini Minecraft simulator and benchmark figures (prints them; no thresholds).

    .venv/bin/python benchmarks/bench_minecraft_simulator.py

Figures: loading the reference datasets, one breadth-first expansion (actions + step + Φ) per
second on a Compositional task, the rule solver over every reference task.
"""

from __future__ import annotations

import time
from collections import deque

from ada.envs.minecraft import MinecraftSimulator, execute_reference_plan, generate_benchmark, load_benchmark, solve_with_rules
from ada.envs.minecraft.paths import has_reference_data


def bfs_expansions(sim: MinecraftSimulator, budget: int) -> tuple[int, int, float]:
    start = time.perf_counter()
    s0 = sim.initial_state()
    seen = {s0}
    queue = deque([s0])
    expanded = generated = 0
    while queue and expanded < budget:
        s = queue.popleft()
        expanded += 1
        sim.abstract(s)
        for a in sim.actions(s):
            out = sim.step(s, a)
            generated += 1
            if out.state not in seen:
                seen.add(out.state)
                queue.append(out.state)
    return expanded, generated, time.perf_counter() - start


def main() -> None:
    source = "reference" if has_reference_data() else "generated"
    print(f"source: {source}")
    all_tasks = []
    for name in ("mining", "crafting", "crafting-exists", "compositional"):
        t = time.perf_counter()
        tasks = load_benchmark(name, source=source)
        print(f"load {name:16s} {len(tasks):4d} tasks  {time.perf_counter() - t:6.3f} s")
        all_tasks.extend(tasks)
    task = next(t for t in all_tasks if t.benchmark == "compositional")
    sim = MinecraftSimulator(task.problem)
    exp, gen, dt = bfs_expansions(sim, 1000)
    print(f"BFS on {task.benchmark}/{task.id}: {exp} expansions, {gen} successors in {dt:.3f} s "
          f"({exp / dt:,.0f} expansions/s, {gen / dt:,.0f} steps/s, {gen / exp:.1f} actions per state)")
    t = time.perf_counter()
    lengths = []
    for task in all_tasks:
        plan = solve_with_rules(task)
        lengths.append(len(plan))
    dt = time.perf_counter() - t
    print(f"solve_with_rules on {len(all_tasks)} tasks: {dt:.3f} s ({1000 * dt / len(all_tasks):.2f} ms/task, "
          f"plan length mean {sum(lengths) / len(lengths):.1f}, max {max(lengths)})")
    t = time.perf_counter()
    ok = sum(execute_reference_plan(MinecraftSimulator(tk.problem), solve_with_rules(tk)).goal_reached
             for tk in all_tasks)
    print(f"plans reaching the hidden goal: {ok}/{len(all_tasks)} ({time.perf_counter() - t:.3f} s incl. re-solving)")
    t = time.perf_counter()
    generate_benchmark("compositional", seed=0)
    print(f"generate compositional (110 tasks): {time.perf_counter() - t:.3f} s")


if __name__ == "__main__":
    main()
