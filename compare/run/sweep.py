"""Parameter sweeps: a grid of cases -> a tidy table of peak results, cached on disk.

A `Sweep` is the cartesian product of bridge parameters, harmonic-motion keywords and solver
options. `run` turns it into one row per case (the varied parameters as columns, then the
peaks of `summarize`), computing each case on any `concurrent.futures.Executor`: a local
process pool by default, or a Dask cluster through `dask_executor(address)`.

Each row is cached in a JSON file named by a hash of the case (bridge parameters, motion,
solver, options) and of the solver source code, so a rerun computes only what changed and a
code change invalidates the cache by itself.
"""
from __future__ import annotations

import itertools
import json
import math
import re
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm import tqdm

from bridge import Bridge, GroundMotion, Response

from compare.run.cache import atomic_write, case_hash, load_entries
from compare.run.cases import Case, announce, estimated_cost, own_pool
from compare.run.paths import DEFAULT_CACHE
from compare.run.solvers import SLOW, SOLVERS

MOTION_KEYS = ("period", "amplitude", "vh", "duration", "delay", "t_end")
#: Cases per task: an analytic case takes ~0.1 s, so single-case tasks would spend a good
#: part of a sweep on inter-process traffic.
CHUNK = 8


@dataclass(frozen=True)
class Sweep:
    """A grid of cases: every combination of the listed values.

    bridge : Bridge parameter -> values (names as in baseline.toml, SI)
    motion : keyword of `GroundMotion.harmonic` -> values (period [s], amplitude [m/s2],
        vh [-] or "dynamic", duration [s], delay [s], t_end [s]); period is required
    options : solver option -> values (e.g. switching, shear_keys, n_modes)
    solver : a name of `compare.run.solvers.SOLVERS`, "analytic" (default) or "opensees"
    variant : the baseline variant the bridge parameters modify (None: the baseline)
    base : the bridge they modify instead (a bridge file's), overriding `variant`
    """

    name: str
    motion: dict[str, list]
    bridge: dict[str, list] = field(default_factory=dict)
    options: dict[str, list] = field(default_factory=dict)
    solver: str = "analytic"
    variant: str | None = None
    base: Bridge | None = None

    def __post_init__(self) -> None:
        # the name becomes a file name in reports/: it must stay there
        if not isinstance(self.name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*",
                                                              self.name):
            raise ValueError(f"Sweep.name must be letters, digits, '_', '-' or '.', starting "
                             f"with a letter or digit (it names reports/sweep_NAME.csv), "
                             f"got {self.name!r}")
        if self.solver not in SOLVERS:
            raise ValueError(f"Sweep.solver must be one of {tuple(SOLVERS)}, "
                             f"got {self.solver!r}")
        if "period" not in self.motion:
            raise ValueError("Sweep.motion must list 'period' values [s]")
        unknown = set(self.motion) - set(MOTION_KEYS)
        if unknown:
            raise ValueError(f"Sweep.motion has unknown keys {sorted(unknown)}; "
                             f"known: {list(MOTION_KEYS)}")
        for part in ("motion", "bridge", "options"):
            for name, values in getattr(self, part).items():
                if not isinstance(values, (list, tuple)) or len(values) == 0:
                    raise ValueError(f"Sweep.{part}.{name} must be a non-empty list of values, "
                                     f"got {values!r}")

    @property
    def size(self) -> int:
        return math.prod(len(v) for part in (self.motion, self.bridge, self.options)
                         for v in part.values())

    def cases(self) -> list[tuple[dict[str, Any], Case]]:
        """(parameter row, Case) for every combination, in a fixed order. Bad values raise
        the `ValueError` of the class that validates them (Bridge, GroundMotion, Options)."""
        return list(self.iter_cases())

    def iter_cases(self):
        """`cases`, one at a time."""
        base = self.base if self.base is not None else Bridge.baseline(self.variant)
        axes = [("bridge", k, v) for k, v in self.bridge.items()] + \
               [("motion", k, v) for k, v in self.motion.items()] + \
               [("options", k, v) for k, v in self.options.items()]
        for combo in itertools.product(*(values for _, _, values in axes)):
            parts: dict[str, dict] = {"bridge": {}, "motion": {}, "options": {}}
            for (part, name, _), value in zip(axes, combo):
                parts[part][name] = value
            bridge = base.replace(**parts["bridge"]) if parts["bridge"] else base
            motion = GroundMotion.harmonic(**parts["motion"])
            row = {**parts["bridge"], **parts["motion"], **parts["options"]}
            yield row, Case(bridge, motion, self.solver, dict(parts["options"]))


def first_periods(sweep: Sweep, table: pd.DataFrame) -> pd.DataFrame:
    """`table` (one row per case of `sweep`, in its order) with each case's own first
    horizontal and vertical contact-state periods [s] (T1_horizontal_s, T1_vertical_s):
    where the varied bridge puts its resonances."""
    from analytic import periods
    found: dict[Bridge, tuple[float, float]] = {}
    rows = []
    for _, case in sweep.iter_cases():
        if case.bridge not in found:
            found[case.bridge] = tuple(float(periods(case.bridge, d, "contact", 1)[0])
                                       for d in ("horizontal", "vertical"))
        rows.append(found[case.bridge])
    out = table.copy()
    out["T1_horizontal_s"] = [r[0] for r in rows]
    out["T1_vertical_s"] = [r[1] for r in rows]
    return out


def summarize(resp: Response) -> dict[str, float]:
    """The peak results of one response, SI units (m, N, N m), plus event counts.

    A multi-span response's row has each interior support's results (`support_key`:
    "pier_top_y_2_m", "separations_1") and, under the two-span names, their envelope: the
    largest peak, the smallest contact force, the switches of every bearing and key; on
    abutment bearings each abutment's too ("abutment_separations_0", `_abutment_summary`),
    whose separations and contact forces the envelope takes in.

    Deterministic on purpose (no wall times): the same case gives the same row on any
    executor, which the tests check.
    """
    if not resp.multi_span:
        row = _support_summary(resp, 1)
    else:
        row = {}
        for j in resp.piers:
            row.update({support_key(key, j): value
                        for key, value in _support_summary(resp, j).items()})
        ends = {support_key(key, j): value for j in resp.abutment_numbers
                for key, value in _abutment_summary(resp, j).items()}
        row.update(_envelope(row, len(resp.piers)))
        row.update(_abutment_envelope(row, ends))
        row.update(ends)
    return {
        **row,
        # the pier and key are elastic in every solver: a DCR past 1 is flagged, not cut
        "beyond_capacity": bool(resp.beyond_capacity()),
        # the solver's own check: 1 passed, 0 failed, NaN where it made no comparison
        "converged": _verdict_number(resp.meta.get("converged", {}).get("verdict")),
    }


#: the SI suffixes of the summary keys, after which a support's number goes
UNIT_SUFFIXES = ("_N_m", "_N", "_m", "_s")


def support_key(key: str, j: int) -> str:
    """The summary key `key` of interior support j: its number before the unit suffix
    ("pier_top_y_m", 2 -> "pier_top_y_2_m"; "separations", 1 -> "separations_1")."""
    for suffix in UNIT_SUFFIXES:
        if key.endswith(suffix):
            return f"{key[:-len(suffix)]}_{j}{suffix}"
    return f"{key}_{j}"


def _support_summary(resp: Response, j: int) -> dict[str, float]:
    """The results of `summarize` at the pier at support j: its columns' peaks, its
    bearing's and keys' events."""
    events = [e for e in resp.events if e.support == j]

    def times(kind):
        return [e.time for e in events if e.kind == kind]

    def peak(quantity):
        return resp.peak(quantity, support=j)
    separations, impacts, releases = times("separation"), times("impact"), times("release")
    return {
        "pier_top_y_m": peak("pier_top_y"),
        "girder_y_m": peak("girder_y"),
        "bearing_y_m": peak("bearing_y"),
        "max_contact_force_N": resp.maximum(resp.column("contact_force", j)),
        "min_contact_force_N": float(resp.series("contact_force", j).min()),
        "pier_base_moment_N_m": peak("pier_base_moment"),
        "shear_key_force_N": peak("shear_key_force"),
        "dcr_moment": peak("dcr_moment"),
        "dcr_moment_axial": peak("dcr_moment_axial"),
        "dcr_shear_key": peak("dcr_shear_key"),
        "separations": len(separations),
        "first_separation_s": separations[0] if separations else float("nan"),
        "collisions": len(impacts),
        "first_impact_s": impacts[0] if impacts else float("nan"),
        "first_release_s": releases[0] if releases else float("nan"),
    }


def _envelope(row: dict, supports: int) -> dict[str, float]:
    """The two-span keys of a multi-span row from its supports' (`support_key`): counts
    summed, first times the earliest, the smallest contact force, every other the
    largest."""
    out = {}
    for key in SUMMARY_KEYS[:-2]:
        values = [row[support_key(key, j)] for j in range(1, supports + 1)]
        if key in ("separations", "collisions"):
            out[key] = sum(values)
        elif key.startswith("first_") or key == "min_contact_force_N":
            out[key] = float(np.nanmin(values)) if not np.all(np.isnan(values)) else float("nan")
        else:
            out[key] = max(values)
    return out


def _abutment_summary(resp: Response, j: int) -> dict[str, float]:
    """The results of the bearing under girder end j (0 or N): its girder end's peak
    displacement, its contact force's extremes, its separations."""
    separations = resp.event_times("separation", j)
    force = resp.column("contact_force", j)
    return {"abutment_girder_y_m": resp.peak("girder_y", support=j),
            "abutment_max_contact_force_N": resp.maximum(force),
            "abutment_min_contact_force_N": float(resp.frame[force].min()),
            "abutment_separations": len(separations),
            "abutment_first_separation_s": separations[0] if separations else float("nan")}


def _abutment_envelope(row: dict, ends: dict) -> dict[str, float]:
    """The envelope's bearing keys of `row` (the interior supports') with the abutments'
    `ends` taken in: every bearing's separations, the earliest, the contact forces'
    extremes."""
    if not ends:
        return {}

    def of(key):
        return [v for k, v in ends.items() if k.startswith(f"abutment_{key}")]
    first = [row["first_separation_s"], *of("first_separation")]
    return {"separations": row["separations"] + sum(of("separations")),
            "first_separation_s": (float(np.nanmin(first)) if not np.all(np.isnan(first))
                                   else float("nan")),
            "max_contact_force_N": max(row["max_contact_force_N"], *of("max_contact_force")),
            "min_contact_force_N": min(row["min_contact_force_N"], *of("min_contact_force"))}


def _verdict_number(verdict) -> float:
    """A solver's verdict as a number a cached row keeps: 1.0, 0.0, or NaN for None."""
    return float("nan") if verdict is None else float(bool(verdict))


def summarize_case(case: Case) -> dict[str, float]:
    """The sweep's row of one case: `summarize` of its run."""
    return summarize(case.run())


def _run_chunk(cases: list[Case], measure=summarize_case) -> list[dict[str, float] | str]:
    """The rows `measure` gives for `cases`; a case that fails gives its error message
    instead, so the rest of its chunk still runs."""
    out = []
    for case in cases:
        try:
            out.append(measure(case))
        except Exception as err:                # reported with the case's parameters
            out.append(f"{type(err).__name__}: {err}")
    return out


class SweepError(RuntimeError):
    """Some cases of a sweep failed; every other case is computed and cached."""


#: the keys every cached row has (an entry without them is invalid and recomputed)
SUMMARY_KEYS = ("pier_top_y_m", "girder_y_m", "bearing_y_m", "max_contact_force_N",
                "min_contact_force_N", "pier_base_moment_N_m", "shear_key_force_N",
                "dcr_moment", "dcr_moment_axial", "dcr_shear_key", "separations",
                "first_separation_s", "collisions", "first_impact_s", "first_release_s",
                "beyond_capacity", "converged")


def read_cached(path: Path, required: tuple = SUMMARY_KEYS) -> dict | None:
    """A cached row, or None if the file is missing, empty, truncated or lacks a key of
    `required`."""
    try:
        row = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(row, dict) or any(key not in row for key in required):
        return None
    if not all(value is None or isinstance(value, (int, float)) for value in row.values()):
        return None
    return {k: float("nan") if v is None else v for k, v in row.items()}


def write_cached(path: Path, row: dict) -> None:
    """Write a cached row atomically (`compare.run.cache.atomic_write`)."""
    atomic_write(path, json.dumps(row, default=_json_default).encode())


def dask_executor(address: str) -> Executor:
    """A `concurrent.futures.Executor` on the Dask scheduler at `address` (extra [dask])."""
    try:
        from distributed import Client
    except ImportError as err:
        raise RuntimeError("the Dask executor needs the optional extra: "
                           "pip install -e '.[dask]'") from err
    return Client(address).get_executor()


def run(sweep: Sweep | list[tuple[dict, Case]], executor: Executor | None = None,
        cache: Path | None = DEFAULT_CACHE, progress: bool = True,
        chunk: int = CHUNK, failures: str = "raise", measure=summarize_case,
        required: tuple = SUMMARY_KEYS, name: str | None = None) -> pd.DataFrame:
    """The tidy table of a sweep: one row a case, its parameters, then `summarize` columns.

    executor : where the cases run; default a process pool on all cores
    cache : directory of cached rows (None: no cache); rows found there are not recomputed,
        and each row is cached as soon as its case finishes
    chunk : cases per submitted task
    failures : "raise" (default) raises `SweepError` naming every failed case with its
        parameters, after all the other cases have run and been cached (a rerun computes
        only what is missing); "keep" returns a failed case's row with its message in an
        `error` column instead (a fit scores it, `compare.audit.fit`)
    measure, required : the function that turns a case into its row (a module-level one,
        since it travels to the workers) and the keys every such row has; a cache folder
        holds the rows of one `measure`
    name : what the progress bar says (default the sweep's name)
    """
    if failures not in ("raise", "keep"):
        raise ValueError(f"failures must be 'raise' or 'keep', got {failures!r}")
    name = name or getattr(sweep, "name", "sweep")
    items, hashes = _prepare(sweep, progress, name)
    results: dict[int, dict] = {}
    if cache is not None:
        cache = Path(cache)
        cache.mkdir(parents=True, exist_ok=True)
        results = _from_cache(cache, hashes, required)
    todo = [i for i in range(len(items)) if i not in results]
    failed: dict[int, str] = {}
    if todo:
        announce([items[i][1] for i in todo])
        with own_pool(executor) as pool:
            _compute(items, todo, pool, chunk, progress, name,
                     lambda i, row: _keep(i, row, results, failed, cache, hashes), measure)
    if failed and failures == "keep":
        results.update({i: {"error": message} for i, message in failed.items()})
    elif failed:
        lines = [f"{items[i][0]}: {message}" for i, message in sorted(failed.items())]
        shown = "\n  ".join(lines[:10]) + (f"\n  ... and {len(lines) - 10} more"
                                            if len(lines) > 10 else "")
        raise SweepError(f"{len(failed)} of {len(items)} sweep cases failed (the other "
                         f"{len(items) - len(failed)} are computed"
                         f"{' and cached' if cache is not None else ''}):\n  {shown}")
    rows = [{**items[i][0], "solver": items[i][1].solver, **results[i]}
            for i in range(len(items))]
    return pd.DataFrame(rows)


def _prepare(sweep, progress: bool, name: str | None = None) -> tuple[list, list[str]]:
    """The (parameters, Case) items and their cache keys, with progress from the start."""
    total = sweep.size if isinstance(sweep, Sweep) else len(sweep)
    source = sweep.iter_cases() if isinstance(sweep, Sweep) else sweep
    name = name or getattr(sweep, "name", "sweep")
    with tqdm(total=total, desc=f"{name}: preparing", disable=not progress or total < 1000,
              unit="case") as bar:
        items, hashes = [], []
        for item in source:
            items.append(item)
            hashes.append(case_hash(item[1]))
            bar.update()
    return items, hashes


def _from_cache(cache: Path, hashes: list[str], required: tuple) -> dict[int, dict]:
    """The rows already cached, by case index (`compare.run.cache.load_entries`)."""
    found = load_entries(cache, hashes, ".json", lambda path: read_cached(path, required),
                         "sweep cache")
    return {i: found[h] for i, h in enumerate(hashes) if h in found}


def _keep(i: int, row, results: dict, failed: dict, cache: Path | None, hashes) -> None:
    if isinstance(row, str):
        failed[i] = row
        return
    results[i] = row
    if cache is not None:
        write_cached(cache / f"{hashes[i]}.json", row)


def by_bridge(items, indices: list[int], chunk: int) -> list[list[int]]:
    """`indices` of `items` in chunks of about `chunk` cases that do not cut through a
    bridge's cases where it has fewer than `chunk`: a worker then prepares such a bridge's
    modes once for all of them (they are cached per process), where a chunk boundary
    inside them would have two workers prepare them. A bridge of more cases (a sweep over
    periods, a fragility study's records) has chunks of its own, `chunk` each, so that
    every worker takes some."""
    groups: dict = {}
    for i in indices:
        groups.setdefault(items[i][1].bridge, []).append(i)
    chunks, current = [], []
    for group in groups.values():
        if len(group) > chunk:
            chunks += [group[k:k + chunk] for k in range(0, len(group), chunk)]
            continue
        current += group
        if len(current) >= chunk:
            chunks.append(current)
            current = []
    return chunks + ([current] if current else [])


def _compute(items, todo: list[int], pool: Executor, chunk: int, progress: bool, name: str,
             keep, measure) -> None:
    """Run the cases `todo` on `pool`, calling keep(i, row or error message) as each ends.
    Slow solvers' cases go one a task and first, the costliest first, so the pool is not
    left with a long one at the end; the fast ones in chunks of whole bridges
    (`by_bridge`)."""
    slow = [[i] for i in sorted((i for i in todo if items[i][1].solver in SLOW),
                                key=lambda i: -estimated_cost(items[i][1]))]
    fast = [i for i in todo if items[i][1].solver not in SLOW]
    chunks = slow + by_bridge(items, fast, chunk)
    futures = {pool.submit(_run_chunk, [items[i][1] for i in c], measure): c for c in chunks}
    with tqdm(total=len(items), initial=len(items) - len(todo), disable=not progress,
              desc=name, unit="case") as bar:
        for future in as_completed(futures):
            try:
                rows = future.result()
            except Exception as err:          # the worker itself died (not one case)
                rows = [f"{type(err).__name__}: {err}"] * len(futures[future])
            for i, row in zip(futures[future], rows):
                keep(i, row)
            bar.update(len(futures[future]))


def _json_default(x):
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    raise TypeError(type(x))
