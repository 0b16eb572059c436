"""The thesis's dynamics tables (7-10) for a study: healthy and the 12 compound faults
(crack lengths of Table 3 x slight/moderate/severe pitting), each cell beside the printed value.

Table 7: maximum displacement and acceleration; Table 8: spectrum amplitude near 2 f_m (the
thesis probes 1857 Hz, which is no spectral line: the bin nearest 1857 Hz is reported, and the
nearest line of the faulty member's rotation beside it); Tables 9-10: % change of the crest
factor and the skewness against the healthy gear, for the displacement and the acceleration.
Every case records two revolutions of the faulty member after the settling time.
"""
from report import dynamics, faults, signals, thesis_values

LEVELS = ("slight", "moderate", "severe")


def cases(study):
    """(label, study) of the healthy gear and the 12 combinations."""
    out = [("healthy", faults.case(study))]
    for level in LEVELS:
        for _, mm, _, _ in thesis_values.TABLE3:
            out.append((f"{level}+{mm:.2f}",
                        faults.case(study, mm, level)))
    return out


def summaries(study, probe_hz=1857.0, progress=None):
    """Vibration summary (signals.summary) of every case, keyed by label."""
    out = {}
    for label, st in cases(study):
        if progress:
            progress(f"dynamics: {label}")
        t = dynamics.timing(st)
        out[label] = signals.summary(dynamics.simulate(st, 2 * t["fault_revolution_s"]), st, probe_hz)
    return out


def _cell(computed, printed):
    return {"computed": computed, "thesis": printed,
            "deviation_pct": None if printed is None else 100.0 * (computed / printed - 1.0)}


def tables(study, progress=None):
    """Tables 7-10 as data."""
    s = summaries(study, progress=progress)
    healthy = s["healthy"]
    t7, t8, t9, t10 = [], [], [], []
    t7.append({"case": "healthy", "displacement_m": _cell(healthy["max_displacement_m"], thesis_values.TABLE7["healthy"][0]),
               "acceleration_m_s2": _cell(healthy["max_acceleration_m_s2"], thesis_values.TABLE7["healthy"][1])})
    for level in LEVELS:
        for _, mm, _, _ in thesis_values.TABLE3:
            label = f"{level}+{mm:.2f}"
            c = s[label]
            d7, a7 = thesis_values.TABLE7[label]
            d8, a8 = thesis_values.TABLE8[label]
            cf9, sk9 = thesis_values.TABLE9[label]
            cf10, sk10 = thesis_values.TABLE10[label]
            change = lambda key: 100.0 * (c[key] / healthy[key] - 1.0)
            t7.append({"case": label, "displacement_m": _cell(c["max_displacement_m"], d7),
                       "acceleration_m_s2": _cell(c["max_acceleration_m_s2"], a7)})
            t8.append({"case": label, "displacement_m": _cell(c["probe_amplitude_displacement_m"], d8),
                       "acceleration_m_s2": _cell(c["probe_amplitude_acceleration_m_s2"], a8),
                       "line_displacement_m": c["nearest_line_amplitude_displacement_m"],
                       "line_acceleration_m_s2": c["nearest_line_amplitude_acceleration_m_s2"],
                       "line_Hz": c["nearest_line_displacement_Hz"]})
            t9.append({"case": label, "crest_factor_pct": _cell(change("crest_factor_displacement"), cf9),
                       "skewness_pct": _cell(change("skewness_displacement"), sk9),
                       "sideband_index": c["sideband_index_displacement"]})
            t10.append({"case": label, "crest_factor_pct": _cell(change("crest_factor_acceleration"), cf10),
                        "skewness_pct": _cell(change("skewness_acceleration"), sk10),
                        "sideband_index": c["sideband_index_acceleration"]})
    return {"table7": t7, "table8": t8, "table9": t9, "table10": t10, "summaries": s}
