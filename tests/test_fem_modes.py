"""OpenSees periods against the exact analytic ones (DESIGN.md §7, issue 2 acceptance)."""
import numpy as np
import pytest

import analytic
import fem


@pytest.mark.parametrize("direction", ["horizontal", "vertical"])
@pytest.mark.parametrize("state", ["contact", "separated"])
def test_opensees_periods_at_20_elements_per_span_within_0p1_percent(baseline, direction, state):
    exact = analytic.periods(baseline, direction, state, 5)
    fe = fem.periods(baseline, direction, state, 5, elements_per_span=20)
    np.testing.assert_allclose(fe, exact, rtol=1e-3)


@pytest.mark.slow
def test_converged_fe_contact_periods_match_to_1e5(baseline):
    # consistent mass converges as h^4: 80 elements per span, 40 in the pier are converged
    for direction in ("horizontal", "vertical"):
        exact = analytic.periods(baseline, direction, "contact", 5)
        fe = fem.periods(baseline, direction, "contact", 5, elements_per_span=80, pier_elements=40)
        np.testing.assert_allclose(fe, exact, rtol=1e-5)


def test_lumped_mass_converges_at_second_order(baseline):
    exact = analytic.periods(baseline, "horizontal", "contact", 1)[0]
    errors = [abs(fem.periods(baseline, "horizontal", "contact", 1, elements_per_span=n,
                              pier_elements=n // 2, mass="lumped")[0] / exact - 1)
              for n in (10, 20)]
    order = np.log2(errors[0] / errors[1])
    assert 1.7 < order < 2.3


def test_bad_mesh_is_named(baseline):
    with pytest.raises(ValueError, match="elements_per_span"):
        fem.periods(baseline, "horizontal", "contact", 1, elements_per_span=1)
    with pytest.raises(ValueError, match="Mesh.mass"):
        fem.periods(baseline, "horizontal", "contact", 1, mass="heavy")
