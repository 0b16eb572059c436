"""The thesis's printed values (thesis-summary.txt), quoted with their table numbers. These are
references to compare against, never outputs."""

#: Table 2: TVMS of the healthy pair at Q and P (N/m), proposed method and the thesis's COMSOL FEM.
TABLE2 = {
    "Q": {"angle_deg": 1.94, "proposed_N_per_m": 3.65e8, "fem_N_per_m": 3.64e8},
    "P": {"angle_deg": 5.24, "proposed_N_per_m": 2.16e8, "fem_N_per_m": 2.17e8},
}

#: Table 3: crack depth (%), crack length (mm), minimum TVMS (N/m), reduction vs healthy (%).
TABLE3 = [(10, 0.53, 2.01e8, 6.94), (30, 1.60, 1.68e8, 22.2), (50, 2.66, 1.28e8, 40.7), (70, 3.72, 0.58e8, 73.1)]

#: Table 4: pitting level, number of pits, minimum TVMS (N/m), reduction vs healthy (%).
TABLE4 = [("slight", 4, 1.88e8, 12.9), ("moderate", 7, 1.41e8, 34.7), ("severe", 14, 1.02e8, 52.8)]

#: Table 5 angles (driving-gear rotation, deg).
TABLE5_ANGLES_DEG = {"Q": 1.94, "P": 5.24}

#: Table 5: pitting level, crack length (mm, Table 3), proposed TVMS at Q and at P (N/m).
TABLE5 = [
    ("slight", 0.53, 3.62e8, 1.93e8), ("slight", 1.60, 3.54e8, 1.71e8),
    ("slight", 2.66, 3.36e8, 1.30e8), ("slight", 3.72, 2.92e8, 0.60e8),
    ("moderate", 0.53, 3.63e8, 1.41e8), ("moderate", 1.60, 3.54e8, 1.29e8),
    ("moderate", 2.66, 3.34e8, 1.05e8), ("moderate", 3.72, 2.92e8, 0.56e8),
    ("severe", 0.53, 3.63e8, 1.41e8), ("severe", 1.60, 3.54e8, 1.29e8),
    ("severe", 2.66, 3.33e8, 1.05e8), ("severe", 3.72, 2.92e8, 0.56e8),
]
