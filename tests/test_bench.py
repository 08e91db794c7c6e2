"""The benchmark's analytic tables run (their numbers are measurements, never asserted)."""
import importlib.util
import sys
from pathlib import Path

import pytest

from bridge import Bridge

BENCH = Path(__file__).resolve().parent.parent / "bench"


@pytest.fixture(scope="module")
def benchmark():
    sys.path.insert(0, str(BENCH))
    try:
        spec = importlib.util.spec_from_file_location("benchmark", BENCH / "benchmark.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.path.remove(str(BENCH))


def test_the_span_table_runs_on_every_bridge_it_names(benchmark):
    """Its rows are bridges that exist (a row of an old parameter layout once broke
    `make bench` without a test noticing)."""
    lines = benchmark.multispan_times(Bridge.baseline(), 1)
    assert any(line.startswith("two spans (the paper's)") for line in lines)
    assert any(line.startswith("three spans (examples/)") for line in lines)


def test_the_first_solve_runs_in_a_fresh_copy_of_the_solver(benchmark, monkeypatch, capsys):
    """`first_solve_times` copies analytic/ and bridge/ alone and solves there: the solver
    needs nothing else of the project (numpy's path here, so that nothing compiles)."""
    monkeypatch.setenv("BRIDGE_NUMBA", "0")
    benchmark.first_solve_times()
    wall, unit = benchmark.FIGURES["first solve in a fresh copy, compiling"]
    assert wall > 0.0 and unit == "s"
    assert "with the loops compiled [s]" in capsys.readouterr().out
