"""Run independent tasks on Ray: an embedded local instance by default, a cluster by address.

    from agents.parallel import run_tasks

    results = run_tasks(mymodule.work, [{"seed": 0}, {"seed": 1}], labels=["seed0", "seed1"])
    for r in results:
        print(r.label, r.status, r.wall_time_s, r.value, r.error)

``fn`` must be importable on the workers (a module-level function of an installed package:
Ray pickles it by reference), and its kwargs and return value picklable. Ray is imported
only when ``run_tasks`` is called.
"""

from __future__ import annotations

import os
import socket
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

STATUSES = ("ok", "failed", "interrupted")


@dataclass
class TaskResult:
    """The outcome of one task.

    status: 'ok' (``value`` is what ``fn`` returned), 'failed' (``fn`` raised, or its worker
    died; ``error`` holds the traceback) or 'interrupted' (KeyboardInterrupt in the task, or
    cancelled before it started). When the exception that ended ``fn`` carries an attribute
    ``task_result``, that is the ``value`` (e.g. the run folder of an interrupted training run).
    ``wall_time_s`` is the time the task ran on its worker (None if it never started).
    """

    label: str
    status: str
    value: Any = None
    error: str | None = None
    wall_time_s: float | None = None
    node: str | None = None
    pid: int | None = None

    def to_dict(self) -> dict:
        return asdict(self)


def _call(fn: Callable, kwargs: dict, label: str) -> TaskResult:
    """Runs on the worker: ``fn(**kwargs)`` with its wall time, and its exception caught as text."""
    t0 = time.time()
    where = {"node": socket.gethostname(), "pid": os.getpid()}
    try:
        value = fn(**kwargs)
    except KeyboardInterrupt as err:
        return TaskResult(label, "interrupted", getattr(err, "task_result", None), traceback.format_exc(),
                          time.time() - t0, **where)
    except Exception as err:
        return TaskResult(label, "failed", getattr(err, "task_result", None), traceback.format_exc(),
                          time.time() - t0, **where)
    return TaskResult(label, "ok", value, None, time.time() - t0, **where)


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def init_local(num_cpus: int, **kwargs) -> None:
    """Start an embedded local Ray instance whose workers run at normal priority.

    Ray starts its workers with niceness 15 by default (``RAY_worker_niceness``), so on a
    machine shared with anything else a training task gets a fraction of a core; this sets
    it to 0 for the embedded instance (a cluster keeps its own setting).
    """
    import ray

    os.environ.setdefault("RAY_worker_niceness", "0")
    ray.init(address="local", num_cpus=num_cpus, include_dashboard=False, **kwargs)


def run_tasks(fn: Callable, kwargs_list: Sequence[dict], *, address: str | None = None, num_cpus: float = 1,
              labels: Sequence[str] | None = None, runtime_env: dict | None = None, grace_s: float = 120.0,
              verbose: bool = True) -> list[TaskResult]:
    """Run ``fn(**kwargs)`` for every kwargs of ``kwargs_list`` as Ray tasks; results in that order.

    address: None starts an embedded local Ray instance with ``os.cpu_count()`` CPUs (shut down
        at the end); an address (``HEAD:6379``, or ``auto`` for the cluster of ``ray start`` on
        this machine) connects to an existing cluster. If Ray is already initialized in this
        process, that instance is used and left running.
    num_cpus: CPUs reserved per task (Ray runs as many tasks at once as the CPUs allow; it also
        sets OMP_NUM_THREADS to this in the task).
    labels: one name per task for the log and the results (default ``task0``, ``task1``, ...).
    runtime_env: passed to ``ray.init`` (e.g. ``{"working_dir": "."}`` on a cluster whose nodes
        lack the code).
    grace_s: after Ctrl-C, how long each running task has to stop after its KeyboardInterrupt.

    A task that raises is reported as 'failed' and does not stop the others. On Ctrl-C in the
    driver, every task gets a KeyboardInterrupt (``ray.cancel(force=False)``; tasks not yet
    started are cancelled), the driver waits up to ``grace_s`` for them to finish (e.g. to save
    their model), force-kills what is left (a second Ctrl-C does that at once) and returns;
    the caller sees status 'interrupted'.
    """
    kwargs_list = list(kwargs_list)
    labels = [f"task{i}" for i in range(len(kwargs_list))] if labels is None else list(labels)
    if len(labels) != len(kwargs_list):
        raise ValueError(f"labels has {len(labels)} entries for {len(kwargs_list)} tasks")
    if not kwargs_list:
        return []
    import ray

    own = not ray.is_initialized()
    if own:
        if address is None:
            init_local(os.cpu_count() or 1, log_to_driver=True, runtime_env=runtime_env)
        else:
            ray.init(address=address, log_to_driver=True, runtime_env=runtime_env)
    try:
        remote = ray.remote(_call)
        refs = [remote.options(num_cpus=num_cpus, max_retries=0, name=label).remote(fn, kw, label)
                for kw, label in zip(kwargs_list, labels)]
        index = {ref: i for i, ref in enumerate(refs)}
        results: list[TaskResult | None] = [None] * len(refs)
        submitted = time.time()

        def collect(ref) -> None:
            i = index[ref]
            try:
                results[i] = ray.get(ref)
            except ray.exceptions.TaskCancelledError:
                results[i] = TaskResult(labels[i], "interrupted", error="cancelled before it started")
            except ray.exceptions.RayError as err:  # the worker died, or the task could not run
                results[i] = TaskResult(labels[i], "failed", error=f"{type(err).__name__}: {err}",
                                        wall_time_s=time.time() - submitted)
            if verbose:
                r = results[i]
                wall = "" if r.wall_time_s is None else f" in {r.wall_time_s:.1f} s"
                _log(f"[{r.label}] {r.status}{wall}" + (f": {r.error.strip().splitlines()[-1]}" if r.error else ""))

        pending = list(refs)
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    collect(ref)
        except KeyboardInterrupt:
            _log(f"\ninterrupted: stopping {len(pending)} tasks (KeyboardInterrupt in each; Ctrl-C again to kill)")
            for ref in pending:
                ray.cancel(ref, force=False)
            try:
                deadline = time.time() + grace_s
                while pending and time.time() < deadline:
                    done, pending = ray.wait(pending, num_returns=1, timeout=max(0.0, deadline - time.time()))
                    for ref in done:
                        collect(ref)
            except KeyboardInterrupt:
                pass
            for ref in pending:
                ray.cancel(ref, force=True)
                i = index[ref]
                results[i] = TaskResult(labels[i], "interrupted", error="killed: did not stop after Ctrl-C")
        return results  # type: ignore[return-value]
    finally:
        if own:
            ray.shutdown()
