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
