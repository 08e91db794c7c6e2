"""`python -m compare envelope`: the reduced model's error against OpenSees with the physics
it leaves out, over the intensity and V/H. The sampling and the boundaries on tables made
by hand, then one small map of the paper's bridge, whose physics the numbers must show
(the estimate between samples and the runners: tests/test_envelope_inside.py)."""
import json

import pandas as pd
import pytest

from compare.cli import main
from compare.envelope import analysis


def _samples(errors: dict[float, float], vh: float = 0.65) -> pd.DataFrame:
    return pd.DataFrame([{"pga_g": g, "vh": vh, "option": "fibre pier",
                          "quantity": "pier_top_y", "reduced": 1.0, "full": 1.0,
                          "error_pct": e} for g, e in errors.items()])


def test_a_crossing_is_refined_at_the_geometric_mean_of_its_bracket_along_its_vh():
    samples = _samples({0.1: 1.0, 0.4: 3.0, 0.8: 4.0})
    assert analysis.crossings(samples) == [(0.2, 0.65)]    # 2 % crossed between 0.1 and 0.4
    assert analysis.crossings(_samples({0.1: 1.0, 0.4: 1.5})) == []
    # each V/H refined where its own error crosses, not where another's does
    two = pd.concat([_samples({0.1: 1.0, 0.4: 1.5}, 0.0), _samples({0.1: 1.0, 0.4: 3.0}, 1.5)])
    assert analysis.crossings(two) == [(0.2, 1.5)]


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


def test_a_small_map_of_the_paper_bridge_shows_its_physics(tmp_path, capsys, monkeypatch,
                                                          coarse_map_mesh):
    """Two intensities and one round on the paper's stocky pier: P-Delta never moves the
    pier top by 2 %; the fibre pier, which cracks and yields, leaves the elastic pier's
    base moment more than 10 % too high at 0.4 g (the elastic one goes past its capacity);
    the page and its JSON carry the boundaries it found."""
    import compare.envelope.inside as inside
    monkeypatch.setattr(inside, "MAPS", tmp_path)
    out = tmp_path / "envelope_T0.2"              # where `case` looks for the baseline's map
    assert main(["envelope", "--pga", "0.1", "0.4", "--rounds", "1", "--t-end", "0.4",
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
    # every point each option and the reduced model, the check round's the reduced model
    # and every physics together (the midpoint of each interval no round split)
    checks = {s["pga_g"] for s in found["samples"] if s["check"]}
    assert found["runs"] == (len(found["intensities_g"]) - len(checks)) * (
        1 + len(analysis.OPTIONS)) + 2 * len(checks)
    page = (out / "envelope.md").read_text()
    assert "## The intensity at which the error leaves each level" in page
    assert (out / "envelope.png").is_file()
    assert "pier-base moment: fibre pier" in capsys.readouterr().out
    # a case inside the map is given its estimated error; one beyond it is told so
    capsys.readouterr()
    assert main(["case", "--period", "0.2", "--amplitude", "0.2g", "--t-end", "0.6"]) == 0
    said = capsys.readouterr().out
    assert "validity: inside the map" in said and "pier-base moment +" in said
    assert main(["case", "--period", "0.2", "--amplitude", "0.6g", "--t-end", "0.6"]) == 0
    assert "validity: outside the map" in capsys.readouterr().out
    assert main(["case", "--period", "0.3"]) == 0
    assert "validity" not in capsys.readouterr().out           # no map at T = 0.3 s
    # a sweep says how many of its cases the map reaches
    grid = tmp_path / "grid.toml"
    grid.write_text('name = "grid"\n[motion]\nperiod = [0.2, 0.3]\n'
                    'amplitude = [1.96133, 5.8840]\nt_end = [0.6]\n')
    assert main(["sweep", str(grid), "--no-cache", "--quiet", "--out",
                 str(tmp_path / "grid.csv")]) == 0
    assert "validity: 1 of 4 cases inside a map of the reduced model's validity (largest " \
           "estimated error" in (said := capsys.readouterr().out)
    assert ", 1 beyond it, 2 not mapped" in said


def test_a_map_of_another_bridge_or_motion_says_so(tmp_path):
    from bridge import Bridge, GroundMotion
    from compare.envelope import inside
    path = inside.map_file(Bridge.baseline(), 0.2, tmp_path)
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps({"bridge": Bridge.baseline().replace(span=30.0).to_dict(),
                                "vh": 0.65, "samples": []}))
    motion = GroundMotion.harmonic(0.2, vh=0.65)
    assert "another bridge" in inside.inside(Bridge.baseline(), motion, tmp_path).why
    import numpy as np
    t = np.linspace(0.0, 1.0, 101)
    record = GroundMotion.sampled(t, np.sin(2 * np.pi * t / 0.2))
    assert "no map of this record" in inside.inside(Bridge.baseline(), record, tmp_path).why
    other_vh = GroundMotion.harmonic(0.2, vh=1.0)
    path.write_text(json.dumps({"bridge": Bridge.baseline().to_dict(), "vh": 0.65,
                                "samples": []}))
    assert "V/H = 0.65" in inside.inside(Bridge.baseline(), other_vh, tmp_path).why


def test_a_record_map_reaches_its_record_at_any_scale_and_no_other_motion(
        tmp_path, coarse_map_mesh, monkeypatch):
    """`envelope --record --vertical`: the shipped pulse record, its horizontal scaled to
    0.1 and 0.4 g and its vertical to V/H 0.3 and 1.0 times that, the first 0.3 s, every
    physics on. A case of the same record at a sampled point is given that sample's error
    exactly, whether scaled as the map scales it or read with --pga (which keeps the
    record's own V/H, 0.65, between the lines); a V/H or a run beyond the map's, another
    record or a harmonic motion are not given one."""
    import math

    import numpy as np
    from bridge import Bridge, GroundMotion
    from bridge.records import STANDARD_GRAVITY
    from compare.envelope import inside
    h, v = "bridge/data/pulse_H.AT2", "bridge/data/pulse_V.AT2"
    out = tmp_path / "envelope_record_pulse_H"
    assert main(["envelope", "--record", h, "--vertical", v, "--vh", "0.3", "1.0", "--pga",
                 "0.1", "0.4", "--t-end", "0.3", "--rounds", "0", "--no-cache", "--quiet",
                 "-o", str(out)]) == 0
    found = json.loads((out / "envelope.json").read_text())
    assert found["record"]["name"] == "pulse_H" and found["period_s"] is None
    assert "record pulse_H (vertical pulse_V)" in (out / "envelope.md").read_text()
    samples = pd.DataFrame(found["samples"])
    record = analysis.Record(h, v)
    at = record.motion(0.4, 0.3, 0.3)
    assert float(np.max(np.abs(at.ag_h))) == pytest.approx(0.4 * STANDARD_GRAVITY, rel=1e-12)
    assert float(np.max(np.abs(at.ag_v))) == pytest.approx(0.12 * STANDARD_GRAVITY, rel=1e-12)
    estimate = inside.inside(Bridge.baseline(), at, tmp_path)
    assert estimate.mapped, estimate.why
    sampled = samples[(samples.option == "all together") & (samples.pga_g == 0.4)
                      & (samples.vh == 0.3)].set_index("quantity").error_pct
    for q, (error, u) in estimate.errors.items():
        assert error == pytest.approx(sampled[q], rel=1e-9, abs=1e-9) and u == 0.0, q
    read = GroundMotion.from_at2(h, v, pga=0.2 * STANDARD_GRAVITY, t_end=0.3)
    estimate = inside.inside(Bridge.baseline(), read, tmp_path)
    assert estimate.mapped and "V/H 0.3-1" in estimate.why, estimate.why
    assert "PGA 0.2 g" in estimate.why
    for case, words in ((record.motion(0.2, 1.2, 0.3), "the case at 1.2"),
                        (record.motion(0.2, 0.5, 1.0), "runs to 1 s, the map's runs to 0.3 s"),
                        (GroundMotion.pulse(0.5, 0.3, t_end=0.3), "no map of this record"),
                        (GroundMotion.harmonic(0.2, vh=0.5), "no map of this bridge at T")):
        estimate = inside.inside(Bridge.baseline(), case, tmp_path)
        assert not estimate.mapped and words in estimate.why, estimate.why
    assert not math.isnan(sampled["pier_top_y"])
    # a fragility study of the record says how many of its runs the map reaches: those
    # of its first 0.3 s at levels the map sampled between (0.5 g is beyond it), not
    # those of the whole record (its runs are longer than the map's)
    from compare.fragility import Study, analysis as fragility, page
    from compare.fragility.suite import Suite, SuiteRecord
    monkeypatch.setattr(inside, "MAPS", tmp_path)
    study = Study(levels=(0.15, 0.3, 0.5), methods=("stripes",), fe_checks=0,
                            bootstrap=10)
    for t_end, tallied in ((0.3, (3, 2, 1)), (None, (3, 0, 3))):
        suite = Suite("pulse", (SuiteRecord(
            "pulse_H", GroundMotion.from_at2(h, v, t_end=t_end), h),))
        result = fragility.run(study, Bridge.baseline(), cache=None, progress=False,
                                        suite=suite)
        assert (result.validity.cases, result.validity.inside,
                result.validity.beyond) == tallied, result.validity
        assert result.to_json()["validity"]["inside"] == tallied[1]
    text = page.markdown(result, {k: tmp_path / f"x.{k}" for k in (
        "csv", "curves", "ida", "spectra", "json", "md")})
    assert "**Validity.** 0 of 3 runs inside a map of the reduced model's validity, 3 " \
           "beyond it, 0 not mapped" in text


def test_a_record_spec_is_checked(capsys, tmp_path):
    """A spec file's record files are read from its folder; a vertical file without a
    record, a V/H above 0 without a vertical component, and a period beside a record are
    refused, each by name."""
    from pathlib import Path

    from compare.envelope.spec import Spec
    spec = tmp_path / "map.toml"
    spec.write_text('record = "h.AT2"\nvertical = "v.AT2"\nvh = [0.0, 1.0]\n')
    read = Spec.from_toml(spec)
    assert (read.record, read.vertical) == (tmp_path / "h.AT2", tmp_path / "v.AT2")
    spec.write_text('record = "h.AT2"\nperiod = 0.3\nvh = [0.0]\n')
    with pytest.raises(ValueError, match="period and record: one motion or the other"):
        Spec.from_toml(spec)
    with pytest.raises(ValueError, match="Spec.vertical goes with a record"):
        Spec(vertical=Path("v.AT2"))
    with pytest.raises(ValueError, match="maps V/H = 0 only"):
        Spec(record=Path("h.AT2"), vh=(0.0, 0.5))
    assert Spec(record=Path("h.AT2"), vh=(0.0,)).motion_name == "record_h"
    assert main(["envelope", "--period", "0.3", "--record", "h.AT2"]) == 2
    assert "give --period or --record, not both" in capsys.readouterr().err


def test_maps_are_looked_for_below_the_root_but_not_in_hidden_folders(tmp_path):
    """`inside` finds a map's envelope.json in a folder of the map's name at any depth,
    and does not walk folders whose name starts with a dot (the result cache, a file per
    case run)."""
    from compare.envelope.inside import _map_files
    for folder in ("envelope_T0.2_pier_height", "bridge-a/envelope_T0.2_cap_mass",
                   ".cache/audit/envelope_T0.2_span", "envelope_T0.3_span",
                   "envelope_T0.2_empty"):
        (tmp_path / folder).mkdir(parents=True)
        if not folder.endswith("empty"):
            (tmp_path / folder / "envelope.json").write_text("{}")
    assert _map_files(tmp_path, "envelope_T0.2_*") == [
        tmp_path / "bridge-a/envelope_T0.2_cap_mass/envelope.json",
        tmp_path / "envelope_T0.2_pier_height/envelope.json"]
