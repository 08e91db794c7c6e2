"""The named studies (issue 7): one cheap study end to end, and the registry's claims."""
from compare import studies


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
    # the paper's separation statement holds for the baseline (issue 3 checks it too)
    assert result.claims[0].verdict in ("agrees", "partly")


def test_every_figure_of_the_paper_has_a_study():
    assert set(studies.STUDIES) == {"fig5", "fig6_7", "fig8", "fig9_10", "fig11", "fig12",
                                    "fig13", "fig14", "fig15"}
