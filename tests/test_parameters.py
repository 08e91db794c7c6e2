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
    assert baseline.span == 40.0
    assert baseline.girder_modulus == 12.1e9
    assert baseline.girder_inertia_transverse == 38.0
    assert baseline.pier_area == 3.09
    assert baseline.bearing_kh == 2e9 and baseline.bearing_kz == 2e9
    assert baseline.pier_diameter == pytest.approx(1.984, abs=5e-4)
    assert baseline.pier_inertia == pytest.approx(0.760, abs=5e-4)


def test_assumed_values_are_flagged():
    flagged = set(assumed())
    assert {"span", "pier_height", "cap_mass", "bearing_kz", "girder_inertia_vertical",
            "shear_key_gap", "pier_density"} <= flagged
    assert "girder_modulus" not in flagged
    assert sources()["bearing_kz"].startswith("assumed")
    assert units()["bearing_kz"] == "N/m"


def test_paper_literal_variant_prints_2e6():
    assert Bridge.baseline("paper-literal").bearing_kz == 2e6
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
    assert other.span == 30.0 and baseline.span == 40.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        other.span = 1.0
    assert hash(other) != hash(baseline)
