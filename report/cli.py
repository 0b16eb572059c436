"""The ``gearfault`` console script.

    gearfault tvms [--study NAME|PATH] [--set KEY=VALUE ...] [--at-deg A ...] [--points N]
                   [--crack PCT | --crack-mm MM] [--pitting LEVEL] [--json]
    gearfault simulate [study and fault options] [--duration S] [--probe-hz F] [--json] [--save FILE]
    gearfault response [--study ...] [--set ...] --from-Hz A --to-Hz B --steps N [--figure FILE.svg] [--json]
    gearfault calibrate [--study ...] [--set ...] [--target-N-per-m K --at-deg A]   lambda meeting a reference
    gearfault fem [--study ...] [--set ...] [--at-deg A ...] [--profile N] [--json]   2-D FEM cross-check
    gearfault report [--study ...] [--set ...] [--out DIR] [--format html,pdf] [--no-cache]
    gearfault sweep SPEC.toml --out DIR [--workers N | --scheduler ADDRESS]; gearfault sweep --summary DIR
    gearfault diagnose --signal FILE --rate-Hz R (--speed-Hz S | --tacho FILE[:COLUMN]) [--study ...] [--column NAME]
                       [--tacho-member M] [--tacho-angle-deg A] [--speed-tolerance-percent PCT]
                       [--snr-dB DB [--validate [--records N]]]
                       [--baseline FILE [--baseline-column NAME] [--baseline-rate-Hz R] [--baseline-speed-Hz S]
                       [--baseline-tacho FILE[:COLUMN]]] [--workers N | --scheduler ADDRESS] [--report DIR] [--json]
    gearfault diagnose --validate [--study ...] [--records N] [--snr-dB DB] [--speed-tolerance-percent PCT]
                       [--with-baseline]
                       [--workers N | --scheduler ADDRESS] [--json]
    gearfault keys [--json | --markdown]                  the study keys: unit, allowed, default, meaning
    gearfault init [PATH] [--from STUDY]                  a commented starter study
    gearfault --version

A thin layer over the Python API (``gearfault.api``). Bad input ends with one line
``gearfault: error: ...`` naming the key, flag or file and exit status 2; an internal error
prints one line saying so (the traceback with ``--debug``) and exit status 1.
"""
import argparse
import importlib.util
import json
import math
import os
import re
import sys
import traceback
import warnings
from pathlib import Path

import gearfault
from gearfault.engine import keys as keys_mod
from gearfault.engine.keys import StudyError

# numpy, the API and the engine are imported by the commands that use them: --version, keys and
# init load none of them, tvms no scipy (the cold start is pinned by tests/test_bench_cli.py).


class _Parser(argparse.ArgumentParser):
    """One-line errors, exit 2; negative numbers in any notation (-1e6) are values, not flags."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$")

    def error(self, message):
        self.exit(2, f"gearfault: error: {message}\n")


class _Version(argparse.Action):
    """--version: the installed version (package metadata), looked up only when asked for."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=argparse.SUPPRESS, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"gearfault {gearfault.__version__}")
        parser.exit()


def _common(p):
    p.add_argument("--study", default="thesis", help="embedded study name or path to a .toml (default: thesis)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a study key (repeatable), e.g. --set pair.module_mm=3.2")


def _fault_flags(p):
    p.add_argument("--crack", type=float, metavar="PCT", help="crack length, percent of fault.crack_max, in (0, 100]")
    p.add_argument("--crack-mm", type=float, metavar="MM", help="crack length in mm")
    p.add_argument("--pitting", choices=("none", "slight", "moderate", "severe"), help="preset pitting layout (fault.pitting)")


def _parser():
    ap = _Parser(prog="gearfault", description="Spur-gear mesh stiffness and fault dynamics.")
    ap.add_argument("--version", action=_Version, help="show the version and exit")
    ap.add_argument("--debug", action="store_true", help="print the traceback of an internal error")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)
    t = sub.add_parser("tvms", help="time-varying mesh stiffness of a study")
    _common(t)
    t.add_argument("--at-deg", nargs="+", type=float, metavar="A",
                   help="driving-member rotation angles (deg) from the engagement of a tooth pair "
                        "(default: the study's evaluation angles)")
    t.add_argument("--points", type=int, help="evenly spaced samples over one revolution of the driving gear")
    _fault_flags(t)
    t.add_argument("--json", action="store_true", help="print one JSON object")
    d = sub.add_parser("simulate", help="8-DOF gear-rotor response, spectra and indicators")
    _common(d)
    _fault_flags(d)
    d.add_argument("--duration", type=float, default=None, metavar="S",
                   help="recorded time after settling, whole revolutions of the fault member (default: 2)")
    d.add_argument("--probe-hz", type=float, default=None, metavar="F",
                   help="frequency whose amplitude is reported (default: evaluation.probe_Hz, or 2 f_m - f_fault)")
    d.add_argument("--json", action="store_true", help="print one JSON object")
    d.add_argument("--save", metavar="FILE", help="save the signals (.npz, .csv or .mat)")
    q = sub.add_parser("response", help="frequency response: input speed swept up then down (jumps, hysteresis)")
    _common(q)
    q.add_argument("--from-Hz", dest="from_hz", type=float, required=True, metavar="A", help="lowest input speed (Hz)")
    q.add_argument("--to-Hz", dest="to_hz", type=float, required=True, metavar="B", help="highest input speed (Hz)")
    q.add_argument("--steps", type=int, required=True, metavar="N", help="speeds from A to B (each way)")
    q.add_argument("--figure", metavar="FILE", help="write the up and down curves as an SVG")
    q.add_argument("--json", action="store_true", help="print one JSON object")
    b = sub.add_parser("stability", help="parametric-instability chart: largest Floquet multiplier over speed and damping")
    _common(b)
    b.add_argument("--speeds-Hz", dest="speeds_hz", nargs="+", type=float, metavar="F",
                   help="input speeds (default: f_m from 0.15 to 2.4 times the mesh mode)")
    b.add_argument("--damping-ratios", dest="ratios", nargs="+", type=float, metavar="Z",
                   help="mesh damping ratios (default: 0, 0.005, 0.01, 0.02, 0.05, 0.1 and the study's)")
    b.add_argument("--figure", metavar="FILE", help="write the chart as an SVG")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    w = sub.add_parser("sweep", help="fault-severity sweep into a labelled dataset (Dask)")
    w.add_argument("spec", nargs="?", help="sweep spec (TOML); see README 'Sweeps'")
    w.add_argument("--out", help="dataset directory (resumed when it exists)")
    w.add_argument("--workers", type=int, default=1, help="workers of the embedded Dask LocalCluster")
    w.add_argument("--scheduler", help="address of an existing Dask scheduler instead")
    w.add_argument("--summary", metavar="DIR", help="plot indicators against severity for a finished dataset")
    f = sub.add_parser("fem", help="2-D finite-element cross-check of the tooth and mesh stiffness ([fem] extra)")
    _common(f)
    f.add_argument("--at-deg", nargs="+", type=float, metavar="A",
                   help="driving-member angles (deg) from the engagement of a tooth pair (default: the study's evaluation angles)")
    f.add_argument("--profile", type=int, default=0, metavar="N", help="also the tooth compliance at N points along each profile")
    f.add_argument("--json", action="store_true", help="print one JSON object")
    c = sub.add_parser("calibrate", help="fit model.lambda to a double-contact TVMS value (default: the study's reference)")
    _common(c)
    c.add_argument("--target-N-per-m", type=float, metavar="K", help="TVMS to meet (N/m)")
    c.add_argument("--at-deg", type=float, metavar="A", help="its driving-member angle (deg), in double contact")
    r = sub.add_parser("report", help="build the report of a study (HTML, figures, tables)")
    _common(r)
    r.add_argument("--out", default="out/report", help="output directory: new, empty or an earlier gearfault report "
                                                        "(replaced only when the build succeeds)")
    r.add_argument("--format", default="html,pdf", help="comma-separated subset of html,pdf (default: both)")
    r.add_argument("--no-cache", action="store_true", help="rebuild even if an identical build is cached")
    i = sub.add_parser("init", help="write a commented starter study (every key with unit, range, default, meaning)")
    i.add_argument("path", nargs="?", default="study.toml", help="file to write (must not exist; default study.toml)")
    i.add_argument("--from", dest="origin", metavar="STUDY", help="start from this study's keys (embedded name or "
                                                                   "path, e.g. thesis; not its reference values)")
    g = sub.add_parser("diagnose", help="condition indicators of a vibration record (synchronous average per member)")
    _common(g)
    g.add_argument("--signal", metavar="FILE", help="record: .csv, .txt, .npz, .mat, .wav or .parquet")
    g.add_argument("--rate-Hz", dest="rate_hz", type=float, metavar="R", help="sampling rate (Hz)")
    g.add_argument("--speed-Hz", dest="speed_hz", type=float, metavar="S",
                   help="rotation frequency of the driving member (Hz), constant; with --tacho optional (its mean)")
    g.add_argument("--column", metavar="NAME", help="the channel of a file with several (name or index)")
    g.add_argument("--tacho", metavar="FILE[:COLUMN]", help="once-per-revolution pulse channel sampled with the signal, "
                                                              "for a varying speed (order tracking)")
    g.add_argument("--tacho-column", metavar="NAME", help="the tacho's channel (of --tacho, or else of --signal's file)")
    g.add_argument("--tacho-member", choices=("pinion", "gear"), help="the member the tacho pulses once per revolution "
                                                                       "of (default: the driving member)")
    g.add_argument("--tacho-angle-deg", dest="tacho_angle_deg", type=float, default=0.0, metavar="DEG",
                   help="the tacho member's angle at its pulse past the engagement of its tooth 0 (default 0): "
                        "locates the faulty tooth")
    g.add_argument("--speed-tolerance-percent", dest="speed_tolerance", type=float, metavar="PCT",
                   help="without a tacho: refine --speed-Hz from the record's mesh harmonics within this tolerance "
                        "(default 2, in [0, 10]; 0: --speed-Hz is exact)")
    g.add_argument("--workers", type=int, metavar="N", help="build a library not cached on an embedded Dask "
                                                            "LocalCluster of N workers")
    g.add_argument("--scheduler", metavar="ADDRESS", help="build a library not cached on this Dask scheduler")
    g.add_argument("--snr-dB", dest="snr_db", type=float, metavar="DB",
                   help="the record's signal-to-noise ratio: also infer the fault from a simulated library")
    g.add_argument("--report", metavar="DIR", help="also write the diagnosis report (HTML, PDF, JSON) into DIR: new, "
                                                   "empty or an earlier gearfault report (replaced when it succeeds)")
    g.add_argument("--validate", action="store_true", help="validate the inference on held-out simulated records of "
                                                           "the study (--records, --snr-dB, default 20); with a "
                                                           "record: beside its diagnosis (and in its report)")
    g.add_argument("--records", type=int, default=30, metavar="N", help="--validate: held-out records (default 30)")
    g.add_argument("--baseline", metavar="FILE", help="a record of the same gearbox when it was healthy: the "
                                                      "diagnosis is of what the record adds to it")
    g.add_argument("--baseline-column", metavar="NAME", help="the baseline's channel (default: --column)")
    g.add_argument("--baseline-rate-Hz", dest="baseline_rate_hz", type=float, metavar="R",
                   help="the baseline's sampling rate (default: --rate-Hz)")
    g.add_argument("--baseline-speed-Hz", dest="baseline_speed_hz", type=float, metavar="S",
                   help="the baseline's driving speed (default: --speed-Hz; with a tacho: its tacho's mean)")
    g.add_argument("--baseline-tacho", metavar="FILE[:COLUMN]", help="the baseline's tacho, when the record has one "
                                                                     "(default: --tacho-column of --baseline's file)")
    g.add_argument("--with-baseline", action="store_true", help="--validate without a record: on held-out pairs of "
                                                                "a baseline and a record of the same gears")
    g.add_argument("--json", action="store_true", help="print one JSON object")
    k = sub.add_parser("keys", help="the study keys: unit, allowed range, default and meaning")
    k.add_argument("--json", action="store_true", help="print one JSON object")
    k.add_argument("--markdown", action="store_true", help="print the README's key table")
    return ap


def fault_overrides(args):
    """--crack / --crack-mm / --pitting as study overrides (checked here for their own range)."""
    out = []
    if args.crack is not None:
        if not 0 < args.crack <= 100:
            raise StudyError(f"--crack = {args.crack:g}: must be a percentage in (0, 100]")
        out += [("fault.crack_percent", args.crack), ("fault.crack_mm", 0.0)]
    if args.crack_mm is not None:
        if args.crack is not None:
            raise StudyError("--crack and --crack-mm: give one of them")
        if not args.crack_mm > 0:
            raise StudyError(f"--crack-mm = {args.crack_mm:g}: must be > 0")
        out += [("fault.crack_mm", args.crack_mm), ("fault.crack_percent", 0.0)]
    if args.pitting is not None:
        out.append(("fault.pitting", args.pitting))
    return out


def _non_finite(data, path=""):
    """The path of the first non-finite number in a JSON-like value, or None (a path is spelled
    out only for a container or the number found, not for every number of a long curve)."""
    if isinstance(data, float):
        return None if math.isfinite(data) else path or "value"
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, (list, tuple)) else ()
    for k, v in items:
        if isinstance(v, float) and math.isfinite(v) or not isinstance(v, (float, dict, list, tuple)):
            continue
        found = _non_finite(v, f"{path}.{k}" if isinstance(k, str) and path else f"{path}[{k}]" if path else str(k))
        if found:
            return found
    return None


def _print_json(data):
    """Strict JSON: a non-finite number is an error naming the quantity, never printed as NaN."""
    bad = _non_finite(data)
    if bad:
        raise ArithmeticError(f"{bad}: not a finite number for this study (too few samples for the quantity?); "
                              "no result printed")
    chunks = []                     # written in batches: neither the whole text nor a write per number
    for chunk in json.JSONEncoder(indent=1, allow_nan=False).iterencode(data):
        chunks.append(chunk)
        if len(chunks) == 65536:
            sys.stdout.write("".join(chunks))
            chunks.clear()
    sys.stdout.write("".join(chunks) + "\n")


def _tvms(args, st):
    import numpy as np

    from gearfault import api
    from gearfault.engine import loaded_contact, tvms as tvms_mod
    degs, r = api.tvms_table(st, args.at_deg, args.points)
    summ = api.tvms_summary(st)
    warnings_seen = tvms_mod.check_foundation_domain(st)
    if args.json:
        out = {
            "study": st.label,
            "angle_deg": degs.tolist(),
            "stiffness_N_per_m": r["stiffness"].tolist(),
            "double_contact": (r["double_contact"] > 0.5).tolist(),
            "pair_loads_N": np.column_stack([r["pair1_load"], r["pair2_load"]]).tolist(),
            "options": tvms_mod.model_options(st),
            "zones": tvms_mod.zones(st),
            "summary": summ,
            "warnings": warnings_seen,
            "fault": st.fault.describe() if st.fault.any else None,
        }
        if loaded_contact.active(st):
            out["loaded_contact"] = {
                "contact_extent": st["model.contact_extent"],
                "pair_loads_N": np.column_stack([r[f"pair{j}_load"] for j in range(4)]).tolist(),
                "transmission_error_m": r["transmission_error"].tolist(),
                "loaded_pairs": [int(n) for n in r["loaded_pairs"]],
            }
        _print_json(out)
        return
    print(f"study: {st.label}   load: {st.line_of_action_load():.1f} N")
    print("model: " + "   ".join(f"{o['key']} = {o['value']:.4g}" if isinstance(o["value"], float) else f"{o['key']} = {o['value']}"
                               for o in tvms_mod.options_in_force(st) if o["value"] != ""))
    print(f"{'angle (deg)':>12} {'k (1e8 N/m)':>12} {'zone':>7} {'F1 (N)':>9} {'F2 (N)':>9}")
    for a, k, d, f1, f2 in zip(degs, r["stiffness"], r["double_contact"], r["pair1_load"], r["pair2_load"]):
        print(f"{a:12.4f} {k / 1e8:12.5f} {'double' if d > 0.5 else 'single':>7} {f1:9.2f} {f2:9.2f}")
    if st.fault.any:
        f = st.fault.describe()
        print(f"fault on the {f['member']}'s tooth 0 (engages at 0 deg): crack {f['crack_mm']:.3f} mm, {f['pits']} pits")
    iso = summ["iso6336"]
    print(f"mesh period mean {summ['mean_N_per_m'] / 1e8:.4f}, single-zone mean {summ['single_zone_mean_N_per_m'] / 1e8:.4f}, "
          f"min {summ['min_N_per_m'] / 1e8:.4f}, max {summ['max_N_per_m'] / 1e8:.4f} (1e8 N/m)")
    print(f"ISO 6336-1 method B: c' = {iso['single_stiffness_N_per_m'] / 1e8:.4f}, c_ga = {iso['mesh_stiffness_N_per_m'] / 1e8:.4f} (1e8 N/m); "
          f"with the low-load factor {iso['low_load_factor']:.3f}: {iso['single_stiffness_low_load_N_per_m'] / 1e8:.4f}, "
          f"{iso['mesh_stiffness_low_load_N_per_m'] / 1e8:.4f}")
    z1 = min(st["pinion.teeth"], st["gear.teeth"])
    print(f"ISO 6336-1 main resonance of the {z1}T: n_E1 = {iso['resonance_pinion_Hz'] * 60:.0f} rpm (mesh "
          f"{iso['resonance_mesh_Hz']:.0f} Hz), with the low-load factor {iso['resonance_pinion_low_load_Hz'] * 60:.0f} rpm "
          f"({iso['resonance_mesh_low_load_Hz']:.0f} Hz); at n1 = {iso['pinion_speed_Hz'] * 60:.0f} rpm N = "
          f"{iso['resonance_ratio']:.3f} ({iso['resonance_regime']}) / {iso['resonance_ratio_low_load']:.3f} "
          f"({iso['resonance_regime_low_load']}; N_S = {iso['resonance_lower_limit']:.3f})")


def _simulate(args, st):
    from gearfault import api
    say = (lambda msg: print(f"[simulate] {msg}", file=sys.stderr, flush=True)) if sys.stderr.isatty() else None
    # progress on a terminal only; the signals kept only to be saved
    sim = api.simulate(st, args.duration, args.probe_hz, progress=say, keep=bool(args.save))
    r, t, duration, summ = sim.response, sim.timing, sim.duration_s, sim.indicators
    stable = summ["steady_state"]["stable"]
    if r.contact_loss_steps and sim.contact == "linear" and stable:
        warnings.warn(f"loss of tooth contact: negative mesh force at {r.contact_loss_steps} steps "
                      "(set dynamics.contact = \"separation\" for the physical contact, or dynamics.contact_loss = \"error\" to stop)")
    if args.save:
        _save(args.save, r, st)
    if args.json:
        _print_json({"study": st.label, "fault": st.fault.describe() if st.fault.any else None,
                     "timing": t, "duration_s": duration, "mesh": sim.mesh, **summ})
        return
    print(f"study: {st.label}   preset: {st['dynamics.preset']}   output: {st['dynamics.output_dof']}   "
          f"f_m = {t['mesh_Hz']:.1f} Hz, sidebands every {t['fault_rotation_Hz']:.2f} Hz")
    print(_measurement_line(summ["measurement"]))
    print(_steady_state_line(summ["steady_state"]))
    if not stable:
        print("no response is summarised: the operating point has no stable periodic steady state")
        return
    m = sim.mesh
    print(f"mesh: contact {m['contact']}, dynamic factor {m['dynamic_factor']:.4f} (peak {m['max_mesh_force_N']:.1f} N over "
          f"static {m['static_mesh_force_N']:.1f} N), {m['separations']} separations, {m['back_contacts']} back-flank impacts, "
          f"{m['contact_loss_steps']} steps {'with negative force' if m['contact'] == 'linear' else 'out of contact'}")
    for name, unit, scale in (("displacement", "m", 1e6), ("acceleration", "m_s2", 1.0)):
        label = "um" if name == "displacement" else "m/s^2"
        print(f"{name:>13}: max {summ[f'max_{name}_{unit}'] * scale:.5g} {label}, at {summ[f'probe_bin_{name}_Hz']:.1f} Hz "
              f"{summ[f'probe_amplitude_{name}_{unit}'] * scale:.4g} {label} (line {summ[f'nearest_line_{name}_Hz']:.1f} Hz: "
              f"{summ[f'nearest_line_amplitude_{name}_{unit}'] * scale:.4g}), CF {summ[f'crest_factor_{name}']:.4f}, "
              f"skewness {summ[f'skewness_{name}']:.4f}, SI {summ[f'sideband_index_{name}'] * scale:.4g} {label}")


def _count(n):
    return "-" if n is None else str(n)


def _steady_state_line(ss):
    """What the record is of, in one line: the periodic orbit (how found, residual) or the
    settled transient, and the largest Floquet multiplier with the verdict."""
    what = (f"periodic steady state ({ss['method']}, period {ss['period_s'] * 1e3:.6g} ms, residual {ss['residual']:.2g})"
            if ss["mode"] == "periodic" else f"transient after {ss['settle_s']:.6g} s of settling")
    return f"record: {what}; largest Floquet multiplier {ss['largest_floquet_multiplier']:.6g}: " \
           f"{'stable' if ss['stable'] else 'UNSTABLE'}"


def _measurement_line(m):
    """The measurement chain in one line: sensor, rates, resampling, noise, and what the indicators are of."""
    sensor = m["sensor"] + (f" ({m['bandwidth_Hz']:g} Hz Butterworth order {m['filter_order']}" +
                            (f", resonance {m['resonance_Hz']:g} Hz, zeta {m['resonance_damping']:g}" if "resonance_Hz" in m else "")
                            + ")" if "bandwidth_Hz" in m else "")
    rates = ", ".join(f"{name} {rate / 1e3:.6g} kHz" for name, rate in m["sample_rate_Hz"].items())
    return f"measurement: sensor {sensor}; {rates}; resampling {m['resampling']}; noise {m['noise']}; " \
           f"indicators on {m['indicators_on']}"


def _check_save(path):
    """--save: a known suffix, into an existing folder, not onto a folder (checked before work)."""
    p = Path(path)
    if p.suffix.lower() not in (".npz", ".csv", ".mat"):
        raise StudyError(f"--save {path}: the file must end in .npz, .csv or .mat")
    if p.is_dir():
        raise StudyError(f"--save {path}: is a folder; give a file name")
    if not p.resolve().parent.is_dir():
        raise StudyError(f"--save {path}: the folder {p.resolve().parent} does not exist")


def _save(path, r, st):
    import numpy as np

    from gearfault.engine import signals
    sig = signals.sampled(r, st)
    (dt_d, disp), (dt_a, acc) = sig["displacement"], sig["acceleration"]
    data = {"t_s": np.arange(disp.size) * dt_d, "displacement_m": disp,
            "acceleration_m_s2": np.interp(np.arange(disp.size) * dt_d, np.arange(acc.size) * dt_a, acc)}
    suffix = Path(path).suffix.lower()
    try:
        if suffix == ".npz":
            np.savez(path, **data)
        elif suffix == ".csv":
            np.savetxt(path, np.column_stack(list(data.values())), delimiter=",", header=",".join(data), comments="")
        else:
            from scipy.io import savemat
            savemat(path, data)
    except OSError as err:
        raise StudyError(f"--save {path}: cannot be written ({err.strerror or err})") from None


def _fem(args, st):
    import numpy as np

    from gearfault import api
    r = api.fem(st, args.at_deg, args.profile, progress=lambda msg: print(f"[fem] {msg}", file=sys.stderr, flush=True))
    degs = r["angle_deg"]
    if args.json:
        out = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in r.items() if k != "profile"}
        out["angle_deg"] = degs.tolist()
        if "profile" in r:
            out["profile"] = {m: {k: v.tolist() for k, v in p.items()} for m, p in r["profile"].items()}
        _print_json({"study": st.label, **out})
        return
    print(f"study: {st.label}   2-D FEM, P2, h = {r['element_size_m'] * 1e3:.3g} mm on the loaded teeth, "
          f"contact term: {r['contact']}, plane {r['plane']} (band: stress-strain)   load: {st.line_of_action_load():.1f} N")
    print(f"{'angle (deg)':>12} {'zone':>7} {'FEM':>8} {'stress':>8} {'strain':>8} {'uncoupled':>10} {'analytical':>11}   (1e8 N/m)")
    for i, a in enumerate(degs):
        print(f"{a:12.4f} {'double' if r['double_contact'][i] else 'single':>7} {r['stiffness'][i] / 1e8:8.4f} "
              f"{r['stiffness_stress'][i] / 1e8:8.4f} {r['stiffness_strain'][i] / 1e8:8.4f} {r['uncoupled'][i] / 1e8:10.4f} "
              f"{r['analytical'][i] / 1e8:11.4f}")
    print(f"double contact at {np.degrees(r['lambda_angle_rad']):.3f} deg: coupled / independent teeth = {r['coupling_ratio']:.4f}"
          f" -> implied lambda = {r['implied_lambda']:.4f} (study: {st.fillet_lambda():.4g})")
    for member, p in r.get("profile", {}).items():
        print(f"{member} tooth compliance (1e-9 m/N): roll (mm), FEM stress, FEM strain, analytical centreline, contact")
        for row in zip(p["roll_m"] * 1e3, *(p[k] * 1e9 for k in ("fem_stress", "fem_strain", "analytical_centreline", "analytical_contact"))):
            print("   " + "  ".join(f"{v:8.4f}" for v in row))


def _calibrate(args, st):
    import numpy as np

    from gearfault import api
    from gearfault.engine import calibration
    if (args.target_N_per_m is None) != (args.at_deg is None):
        raise StudyError("calibrate: give both --target-N-per-m and --at-deg, or neither")
    if args.at_deg is not None:
        angle, target = float(api.angles(st, [args.at_deg])[0]), args.target_N_per_m
        if not np.isfinite(target) or target <= 0:
            raise StudyError(f"--target-N-per-m = {target!r}: must be a positive stiffness in N/m")
        origin = f"--target-N-per-m {target:g} at {angle:g} deg"
    else:
        angle, target, ref = calibration.default_target(st)
        origin = f"reference {ref.label or ''} ({ref.source})"
    lam = api.calibrate_lambda(st, target, angle)
    print(f"lambda = {lam:.6f}  (fitted: {target:.4g} N/m at {angle:g} deg, {origin})")
    tuned = st.with_overrides([("model.lambda", lam)])
    for ref in [r for r in st.references if r.quantity == "tvms_N_per_m" and not r.crack_mm and r.pitting == "none"]:
        a = ref.where["angle_deg"]
        if abs(a - angle) > 1e-9:
            print(f"check: {ref.label or 'reference'} at {a:g} deg = {calibration.stiffness_at(tuned, a):.5g} N/m "
                  f"({ref.source}: {ref.value:.4g})")


def _report(args, st):
    from gearfault import api
    formats = tuple(f.strip() for f in args.format.split(",") if f.strip())
    path = api.build_report(st, args.out, formats=formats, use_cache=not args.no_cache,
                            progress=lambda msg: print(f"[report] {msg}", file=sys.stderr, flush=True))
    print(path)


def _init(args):
    path = Path(args.path)
    if args.path.endswith(("/", os.sep)) or path.is_dir():      # a folder: the study goes inside it
        if not path.is_dir():
            raise StudyError(f"{args.path}: no such folder (a path ending in {args.path[-1]} names a folder; "
                                       "create it, or give a file name)")
        path = path / "study.toml"
    if path.exists() or path.is_symlink():
        raise StudyError(f"{path}: exists; gearfault init writes only a new file")
    if not path.resolve().parent.is_dir():
        raise StudyError(f"{args.path}: the folder {path.resolve().parent} does not exist")
    from gearfault.engine import study as study_mod
    text = study_mod.load(args.origin).starter_text(args.origin) if args.origin else keys_mod.starter_study()
    try:
        with open(path, "x", encoding="utf-8") as fh:
            fh.write(text)
    except OSError as err:
        raise StudyError(f"{args.path}: cannot be written ({err.strerror or err})") from None
    print(path)


def _keys(args):
    rows = keys_mod.key_table()
    if args.json:
        _print_json({"keys": rows})
        return
    if args.markdown:
        print(keys_mod.markdown_table(), end="")
        return
    for r in rows:
        default = "(required)" if r["required"] else json.dumps(r["default"])
        print(f"{r['name']}  [{r['unit'] or '-'}]  {r['allowed']}; default {default}\n    {r['meaning']}"
              + (f" ({r['source']})" if r["source"] else ""))


def _sweep(args):
    from gearfault import api
    from gearfault.sweep import runner as sweep
    missing = [m for m in ("distributed", "pandas", "pyarrow", "h5py", "cryptography") if importlib.util.find_spec(m) is None]
    if missing:
        raise StudyError(f"sweep: needs the [sweep] extra ({', '.join(missing)} missing): "
                                   "pip install -e '.[sweep]'")
    if args.summary:
        print(sweep.summary(args.summary))
        return
    if not args.spec or not args.out:
        raise StudyError("sweep: give SPEC.toml and --out DIR (or --summary DIR)")
    if args.workers < 1:
        raise StudyError(f"--workers = {args.workers}: must be >= 1")
    path = api.sweep(args.spec, args.out, workers=args.workers, scheduler=args.scheduler,
                     progress=lambda msg: print(f"[sweep] {msg}", file=sys.stderr, flush=True))
    if path is not None:
        print(path)


def _response(args, st):
    from gearfault import api
    say = (lambda msg: print(f"[response] {msg}", file=sys.stderr, flush=True)) if sys.stderr.isatty() else None
    if args.figure:
        api.response_figure_path(args.figure)
    r = api.response(st, args.from_hz, args.to_hz, args.steps, progress=say)
    if args.figure:
        api.response_figure(r, args.figure)
    if args.json:
        _print_json(r)
        return
    print(f"contact = {r['contact']}; static mesh force {r['static_mesh_force_N']:.1f} N; periodic steady states "
          "(|mu|: largest Floquet multiplier; '-': no stable periodic orbit there, nothing summarised)")
    print("speed_Hz  rms_dte_up_um  rms_dte_down_um  max_force_up_N  max_force_down_N  separations_up/down  |mu|_up  "
          "|mu|_down  orbit up / down")
    cell = lambda v, width, scale=1.0, digits=4: f"{'-':>{width}}" if v is None else f"{v * scale:{width}.{digits}f}"
    for i, f in enumerate(r["speed_Hz"]):
        print(f"{f:8.3f}  {cell(r['rms_dte_up_m'][i], 13, 1e6)}  {cell(r['rms_dte_down_m'][i], 15, 1e6)}  "
              f"{cell(r['max_mesh_force_up_N'][i], 14, digits=1)}  {cell(r['max_mesh_force_down_N'][i], 16, digits=1)}  "
              f"{_count(r['separations_up'][i])}/{_count(r['separations_down'][i])}  "
              f"{cell(r['largest_multiplier_up'][i], 7)}  {cell(r['largest_multiplier_down'][i], 9)}  "
              f"{r['state_up'][i]} / {r['state_down'][i]}")


def _stability(args, st):
    from gearfault import api
    say = (lambda msg: print(f"[stability] {msg}", file=sys.stderr, flush=True)) if sys.stderr.isatty() else None
    if args.figure:
        api.response_figure_path(args.figure)
    chart = api.stability(st, args.speeds_hz, args.ratios, progress=say)
    if args.figure:
        api.stability_figure(chart, args.figure)
    if args.json:
        _print_json(chart)
        return
    print(f"largest Floquet multiplier per mesh period (drive-flank model); mesh mode {chart['mesh_mode_Hz']:.1f} Hz; "
          "* marks rho >= 1 (unstable)")
    print("speed_Hz   f_m_Hz  " + "  ".join(f"zeta={z:<8g}" for z in chart["damping_ratio"]))
    for j, f in enumerate(chart["speed_Hz"]):
        cells = [f"{row[j]:.6f}{'*' if row[j] >= 1 else ' '}" for row in chart["spectral_radius"]]
        print(f"{f:8.3f} {chart['mesh_Hz'][j]:8.1f}  " + "    ".join(cells))


def _diagnose(args, st):
    from gearfault import api
    if args.validate and args.signal is None:
        _validate(args, st)
        return
    for flag, value in (("--signal", args.signal), ("--rate-Hz", args.rate_hz)):
        if value is None:
            raise StudyError(f"{flag}: required (or --validate, without a record)")
    tacho, tacho_column = _tacho_source(args.tacho, args.tacho_column)
    baseline_tacho, baseline_tacho_column = _tacho_source(args.baseline_tacho, None, "--baseline-tacho")
    if args.baseline is None and any(v is not None for v in (args.baseline_column, args.baseline_rate_hz,
                                                              args.baseline_speed_hz, args.baseline_tacho)):
        raise StudyError("--baseline-*: options of a baseline record; give it with --baseline FILE")
    if args.with_baseline:
        raise StudyError("--with-baseline: for --validate without a record; with one, give --baseline FILE")
    r = api.diagnose(st, args.signal, args.rate_hz, args.speed_hz, args.column, args.snr_db, tacho=tacho,
                     tacho_column=tacho_column, tacho_member=args.tacho_member, report=args.report,
                     validate=args.records if args.validate else None,
                     progress=lambda msg: print(msg, file=sys.stderr, flush=True), tacho_angle_deg=args.tacho_angle_deg,
                     workers=args.workers, scheduler=args.scheduler, speed_tolerance_percent=args.speed_tolerance,
                     baseline=args.baseline, baseline_column=args.baseline_column,
                     baseline_rate_Hz=args.baseline_rate_hz, baseline_speed_Hz=args.baseline_speed_hz,
                     baseline_tacho=baseline_tacho, baseline_tacho_column=baseline_tacho_column)
    r.pop("signals")
    if args.json:
        _print_json({"study": st.label, "signal": args.signal, **r})
        return
    print(f"study: {st.label}   signal: {args.signal}, {r['samples']} samples at {r['rate_Hz']:g} Hz "
          f"({r['duration_s']:.4g} s); mesh {r['mesh_Hz']:.6g} Hz")
    if "speed" in r and r["speed"]["prominence"] is not None:
        sp = r["speed"]
        refined = ("agrees with the mesh harmonics' (kept)" if sp["kept"] else
                   f"refined from the mesh harmonics {sp['refined_Hz']:.8g} Hz "
                   f"({100 * (sp['refined_Hz'] / sp['stated_Hz'] - 1):+.3f} %)")
        print(f"speed: stated {sp['stated_Hz']:.6g} Hz, {refined}; searched within {sp['tolerance_percent']:g} %")
    if "tacho" in r:
        tc = r["tacho"]
        print(f"tacho ({tc['member']}): {tc['pulses']} pulses; driving speed {tc['speed_mean_Hz']:.6g} Hz mean, "
              f"{tc['speed_min_Hz']:.6g}-{tc['speed_max_Hz']:.6g} Hz over its revolutions (order-tracked)")
    if "baseline" in r:
        b = r["baseline"]
        print(f"baseline: {args.baseline}, {b['samples']} samples at {b['rate_Hz']:g} Hz, driving speed "
              f"{b['speed_Hz']:.6g} Hz; window {b['window_s']:.4g} s; " + "; ".join(
                  f"{m}: {i['revolutions']} / {i['baseline_revolutions']} revolutions, shift {i['shift_deg']:.3f} deg "
                  f"({i['aligned_by']})" for m, i in b["members"].items()))
    names = [k for k in r["members"]["pinion"] if k not in ("shaft_Hz", "mesh_order", "samples_per_revolution")]
    print(f"{'indicator':<24}" + "".join(f"{m + ' (' + str(v['mesh_order']) + 'T)':>16}" for m, v in r["members"].items()))
    for name in names:
        print(f"{name:<24}" + "".join(f"{v[name]:>16.6g}" for v in r["members"].values()))
    if "report" in r:
        print(f"report: {r['report']}")
    if "inference" in r:
        inf = r["inference"]
        lib = inf["library"]
        origin = "cached" if lib["cached"] else f"built in {lib['cpu_s']:.0f} s CPU"
        print(f"inference: {inf['method']}; a library of {lib['draws']} simulated records ({origin}), "
              f"noise {inf['snr_dB']:g} dB, first {inf['window_s']:.4g} s")
        for name, p in sorted(inf["posterior"].items(), key=lambda kv: -kv[1]):
            sev = inf["hypotheses"][name]["severity"]
            shown = (f"   {sev['label']}: {sev['estimate']:.3g} {sev['unit']}, 90 % interval "
                     f"[{sev['interval90'][0]:.3g}, {sev['interval90'][1]:.3g}]") if sev else ""
            pitting = inf["hypotheses"][name].get("pitting")
            if pitting:
                shown += f", pitting {pitting['estimate']} (p {max(pitting['probabilities']):.3f})"
            start = inf["hypotheses"][name].get("crack_start")
            if start:
                shown += f", start {start['estimate']} (p {max(start['probabilities']):.3f})"
            tooth = inf["hypotheses"][name].get("tooth") or {}
            if tooth.get("index") is not None:
                shown += f"   tooth {tooth['index']} (p {tooth['confidence']:.3f})"
            print(f"  {name:<22}{p:10.4f}{shown}")
        print("  drivers (z against the healthy model): " + ", ".join(
            f"{d['feature']} ({d['member']}) {d['z']:+.1f}" for d in inf["drivers"][:4]))
        for note in inf["notes"]:
            print(f"  note: {note}")
    if "validation" in r:
        _print_validation(r["validation"])


def _validate(args, st):
    from gearfault import api
    from gearfault.analysis import inference
    if args.baseline is not None:
        raise StudyError("--baseline: the baseline of a record (--signal); --validate without a record takes "
                         "--with-baseline (held-out pairs of a baseline and a record)")
    snr = 20.0 if args.snr_db is None else args.snr_db
    v = inference.validate(st, records=args.records, snr=snr, rate_Hz=args.rate_hz or 50000.0,
                           progress=lambda m: print(m, file=sys.stderr, flush=True),
                           mapper=api.library_mapper(args.workers, args.scheduler),
                           speed_tolerance_percent=args.speed_tolerance, baseline=args.with_baseline)
    if args.json:
        _print_json({"study": st.label, **v})
        return
    print(f"study: {st.label}")
    _print_validation(v)


def _print_validation(v):
    from gearfault.analysis import inference
    print(f"validation: {v['records']} held-out records at {v['snr_dB']:g} dB (bin {v['snr_bin_dB']}), "
          f"library {v['library']['draws']} records ({'cached' if v['library']['cached'] else 'built'})")
    coverage = "no faulty record" if v["coverage90"] is None else f"{v['coverage90']:.3f}"
    print(f"fault type accuracy {v['accuracy']:.3f}; 90 % interval coverage {coverage}")
    width = max(len(n) for n in v["labels"]) + 2
    print(f"{'truth / most probable':<{width}}" + "".join(f"{n:>{width}}" for n in v["labels"]))
    for name, row in zip(v["labels"], v["confusion"]):
        if any(row):
            print(f"{name:<{width}}" + "".join(f"{c:>{width}}" for c in row))
    for kind, e in v["severity_mae"].items():
        print(f"severity MAE ({kind}): {e['value']:.3g} {e['unit']} = {e['percent_of_max']:.3g} % of {e['max_label']}"
              + (f"; pitting level MAE {e['pitting_level_mae']:.3g}" if "pitting_level_mae" in e else ""))
    if "stated_speed" in v:
        sp, ref = v["stated_speed"], v["stated_speed"]["refined"]
        coverage = "no faulty record" if ref["coverage90"] is None else f"{ref['coverage90']:.3f}"
        print(f"stated speed off by up to {sp['tolerance_percent']:g} %, refined from the records: {ref['records']} "
              f"records ({sp['refused']} refused), fault type accuracy {ref['accuracy']:.3f}, 90 % interval coverage "
              f"{coverage}; speed error at most {sp['speed_error_max']:.2g} (RMS {sp['speed_error_rms']:.2g}, "
              f"{sp['speed_wrong']} records over {inference.WRONG_SPEED:g}); "
              f"analysed at the stated speed unrefined: accuracy {sp['unrefined_accuracy']:.3f}")
    for m in v["mismatch"]:
        print(f"mismatch {m['option']}: {m['most_probable']} (p(truth) {m['probability_truth']:.3f}), "
              f"estimate {m['estimate']:.3g}, covered {m['covered']}")


def _tacho_source(tacho, column, option="--tacho"):
    """(file, column) of --tacho FILE[:COLUMN] (``option``) and --tacho-column (the part after the
    last colon is a column unless the whole is a file)."""
    import os
    if tacho and ":" in tacho and not os.path.exists(tacho):
        tacho, name = tacho.rsplit(":", 1)
        if column is not None and column != name:
            raise StudyError(f"--tacho-column = {column}: {option} names the column {name}")
        column = name
    return tacho, column


def _format_warning(message, category, filename, lineno, file=None, line=None):
    return f"gearfault: warning: {message}\n"


def main(argv=None):
    args = _parser().parse_args(argv)
    warnings.formatwarning = _format_warning
    try:
        if args.command == "sweep":
            _sweep(args)
            return 0
        if args.command in ("keys", "init"):
            (_keys if args.command == "keys" else _init)(args)
            return 0
        if args.command == "tvms":
            _numpy_without_blas_threads()
        extra = fault_overrides(args) if args.command in ("tvms", "simulate") else []
        if args.command == "simulate" and args.save:
            _check_save(args.save)
        from gearfault.engine import study as study_mod
        st = study_mod.load(args.study, list(args.overrides) + extra)
        {"tvms": _tvms, "simulate": _simulate, "response": _response, "stability": _stability, "calibrate": _calibrate,
         "report": _report, "fem": _fem, "diagnose": _diagnose}[args.command](args, st)
    except (StudyError, ValueError, ArithmeticError) as err:
        print(f"gearfault: error: {_one_line(err)}", file=sys.stderr)
        return 2
    except MemoryError:
        print("gearfault: error: out of memory; reduce the size of the request (--points, --duration, fem.element_size_mm)",
              file=sys.stderr)
        return 2
    except BrokenPipeError:                       # the reader closed the pipe (| head): not an error
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("gearfault: interrupted", file=sys.stderr)
        return 130
    except Exception as err:                      # an internal error: one line, the traceback on request
        if args.debug:
            traceback.print_exc()
        print(f"gearfault: internal error: {type(err).__name__}: {_one_line(err)} (run with --debug for the traceback)",
              file=sys.stderr)
        return 1
    return 0


def _numpy_without_blas_threads():
    """Load numpy with one OpenBLAS thread, if it is not loaded yet: tvms evaluates the generated
    C through ctypes and does no BLAS work, and starting OpenBLAS's thread pool is a third of
    numpy's import (cold start: tests/test_bench_cli.py). The environment is left as it was."""
    if "numpy" in sys.modules:
        return
    saved = os.environ.get("OPENBLAS_NUM_THREADS")
    os.environ["OPENBLAS_NUM_THREADS"] = saved or "1"
    try:
        import numpy  # noqa: F401
    finally:
        if saved is None:
            del os.environ["OPENBLAS_NUM_THREADS"]


def _one_line(err):
    text = " ".join(str(err).split())
    return text if len(text) <= 400 else text[:397] + "..."


if __name__ == "__main__":
    sys.exit(main())
