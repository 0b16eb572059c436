"""Everything the report shows, computed from the study: tables with their reference columns,
figures (SVG) drawn from the same data as the tables, the data of the interactive figures,
the formulas and the summary of what differs from the references."""
import datetime
import math
import re
from importlib import metadata

import numpy as np

from gearfault import finite_elements, generated
from gearfault.analysis import differences, dynamics_tables, fault_geometry, fault_tables, ladder
from gearfault.document import bibliography, figures, formulas
from gearfault.engine import dynamics, faults, references, signals, stability, tvms

#: Symbols of Table 6's rows (the thesis's notation).
TABLE6 = {"m_driving": ("driving gear mass (kg)", "m₁"), "m_driven": ("driven gear mass (kg)", "m₂"),
          "I_m": ("motor inertia (kg m²)", "I_m"), "I_driving": ("driving gear inertia (kg m²)", "I₁"),
          "I_driven": ("driven gear inertia (kg m²)", "I₂"), "I_b": ("load inertia (kg m²)", "I_b"),
          "k_r": ("bearing stiffness (N/m)", "k_r"), "c_r": ("bearing damping (N s/m)", "c_r"),
          "k_s": ("shaft torsional stiffness (N m/rad)", "k_s"), "c_s": ("shaft damping (N m s/rad)", "c_s")}
SIGNAL_TABLES = ("displacement", "acceleration")
INDICATOR_NAMES = {"crest_factor": "crest factor", "skewness": "skewness", "kurtosis": "kurtosis",
                   "sideband_index": "sideband index"}


def _fem_check(st, angles_deg, progress):
    """The 2-D FEM cross-check at the healthy evaluation angles with the profile figure, or
    None without the [fem] extra (the report says how to add it)."""
    if not finite_elements.available():
        return None
    from gearfault.finite_elements import stiffness
    return stiffness.cross_check(faults.case(st), np.radians(angles_deg), profile_points=24, progress=progress)


def _with_fem(points, fem_check):
    """The healthy evaluation points with this toolkit's FEM values beside them."""
    for i, row in enumerate(points):
        if fem_check is not None:
            row["fem_N_per_m"] = float(fem_check["stiffness"][i])
            row["fem_band_N_per_m"] = (float(fem_check["stiffness_stress"][i]), float(fem_check["stiffness_strain"][i]))
            row["fem_vs_references"] = [{**r, **references.deviation(row["fem_N_per_m"], r["value"], "N/m")}
                                        for r in row["fem_references"]]
    return points


def _fem_summary(fem_check):
    if fem_check is None:
        return None
    keys = ("contact", "plane", "element_size_m", "implied_lambda", "coupling_ratio", "lambda_angle_rad")
    return {k: fem_check[k] for k in keys}


def columns(**groups):
    """Reference columns of one table, from its groups of compared cells (name -> cells): per
    group one slot per reference a cell can carry (several references side by side). A slot is
    headed by what sets its source apart when every slot of the table has one source and they
    differ, else "Reference"; the caption names every source. {"caption", name: [headers]}."""
    sources, slots = [], {}
    for name, cells in groups.items():
        cells = [c for c in cells if c]
        n = max((len(c["references"]) for c in cells), default=0)
        slots[name] = [{c["references"][k]["source"] for c in cells if len(c["references"]) > k} for k in range(n)]
        for c in cells:
            sources += [r["source"] for r in c["references"] if r["source"] not in sources]
    single = [s for group in slots.values() for s in group]
    distinct = all(len(s) == 1 for s in single) and len({next(iter(s)) for s in single}) > 1
    parts = [s.split(", ") for s in sources]
    common = 0
    while parts and all(len(p) > common + 1 for p in parts) and len({p[common] for p in parts}) == 1:
        common += 1
    short = {s: ", ".join(p[common:]) for s, p in zip(sources, parts)}
    out = {"caption": f" — reference values: {'; '.join(sources)}" if sources else "",
           "footnote": footnote(c for cells in groups.values() for c in cells)}
    for name, group in slots.items():
        out[name] = [short[next(iter(s))] if distinct else "Reference" + (f" {k + 1}" if len(group) > 1 else "")
                     for k, s in enumerate(group)]
    return out


def footnote(cells):
    """The footnote of a table whose cells carry fitted or selected references or references
    compared at an angle: one sentence per symbol, naming the keys ('' without any)."""
    keys = {kind: [] for kind in references.TUNED}
    angles = []
    for c in cells:
        for r in (c or {}).get("references", []):
            for kind in references.TUNED:
                keys[kind] += [k for k in r.get(kind, []) if k not in keys[kind]]
            if "compared_with" in r and r["compared_with"]["angle_deg"] not in angles:
                angles.append(r["compared_with"]["angle_deg"])
    parts = [f"{references.TUNED[kind][0]} {', '.join(keys[kind])}: {references.TUNED[kind][1]}"
             for kind in references.TUNED if keys[kind]]
    parts += [f"§ the source lists its value at {a:g}° as this quantity; compared with the computed value there" for a in angles]
    return "; ".join(parts) + "." if parts else ""


def marks(r):
    """The footnote symbols of one reference entry (†: fitted, ‡: selected, §: compared at an angle)."""
    return "".join(sym for kind, (sym, _) in references.TUNED.items() if r.get(kind)) + ("§" if "compared_with" in r else "")


def spread(cell, other):
    """% difference of a cell's first reference from another cell's (the source's own error
    column, e.g. its method against its FEM), or None."""
    if not (cell and other and cell["references"] and other["references"]) or not other["references"][0]["value"]:
        return None
    return 100.0 * (cell["references"][0]["value"] / other["references"][0]["value"] - 1.0)


def _healthy_part(st, progress):
    progress("TVMS over two mesh periods")
    z = tvms.zones(st)
    theta = np.linspace(0.0, 2 * z["mesh_period_rad"], 1441)
    curve = tvms.mesh_stiffness(faults.case(st), theta)
    points = fault_tables.healthy_points(st)
    progress("FEM cross-check (2-D, both members)")
    fem_check = _fem_check(st, [p["angle_deg"] for p in points], progress)
    points = _with_fem(points, fem_check)
    marks = [(p["label"], p["angle_deg"], p["tvms_N_per_m"]["computed"]) for p in points]
    fem_marks = [(p["angle_deg"], p["fem_N_per_m"], *sorted(p["fem_band_N_per_m"])) for p in points if "fem_N_per_m" in p]
    refs, fem_refs = {}, {}
    for p in points:
        for r in p["tvms_N_per_m"]["references"]:
            refs.setdefault(r["source"], []).append((p["angle_deg"], r["value"]))
        for r in p["fem_references"]:
            fem_refs.setdefault(r["source"], []).append((p["angle_deg"], r["value"]))
    one = theta < z["mesh_period_rad"]
    cols = columns(tvms=[p["tvms_N_per_m"] for p in points], fem=[{"references": p["fem_references"]} for p in points])
    return {
        "zones": z, "summary": tvms.summary(st), "points": points, "fem": _fem_summary(fem_check),
        "lambda": st.fillet_lambda(),
        "curve": (theta, curve),
        "healthy_columns": {**cols, "spread": [spread(p["tvms_N_per_m"], {"references": p["fem_references"]}) for p in points]},
        "tvms_svg": figures.tvms_figure(theta, curve, z, marks, fem_marks, fem_refs, refs),
        "components_svg": figures.components_figure(theta[one], {k: v[one] for k, v in curve.items()}),
        "sharing_svg": figures.load_sharing_figure(theta, curve, z, st.line_of_action_load()),
        "ste_um": (float(st.line_of_action_load() / curve["stiffness"].max() * 1e6),
                   float(st.line_of_action_load() / curve["stiffness"].min() * 1e6)),
        "profile_svg": figures.profile_figure(fem_check["profile"]) if fem_check else None,
    }


def _coincidence_note(panels):
    """Caption words for the curves of a panel that coincide (their markers are staggered)."""
    pairs = [p for curves in panels.values() for p in figures.coincident({c["case"]: c["stiffness"] for c in curves})]
    if not pairs:
        return ""
    text = "; ".join(f"{a} and {b} over {100 * share:.0f} % of the passage" for a, b, share in pairs)
    return f" Where curves coincide within 0.1 % ({text}), the staggered markers show each."


def equal_levels(rows, tolerance=1e-6):
    """Pairs of pitting levels whose minimum TVMS agrees within a relative tolerance."""
    k = [(r["pitting"], r["min_tvms_N_per_m"]["computed"]) for r in rows]
    return [(a, b) for i, (a, x) in enumerate(k) for b, y in k[i + 1:] if abs(x - y) <= tolerance * abs(y)]


def equal_responses(rows, tolerance=1e-9):
    """Pairs of dynamics cases (labels) whose displacement and acceleration maxima agree within a
    relative tolerance: the same response."""
    key = lambda r: (r["max_displacement_m"]["computed"], r["max_acceleration_m_s2"]["computed"])
    close = lambda x, y: all(abs(a - b) <= tolerance * abs(b) for a, b in zip(x, y))
    return [(a["case"], b["case"]) for i, a in enumerate(rows) for b in rows[i + 1:] if close(key(a), key(b))]


def _fault_part(st, style, progress):
    progress("fault tables and geometry")
    passages = fault_tables.passages(st, fault_tables.ladder_cases(st))
    tables = {"crack": fault_tables.crack_table(st, passages), "pitting": fault_tables.pitting_table(st, passages),
              "compound": fault_tables.compound_table(st)}
    theta = fault_tables.passage(st)
    curves = fault_tables.passage_curves(st, passages)
    healthy = curves[0]
    cracks = [c for c in curves if c["crack_mm"] and c["pitting"] == "none"]
    pitted = [c for c in curves if not c["crack_mm"] and c["pitting"] != "none"]
    panels = {"crack ladder": [healthy] + cracks}
    if pitted:
        panels["pitting levels"] = [healthy] + pitted
    compound = {f"{level} pitting": [healthy] + [c for c in curves if c["crack_mm"] and c["pitting"] == level]
                for level in ladder.pitting_levels(st)}
    levels = ladder.pitting_levels(st)
    geometry = {"outline": fault_geometry.outline(st),
                "cracks": [fault_geometry.crack(st, mm) for mm in ladder.crack_lengths_mm(st)],
                "pits": [{**fault_geometry.pits(st, lv), "face_width_mm": st["pair.face_width_mm"]} for lv in levels],
                "band": fault_geometry.contact_band(st)}
    stages = fault_geometry.stages(st, levels[0]) if levels else None
    c = tables["compound"]
    cols = {name: columns(min=[t["healthy"]["min_tvms_N_per_m"]] + [r["min_tvms_N_per_m"] for r in t["rows"]],
                          reduction=[r["reduction_percent"] for r in t["rows"]])
            for name, t in (("crack", tables["crack"]), ("pitting", tables["pitting"]))}
    cols["compound"] = []
    for i, a in enumerate(c["angles_deg"]):
        cells, fem = [r["points"][i] for r in c["rows"]], [r["fem_points"][i] for r in c["rows"]]
        cols["compound"].append({"angle_deg": a, "label": c["labels"][i], "zone": c["zones"][i], "index": i,
                                 **columns(slots=cells, fem_slots=fem), "spread": [spread(x, y) for x, y in zip(cells, fem)]})
    return {
        "tables": tables, "passage": theta, "curves": curves, "geometry": geometry, "stages": stages,
        "equal_levels": equal_levels(tables["pitting"]["rows"]),
        "columns": cols,
        "passage_svg": figures.passage_figure(theta, panels, tvms.zones(st), style),
        "passage_note": _coincidence_note(panels),
        "compound_svg": figures.passage_figure(theta, compound, tvms.zones(st), style) if compound else None,
        "compound_note": _coincidence_note(compound),
        "geometry_svg": figures.geometry_figure(geometry["outline"], geometry["cracks"], geometry["pits"],
                                                geometry["band"], style),
        "stages_svg": figures.stages_figure(geometry["outline"], stages, style) if stages else None,
    }


#: Speeds of the report's stability chart (the command's default grid, coarser).
CHART_SPEEDS = 24
#: The band-limited acceleration beside the exact one: an accelerometer with a 5 kHz band, one of
#: the candidate explanations of Table 7c (dynamics_tables.CANDIDATES).
SENSOR = {"measurement.sensor": "accelerometer", "measurement.bandwidth_Hz": 5000.0}


def band_limited(st, runs):
    """{case key: (dt, acceleration)} of every run through the SENSOR chain (engine.signals.measure,
    in the periodic steady state of the record), or None when the study's own signals are not the
    exact ideal ones or the sensor is not resolved at the simulation's rate."""
    if not signals.ideal_chain(st) or st["dynamics.acceleration"] != "exact":
        return None
    sensed = st.with_values(SENSOR)
    timing = next(iter(runs.values())).timing
    try:
        signals.check_chain(sensed, timing)
    except ValueError:
        return None
    period = dynamics.revolution_steps(timing)
    return {key: signals.measure(r.signals["acceleration"][1], r.signals["acceleration"][0], sensed, period, 1)
            for key, r in runs.items()}


def _dynamics_part(st, style, progress):
    progress(f"dynamics: {len(dynamics_tables.cases(st))} cases")
    probe, runs = dynamics_tables.simulations(st, progress)
    dyn = dynamics_tables.tables(st, runs=(probe, runs))
    timing = runs[(0.0, "none")].timing
    f_m, f_r = timing["mesh_Hz"], timing["fault_rotation_Hz"]
    nyquist = min(0.5 / r.signals["acceleration"][0] for r in runs.values())
    f_max = min(3.5 * f_m, nyquist)

    sensed = band_limited(st, runs)

    def case(mm, level):
        r = runs[(mm, level)]
        out = {"crack_mm": mm, "pitting": level, "case": ladder.case_label(mm, level), "spectrum": {}}
        for sig, (dt, x) in r.signals.items():
            out[sig] = (np.arange(x.size) * dt, x)
            out["spectrum"][sig] = signals.spectrum(x, dt)
        if sensed:
            dt, y = sensed[(mm, level)]
            out["sensed"] = (np.arange(y.size) * dt, y)
        return out
    cracks, levels = ladder.crack_lengths_mm(st), ladder.pitting_levels(st)
    by_crack = [case(0.0, "none")] + [case(mm, levels[0]) for mm in cracks] if levels else []
    by_level = [case(0.0, "none")] + [case(cracks[-1], lv) for lv in levels] if levels else []
    worst = [case(0.0, "none")] + [case(cracks[-1], lv) for lv in levels]
    every = [case(mm, level) for mm, level in runs]
    for c in every:       # FM4 and NA4 of a response with no line off the mesh harmonics are kurtoses of round-off
        c["round_off"] = {sig: _off_mesh_share(*c["spectrum"][sig], f_m) < ROUND_OFF for sig in c["spectrum"]}
    rows = dyn["rows"]
    faulty = rows[1:]
    cols = {}
    for name, keys in (("maxima", ("max_displacement_m", "max_acceleration_m_s2")),
                       ("probe", ("amplitude_displacement_m", "amplitude_acceleration_m_s2")),
                       ("displacement", ("crest_factor_change_displacement_percent", "skewness_change_displacement_percent")),
                       ("acceleration", ("crest_factor_change_acceleration_percent", "skewness_change_acceleration_percent"))):
        src = faulty if name in SIGNAL_TABLES else rows
        cols[name] = columns(**{k: [r[k] for r in src] for k in keys})
    drive, driven = _members(st)
    progress("dynamics: stability chart and candidate explanations")
    speeds, _ = stability.default_grid(st.with_values({"dynamics.contact": "linear"}))
    chart = stability.chart(st, np.linspace(speeds[0], speeds[-1], CHART_SPEEDS),
                            sorted({0.0, 0.01, 0.05, st["dynamics.mesh_damping_ratio"]}))
    return {
        "dyn": dyn, "timing": timing, "dyn_columns": cols, "f_max": f_max, "equal_responses": equal_responses(rows),
        "round_off": {c["case"]: c["round_off"] for c in every},
        "sensor": {"bandwidth_Hz": SENSOR["measurement.bandwidth_Hz"],
                   "max_m_s2": {c["case"]: float(np.max(np.abs(c["sensed"][1] - c["sensed"][1].mean()))) for c in every}}
        if sensed else None,
        "steady": runs[(0.0, "none")].summary["steady_state"], "chart": chart,
        "stability_svg": figures.stability_figure(chart),
        "candidates": dynamics_tables.explanations(st),
        "contact": dynamics_tables.contact_comparison(st),
        "by_crack": by_crack, "by_level": by_level, "worst": worst, "every": every,
        "model_svg": figures.model_figure(drive, driven, st["dynamics.line_of_action"] == "inclined"),
        "histories_crack_svg": figures.histories_figure(by_crack, style) if by_crack else None,
        "histories_level_svg": figures.histories_figure(by_level, style) if by_level else None,
        "spectra_crack_svg": figures.spectra_figure(by_crack, style, f_m, f_r, f_max) if by_crack else None,
        "spectra_level_svg": figures.spectra_figure(by_level, style, f_m, f_r, f_max) if by_level else None,
        "sideband_svg": figures.sideband_figure(worst, style, f_m, f_r, dyn["probe_Hz"]),
        "zoom_svg": figures.passage_zoom_figure(worst, style, 1.0 / f_m,
                                                sensed_title=f"acceleration, {SENSOR['measurement.bandwidth_Hz'] / 1e3:g} kHz "
                                                             "sensor (m/s²)"),
        "indicators_svg": figures.indicators_figure(rows, style, INDICATOR_NAMES),
    }


#: Share of a spectrum's RMS off the mesh harmonics below which that part is numerical round-off.
ROUND_OFF = 1e-8


def _off_mesh_share(f, a, f_mesh):
    """RMS of the spectral lines off the mesh harmonics over the RMS of all lines (f > 0): 0 for
    a response that repeats every mesh period."""
    k = f / f_mesh
    off = (f > 0) & (np.abs(k - np.round(k)) > 1e-6)
    total = np.sum(a[f > 0] ** 2)
    return float(np.sqrt(np.sum(a[off] ** 2) / total)) if total > 0 else 0.0


def _members(st):
    drive, driven = ("gear", "pinion") if st["pair.driving"] == "gear" else ("pinion", "gear")
    z1, z2 = st[f"{drive}.teeth"], st[f"{driven}.teeth"]
    torque = st["load.driving_torque_Nm"]
    return ({"member": drive, "teeth": z1, "torque_Nm": torque},
            {"member": driven, "teeth": z2, "torque_Nm": torque * z2 / z1})


def table1(st):
    """Table 1: the study's pair."""
    v = st.values
    rows = [("Number of teeth", "z", v["pinion.teeth"], v["gear.teeth"]),
            ("Module (mm)", "m", v["pair.module_mm"], v["pair.module_mm"]),
            ("Pressure angle (°)", "α₀", v["pair.pressure_angle_deg"], v["pair.pressure_angle_deg"]),
            ("Face width (mm)", "L", v["pair.face_width_mm"], v["pair.face_width_mm"]),
            ("Young's modulus (GPa)", "E", v["material.youngs_modulus_Pa"] / 1e9, v["material.youngs_modulus_Pa"] / 1e9),
            ("Poisson's ratio", "ν", v["material.poisson_ratio"], v["material.poisson_ratio"]),
            ("Hub bore radius (mm)", "r_int", v["pinion.hub_bore_radius_mm"], v["gear.hub_bore_radius_mm"])]
    return [{"name": n, "symbol": s, "pinion": a, "gear": b} for n, s, a, b in rows]


def table6(st, timing):
    """The gear-rotor parameters used; for a printed preset beside the printed and the
    corrected set with the reason of each correction; then the load and the frequencies."""
    used, preset = dynamics.parameters(st), dynamics.preset(st)
    printed, corrected = dynamics.PRESETS["table6"], dynamics.PRESETS["corrected"]
    drive, driven = _members(st)
    rows = []
    for k, (name, symbol) in TABLE6.items():
        if used[k] != preset[k]:
            reason = f"study override {dynamics.OVERRIDES[k]}"
        elif st["dynamics.preset"] == "geometry":
            reason = ("the study's gear body: a disc from the hub bore to the pitch circle" if k[0] in "mI"
                      and k[2:] in ("driving", "driven") else "the lineage's value (Mohammed et al. 2015)")
        else:
            reason = dynamics.CORRECTIONS.get(k, "") if corrected[k] != printed[k] else "—"
        rows.append({"name": name, "symbol": symbol, "used": used[k], "printed": printed[k], "corrected": corrected[k],
                     "reason": reason})
    for name, symbol, value in (("input torque (N m)", "T_p", drive["torque_Nm"]), ("load torque (N m)", "T_g", driven["torque_Nm"]),
                                ("input frequency (Hz)", "f₁", timing["input_Hz"]), ("mesh frequency (Hz)", "f_m", timing["mesh_Hz"])):
        rows.append({"name": name, "symbol": symbol, "used": value, "printed": None, "corrected": None,
                     "reason": "from the study's load and speed"})
    return rows


def _compared(fault, healthy, dyn):
    """Every compared cell as (case, quantity, cell) for the summary of differences."""
    out = [(p["label"] or f"{p['angle_deg']:g}°", "tvms_N_per_m", p["tvms_N_per_m"]) for p in healthy["points"]]
    out += [(p["label"] or f"{p['angle_deg']:g}°", "fem_tvms_N_per_m", {"references": p.get("fem_vs_references", [])})
            for p in healthy["points"]]
    t = fault["tables"]
    for name in ("crack", "pitting"):
        out.append(("healthy", "min_tvms_N_per_m", t[name]["healthy"]["min_tvms_N_per_m"]))
        for r in t[name]["rows"]:
            out += [(r["case"], "min_tvms_N_per_m", r["min_tvms_N_per_m"]), (r["case"], "min_tvms_reduction_percent", r["reduction_percent"])]
    for r in t["compound"]["rows"]:
        for i, label in enumerate(t["compound"]["labels"]):
            where = f"{r['case']} at {label or t['compound']['angles_deg'][i]}"
            out += [(where, "tvms_N_per_m", r["points"][i]), (where, "fem_tvms_N_per_m", r["fem_points"][i])]
    for r in dyn["rows"]:
        for key, cell in r.items():
            if isinstance(cell, dict) and "references" in cell:
                out.append((r["case"], key, cell))
    return out


def _interactive(fault, dyn, style):
    """Data of the HTML's interactive figures (spectra, TVMS over the passage): series with
    their case style, a few significant digits."""
    def colour(mm):
        import matplotlib.colors as mc
        return mc.to_hex(style.colour(mm))

    def series(label, mm, level, x, y):
        return {"label": label, "colour": colour(mm), "dash": figures.LINE_STYLES[level],
                "x": [float(f"{v:.6g}") for v in x], "y": [float(f"{v:.4g}") for v in y]}
    plots = {}
    theta = np.degrees(fault["passage"])[::3]
    plots["passage"] = {"title": "TVMS over the faulty tooth's passage", "xlabel": "rotation (°)",
                        "ylabel": "mesh stiffness (×10⁸ N/m)", "ylog": False, "stems": False,
                        "series": [series(c["case"], c["crack_mm"], c["pitting"], theta, c["stiffness"][::3] / 1e8)
                                   for c in fault["curves"]]}
    for sig, (unit, scale) in figures.SIGNAL_UNITS.items():
        s = []
        for c in dyn["every"]:
            f, a = figures.spectral_lines(*c["spectrum"][sig], dyn["timing"]["fault_rotation_Hz"], dyn["f_max"])
            s.append(series(c["case"], c["crack_mm"], c["pitting"], f, a * scale))
        plots[f"spectrum_{sig}"] = {"title": f"{sig} spectrum (lines)", "xlabel": "frequency (Hz)",
                                    "ylabel": f"{sig} amplitude ({unit})", "ylog": True, "stems": True, "series": s}
    return plots


def foundation(st, points):
    """The Sainsot fit's range warnings (tvms.check_foundation_domain) with the fit's ranges and
    the share of the fillet-foundation compliance in the mesh compliance at the first single-
    contact evaluation point, which is what an extrapolated fit makes uncertain."""
    messages = tvms.check_foundation_domain(st)
    valid = generated.MANIFEST["sainsot_validity"]
    single = [p["angle_deg"] for p in points if not p["double_contact"]] or [points[-1]["angle_deg"]]
    r = tvms.mesh_stiffness(faults.case(st), np.radians(single[:1]))
    pair = "pair1" if r["pair1_stiffness"][0] > 0 else "pair2"
    share = 100.0 * float(r[f"{pair}_fillet_compliance"][0] * r["stiffness"][0])
    words = [re.sub(r"^(\w+): ", r"the \1's ", m).replace("theta_f", "θ_f") for m in messages]
    return {"messages": words,
            "theta_f": valid["theta_f"], "h_f": valid["h_f"], "share_percent": share, "angle_deg": single[0]}


def explanations(healthy, dyn):
    """Computed comparisons that explain a table's deviations, as notes ({"text", "source",
    "sources": the reference sources explained}): the hook through which runs that test a
    candidate explanation (e.g. of the dynamics tables) reach the verdict beside the study's
    notes. Now: the 2-D FEM against the reference FEM values of the healthy pair."""
    out = []
    rows = dyn["candidates"]["rows"]
    if rows:
        said = []
        for q, what in zip(dynamics_tables.RESPONSE_MAXIMA, ("displacement", "acceleration")):
            done = [r for r in rows if r[f"median_deviation_{q}_percent"] is not None]
            if done:
                b = min(done, key=lambda r: r[f"median_deviation_{q}_percent"])
                said.append(f"the {what} comes closest under “{b['candidate']}” (median |deviation| "
                            f"{b[f'median_deviation_{q}_percent']:.0f} %)")
        both = any(all(r[f"verdict_{q}"] == "reproduced" for q in dynamics_tables.RESPONSE_MAXIMA) for r in rows)
        out.append({"text": f"Computed: the response maxima rerun under {len(rows)} candidate explanations (Table "
                            f"7c): {'; '.join(said)}; {'one' if both else 'none'} reproduces "
                            "both columns.", "source": "", "sources": dyn["candidates"]["sources"]})
    fem = healthy["fem"]
    rows = [(p, r) for p in healthy["points"] for r in p.get("fem_vs_references", [])]
    if fem and rows:
        devs = [r["deviation_percent"] for _, r in rows]
        out.append({"text": f"Computed: this toolkit's 2-D FEM lies {min(devs):+.1f} to {max(devs):+.1f} % from the reference "
                            f"FEM values of the healthy pair. In double contact its two loaded teeth are coupled through "
                            f"the gear body, which the analytical model matches with λ = {fem['implied_lambda']:.3f} (the "
                            f"study uses {healthy['lambda']:.3g}), and a 2-D model has no face-width effects; these "
                            f"deviations compare two finite-element models, not the analytical method.",
                    "source": "", "sources": sorted({r["source"] for _, r in rows})})
    return out


def own_results(healthy, fault, dyn):
    """The verdict of a study without references: sentences on its own results."""
    s, z = healthy["summary"], healthy["zones"]
    low = fault["tables"]["crack"]["healthy"]["min_tvms_N_per_m"]["computed"]      # the passage's, as Tables 3-4 give it
    out = [f"The healthy pair's mesh stiffness varies between {low / 1e8:.4f} and "          # the digits of the tables
           f"{s['max_N_per_m'] / 1e8:.4f}×10⁸ N/m (mean {s['mean_N_per_m'] / 1e8:.4f}×10⁸ N/m) at a contact ratio "
           f"of {z['contact_ratio']:.3f}."]
    t = fault["tables"]
    for name, what in (("crack", "crack"), ("pitting", "pitting level")):
        rows = t[name]["rows"]
        if rows:
            worst = max(rows, key=lambda r: r["reduction_percent"]["computed"])
            out.append(f"The largest {what} of the ladder ({worst['case']}) lowers the minimum over the faulty tooth's "
                       f"passage by {worst['reduction_percent']['computed']:.1f} %.")
    rows = dyn["dyn"]["rows"]
    if len(rows) > 1:
        h = rows[0]["max_displacement_m"]["computed"]
        w = max(rows[1:], key=lambda r: r["max_displacement_m"]["computed"])
        out.append(f"The largest vibration displacement, {w['max_displacement_m']['computed'] * 1e6:.4f} µm ({w['case']}), "
                   f"is {100 * (w['max_displacement_m']['computed'] / h - 1):+.0f} % against the healthy pair's "
                   f"{h * 1e6:.4f} µm.")
    return out


def conclusions(verdicts, own, fault, dyn):
    """The conclusions, generated from the verdict (if the study has references) and the study's
    own results: what reproduces and what does not, what the faults do to the stiffness and the
    vibration, which indicators respond, equal levels, and the stability of the operating point."""
    out = []
    if verdicts:
        groups = {}
        for v in verdicts:
            groups.setdefault((v["document"], v["verdict"]), []).append(v)
        said = []
        for (document, verdict), vs in groups.items():
            numbers = [str(v["table"]) for v in vs if v["table"] is not None]
            tables = (f"Table{'s' if len(numbers) > 1 else ''} " + (", ".join(numbers[:-1]) + " and " if len(numbers) > 1
                                                                   else "") + numbers[-1]) if numbers else ""
            said.append(f"{document}{', ' + tables if tables else ''}: {verdict}")
        out.append("Against the reference values (the verdict): " + "; ".join(said) + ".")
    out += own
    for a, b in fault["equal_levels"]:
        out.append(f"{a.capitalize()} and {b} pitting give the same minimum stiffness: the pits the {b} level adds lie "
                   "where they do not change it.")
    rows = dyn["dyn"]["rows"]
    if len(rows) > 1:
        h = rows[0]["indicators"]
        worst = max(rows[1:], key=lambda r: r["max_displacement_m"]["computed"])
        w = worst["indicators"]
        said = [f"{name} {100 * (w[f'{key}_acceleration'] / h[f'{key}_acceleration'] - 1):+.0f} %"
                for key, name in (("rms", "RMS"), ("crest_factor", "crest factor"), ("kurtosis", "kurtosis"))
                if h[f"{key}_acceleration"]]
        line = f"Against the healthy pair, the acceleration of {worst['case']} changes by: {', '.join(said)}"
        if not dyn["round_off"][worst["case"]]["acceleration"]:
            line += f"; its FM4 is {w['fm4_acceleration']:.2f} and its NA4 {w['na4_acceleration']:.2f} (3 for Gaussian noise)"
        out.append(line + ".")
    steady = dyn["steady"]
    out.append(f"The healthy operating point is {'stable' if steady['stable'] else 'unstable'}: the largest Floquet "
               f"multiplier of its orbit is {steady['largest_floquet_multiplier']:.6f} per period.")
    return out


def context(st, progress=print):
    """Everything the template shows, computed from the study."""
    levels = ladder.pitting_levels(st)
    style = figures.CaseStyle(ladder.crack_lengths_mm(st), levels)
    healthy = _healthy_part(st, progress)
    fault = _fault_part(st, style, progress)
    dyn = _dynamics_part(st, style, progress)
    progress("figures and formulas")
    drive, driven = _members(st)
    try:
        version = metadata.version("gearfault")
    except metadata.PackageNotFoundError:
        version = "0+unknown"
    notes = [n for n in st.notes if "citation" not in n]
    citations = [n["citation"] for n in st.notes if "citation" in n]
    compared = _compared(fault, healthy, dyn["dyn"]) if st.references else []
    verdicts = differences.verdicts(compared, notes, explanations(healthy, dyn)) if st.references else None
    own = own_results(healthy, fault, dyn)
    return {
        "study": st, "options": tvms.model_options(st), "foundation": foundation(st, healthy["points"]), "listing": None,
        "fem_hint": finite_elements.INSTALL_HINT, **healthy, **fault, **dyn,
        "degrees": math.degrees, "drive": drive, "driven": driven,
        "table1": table1(st), "table6": table6(st, dyn["timing"]), "formulas": formulas.appendix(),
        "symbols": formulas.symbols(), "notes": notes,
        "differences": differences.summary(compared) if st.references else None,
        "verdicts": verdicts, "thresholds": differences.THRESHOLDS, "own_results": own,
        "conclusions": conclusions(verdicts, own, fault, dyn),
        "bibliography": bibliography.reference_list(st, citations, ["ISO 6336-1", "Stewart 1977", "Zakrajsek 1993"] + [n["source"] for n in notes]), "marks": marks,
        "interactive": _interactive(fault, dyn, style),
        "built": {"date": datetime.date.today().isoformat(), "version": version, "source_hash": generated.SOURCE_HASH},
    }
