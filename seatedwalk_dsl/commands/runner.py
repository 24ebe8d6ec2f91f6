"""Where the tasks of a study run (`sw experiments --randomize`): worker processes of this
machine (`LocalPool`), or Ray tasks on a Ray instance started for them or on a running
cluster (`RayTasks`, `--ray`).

A runner is used as `with runner: runner.run(task, calls, done)`: `done(key, result)` is
called for each `(key, arguments)` of `calls` as `task(*arguments)` finishes, in the order
they finish; a bounded number of them are submitted ahead of those running, so a long
study holds few in memory. Leaving the `with` drops what has not started. `task` is a
module-level function (a worker imports it by name), its arguments and result plain data.
"""

from __future__ import annotations

import itertools
import logging
import re

from ..usage import UsageError

LOCAL_AHEAD = 4  # per worker process: the tasks submitted to a local pool at a time
RAY_AHEAD = 1000  # at least: the tasks submitted to Ray at a time (4 per CPU if more)


class LocalPool:
    """The tasks in `jobs` worker processes of this machine, each started afresh (spawn:
    a process that has loaded MuJoCo, or started threads, is not to be forked)."""

    def __init__(self, jobs: int):
        self.jobs, self.pool = jobs, None
        self.where = f"in {jobs} worker process{'es' if jobs != 1 else ''}"

    def __enter__(self) -> "LocalPool":
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        self.pool = ProcessPoolExecutor(self.jobs, initializer=_worker_starts,
                                        mp_context=multiprocessing.get_context("spawn"))
        return self

    def __exit__(self, *exc) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)

    def run(self, task, calls, done) -> None:
        from concurrent.futures import FIRST_COMPLETED, wait
        from concurrent.futures.process import BrokenProcessPool

        running: dict = {}
        calls = iter(calls)
        while True:
            for key, args in itertools.islice(calls, LOCAL_AHEAD * self.jobs - len(running)):
                running[self.pool.submit(task, *args)] = key
            if not running:
                return
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in finished:
                try:
                    result = future.result()
                except BrokenProcessPool:
                    many = "s" if len(running) != 1 else ""
                    raise UsageError("a worker process died (killed, or out of memory?) with "
                                     f"{len(running)} task{many} under way") from None
                done(running.pop(future), result)


def _worker_starts() -> None:
    """A worker leaves Ctrl-C to the command (it gets it too, as one of its group): an idle
    one ignores it; in a run, the run's session stops the run. A worker whose command is
    gone, however it went, goes too (Linux: the kernel kills it), rather than idling on."""
    import ctypes
    import os
    import signal
    import sys

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL))
    if os.getppid() == 1:  # the command went before the line above
        os._exit(1)


class RayTasks:
    """The tasks as Ray tasks, one CPU each: on a Ray instance started for them (`address`
    None; `jobs` CPUs) or on the running cluster at `address` (`auto`, HOST:PORT,
    ray://HOST:PORT), whose every node has this package installed with `[sim,ray]`. An
    argument that several tasks share (a program) is sent to the cluster once."""

    def __init__(self, address: str | None, jobs: int):
        try:
            import ray
        except ImportError:
            raise UsageError("--ray needs Ray: pip install 'seatedwalk_dsl[ray]'") from None
        self.ray, self.address, self.jobs = ray, address, jobs
        self.where = (f"as Ray tasks on the cluster at {address}" if address else
                      f"as Ray tasks on a local Ray instance ({jobs} CPUs)")

    def __enter__(self) -> "RayTasks":
        _reachable(self.address)
        quiet = dict(log_to_driver=False, logging_level=logging.WARNING)
        try:
            if self.address:
                self.ray.init(address=self.address, **quiet)
            else:
                self.ray.init(address="local", num_cpus=self.jobs, include_dashboard=False,
                              **quiet)  # "local": a new instance, whatever RAY_ADDRESS says
        except (ConnectionError, ValueError, RuntimeError) as err:
            raise UsageError(f"--ray {self.address or ''}: Ray cannot start: {err}") from None
        return self

    def __exit__(self, *exc) -> None:
        self.ray.shutdown()  # a local instance stops; a cluster drops this study's tasks

    def run(self, task, calls, done) -> None:
        ray = self.ray
        remote = ray.remote(num_cpus=1)(task)
        ahead = max(RAY_AHEAD, 4 * int(ray.cluster_resources().get("CPU", 1)))
        shared: dict = {}  # id of an argument -> (its reference in the object store, itself)
        running: dict = {}
        calls = iter(calls)
        while True:
            for key, args in itertools.islice(calls, ahead - len(running)):
                refs = [_shared(ray, shared, a) for a in args]
                running[remote.remote(*refs)] = key
            if not running:
                return
            (ready,), _ = ray.wait(list(running), num_returns=1)
            try:
                result = ray.get(ready)
            except ray.exceptions.RayTaskError as err:  # the task's own exception
                raise getattr(err, "cause", None) or err from None
            except ray.exceptions.RayError as err:  # a worker or a node lost
                first = (str(err).strip().splitlines() or [""])[0]
                raise UsageError(f"Ray lost a task ({type(err).__name__}): {first}") from None
            done(running.pop(ready), result)


def _shared(ray, shared: dict, arg):
    """`arg` itself if it is small (a string, a number, a scene's parameters), else its
    reference, put in the object store the first time (the same object: the same ref)."""
    if arg is None or isinstance(arg, (str, int, float, dict, list, tuple)):
        return arg
    if id(arg) not in shared:
        shared[id(arg)] = (ray.put(arg), arg)  # the object kept: its id stays its own
    return shared[id(arg)][0]


def _reachable(address: str | None, timeout_s: float = 5.0) -> None:
    """A HOST:PORT address (or ray://HOST:PORT) answers, or a usage error: Ray itself
    retries a silent address for minutes."""
    found = re.fullmatch(r"(?:ray://)?\[?([^\[\]/]+?)\]?:([0-9]{1,5})", address or "")
    if not found:
        return  # `auto`, or none: Ray finds the cluster, or says at once that there is none
    import socket

    try:
        socket.create_connection((found[1], int(found[2])), timeout=timeout_s).close()
    except (OSError, OverflowError) as err:
        raise UsageError(f"--ray {address}: no Ray cluster answers there "
                         f"({getattr(err, 'strerror', None) or err})") from None
