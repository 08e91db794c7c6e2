# One-command set-up: each target creates .venv, installs the project with its test extras,
# and makes sure the system BLAS/LAPACK that openseespy's Linux wheel links against is present.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: verify figures audit fragility envelope test test-all test-kernels explore bench readme clean sysdeps

verify: $(STAMP)
	$(PY) -m compare verify

# The paper's Figs 5-15 regenerated (analytic; add ARGS=--opensees for spot checks).
figures: $(STAMP)
	$(PY) -m compare figures $(ARGS)

# The paper's reported numbers fitted group by group, with the conflict matrix.
# Run it before `make figures`, whose page links each differing claim to its finding.
audit: $(STAMP)
	$(PY) -m compare audit $(ARGS)

# Fragility of the baseline bridge over the shipped synthetic near-fault suite, with
# OpenSees on a subset (reports/fragility_synthetic/; docs/fragility.md).
fragility: $(STAMP)
	$(PY) -m compare fragility --study examples/fragility-synthetic.toml $(ARGS)

# Where the reduced model holds on the paper's bridge: its error against OpenSees with the
# physics it leaves out, over intensity and V/H (reports/envelope_T0.2/; docs/model.md §7).
envelope: $(STAMP)
	$(PY) -m compare envelope examples/envelope.toml $(ARGS)

# Two workers, each taking whole test files (their module fixtures run once).
test: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadfile

# The slow OpenSees convergence studies as well (minutes, not part of CI's budget).
test-all: $(STAMP)
	$(PY) -m pytest -q -m "slow or not slow"

# Property tests with fresh random examples: 500 per property, 1000 for switching, fewer
# for the OpenSees ones (about 8 minutes when all pass; shrinking takes longer).
explore: $(STAMP)
	HYPOTHESIS_PROFILE=explore $(PY) -m pytest -q tests/test_properties.py

# Every shell command of the README run as written, in a copy of the tracked files
# (tools/readme_commands.py; minutes: it verifies two bridges and fits an audit).
readme: $(STAMP)
	$(PY) tools/readme_commands.py

# Speed of both solvers as ratios measured in one run (prints it and writes
# reports/bench.md; never a test).
bench: $(STAMP)
	$(PY) bench/benchmark.py

sysdeps:
	@$(PYTHON) tools/check_sysdeps.py

$(STAMP): pyproject.toml tools/check_sysdeps.py
	@$(PYTHON) tools/check_sysdeps.py
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[test,dask]"
	@touch $(STAMP)

clean:
	rm -rf $(VENV) reports/*.csv reports/*.md.tmp reports/*.png reports/*.json reports/.cache reports/fragility_*

# The tests whose tolerances round-off decides (regression baselines, the compiled loop
# against the numpy driver), once per OpenBLAS kernel, with numba off and on one BLAS
# thread: what another processor would give (docs/tests.md, "How tolerances are set").
# A kernel this processor cannot run (SkylakeX needs AVX-512) is said and skipped.
ROUNDOFF_TESTS := tests/test_switched.py tests/test_basis.py tests/test_expsum.py tests/test_multispan_compiled.py \
                  tests/test_verify_regression.py tests/test_table1_regression.py tests/test_chaos.py \
                  tests/test_multispan_energy.py tests/test_shear_keys.py tests/test_replay.py \
                  "tests/test_odd_inputs.py::test_a_chaotic_record_is_checked_up_to_its_own_horizon"
test-kernels: $(STAMP)
	@for kernel in Haswell SkylakeX Zen Sandybridge Prescott; do \
	  if ! OPENBLAS_CORETYPE=$$kernel $(PY) -c "import numpy; numpy.ones((64, 64)) @ numpy.ones((64, 64))" 2>/dev/null; then \
	    echo "OPENBLAS_CORETYPE=$$kernel: this processor cannot run it, skipped"; continue; fi; \
	  echo "OPENBLAS_CORETYPE=$$kernel"; \
	  OPENBLAS_CORETYPE=$$kernel $(PY) -m pytest -q -p no:cacheprovider $(ROUNDOFF_TESTS) || exit 1; \
	done
	NUMBA_DISABLE_JIT=1 $(PY) -m pytest -q -p no:cacheprovider $(ROUNDOFF_TESTS)
	OPENBLAS_NUM_THREADS=1 $(PY) -m pytest -q -p no:cacheprovider $(ROUNDOFF_TESTS)
	OPENBLAS_NUM_THREADS=2 $(PY) -m pytest -q -p no:cacheprovider $(ROUNDOFF_TESTS)
