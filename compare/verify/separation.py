"""At which excitation periods does the bearing separate? (paper §3.1.1)

The paper: at V/H = 0.65 and a_H = 0.5 g the girder separates at T = 0.2 s (seven times,
F_min = 0) and not at T = 0.1 s or 0.5 s. This survey runs the analytic solver over
T = 0.1 ... 0.5 s and reports, for each period, the number of separations, the first
separation time, the minimum contact force of the linear (bilateral) model, whose sign says
whether contact would be lost at all, and the peak girder displacement (relative to the
ground) and bearing deformation (girder minus pier top) with and without the vertical
excitation (the paper: a horizontal relative displacement of 44.98 mm without and 77.15 mm
with it at T = 0.2 s, without saying relative to what).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from bridge import Bridge, GroundMotion

from compare.audit import paper
from compare.run.cases import Case

PERIODS_S = tuple(np.round(np.arange(0.10, 0.5001, 0.025), 3))


def cases(bridge: Bridge, vh: float = 0.65) -> dict:
    out = {}
    for T in PERIODS_S:
        motion = GroundMotion.harmonic(float(T), vh=vh)
        out[("full", T)] = Case(bridge, motion, "analytic", {"switching": "full"})
        out[("none", T)] = Case(bridge, motion, "analytic", {"switching": "none"})
        out[("horizontal", T)] = Case(bridge, GroundMotion.harmonic(float(T), vh=0.0), "analytic",
                                      {"switching": "none"})
    return out


def table(results: dict) -> pd.DataFrame:
    rows = []
    for T in PERIODS_S:
        full, linear = results[("full", T)], results[("none", T)]
        n0 = full.meta_at("static_contact_force_N")
        rows.append({
            "period_s": float(T),
            "separates": bool(full.event_times("separation")),
            "separations": len(full.event_times("separation")),
            "first_separation_s": full.first_event("separation"),
            "min_linear_contact_force_MN": linear.frame.contact_force.min() / 1e6,
            "static_contact_force_MN": n0 / 1e6,
            "max_contact_force_MN": full.maximum("contact_force") / 1e6,
            "girder_peak_mm": 1e3 * full.peak("girder_y"),
            "girder_peak_no_vertical_mm": 1e3 * results[("horizontal", T)].peak("girder_y"),
            "bearing_peak_mm": 1e3 * full.peak("bearing_y"),
            "bearing_peak_no_vertical_mm": 1e3 * results[("horizontal", T)].peak("bearing_y"),
            "paper_says_separates": paper.SEPARATION_CLAIM.get(round(float(T), 3)),
        })
    return pd.DataFrame(rows)


def summary(df: pd.DataFrame) -> str:
    """Sentences comparing the survey with the paper's statement."""
    sep = df[df.separates].period_s.tolist()
    text = [f"Separation occurs at T = {', '.join(f'{t:g}' for t in sep)} s "
            f"(of {len(df)} periods from {df.period_s.min():g} to {df.period_s.max():g} s)."
            if sep else "No separation at any period surveyed."]
    checks = []
    for T, claim in paper.SEPARATION_CLAIM.items():
        row = df[np.isclose(df.period_s, T)]
        if row.empty:
            continue
        ours = bool(row.separates.iloc[0])
        word = "agrees" if ours == claim else "**differs**"
        checks.append(f"T = {T:g} s: paper {'separation' if claim else 'no separation'}, "
                      f"here {'separation' if ours else 'no separation'} "
                      f"({int(row.separations.iloc[0])} separations) — {word}")
    return "\n".join([text[0], ""] + [f"- {c}" for c in checks])
