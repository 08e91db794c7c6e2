"""`external`: a user's own results are read as written or refused with the file, line and
column, and a disagreement fails the command. Each test is one way a file used to pass
without a word: a NaN, a unit in a header, times in milliseconds, a misspelt column, a
contact force with its sign flipped, a row "not acceptable" with exit 0."""
import numpy as np
import pandas as pd
import pytest

import analytic
from bridge import Bridge, GroundMotion, Response
from compare.cli import main
from compare.verify.external import compare, failures

MOTION = dict(period=0.3, t_end=0.2)
FLAGS = ["--period", "0.3", "--t-end", "0.2", "--solver", "analytic"]


@pytest.fixture(scope="module")
def reference():
    return analytic.solve(Bridge.baseline(), GroundMotion.harmonic(**MOTION))


def _table(reference, **columns) -> pd.DataFrame:
    """The reference's own histories as a user's table, `columns` renamed or rescaled."""
    frame = pd.DataFrame({"time": reference.time})
    for name in ("girder_y", "pier_top_y", "contact_force"):
        frame[name] = reference.frame[name].to_numpy()
    return frame.assign(**columns)


def test_a_nan_is_refused_with_its_line_and_column(reference, tmp_path):
    table = _table(reference)
    table.loc[5, "girder_y"] = np.nan
    table.to_csv(tmp_path / "r.csv", index=False)
    with pytest.raises(ValueError, match=r"r\.csv: line 7: column 'girder_y': 'nan' is not a "
                                         r"finite number"):
        Response.from_csv(tmp_path / "r.csv")


def test_a_unit_in_the_header_is_read_as_the_column_unit(reference, tmp_path):
    """`girder_y [mm]` and `time (ms)` are the column and its unit, not a column dropped."""
    table = _table(reference)
    mine = pd.DataFrame({"time (ms)": 1e3 * table.time, "girder_y [mm]": 1e3 * table.girder_y})
    mine.to_csv(tmp_path / "r.csv", index=False, float_format="%.17g")
    given = Response.from_csv(tmp_path / "r.csv")
    np.testing.assert_allclose(given.time, reference.time, rtol=1e-14)
    np.testing.assert_allclose(given.frame.girder_y, table.girder_y, rtol=1e-12, atol=1e-18)
    assert given.meta["units"] == {"girder_y": "mm"}
    pd.DataFrame({"time": table.time, "girder_y [furlong]": table.girder_y}).to_csv(
        tmp_path / "f.csv", index=False)
    with pytest.raises(ValueError, match=r"f\.csv: line 1: column 'girder_y': .*'furlong' is "
                                         r"not a length unit"):
        Response.from_csv(tmp_path / "f.csv")


def test_times_in_milliseconds_are_refused_against_the_motion(reference, tmp_path):
    table = _table(reference).assign(time=lambda t: 1e3 * t.time)
    table.to_csv(tmp_path / "ms.csv", index=False)
    with pytest.raises(ValueError, match=r"its times run to 200, the motion to 0.2 s: times in "
                                         r"seconds"):
        compare(Response.from_csv(tmp_path / "ms.csv"), reference)


def test_a_misspelt_column_is_refused_naming_the_nearest(reference, tmp_path):
    table = _table(reference).rename(columns={"contact_force": "contact_forces"})
    table.to_csv(tmp_path / "r.csv", index=False)
    with pytest.raises(ValueError, match=r"line 1: column 4 'contact_forces' .* did you mean "
                                         r"'contact_force'"):
        Response.from_csv(tmp_path / "r.csv")


def test_a_sign_flipped_contact_force_is_not_acceptable(reference, tmp_path):
    """The same peak |value|, the opposite sign: its largest value is minus the reference's
    smallest (the static compression and less), so the signed peaks are more than 100 % apart
    and the history 200 %, where peaks of absolute values read "exact"."""
    table = _table(reference).assign(contact_force=lambda t: -t.contact_force)
    table.to_csv(tmp_path / "r.csv", index=False, float_format="%.17g")
    result = compare(Response.from_csv(tmp_path / "r.csv"), reference)
    row = result.rows.set_index("quantity").loc["contact_force"]
    assert row.peak_difference_pct < -100.0
    assert row.history_error_pct == pytest.approx(200.0)
    assert row.verdict == "not acceptable"
    assert [f.split(":")[0] for f in failures(result)] == ["contact_force"]


def test_the_command_exits_1_on_a_row_that_is_not_acceptable(reference, tmp_path, capsys):
    _table(reference).to_csv(tmp_path / "same.csv", index=False, float_format="%.17g")
    assert main(["external", str(tmp_path / "same.csv"), *FLAGS,
                 "-o", str(tmp_path / "same")]) == 0
    assert "PASS: 4 quantities" in capsys.readouterr().out
    _table(reference).assign(girder_y=lambda t: 1.2 * t.girder_y).to_csv(
        tmp_path / "off.csv", index=False, float_format="%.17g")
    assert main(["external", str(tmp_path / "off.csv"), *FLAGS,
                 "-o", str(tmp_path / "off")]) == 1
    out = capsys.readouterr().out
    assert "FAIL: girder_y: not acceptable (peak difference +20 %" in out
    assert "**FAIL**: girder_y: not acceptable" in (tmp_path / "off" / "external.md").read_text()
