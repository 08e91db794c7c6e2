"""The ground motion's effective loads in the OpenSees model (`fem.solver.inertia_loads`):
-M iota from the consistent mass, applied as nodal loads, reproduce UniformExcitation."""
import numpy as np
import openseespy.opensees as ops
import pytest

import fem
import fem.solver as fem_solver
from bridge import Bridge, GroundMotion


def test_inertia_loads_sum_to_the_total_mass():
    bridge = Bridge.baseline()
    pier = bridge.pier(1)
    total = (sum(bridge.span) * bridge.girder_mass_per_length
             + pier.pier_height * pier.pier_mass_per_length + pier.cap_mass)
    for direction, dof in (("horizontal", 1), ("vertical", 2)):
        loads = fem_solver.inertia_loads(bridge)[direction]
        assert sum(force[dof] for _, force in loads) == pytest.approx(-total, rel=1e-12)
        # a uniform translation loads no other translation
        others = [i for i in range(3) if i != dof]
        assert max(abs(force[i]) for _, force in loads for i in others) <= 1e-9 * total


def uniform_excitation(motion, t_grid, loads):
    """The former `fem.solver.ground_series`: OpenSees' UniformExcitation patterns."""
    for tag, (direction, dof) in enumerate((("horizontal", 2), ("vertical", 3)), start=1):
        if not motion.has(direction):
            continue
        t, a = motion.samples(direction, t_grid)
        ops.timeSeries("Path", 10 + tag, "-dt", float(t[1] - t[0]), "-values", *a.tolist())
        ops.pattern("UniformExcitation", 10 + tag, dof, "-accel", 10 + tag)


def cmass_beam(mesh, tag, i, j, area, modulus, shear_modulus, torsion, inertia_y, inertia_z,
               transf, mass, carrier_offset, shear_area=None, integration=None):
    """The beam as OpenSees' own elasticBeamColumn -cMass (the former `fem.model._beam`;
    the reduced physics, no shear area or fibre integration)."""
    assert shear_area is None and integration is None
    ops.element("elasticBeamColumn", tag, i, j, area, modulus, shear_modulus, torsion,
                inertia_y, inertia_z, transf, "-mass", mass, "-cMass")


def test_nodal_loads_reproduce_uniform_excitation(monkeypatch):
    """Linear model (no switching, no damping): the same displacements and contact force
    to round-off, the model's mass carriers and nodal loads against OpenSees' own
    consistent-mass beams under UniformExcitation (which drives ElasticTimoshenkoBeam3d's
    mass at twice the ground acceleration in openseespy 3.7: it subtracts the inertia load
    twice, so the carriers are never used with it). The element end moment differs by
    3e-5: UniformExcitation adds the element's share of the ground inertia to its end
    forces, nodal loads do not."""
    bridge, motion = Bridge.baseline(), GroundMotion.harmonic(0.2, vh=0.65, t_end=0.3)
    ours = fem.solve(bridge, motion, switching="none", damping="none").frame
    monkeypatch.setattr(fem_solver, "ground_series", uniform_excitation)
    monkeypatch.setattr(fem.model, "_beam", cmass_beam)
    theirs = fem.solve(bridge, motion, switching="none", damping="none").frame
    for column in ("girder_y", "pier_top_y", "girder_z", "contact_force"):
        scale = np.max(np.abs(theirs[column]))
        assert np.max(np.abs(ours[column] - theirs[column])) <= 1e-11 * scale
    scale = np.max(np.abs(theirs["pier_base_moment"]))
    assert np.max(np.abs(ours["pier_base_moment"] - theirs["pier_base_moment"])) <= 1e-4 * scale
