"""Published numbers of the paper ("A state-switching PDE model for contact separation
induced response amplification in girder bridges under bidirectional seismic excitation")
as named data, and the same numbers as fit targets in the workbench's terms (`Target`, `GROUPS`)."""
from dataclasses import dataclass, field

#: Table 1: pier-top peak horizontal displacement [mm], analytic and OpenSees, and the
#: relative error [%] the paper prints (analytic value as reference), by excitation period [s].
TABLE1 = {
    0.1: {"analytic_mm": 4.68, "opensees_mm": 5.10, "error_pct": 8.97},
    0.2: {"analytic_mm": 47.40, "opensees_mm": 49.19, "error_pct": 3.77},
    0.4: {"analytic_mm": 69.62, "opensees_mm": 75.54, "error_pct": 8.50},
}

#: §3.1.1: separation at T = 0.2 s (girder above the pier top on seven occasions, F_min = 0),
#: none at T = 0.1 s and 0.5 s; peak horizontal relative displacement 44.98 mm without and
#: 77.15 mm with vertical excitation at T = 0.2 s.
SEPARATION_CLAIM = {0.1: False, 0.2: True, 0.5: False}

#: Numbers the paper states for its figures (§3.1-3.2), by figure. Lengths in mm, forces in
#: MN, moments in MN m, times in s, amplitudes in g.
FIGURES = {
    "fig5": {"separations_at_0.2": 7, "no_vertical_mm": 44.98, "with_vertical_mm": 77.15},
    "fig6": {"contact_force_fixed_MN": 46.1, "contact_force_dynamic_MN": 50.6,
             "dynamic_mm": 113.8, "dynamic_over_fixed": 1.48},
    "fig7": {"peak_period_s": 0.3},
    "fig8": {"t_cr_0.1_mm": 107.12, "t_cr_0.15_mm": 116.19, "band_over_dmax": (2.0, 2.5)},
    "fig9": {"L30_mm": 49.1, "L50_mm": 134.2},
    "fig10": {"diverges_from_span_m": 30.0, "no_vertical_peak_span_m": 40.0},
    "fig11": {"peak_period_s": 0.25, "peak_moment_MN_m": 8.38, "dcr": 1.73},
    "fig13": {"onset_s": 0.472, "peak_MN": 3.94, "end_s": 0.518},
    "fig14": {"peak_period_s": 0.25},
    "fig15": {"exceeds_capacity_at_g": 0.4},
}


# ---- the paper's numbers as fit targets ------------------------------------------

#: What a target measures: the peak of a `Response` column, a count or first time of its
#: events, a natural period of the model, or the excitation period of a column's largest peak.
QUANTITIES = ("peak", "separations", "first_separation", "first_impact", "first_release",
              "period", "peak_period", "peak_span")
#: `compare.run.sweep.summarize` key of each column a "peak" target may read.
SUMMARY_KEYS = {"pier_top_y": "pier_top_y_m", "girder_y": "girder_y_m",
                "bearing_y": "bearing_y_m", "contact_force": "max_contact_force_N",
                "pier_base_moment": "pier_base_moment_N_m",
                "shear_key_force": "shear_key_force_N", "dcr_moment": "dcr_moment",
                "dcr_shear_key": "dcr_shear_key"}
#: "relative displacement" in the paper's words: read both ways, the fit keeps the closer.
RELATIVE = ("girder_y", "bearing_y")
#: Excitation periods [s] a "peak_period" target scans, spans [m] a "peak_span" one (the
#: paper's figures' ranges).
PEAK_PERIODS_S = (0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45)
PEAK_SPANS_M = (20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0)


@dataclass(frozen=True)
class Target:
    """One reported number, in the workbench's terms.

    value : the number, SI units (m, N, N m, s; counts and ratios as they are); a
        "peak_period" or "peak_span" target is the excitation period [s] or span [m] at which
        its column peaks, over `PEAK_PERIODS_S` or `PEAK_SPANS_M`
    quantity : one of `QUANTITIES`
    columns : the `Response` column(s) read; several are alternative readings of one
        phrase (`RELATIVE`), and the fit takes the closest. For "period": ("vertical",
        "contact") style (direction, state).
    motion : keywords of `GroundMotion.harmonic`; options : of `analytic.solve`
    bridge : parameters the target fixes itself (a span study's span)
    place : where the paper gives it (table, figure, section)
    """

    name: str
    value: float
    quantity: str
    columns: tuple = ()
    motion: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)
    bridge: dict = field(default_factory=dict)
    place: str = ""

    def __post_init__(self) -> None:
        if self.quantity not in QUANTITIES:
            raise ValueError(f"Target.quantity must be one of {QUANTITIES}, got "
                             f"{self.quantity!r}")
        if self.quantity in ("peak", "peak_period", "peak_span"):
            unknown = [c for c in self.columns if c not in SUMMARY_KEYS]
            if not self.columns or unknown:
                raise ValueError(f"Target {self.name!r}: columns must be some of "
                                 f"{sorted(SUMMARY_KEYS)}, got {self.columns!r}")
        if self.quantity == "period" and (len(self.columns) != 2 or self.columns[0] not in
                                          ("horizontal", "vertical") or self.columns[1] not in
                                          ("contact", "separated")):
            raise ValueError(f"Target {self.name!r}: a period's columns are (direction, "
                             f"state), e.g. ('vertical', 'contact'), got {self.columns!r}")
        if self.quantity not in ("separations",) and not self.value > 0:
            raise ValueError(f"Target {self.name!r}: value must be > 0, got {self.value!r}")
        if self.quantity == "separations" and (self.value < 0 or self.value != int(self.value)):
            raise ValueError(f"Target {self.name!r}: a count must be an integer >= 0, got "
                             f"{self.value!r}")


@dataclass(frozen=True)
class TargetGroup:
    """Targets fitted together, and the free parameters they can inform."""

    name: str
    title: str
    targets: tuple
    free: tuple
    claims: tuple = ()          # the studies (compare.studies.compute names) whose claims these are


_FIXED = dict(vh=0.65)
_SWITCHING = dict(switching="full")
_PAPER_FE = dict(switching="none", damping="dashpot")   # the paper's OpenSees model (§4)
_KEYS = dict(switching="full", shear_keys=True)


def _table1(column: str, options: dict) -> tuple:
    return tuple(Target(f"Table 1 {column} pier top, T = {T:g} s",
                        1e-3 * TABLE1[T][f"{column}_mm"], "peak", ("pier_top_y",),
                        dict(period=T, **_FIXED), options, place="Table 1")
                 for T in TABLE1)


GROUPS = (
    TargetGroup("table1", "Table 1, analytic column (pier top, V/H = 0.65)",
                _table1("analytic", _SWITCHING), ("pier_height", "cap_mass", "span")),
    TargetGroup("table1_fe", "Table 1, OpenSees column, read as the paper's FE model "
                "(linear vertical spring, bearing dashpot)",
                _table1("opensees", _PAPER_FE), ("pier_height", "cap_mass", "span")),
    TargetGroup("vertical", "The vertical period and the contact forces (§3, Fig 6)", (
        Target("first vertical period", 0.23, "period", ("vertical", "contact"),
               place="§3 (T_1v = 0.23 s)"),
        Target("Fig 6 contact force, fixed V/H", 46.1e6, "peak", ("contact_force",),
               dict(period=0.2, **_FIXED), _SWITCHING, place="Fig 6 (T read as 0.2 s)"),
        Target("Fig 6 contact force, dynamic V/H", 50.6e6, "peak", ("contact_force",),
               dict(period=0.2, vh="dynamic"), _SWITCHING, place="Fig 6 (T read as 0.2 s)"),
    ), ("girder_inertia_vertical", "bearing_kz", "pier_height"), ("fig6_7",)),
    TargetGroup("fig5", "Fig 5: separation and the relative displacement at T = 0.2 s", (
        Target("Fig 5 relative displacement without vertical", 44.98e-3, "peak", RELATIVE,
               dict(period=0.2, vh=0.0), _SWITCHING, place="Fig 5, §3.1.1"),
        Target("Fig 5 relative displacement with vertical", 77.15e-3, "peak", RELATIVE,
               dict(period=0.2, **_FIXED), _SWITCHING, place="Fig 5, §3.1.1"),
        Target("Fig 5 separations at T = 0.2 s", 7, "separations", (),
               dict(period=0.2, **_FIXED), _SWITCHING, place="§3.1.1"),
        Target("Fig 5 separations at T = 0.1 s", 0, "separations", (),
               dict(period=0.1, **_FIXED), _SWITCHING, place="§3.1.1"),
        Target("Fig 5 separations at T = 0.5 s", 0, "separations", (),
               dict(period=0.5, **_FIXED), _SWITCHING, place="§3.1.1"),
    ), ("pier_height", "girder_inertia_vertical", "bearing_kz"), ("fig5",)),
    TargetGroup("fig6_7", "Figs 6-7: the dynamic V/H peak and the period of the peak", (
        Target("Fig 6 relative displacement, dynamic V/H", 113.8e-3, "peak", RELATIVE,
               dict(period=0.2, vh="dynamic"), _SWITCHING, place="Fig 6 (T read as 0.2 s)"),
        Target("Fig 7 period of the largest peak", 0.3, "peak_period", ("girder_y",),
               dict(**_FIXED), _SWITCHING, place="Fig 7"),
    ), ("pier_height", "cap_mass"), ("fig6_7",)),
    TargetGroup("fig8", "Fig 8: arrival-time difference (T = 0.2 s, dynamic V/H)", (
        Target("Fig 8 relative displacement, t_cr = 0.1 s", 107.12e-3, "peak", RELATIVE,
               dict(period=0.2, vh="dynamic", delay=0.1), _SWITCHING, place="Fig 8"),
        Target("Fig 8 relative displacement, t_cr = 0.15 s", 116.19e-3, "peak", RELATIVE,
               dict(period=0.2, vh="dynamic", delay=0.15), _SWITCHING, place="Fig 8"),
    ), ("pier_height", "girder_inertia_vertical", "bearing_kz"), ("fig8",)),
    TargetGroup("fig9_10", "Figs 9-10: the span study (T = 0.2 s, dynamic V/H)", (
        Target("Fig 9 relative displacement, L = 30 m", 49.1e-3, "peak", RELATIVE,
               dict(period=0.2, vh="dynamic"), _SWITCHING, dict(span=30.0), place="Fig 9"),
        Target("Fig 9 relative displacement, L = 50 m", 134.2e-3, "peak", RELATIVE,
               dict(period=0.2, vh="dynamic"), _SWITCHING, dict(span=50.0), place="Fig 9"),
        Target("Fig 10 span of the largest peak without vertical", 40.0, "peak_span",
               ("girder_y",), dict(period=0.2, vh=0.0), _SWITCHING, place="Fig 10"),
    ), ("pier_height", "cap_mass"), ("fig9_10",)),
    TargetGroup("fig11", "Fig 11: the pier-base moment at T = 0.25 s", (
        Target("Fig 11 pier-base moment", 8.38e6, "peak", ("pier_base_moment",),
               dict(period=0.25, **_FIXED), _SWITCHING, place="Fig 11"),
    ), ("pier_height", "cap_mass"), ("fig11",)),
    TargetGroup("shear_keys", "Figs 13 and 15: the shear-key collision", (
        Target("Fig 13 first impact", 0.472, "first_impact", (),
               dict(period=0.2, **_FIXED), _KEYS, place="Fig 13"),
        Target("Fig 13 peak collision force", 3.94e6, "peak", ("shear_key_force",),
               dict(period=0.2, **_FIXED), _KEYS, place="Fig 13"),
        Target("Fig 13 end of the first collision", 0.518, "first_release", (),
               dict(period=0.2, **_FIXED), _KEYS, place="Fig 13"),
        Target("Fig 15 DCR_V = 1 at 0.4 g", 1.0, "peak", ("dcr_shear_key",),
               dict(period=0.2, amplitude=0.4 * 9.80665, **_FIXED), _KEYS, place="Fig 15"),
    ), ("shear_key_gap", "pier_height"), ("fig13", "fig15")),
    TargetGroup("fig14", "Fig 14: the period of the largest collision force", (
        Target("Fig 14 period of the largest collision force", 0.25, "peak_period",
               ("shear_key_force",), dict(**_FIXED), _KEYS, place="Fig 14"),
    ), ("shear_key_gap", "pier_height"), ("fig14",)),
)
