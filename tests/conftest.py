"""Shared fixtures. OpenSees keeps one global domain: wipe it around every test."""
import os

import openseespy.opensees as ops
import pytest
from hypothesis import settings

from bridge import Bridge


@pytest.fixture(autouse=True)
def _wipe_opensees():
    ops.wipe()
    yield
    ops.wipe()


@pytest.fixture(autouse=True)
def _no_validity_maps(tmp_path_factory, monkeypatch):
    """Every test looks for the reduced model's validity maps in an empty folder of its own
    (`compare.envelope.inside.MAPS`), not in reports/, whose maps a developer's runs left:
    a test's output must not depend on them."""
    import compare.envelope.inside as inside
    monkeypatch.setattr(inside, "MAPS", tmp_path_factory.mktemp("maps"))


@pytest.fixture(scope="session")
def baseline() -> Bridge:
    return Bridge.baseline()


@pytest.fixture(scope="session")
def run_cases():
    """`compare.run.cases.run_unique` through one memo for the whole test session, so no case (an
    OpenSees one above all) is solved twice by different test modules."""
    from compare.run.cases import case_key, run_unique
    memo = {}

    def run(cases):
        new = [case for case in cases if case_key(case) not in memo]
        for case, resp in zip(new, run_unique(new, progress=False)):
            memo[case_key(case)] = resp
        return [memo[case_key(case)] for case in cases]
    return run


# Property tests draw a fixed sequence of examples by default, so a CI run is reproducible
# and a red run can be re-run to the same failure; `make explore` draws fresh random
# examples, more of them, to look for new counterexamples (pin each one with @example).
settings.register_profile("default", derandomize=True, max_examples=20)
settings.register_profile("explore", derandomize=False, max_examples=500)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


#: T = 0.3 s: without keys the bearing deforms up to 136 mm, the gap is 50 mm
KEYED_MOTION = dict(period=0.3)


@pytest.fixture(scope="session")
def keyed_runs(baseline, run_cases):
    """The keyed T = 0.3 s case by every solver of the registry, and OpenSees without keys:
    {solver: Response, "opensees, no keys": Response}."""
    from bridge import GroundMotion
    from compare.run.cases import Case
    from compare.run.solvers import SOLVERS
    motion = GroundMotion.harmonic(**KEYED_MOTION)
    cases = {name: Case(baseline, motion, name, {"shear_keys": True}) for name in SOLVERS}
    cases["opensees, no keys"] = Case(baseline, motion, "opensees")
    return dict(zip(cases, run_cases(list(cases.values()))))


#: the mesh of a map's runs in the tests: both sides of every comparison share it, so the
#: modelling error it measures is that of `compare.envelope.analysis.MESH` (to 0.05 % of
#: the paper's base moment with every physics on, 0.2 g) at a fifth of the fibre runs' cost
COARSE_MAP_MESH = {"elements_per_span": 4, "pier_elements": 2, "max_step": 1e-3}


@pytest.fixture
def coarse_map_mesh(monkeypatch):
    """Maps drawn on `COARSE_MAP_MESH` while the test runs."""
    from compare.envelope import analysis
    monkeypatch.setattr(analysis, "MESH", COARSE_MAP_MESH)
