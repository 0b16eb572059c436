"""The thesis's printed values (thesis-summary.txt), quoted with their table numbers. These are
references to compare against, never outputs."""

#: Table 2: TVMS of the healthy pair at Q and P (N/m), proposed method and the thesis's COMSOL FEM.
TABLE2 = {
    "Q": {"angle_deg": 1.94, "proposed_N_per_m": 3.65e8, "fem_N_per_m": 3.64e8},
    "P": {"angle_deg": 5.24, "proposed_N_per_m": 2.16e8, "fem_N_per_m": 2.17e8},
}
