"""A solver's located switches, as both solvers report them and a result file's contact force
gives them: a leaf module, so that the response container and the result reader share it
without importing the solver contract."""
from __future__ import annotations

from dataclasses import dataclass

#: Event kinds: the bearing's vertical switches and the shear keys' (Eq 1-2, Eq 34).
EVENT_KINDS = ("separation", "recontact", "impact", "release")


@dataclass(frozen=True)
class Event:
    """One switch of a solver's state, located in time.

    kind : one of `EVENT_KINDS`
    time : instant [s]
    side : +1 or -1 for a shear key (the key on the + or - y side), 0 for the bearing
    residual_m, rate_m_s : the switching function and its rate at the located instant
        [m, m/s] (their ratio is the timing error [s]); NaN where a solver does not say
    late : the step prediction missed the crossing and it was switched at the end of
        its step (a time-stepping solver), so `time` is late by less than one step
    support : the support whose bearing or key switched, numbered along the bridge: 0 the
        left abutment, 1 .. N-1 the piers left to right, N the right abutment (the
        paper's two spans: its pier, 1)
    """

    kind: str
    time: float
    side: int = 0
    residual_m: float = float("nan")
    rate_m_s: float = float("nan")
    late: bool = False
    support: int = 1

    def __post_init__(self) -> None:
        if self.kind not in EVENT_KINDS:
            raise ValueError(f"Event.kind must be one of {EVENT_KINDS}, got {self.kind!r}")
        if self.side not in ((0,) if self.kind in ("separation", "recontact") else (-1, 1)):
            raise ValueError(f"Event.side must be 0 for the bearing and +-1 for a shear key, "
                             f"got {self.side!r} for a {self.kind}")
        if isinstance(self.support, bool) or not isinstance(self.support, int) \
                or self.support < 0:
            raise ValueError(f"Event.support must be an integer >= 0, got {self.support!r}")
        object.__setattr__(self, "time", float(self.time))

    @property
    def label(self) -> str:
        """"separation at 1", "recontact at 0", or "key+ impact at 2" / "key- release at
        2" for a shear key: the kind and the support."""
        what = self.kind if not self.side else f"key{'+' if self.side > 0 else '-'} {self.kind}"
        return f"{what} at {self.support}"
