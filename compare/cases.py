"""One comparison case (bridge, motion, solver and options) and a parallel runner for many.

Each case runs in a worker process: OpenSees keeps one global domain per process, so
processes (not threads) are the unit of parallelism. Results come back as `Response`s.
"""
from __future__ import annotations

import os
import signal
import sys
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

from tqdm import tqdm

from bridge import Bridge, GroundMotion, Response

from . import solvers


@dataclass(frozen=True)
class Case:
    """solver : a name of `compare.solvers.SOLVERS`; options : keywords of its `solve`."""

    bridge: Bridge
    motion: GroundMotion
    solver: str
    options: dict = field(default_factory=dict)
    label: str = ""

    def __post_init__(self) -> None:
        solvers.package(self.solver)        # an unknown name is refused here, not in a worker

    def run(self) -> Response:
        return solvers.get(self.solver).solve(self.bridge, self.motion, **self.options)


def _worker_init() -> None:
    """Worker initializer: end with the parent, and BLAS with one thread.

    A worker gets SIGTERM when its parent dies (Linux's PR_SET_PDEATHSIG), so a sweep that
    is killed leaves no process behind. With one worker per core the libraries' own threads
    only fight over the cores (on 2 cores, two workers ran slower than one)."""
    if sys.platform.startswith("linux"):
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM)           # PR_SET_PDEATHSIG = 1
        if os.getppid() == 1:                   # the parent died before the call
            os._exit(1)
    from threadpoolctl import threadpool_limits
    threadpool_limits(1)


def process_pool(max_workers: int | None = None) -> ProcessPoolExecutor:
    """A pool of worker processes, one per core by default, each with single-threaded BLAS."""
    return ProcessPoolExecutor(max_workers=max_workers or os.cpu_count() or 1,
                               initializer=_worker_init)


def _run(case: Case) -> Response:
    return case.run()


def case_key(case: Case) -> tuple:
    """Identity of a case within one run: equal keys give equal responses."""
    return (case.solver, case.bridge, repr(case.motion.describe()),
            tuple(sorted(case.options.items())))


def run_unique(cases: list[Case], **kwargs) -> list[Response]:
    """`run_all`, computing each distinct case once."""
    unique: dict[tuple, Case] = {}
    for case in cases:
        unique.setdefault(case_key(case), case)
    keys = list(unique)
    done = dict(zip(keys, run_all([unique[k] for k in keys], **kwargs)))
    return [done[case_key(case)] for case in cases]


def run_all(cases: list[Case], progress: bool = True, executor: Executor | None = None,
            desc: str = "cases") -> list[Response]:
    """Responses of `cases`, in order, computed on `executor` (default: a process pool on all
    cores). The slow solvers' cases (`compare.solvers.SLOW`) are submitted first so the pool stays busy."""
    order = sorted(range(len(cases)), key=lambda i: cases[i].solver not in solvers.SLOW)
    own = executor is None
    pool = executor or process_pool()
    try:
        futures = {pool.submit(_run, cases[i]): i for i in order}
        results: dict[int, Response] = {}
        with tqdm(total=len(cases), desc=desc, disable=not progress, unit="case") as bar:
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                bar.update()
        return [results[i] for i in range(len(cases))]
    finally:
        if own:
            pool.shutdown()
