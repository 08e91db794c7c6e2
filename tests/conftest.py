"""Shared fixtures. OpenSees keeps one global domain: wipe it around every test."""
import openseespy.opensees as ops
import pytest

from bridge import Bridge


@pytest.fixture(autouse=True)
def _wipe_opensees():
    ops.wipe()
    yield
    ops.wipe()


@pytest.fixture(scope="session")
def baseline() -> Bridge:
    return Bridge.baseline()
