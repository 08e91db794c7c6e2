"""OpenSees refined where its event sequence parts from the analytic one before the end.

The two solvers model the same switching; where their separations and re-contacts stop
matching one to one before the end of the history, a row compared only up to there proves
less than it seems. The analytic solution is exact between its located switches, so the
first suspect is OpenSees' time step: each landing is resolved to its step, and an error
in one landing moves every later one; the next is its mesh, whose girder and pier modes
carry the landing's contact dynamics. Verify re-runs such a case with the analysis step
halved, then quartered (`STEPS_S`, the convergence study's two finer steps, so that the
paper's page reuses its runs), then quartered on twice the elements (`MESH`, the study's
finest mesh): within that budget of three refined runs per case (`TRIES`), it compares the
first refined run whose sequence matches the analytic one to the end. Where none does, the
row keeps the default run, compared up to the horizon, and says so. A shear-key case whose
collisions do not match (their count, the first start, the peak force) is refined the same
way, until they do (`compare.verify.demands.matched`).
"""
from __future__ import annotations

import math

import pandas as pd

from compare.run.cases import Case
from compare.verify import metrics
from compare.verify.convergence import MESHES, STEPS_S as _STUDY_STEPS

#: the refined OpenSees analysis steps tried in order [s]: the default 2.5e-4 s halved,
#: then quartered
STEPS_S = tuple(sorted(_STUDY_STEPS[:-1], reverse=True))
#: the doubled mesh of the last try: (elements per span, pier elements)
MESH = MESHES[0]
#: the refinements tried in order, the budget: (step [s], mesh or None for the default)
TRIES = (*((step, None) for step in STEPS_S), (STEPS_S[-1], MESH))


def _tried(step: float, mesh) -> str:
    """A try in words: its step, and its mesh where it is not the default."""
    return f"{step:g}" + ("" if mesh is None else f" on {mesh[0]}/{mesh[1]} elements")


def whole(an, fe) -> tuple[float, bool]:
    """The agreement horizon [s] of two responses on one output grid, and whether it is the
    whole history (`metrics.agreed_window`)."""
    horizon, _, is_whole = metrics.agreed_window(an, fe, float(an.meta["options"]["dt"]))
    return horizon, is_whole


def refined(case: Case, step: float, mesh=None) -> Case:
    """The OpenSees `case` at the analysis step `step` [s], on `mesh` ((elements per span,
    pier elements); None: the case's own)."""
    elements = {} if mesh is None else {"elements_per_span": mesh[0], "pier_elements": mesh[1]}
    return Case(case.bridge, case.motion, "opensees",
                {**case.options, "max_step": step, **elements})


def refine(parted: dict, responses: dict, run, matches=whole) -> tuple[dict, pd.DataFrame]:
    """Refine each parted case: `parted` maps a row key (study, period, ...) to its
    OpenSees `Case`, `responses` the key to (analytic, OpenSees), `run` runs a list of
    cases, `matches(an, fe)` says how far two responses agree ([s]) and whether that is
    enough (default: their event sequences to the end, `whole`). Returns the responses with
    each refined run that matches in place of the default one, and a row per parted case:
    its default horizon [s], the refinements tried, the step used [s] and the mesh (both
    NaN / "" where none matched) and the horizon reached [s]."""
    out = dict(responses)
    log = {}
    for key in parted:
        horizon = matches(*responses[key])[0]
        log[key] = {"study": key[0], "period_s": key[1],
                    **({"vh": key[2]} if len(key) > 2 else {}), "default_horizon_s": horizon,
                    "steps_tried_s": [], "refined_step_s": math.nan, "refined_mesh": "",
                    "horizon_s": horizon, "whole_history": False}
    left = list(parted)
    for step, mesh in TRIES:
        if not left:
            break
        found = run([refined(parted[key], step, mesh) for key in left])
        for key, fe in zip(left, found):
            an = responses[key][0]
            horizon, reached = matches(an, fe)
            entry = log[key]
            entry["steps_tried_s"].append(_tried(step, mesh))
            entry["horizon_s"] = max(entry["horizon_s"], horizon)
            if reached:
                out[key] = (an, fe)
                entry.update(refined_step_s=step, whole_history=True,
                             refined_mesh="default" if mesh is None else f"{mesh[0]}/{mesh[1]}")
        left = [key for key in left if not log[key]["whole_history"]]
    table = pd.DataFrame(list(log.values()))
    if not table.empty:
        table["steps_tried_s"] = [", ".join(steps) for steps in table.steps_tried_s]
    return out, table
