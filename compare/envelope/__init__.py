"""Where the reduced model holds: its error against OpenSees with the physics it leaves out,
over the intensity (`python -m compare envelope`; docs/model.md §7).

`analysis` samples the intensity adaptively and measures, per quantity and omitted physics,
the reduced model's error and the intensity at which it leaves 2, 5 and 10 %; `page`
writes what it found (reports/envelope/ for the baseline).
"""
from compare.envelope.analysis import Envelope, run

__all__ = ["Envelope", "run"]
