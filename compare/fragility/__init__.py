"""Record suites and fragility: how likely a bridge is to reach each limit state at an
intensity, from the analytic solver's runs, verified by OpenSees on a subset.

`run` is the whole study (records -> runs -> fits -> page); its parts are
`suite` (the records), `intensity` (the intensity measures), `limits` (the limit states),
`study` (the study file), `runs` (the runs as rows), `fit` (the lognormal fits),
`analysis` (the study run and judged) and `page` (what is written).
"""
from __future__ import annotations

from pathlib import Path

from compare.fragility.fit import FitError, Lognormal, fit_lognormal
from compare.fragility.limits import DEFAULTS, LimitState
from compare.fragility.study import Study

__all__ = ["run", "fit_lognormal", "Lognormal", "FitError", "LimitState", "DEFAULTS",
           "Study", "default_out"]


def default_out(study: Study, bridge, suite=None) -> Path:
    """reports/fragility_<suite>/ for the baseline bridge, reports/<bridge>/fragility_<suite>/
    for another (`compare.run.paths.default_folder`)."""
    from compare.run.paths import default_folder
    name = study.suite if study.suite and not study.records else "records"
    if suite is not None:
        name = suite.name
    return default_folder(Path(name), bridge, "fragility")


def run(study: Study | None = None, bridge=None, out=None, executor=None, cache="default",
        progress: bool = True, suite=None):
    """Run `study` (default: `Study()`, the synthetic suite) on `bridge` (default: the
    baseline) and write its page into `out` (default `default_out`). `suite` : a
    `suite.Suite` of one's own records instead of the study's. Returns
    (`analysis.Result`, {kind: path})."""
    from bridge import Bridge

    from compare.fragility import analysis, page
    from compare.run.paths import DEFAULT_CACHE
    study = study or Study()
    bridge = bridge or Bridge.baseline()
    out = Path(out) if out is not None else default_out(study, bridge, suite)
    result = analysis.run(study, bridge, executor=executor,
                          cache=DEFAULT_CACHE if cache == "default" else cache,
                          progress=progress, suite=suite)
    return result, page.write(result, out)
