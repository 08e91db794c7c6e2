"""One comparison case (bridge, motion, solver and options) and a parallel runner for many.

Each case runs in a worker process: OpenSees keeps one global domain per process, so
processes (not threads) are the unit of parallelism. Results come back as `Response`s.
"""
from __future__ import annotations

import os
import signal
import sys
from contextlib import contextmanager
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from pathlib import Path

from tqdm import tqdm

from bridge import Bridge, GroundMotion, Response

from compare.run import solvers


@dataclass(frozen=True)
class Case:
    """solver : a name of `compare.run.solvers.SOLVERS`; options : keywords of its `solve`."""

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
    """Worker initializer: end with the parent, leave Ctrl-C to it, and BLAS with one
    thread.

    A worker gets SIGTERM when its parent dies (Linux's PR_SET_PDEATHSIG), so a sweep that
    is killed leaves no process behind. With one worker per core the libraries' own threads
    only fight over the cores (on 2 cores, two workers ran slower than one)."""
    # Ctrl-C reaches every process of the terminal's group: the parent answers it (it ends
    # the workers, `own_pool`), and an idle worker would only print its traceback
    signal.signal(signal.SIGINT, signal.SIG_IGN)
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


@contextmanager
def own_pool(executor=None):
    """`executor`, or else a `process_pool` of the caller's own, shut down on leaving (the
    cases not yet started cancelled). Left by an exception (Ctrl-C above all) its workers
    are ended at once: they ignore the interrupt themselves (`_worker_init`)."""
    if executor is not None:
        yield executor
        return
    pool = process_pool()
    try:
        yield pool
    except BaseException:
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            process.terminate()
        pool.shutdown(cancel_futures=True)
        raise
    pool.shutdown(cancel_futures=True)


def announce(cases) -> None:
    """Before a runner hands analytic `cases` to worker processes: say in this one that the
    solver's loops are being compiled, where they are (the workers compile silently,
    `analytic.kernel.announce_compilation`)."""
    if any(case.solver == "analytic" for case in cases):
        from analytic.kernel import announce_compilation
        announce_compilation()


def _run(case: Case) -> Response:
    return case.run()


def _resolved(case: Case) -> dict:
    """The case's options as its solver resolves them, dt included."""
    solver = solvers.get(case.solver)
    options = solver.options.from_keywords(case.options)
    resolved = asdict(options)
    if resolved["dt"] is None:
        resolved["dt"] = solver.default_step(case.bridge, case.motion, options)
    return resolved


def case_key(case: Case) -> tuple:
    """Identity of a case within one run: equal keys give equal responses. The options are
    taken as the solver resolves them, so {} and the defaults spelt out (dt too) are one
    case."""
    return (case.solver, case.bridge, repr(case.motion.describe()),
            tuple(sorted(_resolved(case).items())))


def input_key(case: Case) -> tuple:
    """Identity of a case by its inputs as given, no option resolved: for cases built
    alike (a fit's, which never spell out a default), as good as `case_key` and free of
    its default step, which on a bridge not seen before costs a search for its modes in
    the calling process."""
    return (case.solver, case.bridge, repr(case.motion.describe()),
            tuple(sorted(case.options.items())))


def paired(bridge: Bridge, motion: GroundMotion, options: dict[str, dict]) -> list[Case]:
    """One case per solver (name -> options) on one output grid: where no solver is given
    `dt`, each gets the finest of their default steps, since a comparison subtracts the
    responses sample by sample (a stiff bridge can make the solvers' own defaults differ)."""
    cases = [Case(bridge, motion, name, dict(opts)) for name, opts in options.items()]
    if any("dt" in c.options for c in cases):
        return cases
    dt = min(_resolved(c)["dt"] for c in cases)
    return [Case(bridge, motion, c.solver, {**c.options, "dt": dt}) for c in cases]


def perturbed(case: Case, eps: float) -> Case:
    """The same case with its input scaled by 1 + eps [-]: its events against the case's
    own say how predictable the response is (a chaotic bounce sequence parts)."""
    return Case(case.bridge, case.motion.scaled(1.0 + eps), case.solver, case.options)


def estimated_cost(case: Case) -> float:
    """The solver's estimate of the case's work (`bridge.contract.Solver.estimate`)."""
    solver = solvers.get(case.solver)
    return solver.estimate(case.bridge, case.motion, solver.options.from_keywords(case.options))


def run_unique(cases: list[Case], **kwargs) -> list[Response]:
    """`run_all`, computing each distinct case once."""
    unique: dict[tuple, Case] = {}
    for case in cases:
        unique.setdefault(case_key(case), case)
    keys = list(unique)
    done = dict(zip(keys, run_all([unique[k] for k in keys], **kwargs)))
    return [done[case_key(case)] for case in cases]


class Refused:
    """A case a solver refused or failed on: `error` is the exception's type and message,
    kept in the case's place so that the cases that ran are not lost with it."""

    def __init__(self, error: BaseException) -> None:
        self.error = f"{type(error).__name__}: {error}"

    def __repr__(self) -> str:
        return f"Refused({self.error!r})"


def run_all(cases: list[Case], progress: bool = True, executor: Executor | None = None,
            desc: str = "cases", cache: Path | None = None, keep_failures: bool = False
            ) -> list[Response]:
    """Responses of `cases`, in order, computed on `executor` (default: a process pool on all
    cores). The slow solvers' cases (`compare.run.solvers.SLOW`) are submitted first, the
    costliest first (`estimated_cost`), so that the pool stays busy to the end and no long
    case is left to run alone. With a `cache` folder, a case run before with the same inputs and solver
    source is read back instead, and each new one is stored as it finishes (a cache that
    cannot be written is said once and the run goes on without it). With `keep_failures`
    a case that raises gives a `Refused` in its place; otherwise its error ends the run."""
    from compare.run.cache import case_hash, load_responses, store_response, usable
    cache = usable(cache) if cache is not None else None
    hashes = [case_hash(case) for case in cases] if cache is not None else []
    results: dict[int, Response] = {}
    if cache is not None:
        found = load_responses(Path(cache), hashes)
        results = {i: found[h] for i, h in enumerate(hashes) if h in found}
    todo = sorted((i for i in range(len(cases)) if i not in results),
                  key=lambda i: (cases[i].solver not in solvers.SLOW, -estimated_cost(cases[i])))
    if todo:
        announce([cases[i] for i in todo])
        with own_pool(executor) as pool:
            futures = {pool.submit(_run, cases[i]): i for i in todo}
            with tqdm(total=len(cases), initial=len(cases) - len(todo), desc=desc,
                      disable=not progress, unit="case") as bar:
                for future in as_completed(futures):
                    i = futures[future]
                    try:
                        results[i] = future.result()
                    except Exception as err:        # the solver's refusal, kept with its case
                        if not keep_failures:
                            raise
                        results[i] = Refused(err)
                    else:
                        if cache is not None and not store_response(Path(cache), hashes[i],
                                                                    results[i]):
                            cache = None
                    bar.update()
    return [results[i] for i in range(len(cases))]
