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

_CASES = [f"{level}+{mm:.2f}" for level in ("slight", "moderate", "severe") for mm in (0.53, 1.60, 2.66, 3.72)]


def _by_case(rows):
    """Rows listed per crack depth with (slight, moderate, severe) columns -> case -> value."""
    out = {}
    for mm, cells in rows:
        for level, cell in zip(("slight", "moderate", "severe"), cells):
            out[f"{level}+{mm:.2f}"] = cell
    return out


#: Table 7: maximum displacement (m) and acceleration (m/s^2).
TABLE7 = {"healthy": (0.06e-6, 8.43), **_by_case([
    (0.53, [(0.07e-6, 9.25), (0.16e-6, 18.82), (0.17e-6, 19.65)]),
    (1.60, [(0.12e-6, 15.22), (0.25e-6, 29.49), (0.27e-6, 30.81)]),
    (2.66, [(0.35e-6, 36.70), (0.3794e-6, 38.84), (0.3796e-6, 39.76)]),
    (3.72, [(0.65e-6, 56.14), (1.08e-6, 59.75), (1.20e-6, 62.90)])])}

#: Table 8: amplitude at 1857 Hz, displacement (m) and acceleration (m/s^2).
TABLE8 = _by_case([
    (0.53, [(0.002e-6, 0.268), (0.004e-6, 0.419), (0.005e-6, 0.494)]),
    (1.60, [(0.003e-6, 0.439), (0.006e-6, 0.741), (0.007e-6, 0.795)]),
    (2.66, [(0.009e-6, 0.471), (0.010e-6, 1.056), (0.012e-6, 1.057)]),
    (3.72, [(0.019e-6, 1.665), (0.030e-6, 1.793), (0.032e-6, 2.189)])])

#: Tables 9 and 10: % change of crest factor and skewness (displacement; acceleration).
TABLE9 = dict(zip(_CASES, [(1, 50), (2, 550), (7, 800), (14, 3100), (2.6, 300), (4.5, 750), (7.6, 1850), (24, 3600),
                           (3, 600), (5.2, 1050), (8.3, 1900), (26, 4000)]))
TABLE10 = dict(zip(_CASES, [(8.9, 3.4), (71.5, 3.7), (196, 36.2), (226, 80.7), (104, 23.4), (192, 53.5), (220, 73.6),
                            (246, 297), (110, 46.6), (204, 59.3), (235, 81.2), (263, 150)]))
