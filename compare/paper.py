"""Published numbers of the paper, as named data (seeds/000_d899da16b6807f3e.txt)."""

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
