"""TVMS tables of a study's fault ladder, each computed value beside the study's reference
values that apply (``engine.references``).

Conventions (documented in the README): the faulty tooth (tooth 0 of fault.gear) engages at
theta = 0 of the driving member; its passage is theta in [0, T + T_double] (entering pair,
single contact, leaving pair); "minimum TVMS" is the minimum over that passage (3,000 samples).
Healthy TVMS at ``tvms.evaluation_angles_deg`` (plus every angle a healthy reference names);
compound faults at ``tvms.fault_angles_deg`` (plus the angles their references name).
"""
import numpy as np

from gearfault.analysis import ladder
from gearfault.engine import faults, references, tvms

PASSAGE_SAMPLES = 3000


def passage(study):
    """Driving-gear angles covering the faulty tooth's whole passage through the mesh."""
    g = study.geometry
    return np.linspace(0.0, g["mesh_period"] + g["double_zone_angle"], PASSAGE_SAMPLES)


def minimum(study):
    """Minimum TVMS over the faulty tooth's passage (N/m) of the study's own fault."""
    return float(tvms.mesh_stiffness(study, passage(study))["stiffness"].min())


def passages(study, cases):
    """{(crack_mm, pitting): TVMS over the faulty tooth's passage (N/m)} of each case, computed
    once: the minima of the crack and pitting tables and the passage curves read them."""
    theta = passage(study)
    return {(mm, level): tvms.mesh_stiffness(faults.case(study, mm, level), theta)["stiffness"] for mm, level in cases}


def ladder_cases(study):
    """(crack_mm, pitting) of the healthy pair and of every case of the ladder: cracks, pitting
    levels, compound faults."""
    return ([(0.0, "none")] + [(mm, "none") for mm in ladder.crack_lengths_mm(study)]
            + [(0.0, level) for level in ladder.pitting_levels(study)]
            + [(mm, level) for level, mm in ladder.compound_cases(study)])


def _angles(base, refs):
    """The evaluation angles with those the references name, sorted, to 1e-6 deg."""
    out = sorted(set(round(a, 6) for a in base) | {round(r.where["angle_deg"], 6) for r in refs})
    return out


def _label(refs, angle):
    names = sorted({r.label for r in refs if r.label and abs(r.where["angle_deg"] - angle) < 1e-6})
    return "/".join(names)


def healthy_points(study):
    """The healthy TVMS at the evaluation angles: rows {angle_deg, label, double_contact,
    tvms_N_per_m: compare(...)}; FEM references (fem_tvms_N_per_m) in ``fem_references``."""
    healthy = faults.case(study)
    refs = references.matching(study.references, "tvms_N_per_m")
    fem_refs = references.matching(study.references, "fem_tvms_N_per_m")
    angles = _angles(tvms.evaluation_angles_deg(study), refs + fem_refs)
    r = tvms.mesh_stiffness(healthy, np.radians(angles))
    rows = []
    for i, a in enumerate(angles):
        k = float(r["stiffness"][i])
        rows.append({"angle_deg": a, "label": _label(refs + fem_refs, a), "double_contact": bool(r["double_contact"][i] > 0.5),
                     "tvms_N_per_m": references.compare(k, references.matching(refs, "tvms_N_per_m", angle_deg=a)),
                     "fem_references": [x.as_dict() for x in references.matching(fem_refs, "fem_tvms_N_per_m", angle_deg=a)]})
    return rows


def _minimum_row(study, curves, healthy_min, crack_mm=0.0, pitting="none"):
    st = faults.case(study, crack_mm, pitting)
    k = float(curves[(crack_mm, pitting)].min())
    refs = study.references

    def at(angle_deg):      # a reference that lists the value at an angle as the minimum
        return float(tvms.mesh_stiffness(st, np.radians([angle_deg]))["stiffness"][0])
    return {"case": ladder.case_label(crack_mm, pitting), "crack_mm": crack_mm, "pitting": pitting,
            "min_tvms_N_per_m": references.compare(k, references.matching(refs, "min_tvms_N_per_m", crack_mm, pitting), at),
            "reduction_percent": references.compare(
                100 * (1 - k / healthy_min), references.matching(refs, "min_tvms_reduction_percent", crack_mm, pitting))}


def crack_table(study, curves=None):
    """Minimum TVMS over the faulty passage for each crack of the ladder, with its reduction;
    ``curves`` (``passages``) holds the passages already computed."""
    cracks = ladder.crack_lengths_mm(study)
    curves = curves or passages(study, [(0.0, "none")] + [(mm, "none") for mm in cracks])
    healthy = _minimum_row(study, curves, 1.0)
    h = healthy["min_tvms_N_per_m"]["computed"]
    healthy["reduction_percent"] = None
    rows = [{**_minimum_row(study, curves, h, crack_mm=mm), "crack_percent": ladder.crack_percent(study, mm)}
            for mm in cracks]
    return {"healthy": healthy, "rows": rows}


def pitting_table(study, curves=None):
    """Minimum TVMS over the faulty passage for each pitting level, with its reduction;
    ``curves`` (``passages``) holds the passages already computed."""
    levels = ladder.pitting_levels(study)
    curves = curves or passages(study, [(0.0, "none")] + [(0.0, level) for level in levels])
    healthy = _minimum_row(study, curves, 1.0)
    h = healthy["min_tvms_N_per_m"]["computed"]
    healthy["reduction_percent"] = None
    rows = [{**_minimum_row(study, curves, h, pitting=level), "pits": len(faults.pit_layout(faults.case(study, pitting=level))[0])}
            for level in levels]
    return {"healthy": healthy, "rows": rows}


def compound_table(study):
    """TVMS of every compound case at the fault evaluation angles (N/m), beside the study's
    references (``points``) and its finite-element references (``fem_points``)."""
    cases = ladder.compound_cases(study)
    faulty = [r for level, mm in cases for q in ("tvms_N_per_m", "fem_tvms_N_per_m")
              for r in references.matching(study.references, q, mm, level)]
    angles = _angles(tvms.fault_angles_deg(study), faulty)
    rows = []
    for level, mm in cases:
        st = faults.case(study, mm, level)
        k = tvms.mesh_stiffness(st, np.radians(angles))["stiffness"]

        def cells(quantity):
            return [references.compare(float(k[i]), references.matching(study.references, quantity, mm, level, angle_deg=a))
                    for i, a in enumerate(angles)]
        rows.append({"case": ladder.case_label(mm, level), "crack_mm": mm, "pitting": level,
                     "points": cells("tvms_N_per_m"), "fem_points": cells("fem_tvms_N_per_m")})
    labels = [_label(faulty, a) for a in angles]
    zones = ["double" if d > 0.5 else "single" for d in
             tvms.mesh_stiffness(faults.case(study), np.radians(angles))["double_contact"]]
    return {"angles_deg": angles, "labels": labels, "zones": zones, "rows": rows}


def passage_curves(study, curves=None):
    """TVMS over the faulty tooth's passage of the healthy pair and of every case of the ladder
    (``ladder_cases``): rows {crack_mm, pitting, case, stiffness}."""
    curves = curves or passages(study, ladder_cases(study))
    return [{"crack_mm": mm, "pitting": level, "case": ladder.case_label(mm, level), "stiffness": curves[(mm, level)]}
            for mm, level in ladder_cases(study)]


def tables(study):
    """All TVMS tables of the study (JSON-ready)."""
    curves = passages(study, ladder_cases(study))
    return {"healthy_points": healthy_points(study), "crack": crack_table(study, curves),
            "pitting": pitting_table(study, curves), "compound": compound_table(study)}

