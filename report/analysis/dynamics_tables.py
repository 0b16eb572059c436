"""Dynamics tables of a study's fault ladder: the healthy pair and every compound case, each
computed value beside the study's reference values that apply.

Per case (two revolutions of the faulty member on its periodic steady state, with its
stability; the numbers of a case without a stable orbit are None): the maxima of the
displacement and the acceleration; the spectrum amplitude at the probe frequency
(``signals.probe_frequency``; the nearest bin, with the nearest line of the faulty member's
rotation beside it); the % change of the crest factor, the skewness and the kurtosis against
the healthy pair, the sideband index and the indicators themselves, for both signals. The
signals of every case are kept (``simulations``), so that figures show the runs the tables
come from.
"""
from dataclasses import dataclass

from gearfault.analysis import ladder
from gearfault.engine import dynamics, faults, references, signals

SIGNALS = {"displacement": "m", "acceleration": "m_s2"}
INDICATORS = ("crest_factor", "skewness", "kurtosis", "sideband_index", "rms", "fm4", "na4")


@dataclass
class Run:
    """One simulated case: its vibration summary, its sampled signals ({name: (dt, x)}) and timing."""
    summary: dict
    signals: dict
    timing: dict


def cases(study):
    """(crack mm, pitting) of the healthy pair and the compound cases."""
    return [(0.0, "none")] + [(mm, level) for level, mm in ladder.compound_cases(study)]


def simulations(study, progress=None):
    """(probe Hz, {(crack mm, pitting): Run}) of every case."""
    out, probe = {}, None
    for mm, level in cases(study):
        st = faults.case(study, mm, level)
        if progress:
            progress(f"dynamics: {ladder.case_label(mm, level)}")
        t = dynamics.timing(st)
        probe = signals.probe_frequency(st, t) if probe is None else probe
        response = dynamics.simulate(st, 2 * t["fault_revolution_s"])
        out[(mm, level)] = Run(signals.qualified(signals.summary(response, st, probe), response, st),
                               signals.sampled(response, st), response.timing)
    return probe, out


def tables(study, progress=None, runs=None):
    """Rows per case, JSON-ready: maxima, probe amplitudes, indicators and their changes.
    ``runs``: the result of ``simulations`` when the caller already has it."""
    probe, runs = runs or simulations(study, progress)
    s = {k: r.summary for k, r in runs.items()}
    healthy = s[(0.0, "none")]
    refs = study.references

    def cell(quantity, value, mm, level, **where):
        return references.compare(value, references.matching(refs, quantity, mm, level, **where))

    rows = []
    for (mm, level), c in s.items():
        change = lambda key: None if c[key] is None or healthy[key] is None else 100.0 * (c[key] / healthy[key] - 1.0)
        row = {"case": ladder.case_label(mm, level), "crack_mm": mm, "pitting": level,
               "max_displacement_m": cell("max_displacement_m", c["max_displacement_m"], mm, level),
               "max_acceleration_m_s2": cell("max_acceleration_m_s2", c["max_acceleration_m_s2"], mm, level),
               "probe_bin_Hz": c["probe_bin_displacement_Hz"], "line_Hz": c["nearest_line_displacement_Hz"],
               "amplitude_displacement_m": cell("amplitude_displacement_m", c["probe_amplitude_displacement_m"], mm, level,
                                                frequency_Hz=probe),
               "amplitude_acceleration_m_s2": cell("amplitude_acceleration_m_s2", c["probe_amplitude_acceleration_m_s2"],
                                                   mm, level, frequency_Hz=probe),
               "line_amplitude_displacement_m": c["nearest_line_amplitude_displacement_m"],
               "line_amplitude_acceleration_m_s2": c["nearest_line_amplitude_acceleration_m_s2"],
               "sideband_index_displacement_m": c["sideband_index_displacement"],
               "sideband_index_acceleration_m_s2": c["sideband_index_acceleration"],
               "indicators": {f"{ind}_{sig}": c[f"{ind}_{sig}"] for sig in SIGNALS for ind in INDICATORS},
               "contact_loss_steps": c["contact_loss_steps"]}
        if (mm, level) != (0.0, "none"):
            for sig in SIGNALS:
                for ind in ("crest_factor", "skewness", "kurtosis"):
                    q = f"{ind}_change_{sig}_percent"
                    row[q] = cell(q, change(f"{ind}_{sig}"), mm, level)
        rows.append(row)
    return {"probe_Hz": probe, "rows": rows, "measurement": healthy["measurement"],
            "healthy": {k: v for k, v in healthy.items() if isinstance(v, (int, float, str))}}


def contact_comparison(study):
    """The deepest crack of the ladder at each pitting level under the linear mesh (which may
    pull) and under ``separation`` (no force once the teeth part), two revolutions each: rows
    {case, linear: {...}, separation: {...}} with the maximum displacement, the minimum mesh
    force, the dynamic factor and the separations."""
    rows = []
    mm = ladder.crack_lengths_mm(study)[-1]
    for level in ladder.pitting_levels(study) or ["none"]:
        row = {"case": ladder.case_label(mm, level)}
        for model in ("linear", "separation"):
            st = faults.case(study, mm, level).with_values({"dynamics.contact": model})
            r = dynamics.simulate(st, 2 * dynamics.timing(st)["fault_revolution_s"])
            x = r.displacement - r.displacement.mean()
            row[model] = {"max_displacement_m": float(abs(x).max()), "min_mesh_force_N": float(r.mesh_force.min()),
                          "dynamic_factor": float(r.dynamic_factor), "separations": int(r.separations)}
        rows.append(row)
    return {"model_in_study": study["dynamics.contact"], "rows": rows}


#: Candidate explanations of a study's dynamics references: a label and the study values that
#: try it (each against the study as modelled). They cover the contact model, the sensor's band,
#: the sampling and the parameter set.
CANDIDATES = (
    ("as modelled", {}),
    ("teeth may separate (dynamics.contact = separation)", {"dynamics.contact": "separation"}),
    ("accelerometer with a 3 kHz band", {"measurement.sensor": "accelerometer", "measurement.bandwidth_Hz": 3000.0}),
    ("accelerometer with a 5 kHz band", {"measurement.sensor": "accelerometer", "measurement.bandwidth_Hz": 5000.0}),
    ("sampled at 10 kHz (anti-aliased)", {"measurement.sample_rate_Hz": 10000.0}),
    ("velocity differenced at 5 kHz", {"dynamics.acceleration": "differenced", "dynamics.sample_rate_Hz": 5000.0}),
    ("consistent inertias and lineage bearings (dynamics.preset = corrected)", {"dynamics.preset": "corrected"}),
)
#: The reference quantities the candidates are judged on.
RESPONSE_MAXIMA = ("max_displacement_m", "max_acceleration_m_s2")
#: Verdict thresholds on the median |deviation| of a column (%): reproduced, partly.
REPRODUCED, PARTLY = 10.0, 30.0


def verdict(median_percent):
    """'reproduced' (median |dev| <= REPRODUCED %), 'partly' (<= PARTLY %) or 'not'."""
    if median_percent is None:
        return "no references"
    return "reproduced" if median_percent <= REPRODUCED else ("partly" if median_percent <= PARTLY else "not")


def explanations(study, progress=None):
    """What each candidate explanation (CANDIDATES) does to the study's references of the
    response maxima (quantities max_displacement_m, max_acceleration_m_s2): per candidate the
    median |deviation| (%) of each column over the cases that have a reference, its verdict and
    the number of cases; candidates whose values the study already has are skipped. Computed on
    the healthy pair and the study's deepest pitting level's crack ladder (each case on its
    periodic steady state)."""
    refs = study.references
    quantities = RESPONSE_MAXIMA
    levels = ladder.pitting_levels(study)
    chosen = [(0.0, "none")] + [(mm, levels[0] if levels else "none") for mm in ladder.crack_lengths_mm(study)]
    chosen = [c for c in chosen if any(references.matching(refs, q, *c) for q in quantities)]
    rows = []
    sources = sorted({r.source for r in refs if r.quantity in quantities})
    if not chosen:
        return {"cases": [], "rows": rows, "sources": sources}
    for label, values in CANDIDATES:
        if values and all(study[k] == v for k, v in values.items()):
            continue
        if progress:
            progress(f"dynamics references: {label}")
        deviations = {q: [] for q in quantities}
        for mm, level in chosen:
            st = faults.case(study, mm, level).with_values(values)
            t = dynamics.timing(st)
            try:
                signals.check_chain(st, t)
                response = dynamics.simulate(st, 2 * t["fault_revolution_s"])
                summary = signals.qualified(signals.summary(response, st, signals.probe_frequency(st, t)), response, st)
            except (ValueError, ArithmeticError):
                summary = {}
            for q in quantities:
                for r in references.matching(refs, q, mm, level):
                    dev = references.deviation(summary.get(q), r.value, r.unit)["deviation_percent"]
                    if dev is not None:
                        deviations[q].append(abs(dev))
        medians = {q: (float(sorted(d)[len(d) // 2]) if d else None) for q, d in deviations.items()}
        rows.append({"candidate": label, "values": values, "cases": len(chosen),
                     **{f"median_deviation_{q}_percent": medians[q] for q in quantities},
                     **{f"verdict_{q}": verdict(medians[q]) for q in quantities}})
    return {"cases": [ladder.case_label(*c) for c in chosen], "rows": rows, "sources": sources}
