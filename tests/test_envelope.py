"""`python -m compare envelope`: the reduced model's error against OpenSees with the physics
it leaves out, over the intensity. The sampling and the boundaries on tables made by hand,
then one small map of the paper's bridge, whose physics the numbers must show."""
import json

import pandas as pd
import pytest

from compare.cli import main
from compare.envelope import analysis


def _samples(errors: dict[float, float]) -> pd.DataFrame:
    return pd.DataFrame([{"pga_g": g, "option": "fibre pier", "quantity": "pier_top_y",
                          "reduced": 1.0, "full": 1.0, "error_pct": e}
                         for g, e in errors.items()])


def test_a_crossing_is_refined_at_the_geometric_mean_of_its_bracket():
    samples = _samples({0.1: 1.0, 0.4: 3.0, 0.8: 4.0})
    assert analysis.crossings(samples) == [0.2]              # 2 % crossed between 0.1 and 0.4
    assert analysis.crossings(_samples({0.1: 1.0, 0.4: 1.5})) == []


def test_a_boundary_is_interpolated_in_log_intensity_or_said_to_lie_outside():
    b = analysis.boundaries(_samples({0.1: -1.0, 0.4: -3.0, 0.8: -12.0}))
    at = b.set_index("level_pct")
    # |error| from 1 to 3 % over 0.1 -> 0.4 g: 2 % halfway in log, at 0.2 g
    assert at.loc[2.0, "pga_g"] == pytest.approx(0.2, rel=1e-12)
    assert at.loc[2.0, "where"] == "between" and at.loc[10.0, "where"] == "between"
    assert 0.4 < at.loc[10.0, "pga_g"] < 0.8
    beyond = analysis.boundaries(_samples({0.1: 0.5, 0.4: 1.0})).set_index("level_pct")
    assert beyond.loc[2.0, "where"] == "beyond"
    below = analysis.boundaries(_samples({0.1: 30.0, 0.4: 40.0})).set_index("level_pct")
    assert below.loc[10.0, "where"] == "below" and below.loc[10.0, "pga_g"] == 0.1


def test_a_small_map_of_the_paper_bridge_shows_its_physics(tmp_path, capsys):
    """Two intensities and one round on the paper's stocky pier: P-Delta never moves the
    pier top by 2 %; the fibre pier, which cracks and yields, leaves the elastic pier's
    base moment more than 10 % too high at 0.4 g (the elastic one goes past its capacity);
    the page and its JSON carry the boundaries it found."""
    out = tmp_path / "envelope"
    assert main(["envelope", "--pga", "0.1", "0.4", "--rounds", "1", "--t-end", "0.6",
                 "--no-cache", "--quiet", "--out", str(out)]) == 0
    samples = pd.read_csv(out / "envelope.csv")
    assert set(samples.option) == set(analysis.OPTIONS)
    pdelta = samples[(samples.option == "P-Delta") & (samples.quantity == "pier_top_y")]
    assert (pdelta.error_pct.abs() < 2.0).all()
    fibre = samples[(samples.option == "fibre pier") & (samples.quantity == "pier_base_moment")
                    & (samples.pga_g == 0.4)]
    assert fibre.error_pct.iloc[0] > 10.0
    found = json.loads((out / "envelope.json").read_text())
    assert len(found["boundaries"]) == len(analysis.OPTIONS) * 5 * 3
    assert found["runs"] == len(found["intensities_g"]) * (1 + len(analysis.OPTIONS))
    page = (out / "envelope.md").read_text()
    assert "## The intensity at which the error leaves each level" in page
    assert (out / "envelope.png").is_file()
    assert "pier-base moment: fibre pier" in capsys.readouterr().out
