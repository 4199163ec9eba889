"""How the benchmark runs: one task in whatever process, every task on local processes or Ray.

Each task is a pure function of its arguments, so the table is the same on every executor (but
the measured compute-time columns). Workers import this installed package — no path set-up.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor

import pandas as pd

from fuzzy_envs.evaluation import Trajectory, evaluate
from fuzzybench.benchmark.conditions import Task
from fuzzybench.policies import available_policies

EXECUTORS = ("local", "ray")


def run_task(task: Task) -> tuple[pd.DataFrame, Trajectory | None]:
    """Evaluate one task (in whatever process the executor chose); returns rows + seed-0 trajectory."""
    factory = available_policies()[task.policy].factory
    trajs: list[Trajectory] = []
    df = evaluate(factory, task.env_id, task.seeds, policy_name=task.policy, trajectories=trajs, **task.env_kwargs)
    df.insert(1, "condition", task.condition)
    return df, (trajs[0] if trajs else None)


def _execute_ray(tasks: list[Task], workers: int) -> list[tuple[pd.DataFrame, Trajectory | None]]:
    try:
        import ray
    except ImportError as exc:
        raise ImportError("the ray executor needs the optional extra: pip install -e '.[ray]'") from exc
    started = not ray.is_initialized()
    if started:  # a local instance on loopback only
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, _node_ip_address="127.0.0.1")
    try:
        remote = ray.remote(run_task)
        return ray.get([remote.remote(t) for t in tasks])
    finally:
        if started:
            ray.shutdown()


def execute(tasks: list[Task], executor: str, workers: int) -> list[tuple[pd.DataFrame, Trajectory | None]]:
    """Run tasks locally (processes) or on Ray; results in task order either way."""
    if executor not in EXECUTORS:
        raise ValueError(f"unknown executor {executor!r}; allowed: {', '.join(EXECUTORS)}")
    if executor == "ray":
        return _execute_ray(tasks, workers)
    if workers <= 1:
        return [run_task(t) for t in tasks]
    # the long tasks first (the digger's 1 ms physics; many seeds), so no worker idles at the end
    # behind one long task; the results are returned in task order all the same
    def cost(i: int) -> tuple[bool, int]:
        return not tasks[i].env_id.startswith("WireDigger"), -len(tasks[i].seeds)

    order = sorted(range(len(tasks)), key=cost)
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {i: pool.submit(run_task, tasks[i]) for i in order}
        return [futures[i].result() for i in range(len(tasks))]
