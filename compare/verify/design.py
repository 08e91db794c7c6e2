"""Cases designed for a user's bridge: excitations at which its switching is exercised.

A verify page passes only what its cases exercise. On a bridge nobody tuned, the paper's
V/H = 0.65 at 0.5 g may lift no bearing at any of the bridge's own periods, and the paper's
two shear-key cases may close no key, so that every row compares the linear contact state
and "shear keys matched" would claim a collision nobody saw. The analytic solver decides
in milliseconds a trial what a case exercises, so the plan asks it before running both
solvers: the smallest V/H of `LIFT_VH` at which a bearing separates at enough of the
page's periods (`lifting_vh`), and the cases at which the bridge's shear keys close
(`key_cases`). What a run then really exercised, in both solvers, is
`compare.verify.exercised`'s.
"""
from __future__ import annotations

from bridge import Bridge, GroundMotion

from compare.verify.demands import CASES

#: the V/H ratios tried for the lifting study, from the paper's up to a strong near-fault
#: record's [-]
LIFT_VH = (0.65, 1.0, 1.5, 2.0, 2.5, 3.0)
#: the lifting study wants a separation at this many of the page's periods (all of them
#: where there are fewer)
LIFTED_PERIODS = 3
#: how many shear-key cases a page runs
KEY_CASES = 2

_TRIAL = dict(switching="full", damping="modal", modal_check=False)


def _events(bridge: Bridge, period: float, vh: float, kind: str, **options) -> int:
    """How many events of `kind` (any support's) the analytic solver finds for a harmonic
    of period [s] at `vh`: "separation" to tell a lifting case, "impact" a colliding one
    (with `shear_keys=True`)."""
    import analytic
    response = analytic.solve(bridge, GroundMotion.harmonic(period, vh=vh), **_TRIAL, **options)
    return len(response.event_times(kind))


def lifting_vh(bridge: Bridge, periods: tuple[float, ...]) -> tuple[float | None, dict]:
    """The smallest V/H of `LIFT_VH` at which the analytic solver separates a bearing at
    `LIFTED_PERIODS` of `periods` [s] (or at all of them, where fewer), and the
    separations per period at it; (None, {}) where even the largest does not."""
    wanted = min(LIFTED_PERIODS, len(periods))
    for vh in LIFT_VH:
        found = {p: _events(bridge, p, vh, "separation") for p in periods}
        if sum(n > 0 for n in found.values()) >= wanted:
            return vh, found
    return None, {}


def key_cases(bridge: Bridge, periods: tuple[float, ...]) -> tuple[tuple, str]:
    """Up to `KEY_CASES` (T [s], V/H) harmonic cases at which the analytic solver closes a
    shear key of `bridge`: the paper's cases where keys close in them, then the page's
    `periods` over `LIFT_VH`, the lowest V/H first, one case per period; and a sentence
    saying how they were chosen. Empty where no key closes in any."""
    chosen = [case for case in CASES if _events(bridge, *case, "impact", shear_keys=True) > 0]
    for vh in LIFT_VH:
        for period in periods:
            if len(chosen) >= KEY_CASES:
                break
            if period not in {t for t, _ in chosen} and _events(
                    bridge, period, vh, "impact", shear_keys=True) > 0:
                chosen.append((period, vh))
    chosen = chosen[:KEY_CASES]
    tried = (f"the paper's two cases (T, V/H) = "
             f"{', '.join(f'({t:g} s, {v:g})' for t, v in CASES)}, then the "
             f"page's periods at V/H {', '.join(f'{v:g}' for v in LIFT_VH)}")
    if not chosen:
        return (), (f"No shear key of this bridge closes in the analytic solver at any case "
                    f"tried ({tried}): the page has no shear-key rows and claims nothing "
                    "about the keys.")
    return tuple(chosen), (
        f"The shear-key cases are those of {tried} at which the analytic solver closes a "
        f"key: {', '.join(f'T = {t:g} s at V/H = {v:g}' for t, v in chosen)}.")
