"""The shared problem definition: the baseline file, variants and validation."""
import dataclasses
import math

import pytest

from bridge import VARIANTS, Bridge, assumed, sources, units
from bridge.baseline import BASELINE_FILE


def test_every_baseline_value_has_unit_and_source():
    for section in ("bridge", "excitation", "analysis"):
        for name, entry in BASELINE_FILE[section].items():
            assert {"value", "unit", "source"} <= set(entry), name
            assert entry["source"].strip(), name


def test_baseline_matches_design_table(baseline):
    # docs/model.md §2, SI units
    assert baseline.span == (40.0, 40.0)
    assert baseline.girder_modulus == 12.1e9
    assert baseline.girder_inertia_transverse == 38.0
    pier = baseline.pier(1)
    assert pier.pier_area == 3.09 and baseline.pier_area == (3.09,)
    assert pier.bearing_kh == 2e9 and pier.bearing_kz == 2e9
    assert pier.pier_diameter == pytest.approx(1.984, abs=5e-4)
    assert pier.pier_inertia == pytest.approx(0.760, abs=5e-4)


def test_parameters_are_typed_as_they_are_and_numbers_broadcast(baseline):
    """Spans are always a tuple of N, per-support values a tuple of N - 1, abutment
    bearings a pair: a number is broadcast on construction, so the paper's bridge given
    with numbers and as sequences is one bridge, and `compact` gives the numbers back."""
    as_sequences = baseline.replace(span=(40.0, 40.0), pier_height=(6.0,))
    assert as_sequences == baseline.replace() and hash(as_sequences) == hash(baseline)
    three = baseline.replace(span=(30.0, 40.0, 30.0))
    assert three.pier_height == (6.0, 6.0) and three.bearing_kz == (2e9, 2e9)
    assert three.compact("pier_height") == 6.0 and three.compact("span") == (30.0, 40.0, 30.0)
    assert baseline.compact("span") == 40.0
    on_bearings = baseline.replace(abutment_bearing_kh=1e9, abutment_bearing_kz=(2e9, 3e9))
    assert on_bearings.abutment_bearing_kh == (1e9, 1e9)
    assert on_bearings.compact("abutment_bearing_kz") == (2e9, 3e9)


def test_assumed_values_are_flagged():
    flagged = set(assumed())
    assert {"span", "pier_height", "cap_mass", "bearing_kz", "girder_inertia_vertical",
            "shear_key_gap", "pier_density"} <= flagged
    assert "girder_modulus" not in flagged
    assert sources()["bearing_kz"].startswith("assumed")
    assert units()["bearing_kz"] == "N/m"


def test_paper_literal_variant_prints_2e6():
    assert Bridge.baseline("paper-literal").bearing_kz == (2e6,)
    assert "paper-literal" in VARIANTS


def test_unknown_variant_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown variant 'nope'"):
        Bridge.baseline("nope")


@pytest.mark.parametrize("name", ["span", "pier_height", "bearing_kh", "bearing_kz",
                                  "girder_modulus", "pier_area", "girder_density",
                                  "shear_key_gap"])
@pytest.mark.parametrize("bad", [0.0, -1.0])
def test_non_positive_values_name_the_field(baseline, name, bad):
    with pytest.raises(ValueError, match=rf"Bridge\.{name} must be > 0"):
        baseline.replace(**{name: bad})


def test_negative_mass_and_bad_types(baseline):
    with pytest.raises(ValueError, match=r"Bridge\.cap_mass must be >= 0"):
        baseline.replace(cap_mass=-1.0)
    with pytest.raises(ValueError, match=r"Bridge\.span must be a number"):
        baseline.replace(span="40")
    with pytest.raises(ValueError, match=r"Bridge\.span must be finite"):
        baseline.replace(span=math.inf)
    with pytest.raises(ValueError, match="bearing_damping_ratio"):
        baseline.replace(bearing_damping_ratio=1.5)
    with pytest.raises(ValueError, match="unknown Bridge parameters"):
        baseline.replace(spam=1.0)


def test_replace_returns_validated_frozen_copy(baseline):
    other = baseline.replace(span=30.0)
    assert other.span == (30.0, 30.0) and baseline.span == (40.0, 40.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        other.span = 1.0
    assert hash(other) != hash(baseline)


def test_supports_are_numbered_one_way_along_the_bridge(tmp_path):
    """0 the left abutment, 1 .. N - 1 the piers, N the right abutment: the paper's pier is
    support 1 in `Bridge.pier`, in both solvers' events and in a user's results; a support
    that is not a pier, or an abutment without bearings, is refused naming the range."""
    import pandas as pd

    import analytic
    import fem
    from bridge import GroundMotion, Response
    paper = Bridge.baseline()
    assert paper.pier_height == (paper.pier(1).pier_height,)
    with pytest.raises(IndexError, match=r"piers at supports 1 \.\. 1 \(0 and 2 are the "
                                         r"abutments\), not 0"):
        paper.pier(0)
    three = paper.replace(span=(30.0, 40.0, 30.0), pier_height=(8.0, 11.0),
                          abutment_bearing_kh=1e9, abutment_bearing_kz=(2e9, 3e9))
    assert three.pier(2).pier_height == 11.0 and three.abutment(3) == (1e9, 3e9)
    with pytest.raises(IndexError, match=r"supports 0 \(left\) and 3 \(right\), not 1"):
        three.abutment(1)
    motion = GroundMotion.harmonic(0.2, t_end=0.8)
    for resp in (analytic.solve(paper, motion), fem.solve(paper, motion)):
        assert resp.events and {e.support for e in resp.events} == {1}
        assert resp.events[0].label == "separation at 1"
    path = tmp_path / "mine.csv"
    pd.DataFrame({"time": [0.0, 0.1, 0.2], "contact_force": [1.0, -1.0, 1.0]}).to_csv(path)
    assert [(e.kind, e.support) for e in Response.from_csv(path).events] == \
        [("separation", 1), ("recontact", 1)]
