"""The named studies: one cheap study end to end, the judges on tables made by hand, and
the registry's claims."""
import json

import numpy as np
import pandas as pd
import pytest

from compare.render import studies_page as studies


def test_fig5_study_writes_its_figure_table_and_claims(tmp_path):
    results, page_path = studies.run(["fig5"], out=tmp_path, cache=tmp_path / "cache",
                                     progress=False)
    (result,) = results
    assert (tmp_path / result.figure).stat().st_size > 10_000
    table = (tmp_path / result.table).read_text().splitlines()
    assert table[0].startswith("period_s,separations") and len(table) == 4
    assert page_path == tmp_path / "studies_fig5.md"
    page = page_path.read_text()
    assert all(c.verdict in ("agrees", "partly", "differs") for c in result.claims)
    for claim in result.claims:
        assert claim.paper in page and claim.ours in page
    # the same verdicts as data beside the page, with the numbers they rest on
    judged = json.loads((tmp_path / "studies_fig5.json").read_text())["fig5"]
    assert [f["verdict"] for f in judged["findings"]] == [c.verdict for c in result.claims]
    assert judged["findings"][0]["ours"]["separations_at_0.2"] == int(
        pd.read_csv(tmp_path / result.table).set_index("period_s").separations[0.2])
    # the paper's separation statement holds for the baseline (the separation survey checks it too)
    assert result.claims[0].verdict in ("agrees", "partly")


def test_a_claims_verdict_and_note_follow_the_numbers(tmp_path, monkeypatch):
    """The same run against two versions of the paper's Fig 5 count: the verdict and the
    note change with the comparison, not with the text."""
    def run():
        (result,), _ = studies.run(["fig5"], out=tmp_path, cache=tmp_path / "c", progress=False)
        return result

    table = pd.read_csv(tmp_path / run().table).set_index("period_s")
    ours = int(table.separations[0.2])
    from compare.audit import paper
    figures = dict(paper.FIGURES)
    monkeypatch.setattr(paper, "FIGURES", {**figures, "fig5": {
        **figures["fig5"], "separations_at_0.2": ours}})
    same = run()
    assert same.claims[0].verdict == "agrees" and same.notes == ""
    monkeypatch.setattr(paper, "FIGURES", {**figures, "fig5": {
        **figures["fig5"], "separations_at_0.2": ours - 1}})
    fewer = run()
    assert fewer.claims[0].verdict == "partly"
    assert f"{ours} separations at T = 0.2 s against the paper's {ours - 1}" in fewer.notes


def test_every_figure_of_the_paper_has_a_study():
    from compare.studies import NAMES
    from compare.studies.judge import JUDGES
    assert set(studies.STUDIES) == {"fig5", "fig6_7", "fig8", "fig9_10", "fig11", "fig12",
                                    "fig13", "fig14", "fig15"}
    # the names the command line offers, and every study judged, drawn and worded
    assert tuple(studies.STUDIES) == NAMES == tuple(JUDGES) == tuple(studies.DRAW)
    assert tuple(studies.WORDS) == NAMES == tuple(studies.TITLES)


def _fig14_data(peak_period: float, small_at_01: bool):
    """Fig 14's table by hand: a collision force peaking at `peak_period` over 0.1-0.5 s,
    small (or not) at 0.1 s."""
    from compare.studies.compute import PERIODS_11_14, StudyData
    periods = np.array(PERIODS_11_14)
    force = 1e6 * np.exp(-((periods - peak_period) / 0.05) ** 2)
    if not small_at_01:
        force = np.maximum(force, 0.5e6)
    table = pd.DataFrame({"solver": "analytic", "period": periods, "vh": 0.65,
                          "shear_key_force_N": force})
    return StudyData("fig14", table)


@pytest.mark.parametrize("peak_period, small_at_01, expected", [
    (0.25, True, "agrees"), (0.4, True, "partly"), (0.4, False, "differs")])
def test_a_judge_reads_its_verdict_from_the_table(peak_period, small_at_01, expected):
    """Fig 14's judge on tables made by hand: the paper's peak period (0.25 s) met, missed
    with a small force at 0.1 s, missed outright; its numbers are the table's."""
    from compare.studies import judge
    judged = judge.fig14(_fig14_data(peak_period, small_at_01))
    (finding,) = judged.findings
    assert finding.verdict == expected
    assert finding.ours["peak_period_s"] == pytest.approx(peak_period)
    assert finding.ours["peak_MN"] == pytest.approx(1.0)
    assert judged.spot is None
