"""A response's support axis: which supports it has columns for, numbered along the bridge,
declared by the solver that made it (`bridge.columns.Layout`), and read by quantity and
support, so that no caller builds or parses a column's name."""
import numpy as np
import pandas as pd
import pytest

import analytic
import fem
from bridge import Bridge, GroundMotion, Response

MOTION = GroundMotion.harmonic(0.2, vh=1.0, t_end=0.3)


@pytest.mark.parametrize("solve", [analytic.solve, fem.solve], ids=["analytic", "opensees"])
def test_both_solvers_declare_the_same_supports(solve):
    paper = solve(Bridge.baseline(), MOTION)
    assert paper.supports == paper.piers == (1,) and not paper.multi_span
    np.testing.assert_array_equal(paper.series("girder_y"), paper.frame["girder_y"])
    assert paper.peak("girder_y", support=1) == paper.peak("girder_y")
    three = Bridge.baseline().replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                                      abutment_bearing_kh=1e9, abutment_bearing_kz=2e9)
    resp = solve(three, MOTION)
    assert resp.supports == (0, 1, 2, 3) and resp.piers == (1, 2)
    assert resp.abutment_numbers == [0, 3]
    assert resp.column("girder_y", 2) == "girder_y_2"
    assert resp.column("contact_force", 3) == "abutment_contact_force_3"
    assert resp.peak("contact_force", support=0) == resp.peak("abutment_contact_force_0")
    with pytest.raises(KeyError, match=r"no support 4: .* supports \(0, 1, 2, 3\)"):
        resp.column("girder_y", 4)
    with pytest.raises(KeyError, match="an abutment's bearing has no 'pier_top_y'"):
        resp.column("pier_top_y", 0)
    with pytest.raises(ValueError, match="say which support"):
        resp.column("girder_y")


def test_a_results_file_declares_the_supports_its_columns_give(tmp_path):
    t = np.array([0.0, 0.1, 0.2])
    pd.DataFrame({"time": t, "girder_y": t}).to_csv(tmp_path / "two.csv", index=False)
    assert Response.from_csv(tmp_path / "two.csv").supports == (1,)
    pd.DataFrame({"time": t, "girder_y_2": t, "abutment_contact_force_3": t + 1}).to_csv(
        tmp_path / "three.csv", index=False)
    given = Response.from_csv(tmp_path / "three.csv")
    assert given.supports == (1, 2, 3) and given.piers == (1, 2)
    np.testing.assert_array_equal(given.series("contact_force", 3), t + 1)
    assert np.isnan(given.series("girder_y", 1)).all()
