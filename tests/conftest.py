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


@pytest.fixture(scope="session")
def baseline() -> Bridge:
    return Bridge.baseline()


# Property tests draw a fixed sequence of examples by default, so a CI run is reproducible
# and a red run can be re-run to the same failure; `make explore` draws fresh random
# examples, more of them, to look for new counterexamples (pin each one with @example).
settings.register_profile("default", derandomize=True, max_examples=20)
settings.register_profile("explore", derandomize=False, max_examples=500)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
