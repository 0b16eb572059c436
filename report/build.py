"""Build the report of a study into a directory: HTML with inline SVG figures, and the data
behind it (CSV, JSON). The output directory is replaced only when the whole build succeeded.
"""
import csv
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import jinja2
import numpy as np

from report import dynamics, dynamics_tables, figures, signals, thesis_tables, thesis_values, tvms


def _table2(st):
    rows = []
    for point, ref in thesis_values.TABLE2.items():
        k = float(tvms.mesh_stiffness(st, [math.radians(ref["angle_deg"])])["stiffness"][0])
        rows.append({"point": point, "angle_deg": ref["angle_deg"], "computed_N_per_m": k,
                     "thesis_N_per_m": ref["proposed_N_per_m"], "thesis_fem_N_per_m": ref["fem_N_per_m"],
                     "deviation_pct": 100.0 * (k / ref["proposed_N_per_m"] - 1.0)})
    return rows


def context(st, progress=print):
    """Everything the template shows, computed from the study."""
    progress("TVMS over two mesh periods")
    z = tvms.zones(st)
    theta = np.linspace(0.0, 2 * z["mesh_period_rad"], 1441)
    curve = tvms.mesh_stiffness(st, theta)
    progress("Table 2 and ISO 6336-1 comparison")
    table2 = _table2(st)
    marks = [(r["point"], r["angle_deg"], r["computed_N_per_m"]) for r in table2]
    progress("fault Tables 3-5")
    fault_tables = {"table3": thesis_tables.table3(st), "table4": thesis_tables.table4(st), "table5": thesis_tables.table5(st)}
    passage = thesis_tables.passage(st)
    crack_curves = {"healthy": tvms.mesh_stiffness(st, passage)["stiffness"]}
    for row in thesis_values.TABLE3:
        case = st.with_overrides([("fault.crack_mm", row[1]), ("fault.crack_percent", 0.0), ("fault.pitting", "none")])
        crack_curves[f"crack {row[1]:.2f} mm"] = tvms.mesh_stiffness(case, passage)["stiffness"]
    for level in ("slight", "moderate", "severe"):
        case = st.with_overrides([("fault.pitting", level), ("fault.crack_mm", 0.0), ("fault.crack_percent", 0.0)])
        crack_curves[f"{level} pitting"] = tvms.mesh_stiffness(case, passage)["stiffness"]
    progress("dynamics: 13 cases (Tables 7-10)")
    dyn = dynamics_tables.tables(st)
    shown = {"healthy": st.with_overrides([("fault.crack_mm", 0.0), ("fault.pitting", "none")]),
             "70 % crack + slight pitting": st.with_overrides([("fault.crack_mm", 3.72), ("fault.pitting", "slight")])}
    histories, spectra = {}, {}
    for label, case in shown.items():
        r = dynamics.simulate(case, 2 * dynamics.timing(case)["fault_revolution_s"])
        dt, x = signals.sampled(r, case)["displacement"]
        histories[label] = (np.arange(x.size) * dt, x)
        freqs, spectra[label] = signals.spectrum(x, dt)
        timing = r.timing
    progress("figures")
    one = theta[theta < z["mesh_period_rad"]]
    return {
        "study": st, "options": tvms.model_options(st), "zones": z, "summary": tvms.summary(st),
        "table2": table2, "warnings": tvms.check_foundation_domain(st),
        "tvms_svg": figures.tvms_figure(theta, curve, z, marks),
        "components_svg": figures.components_figure(one, {k: v[: len(one)] for k, v in curve.items()}),
        "fault_svg": figures.fault_figure(passage, crack_curves, z), "fault_tables": fault_tables,
        "dyn": dyn, "timing": timing,
        "history_svg": figures.response_figure(histories, 1e6, "displacement y (µm), mean removed"),
        "spectrum_svg": figures.spectrum_figure(freqs, spectra, 1e6, "displacement amplitude (µm)",
                                                timing["mesh_Hz"], timing["fault_rotation_Hz"]),
        "cf_svg": figures.indicator_figure([r["case"] for r in dyn["table9"]],
                                           [r["crest_factor_pct"]["computed"] for r in dyn["table9"]],
                                           "crest factor change, displacement (%)"),
        "curve": (theta, curve), "degrees": math.degrees,
    }


def _write_data(ctx, out):
    theta, curve = ctx["curve"]
    with open(out / "tvms.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["angle_deg", "stiffness_N_per_m", "double_contact", "pair1_load_N", "pair2_load_N"])
        for row in zip(np.degrees(theta), curve["stiffness"], curve["double_contact"], curve["pair1_load"], curve["pair2_load"]):
            w.writerow([f"{row[0]:.6f}", f"{row[1]:.6e}", int(row[2] > 0.5), f"{row[3]:.4f}", f"{row[4]:.4f}"])
    (out / "table2.json").write_text(json.dumps(ctx["table2"], indent=1) + "\n")
    (out / "tables3-5.json").write_text(json.dumps(ctx["fault_tables"], indent=1) + "\n")
    (out / "tables7-10.json").write_text(json.dumps({k: v for k, v in ctx["dyn"].items()}, indent=1) + "\n")


def build(st, outdir, progress=print):
    """Render the report of study ``st`` into ``outdir`` (atomically replaced); returns its index."""
    outdir = Path(outdir)
    ctx = context(st, progress)
    env = jinja2.Environment(loader=jinja2.PackageLoader("report", "templates"), autoescape=True,
                             undefined=jinja2.StrictUndefined)
    progress("HTML")
    html = env.get_template("report.html.j2").render(**ctx)
    outdir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".report-", dir=outdir.parent))
    tmp.chmod(0o755)
    try:
        (tmp / "index.html").write_text(html)
        _write_data(ctx, tmp)
        old = None
        if outdir.exists():
            old = outdir.with_name(outdir.name + ".old")
            shutil.rmtree(old, ignore_errors=True)
            os.replace(outdir, old)
        os.replace(tmp, outdir)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return outdir / "index.html"
