"""Where the reduced model holds: its error against OpenSees with the physics it leaves out,
over the intensity and V/H of a harmonic motion or a record (`python -m compare envelope
[SPEC]`; docs/model.md §7).

`analysis` samples the intensity adaptively at each V/H and measures, per quantity and
omitted physics, the reduced model's error and the intensity at which it leaves 2, 5 and
10 %; `page` writes what it found (reports/envelope_T<period>/ or envelope_record_<name>/
for the baseline); `spec`
reads a map's TOML file; `inside` says whether a case lies inside a map, and its error.
"""
from compare.envelope.analysis import Envelope, run

__all__ = ["Envelope", "run"]
