"""The contact-force rows of the verify gate (compare.verify.contact) fail where a bearing's
force differs: its peak compression, or one landing's impulse while the peak matches."""
import numpy as np
import pytest

import analytic
from bridge import Bridge, GroundMotion, Response
from compare.verify import contact, gates, table1


@pytest.fixture(scope="module")
def bouncing():
    """The paper's bridge at T = 0.2 s, V/H = 0.65 for 1.5 s: the girder lands several
    times."""
    an = analytic.solve(Bridge.baseline(), GroundMotion.harmonic(0.2, vh=0.65, t_end=1.5))
    assert len(contact.contact_phases(an, 1, 1.5)) >= 3
    return an


def _changed(an: Response, factor) -> Response:
    """`an` as another solver's response with its contact force multiplied by factor(t)."""
    frame = an.frame.copy()
    frame["contact_force"] = frame["contact_force"] * factor(an.time)
    peaks = dict(an.meta.get("peaks", {}))
    found = peaks.get("contact_force")
    if found:
        times = np.asarray(found["times"], float)
        peaks["contact_force"] = {"times": found["times"],
                                  "values": list(np.asarray(found["values"]) * factor(times))}
    return Response(frame=frame, meta={**an.meta, "peaks": peaks, "solver": "opensees"})


def test_a_bearing_against_itself_is_exact(bouncing):
    (row,) = contact.rows(table1.FIXED, 0.2, bouncing, bouncing)
    assert row["verdict"] == "exact" and row["difference_pct"] == 0.0
    assert row["impulse_difference_pct"] == 0.0 and row["landings"] >= 3


def test_a_contact_force_eight_percent_larger_fails_the_gate(bouncing):
    rows = contact.rows(table1.FIXED, 0.2, bouncing, _changed(bouncing, lambda t: 1.08))
    (row,) = rows
    assert row["difference_pct"] == pytest.approx(8.0)
    assert row["verdict"] == "not acceptable"
    (sentence,) = gates.contact_failures(__import__("pandas").DataFrame(rows))
    assert sentence.startswith("fixed, T = 0.2 s, contact force: not acceptable: peak "
                               "contact force difference +8.00 %")


def test_one_landing_pressed_harder_fails_though_the_peak_matches(bouncing):
    """One contact phase's force, well below the peak, raised by a fifth: the peak is
    unchanged, the landing impulse differs by more than the tolerance."""
    phases = contact.contact_phases(bouncing, 1, 1.5)
    mine = contact.impulses(bouncing, "contact_force", phases)
    t, force = bouncing.time, bouncing.frame.contact_force.to_numpy()
    peak = bouncing.maximum("contact_force")
    candidates = [k for k, (a, b) in enumerate(phases)
                  if 1.2 * force[(t >= a) & (t <= b)].max() < 0.99 * peak
                  and mine[k] > 0.5 * mine.max()]
    start, end = phases[candidates[0]]
    raised = _changed(bouncing, lambda t: np.where((t >= start) & (t <= end), 1.2, 1.0))
    assert raised.maximum("contact_force") == bouncing.maximum("contact_force")
    (row,) = contact.rows(table1.FIXED, 0.2, bouncing, raised)
    assert row["difference_pct"] == 0.0
    assert abs(row["impulse_difference_pct"]) > gates.CONTACT_FORCE_TOLERANCE_PCT
    assert row["worst_landing"] == candidates[0] + 1
    assert row["verdict"] == "not acceptable" and not row["within_tolerance"]
