"""OpenSees periods against the exact analytic ones (docs/model.md §7)."""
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


def _element_matrices(add_element) -> tuple[np.ndarray, np.ndarray]:
    """Mass and stiffness [SI] of one free, inclined 3D beam element built by add_element()."""
    import openseespy.opensees as ops
    from fem.model import assembled_matrix
    matrices = []
    for factors in ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)):       # M, then K
        ops.wipe()
        ops.model("basic", "-ndm", 3, "-ndf", 6)
        ops.node(1, 0.0, 0.0, 0.0)
        ops.node(2, 1.5, 0.7, -2.0)
        ops.geomTransf("Linear", 1, 0.3, 1.0, 0.2)
        add_element()
        matrices.append(assembled_matrix(*factors)[0])
    ops.wipe()
    return matrices[0], matrices[1]


def test_mass_carrier_gives_the_cmass_element_matrices_to_round_off():
    # fem.model._beam puts the consistent mass on a twin element (formed once, not at
    # every step): mass and stiffness must be elasticBeamColumn -cMass's, in every direction
    # (an inclined element with all 12 degrees of freedom free, torsion included)
    import openseespy.opensees as ops
    from fem.model import Mesh, _beam
    section = (2.3, 3.1e10, 1.3e10, 0.9, 0.4, 0.7, 1)
    rho = 7.9e3
    mass_ref, stiff_ref = _element_matrices(lambda: ops.element(
        "elasticBeamColumn", 1, 1, 2, *section, "-mass", rho, "-cMass"))
    mass, stiff = _element_matrices(lambda: _beam(Mesh(), 1, 1, 2, *section, rho, 50_000))
    np.testing.assert_allclose(mass, mass_ref, rtol=0, atol=1e-12 * np.abs(mass_ref).max())
    np.testing.assert_allclose(stiff, stiff_ref, rtol=0, atol=1e-9 * np.abs(stiff_ref).max())


def test_damped_modes_are_mass_normalised(baseline):
    # ops.modalDamping applies 2 zeta omega (phi^T M v) M phi, exact only for phi^T M phi = 1:
    # LAPACK's dense solver returned vectors normalised to 2e-4 .. 1.5 % only (a damping
    # off by as much), the ARPACK ones that fem.eigen.eigen_analysis uses are exact
    import openseespy.opensees as ops
    from fem.eigen import eigen_analysis
    from fem.model import Mesh, assembled_matrix, build
    build(baseline, Mesh(), bearing=True)
    mass, dofs = assembled_matrix()
    n = mass.shape[0]
    count = 40
    eigen_analysis(build(baseline, Mesh(), bearing=True), count)
    norms = []
    for k in range(1, count + 1):
        phi = np.zeros(n)
        for node, eqs in dofs.items():
            for value, eq in zip(ops.nodeEigenvector(node, k), eqs):
                if eq >= 0:
                    phi[eq] = value
        norms.append(phi @ mass @ phi)
    ops.wipe()
    np.testing.assert_allclose(norms, 1.0, rtol=1e-9)
