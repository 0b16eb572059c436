"""The public Python API of gearfault; the command line is a thin layer over it.

    import gearfault
    s = gearfault.Study.load("thesis")                      # or a path to a .toml study
    k = gearfault.tvms(s, angles_deg=[1.94, 5.24])          # DataFrame indexed by angle_deg
    r = gearfault.simulate(s.with_values({"fault.crack_mm": 1.6}))
    r.indicators["crest_factor_displacement"], r.signals, r.spectra, r.to_xarray()

Angles are rotations of the driving member in degrees from the engagement of a tooth pair;
everything else is SI, with the unit in every column and key name.
"""
import os
import warnings
from dataclasses import dataclass

import numpy as np

from gearfault.engine import arguments
from gearfault.engine import loaded_contact as _loaded_contact
from gearfault.engine import tvms as _tvms
from gearfault.engine.keys import KEYS, StudyError, as_list, shown
from gearfault.engine.study import Study

#: Largest number of angles evaluated in one call (memory: about 1 kB per angle).
MAX_ANGLES = 2_000_000


def _pandas():
    try:
        import pandas
    except ImportError:
        raise StudyError("pandas is needed for DataFrames: pip install pandas") from None
    return pandas


def _study(study):
    return arguments.instance("study", study, Study, 'a gearfault.Study (gearfault.Study.load("thesis"))')


def angle(name, value):
    """One driving-member angle (deg): a finite number in [-1e6, 1e6]."""
    return arguments.number(name, value, -1e6, 1e6)


def angles(study, angles_deg=None, points=None, max_count=MAX_ANGLES):
    """The driving-member angles (deg) of a TVMS evaluation: the given ones (a number, list,
    tuple, array or Series), ``points`` evenly spaced over one revolution, or (neither) the
    study's evaluation angles."""
    _study(study)
    if angles_deg is not None and points is not None:
        raise StudyError("--at-deg and --points: give one of them")
    if points is not None:
        return np.degrees(_tvms.revolution_angles(arguments.number("--points", points, 1, MAX_ANGLES, kind="int")))
    if angles_deg is None:
        return np.array(_tvms.evaluation_angles_deg(study), dtype=float)
    return arguments.numbers("--at-deg", angles_deg, -1e6, 1e6, max_count, what="a finite angle (deg)")


def tvms_table(study, angles_deg=None, points=None):
    """(angles deg, outputs dict of arrays) of the generated mesh function."""
    degs = angles(study, angles_deg, points)
    return degs, _tvms.mesh_stiffness(study, np.radians(degs))


def tvms(study, angles_deg=None, points=None):
    """The TVMS as a pandas DataFrame indexed by ``angle_deg``: ``stiffness_N_per_m``,
    ``double_contact`` (bool), ``pair1_load_N``, ``pair2_load_N``; with the loaded-contact options
    (model.contact_extent = extended, a tip relief) also ``pair0_load_N`` (the pair engaging next),
    ``pair3_load_N`` (the pair before pair 2), ``transmission_error_m`` (along the line of
    action), ``transmission_error_driven_rad`` and ``loaded_pairs``."""
    pd = _pandas()
    degs, r = tvms_table(study, angles_deg, points)
    columns = {"stiffness_N_per_m": r["stiffness"], "double_contact": r["double_contact"] > 0.5,
               "pair1_load_N": r["pair1_load"], "pair2_load_N": r["pair2_load"]}
    if _loaded_contact.active(study):
        columns.update({"pair0_load_N": r["pair0_load"], "pair3_load_N": r["pair3_load"],
                        "transmission_error_m": r["transmission_error"],
                        "transmission_error_driven_rad": r["transmission_error_driven_rad"],
                        "loaded_pairs": r["loaded_pairs"]})
    return pd.DataFrame(columns, index=pd.Index(degs, name="angle_deg"))


def loaded_contact(study, torques_Nm=None, samples=720, contact_extent="extended"):
    """Loaded tooth contact over a list of driving torques (default 0.1, 1 and 10 times the
    study's), with model.contact_extent = ``contact_extent`` and the study's tip reliefs: a DataFrame
    indexed by ``torque_Nm`` with ``loaded_contact_ratio``, ``mean_stiffness_N_per_m``,
    ``min_stiffness_N_per_m``, ``max_stiffness_N_per_m``, ``largest_stiffness_step_N_per_m``
    (largest change between neighbouring samples: the jump where a pair enters or leaves),
    ``mean_transmission_error_m`` and ``peak_to_peak_transmission_error_m``, from ``samples``
    evenly spaced angles per mesh period (over one revolution of the faulty member with a fault)."""
    pd = _pandas()
    _study(study)
    contact_extent = arguments.choice("contact_extent", contact_extent, KEYS["model.contact_extent"].choices)
    torque = KEYS["load.driving_torque_Nm"]
    torques_Nm = None if torques_Nm is None else arguments.numbers("torques_Nm", torques_Nm, 0.0, torque.high, 100,
                                                                   what="a positive torque (N m)")
    samples = arguments.number("samples", samples, 2, MAX_ANGLES, kind="int")
    base = study.with_values({"model.contact_extent": contact_extent})
    if not _loaded_contact.active(base):
        raise StudyError(f'contact_extent = "{contact_extent}": without a tip relief only "extended" changes the load sharing')
    if torques_Nm is None:
        torques_Nm = [f * study["load.driving_torque_Nm"] for f in (0.1, 1.0, 10.0)]
    period = study.geometry["mesh_period"]
    periods = 1
    if study.fault.any:
        periods = study.fault_teeth
    theta = np.arange(samples * periods) * period / samples
    rows = []
    for torque in torques_Nm:
        r = _tvms.mesh_stiffness(base.with_values({"load.driving_torque_Nm": float(torque)}), theta)
        k, te = r["stiffness"], r["transmission_error"]
        rows.append({"torque_Nm": float(torque), "loaded_contact_ratio": _loaded_contact.loaded_contact_ratio(r),
                     "mean_stiffness_N_per_m": float(k.mean()), "min_stiffness_N_per_m": float(k.min()),
                     "max_stiffness_N_per_m": float(k.max()),
                     "largest_stiffness_step_N_per_m": float(np.abs(np.diff(np.append(k, k[0]))).max()),
                     "mean_transmission_error_m": float(te.mean()),
                     "peak_to_peak_transmission_error_m": float(te.max() - te.min())})
    return pd.DataFrame(rows).set_index("torque_Nm")


def tvms_summary(study):
    """Mean, min, max, zone means of the TVMS over a mesh period and ISO 6336-1's values (c', c_ga in
    N/m; the main resonance n_E1 and the resonance ratio at the study's input speed)."""
    return _tvms.summary(_study(study))


@dataclass
class Simulation:
    """An 8-DOF response: the raw response, its timing, the recorded duration and the
    indicators (maxima, spectrum amplitude at the probe, CF, skewness, kurtosis, SI, FM0, FM4,
    NA4 of the displacement and the acceleration)."""
    response: object
    timing: dict
    duration_s: float
    indicators: dict
    contact: str = "linear"
    study: object = None

    @property
    def signals(self):
        """DataFrame indexed by ``time_s``: displacement_m, velocity_m_s, acceleration_m_s2,
        mesh_deflection_m (the dynamic transmission error g . q), mesh_force_N,
        acceleration_along_m_s2 and acceleration_across_m_s2 (the output gear centre's, along and
        across the line of action) (full rate, after settling)."""
        from gearfault.engine import signals
        pd = _pandas()
        r = signals.kept(self.response)
        return pd.DataFrame({"displacement_m": r.displacement, "velocity_m_s": r.velocity,
                             "acceleration_m_s2": r.acceleration, "mesh_deflection_m": r.deflection,
                             "mesh_force_N": r.mesh_force, "acceleration_along_m_s2": r.acceleration_along,
                             "acceleration_across_m_s2": r.acceleration_across}, index=pd.Index(r.t, name="time_s"))

    @property
    def measured(self):
        """The signals the indicators are computed from: {"displacement": Series (m),
        "acceleration": Series (m/s^2)}, each indexed by ``time_s`` at its own rate, after the
        study's measurement chain (sensor, anti-aliased resampling, noise; ``signals`` is the
        chain's input). With the ideal chain they are the full-rate signals (the displacement
        with its mean removed)."""
        from gearfault.engine import signals
        pd = _pandas()
        r = signals.kept(self.response)
        t0 = r.t[0]
        return {name: pd.Series(x, index=pd.Index(t0 + dt * np.arange(x.size), name="time_s"), name=name)
                for name, (dt, x) in signals.sampled(r, self.study).items()}

    @property
    def mesh(self):
        """The mesh over the record: contact model, static force T / R_b, peak dynamic mesh force,
        dynamic factor (peak over static), drive-flank separations, back-flank impacts and steps
        out of contact (linear model: steps with a negative force)."""
        r = self.response
        stable = r.steady.stable
        return {"contact": self.contact, "static_mesh_force_N": r.static_mesh_force_N,
                "max_mesh_force_N": r.max_mesh_force_N if stable else None,
                "dynamic_factor": r.dynamic_factor if stable else None,
                "separations": r.separations, "back_contacts": r.back_contacts,
                "contact_loss_steps": r.contact_loss_steps}

    @property
    def spectra(self):
        """DataFrame indexed by ``frequency_Hz``: amplitude spectra of the displacement (m) and
        the acceleration (m/s^2), rectangular window over whole revolutions of the faulty member."""
        from gearfault.engine import signals
        pd = _pandas()
        dt = self.timing["dt_s"]
        r = signals.kept(self.response)
        f, disp = signals.spectrum(r.displacement, dt)
        _, acc = signals.spectrum(r.acceleration, dt)
        return pd.DataFrame({"displacement_m": disp, "acceleration_m_s2": acc}, index=pd.Index(f, name="frequency_Hz"))

    def to_xarray(self):
        """The signals and spectra as an xarray.Dataset (needs the [xarray] extra)."""
        try:
            import xarray
        except ImportError:
            raise StudyError("to_xarray needs the [xarray] extra: pip install 'gearfault[xarray]'") from None
        sig, spec = self.signals, self.spectra
        ds = xarray.Dataset({**{k: ("time_s", sig[k].to_numpy()) for k in sig},
                             **{f"spectrum_{k}": ("frequency_Hz", spec[k].to_numpy()) for k in spec}},
                            coords={"time_s": sig.index.to_numpy(), "frequency_Hz": spec.index.to_numpy()})
        ds.attrs.update({k: v for k, v in self.indicators.items() if isinstance(v, (int, float, str))})
        return ds


#: Longest simulated record (s) in one call. Records beyond dynamics.KEEP_STEPS steps are
#: streamed in chunks (memory bounded: about 100 MB whatever the duration), so the bound is time:
#: under 80 ms CPU per simulated second of the thesis study (README, Speed).
MAX_DURATION_S = 1000.0
#: Largest number of time steps (settling included) of one simulation.
MAX_STEPS = 5e8


def simulate(study, duration_s=None, probe_Hz=None, progress=None, keep=True):
    """Simulate the study's 8-DOF model for ``duration_s`` after settling (default: two
    revolutions of the faulty member) and compute its indicators; the spectrum amplitude is
    read at ``probe_Hz`` (default: ``signals.probe_frequency``). A record longer than one
    stepper chunk (dynamics.CHUNK_STEPS) streams into signals.StreamingSummary (folded per
    revolution); beyond dynamics.KEEP_STEPS steps, or with ``keep`` False, only its indicators
    are kept (no signals or spectra), and ``progress(message)`` reports every tenth of the run."""
    from gearfault.engine import dynamics, signals  # scipy: imported only when simulating
    t = dynamics.timing(_study(study))
    arguments.callback("progress", progress)
    dof = study["dynamics.output_dof"]
    if dof.startswith("x") and study["dynamics.line_of_action"] == "y" and study["dynamics.friction"] == "none":
        raise StudyError(f'dynamics.output_dof = "{dof}": with dynamics.line_of_action = "y" and dynamics.friction = "none" '
                         "no force acts along x, so this signal is zero and its indicators (crest factor, kurtosis) are "
                         '0/0; must be "y1" or "y2", or set dynamics.line_of_action = "inclined" or dynamics.friction = '
                         '"constant"', key="dynamics.output_dof", value=dof)
    duration = 2 * t["fault_revolution_s"] if duration_s is None else \
        arguments.number("--duration", duration_s, 0.0, MAX_DURATION_S, low_open=True,
                         allowed=f"a number of seconds in (0, {MAX_DURATION_S:g}]")
    nyquist = 0.5 / t["dt_s"]
    probe = signals.probe_frequency(study, t) if probe_Hz is None else arguments.number(
        "--probe-hz", probe_Hz, 0.0, nyquist, allowed=f"a frequency in [0, {nyquist:.6g}] Hz (the Nyquist limit)")
    signals.probe_line(probe, t, "--probe-hz" if probe_Hz is not None else "evaluation.probe_Hz")
    settle = dynamics.settle_time(study) if study["dynamics.steady_state"] == "transient" else 0.0
    steps = (duration + settle) / t["dt_s"]
    if steps > MAX_STEPS:
        raise StudyError(f"--duration = {duration:g}: {steps:.3g} time steps at {t['dt_s'] * 1e6:.3g} us (settling "
                         f"{settle:.4g} s included); at most {MAX_STEPS:.0e} (shorten it, lower "
                         "dynamics.steps_per_mesh_period or set dynamics.settle_s)", value=duration)
    recorded = dynamics.record_steps(study, duration, t=t)[1]
    signals.check_chain(study, t, streamed=recorded > dynamics.CHUNK_STEPS)
    if recorded <= dynamics.CHUNK_STEPS:                  # one chunk: one FFT of the whole record
        r = dynamics.simulate(study, duration)
        summary = signals.summary(r, study, probe)
    else:
        streamed = signals.StreamingSummary(study, t, recorded, probe)
        r = dynamics.simulate(study, duration, progress=progress, on_chunk=streamed.add, keep=keep)
        summary = streamed.result(r.contact_loss_steps)
    summary = signals.qualified(summary, r, study)
    if not summary["steady_state"]["stable"]:
        warnings.warn(f"{study['dynamics.input_speed_Hz']:g} Hz: the operating point is "
                      f"{dynamics.describe_stability(r.steady)}; its response is not summarised", UnstableWarning,
                      stacklevel=2)
    return Simulation(r, t, duration, summary, study["dynamics.contact"], study)


class UnstableWarning(UserWarning):
    """The simulated operating point has no stable periodic steady state (a Floquet multiplier of
    modulus 1 or more): the response grows, and no indicator summarises it."""


def fem(study, angles_deg=None, profile_points=0, progress=None):
    """The 2-D FEM cross-check at driving-member angles (default: the evaluation angles):
    mesh stiffness (stress/strain band), uncoupled and analytical values, the implied lambda and,
    with ``profile_points``, the tooth compliance along each profile. Needs the [fem] extra."""
    from gearfault import finite_elements as fem_pkg
    if not fem_pkg.available():
        raise StudyError(fem_pkg.INSTALL_HINT)
    from gearfault.finite_elements import stiffness
    profile_points = arguments.number("--profile", profile_points, 0, 200, kind="int")
    if profile_points == 1:
        raise StudyError("--profile = 1: must be 0 (none) or an integer in [2, 200]")
    arguments.callback("progress", progress)
    degs = angles(study, angles_deg, max_count=1000)
    out = stiffness.cross_check(study, np.radians(degs), profile_points, progress=progress)
    out["angle_deg"] = degs
    return out


def calibrate_lambda(study, target_N_per_m=None, angle_deg=None):
    """The lambda at which the TVMS at ``angle_deg`` meets ``target_N_per_m`` (default: the
    study's first healthy double-contact TVMS reference). A fitted value: label it so."""
    from gearfault.engine import calibration
    _study(study)
    target = arguments.optional_number("target_N_per_m", target_N_per_m, low=0.0, low_open=True)
    return calibration.calibrate_lambda(study, target, None if angle_deg is None else angle("angle_deg", angle_deg))


def build_report(study, out, formats=("html", "pdf"), use_cache=True, progress=None):
    """Build the study's report (HTML, PDF, data) into ``out``: a new or empty folder, or an
    earlier gearfault report (anything else is refused before any work)."""
    from gearfault.document import build
    _study(study)
    out = arguments.path("out", out)
    formats = as_list(formats.split(",") if isinstance(formats, str) else formats)
    if not isinstance(formats, list) or not formats:
        raise StudyError(f"--format = {shown(formats)}: must be a non-empty list of {', '.join(build.FORMATS)}",
                         key="--format", value=formats)
    formats = [arguments.choice("--format", f, build.FORMATS) for f in formats]
    use_cache = arguments.flag("use_cache", use_cache)
    arguments.callback("progress", progress)
    return build.build(study, out, progress=progress or (lambda msg: None), formats=tuple(formats), use_cache=use_cache)


def sweep(spec, out, workers=1, scheduler=None, progress=None):
    """Run a fault-severity sweep spec (TOML path) into the dataset folder ``out`` on Dask;
    resumes an interrupted run. Needs the [sweep] extra."""
    from gearfault.sweep import runner
    spec, out = arguments.path("spec", spec), arguments.path("out", out)
    workers = arguments.number("--workers", workers, 1, runner.cluster.MAX_WORKERS, kind="int")
    if scheduler is not None and not isinstance(scheduler, str):
        raise StudyError(f"scheduler = {shown(scheduler)}: must be None or a scheduler address (str)", key="scheduler")
    arguments.callback("progress", progress)
    return runner.run(spec, out, workers=workers, scheduler=scheduler, progress=progress or (lambda msg: None))


#: Most speeds of a response sweep (each way).
MAX_RESPONSE_STEPS = 400


def response(study, from_Hz, to_Hz, steps, revolutions=4, progress=None):
    """Frequency response from periodic steady states: dynamics.input_speed_Hz swept from
    ``from_Hz`` to ``to_Hz`` in ``steps`` equal steps and back. The linear model's orbit is unique
    (computed directly at each speed); the contact models' orbit is continued along the speed
    (Newton shooting from the previous speed's orbit), and where the followed branch ends or
    loses stability the motion jumps: the response is marched from the previous orbit for the
    time its disturbances need to decay, then shot again. Per speed and way: the largest Floquet
    multiplier, whether the orbit is stable, and over ``revolutions`` revolutions of the faulty
    member on it the rms of the dynamic transmission error about its mean, sqrt(mean((delta -
    mean delta)^2)) with delta = g . q, the peak mesh force and the separations; None where the
    operating point has no stable periodic orbit (never a diverged state carried on). Returns
    the lists ``speed_Hz``, ``rms_dte_{up,down}_m``, ``max_mesh_force_{up,down}_N``,
    ``separations_{up,down}``, ``largest_multiplier_{up,down}`` (None: no orbit converged),
    ``state_{up,down}`` ("stable", "unstable" or "no periodic orbit") (down: at the
    same speeds, listed in increasing order), and ``contact`` and ``static_mesh_force_N``."""
    from gearfault.engine import continuation
    _study(study)
    low, high = KEYS["dynamics.input_speed_Hz"].low, KEYS["dynamics.input_speed_Hz"].high
    from_Hz, to_Hz = (arguments.number(name, value, low, high) for name, value in (("--from-Hz", from_Hz), ("--to-Hz", to_Hz)))
    if not to_Hz > from_Hz:
        raise StudyError(f"--to-Hz = {to_Hz!r}: must be above --from-Hz = {from_Hz!r}")
    steps = arguments.number("--steps", steps, 2, MAX_RESPONSE_STEPS, kind="int")
    revolutions = arguments.number("revolutions", revolutions, 1.0, 1000.0)
    arguments.callback("progress", progress)
    return continuation.response(study, list(np.linspace(from_Hz, to_Hz, steps)), revolutions, progress)


def stability(study, speeds_Hz=None, damping_ratios=None, progress=None):
    """The parametric-instability chart of the study (engine/stability.chart): the largest
    Floquet multiplier per mesh period of its drive-flank (linear) orbit over input speed and
    mesh damping ratio (default: f_m from 0.15 to 2.4 times the mesh mode, the ratios 0-0.1 and
    the study's own)."""
    from gearfault.engine import stability as _stability
    _study(study)
    arguments.callback("progress", progress)
    speed = KEYS["dynamics.input_speed_Hz"]
    if speeds_Hz is not None:
        speeds_Hz = arguments.numbers("speeds_Hz", speeds_Hz, speed.low, speed.high, MAX_CHART_POINTS, what="a speed (Hz)")
    if damping_ratios is not None:
        damping_ratios = arguments.numbers("damping_ratios", damping_ratios, 0.0, 1.0, MAX_CHART_POINTS,
                                           what="a damping ratio")
    return _stability.chart(study, speeds_Hz, damping_ratios, progress)


#: Most speeds, and most damping ratios, of one stability chart.
MAX_CHART_POINTS = 400


def stability_figure(chart, path):
    """Write the chart as an SVG file (path checked as for ``response_figure``)."""
    response_figure_path(path)
    from gearfault.document import figures
    _write_svg(path, figures.stability_figure(chart))


def response_figure_path(path):
    """Refuse a figure path that is not an .svg file that can be written in an existing folder
    (before any work): a folder of that name, a read-only file or folder are refused."""
    import os
    import tempfile
    path = arguments.path("--figure", path)
    folder = os.path.dirname(os.path.abspath(path))
    if not path.lower().endswith(".svg"):
        raise StudyError(f"--figure = {path}: must be an .svg file")
    if not os.path.isdir(folder):
        raise StudyError(f"--figure = {path}: its folder does not exist")
    if os.path.isdir(path):
        raise StudyError(f"--figure = {path}: is a folder; give a file name ending in .svg")
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise StudyError(f"--figure = {path}: the file exists and cannot be written")
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".gearfault-probe-"):
            pass
    except OSError as err:
        raise StudyError(f"--figure = {path}: cannot write in {folder} ({err.strerror or err})") from None


def response_figure(result, path):
    """Write the response sweep (``response``) as an SVG file (document/figures.response_figure),
    the path checked before any work."""
    response_figure_path(path)
    from gearfault.document import figures
    _write_svg(path, figures.response_figure(result))


def _write_svg(path, svg):
    """Write an inline-ready SVG (document/figures) as a standalone SVG file."""
    try:
        with open(path, "w", encoding="utf-8") as out:
            out.write('<?xml version="1.0" encoding="utf-8"?>\n' + svg)
    except OSError as err:                      # changed since the check before the run
        raise StudyError(f"--figure = {path}: cannot be written ({err.strerror or err})") from None


def diagnose(study, signal, rate_Hz, speed_Hz=None, column=None, snr_dB=None, draws=12, tacho=None,
             tacho_column=None, tacho_member=None, report=None, validate=None, progress=None, tacho_angle_deg=0.0,
             workers=None, scheduler=None, speed_tolerance_percent=None, baseline=None, baseline_column=None,
             baseline_rate_Hz=None, baseline_speed_Hz=None, baseline_tacho=None, baseline_tacho_column=None):
    """Condition-monitoring indicators of a vibration record of the study's pair (measured, or a
    simulated ``Simulation.measured`` signal): ``signal`` is a file (engine.recording: CSV, NPZ,
    MAT, WAV, Parquet; ``column`` names its channel) or the samples, at ``rate_Hz``, the driving
    member turning at ``speed_Hz`` (constant). Per member (engine.condition): its synchronous
    average over the whole revolutions recorded (``revolutions``), and on it RMS, crest factor,
    skewness, kurtosis, FM0, FM4, NA4, M6A, M8A, energy ratio, sideband index and sideband level
    factor; ``signals``: its average, regular, residual and difference signals (Q samples per
    revolution). For a varying speed, ``tacho``: a once-per-revolution pulse channel sampled with
    the signal (samples, or a file with ``tacho_column``; ``tacho_column`` alone: a channel of the
    signal's file) of ``tacho_member`` (default the driving member); the record is order-tracked
    (condition.OrderTracker) and ``speed_Hz``, optional then, the tacho's mean (a stated one must
    agree within analysis.measured.TACHO_SPEED_TOLERANCE); ``tacho_angle_deg``: the tacho member's angle at its
    pulse past the engagement of its tooth 0 (locates the faulty tooth). With ``snr_dB`` (the
    record's SNR), ``inference``: the posterior over the fault hypotheses and their severity
    posteriors of analysis.inference (a library of ``draws`` simulated records per severity
    node, cached), on the order-tracked record when there is a tacho; ``validate`` (a number of records, with ``snr_dB``): also
    ``validation``, analysis.inference.validate on that many held-out simulated records at the
    record's rate and SNR. ``report``: a folder to write the diagnosis report into
    (document.diagnosis_report, HTML and PDF; with an inference, beside the record its most
    probable hypothesis' best match simulated at the record's rate; with a validation, its
    figures), checked before any work; ``progress(message)`` reports its steps. ``workers`` or
    ``scheduler``: a library not cached is built on Dask (sweep.cluster.mapper: an embedded
    LocalCluster of that many workers, or the scheduler at that address), the same records as
    the serial build. Without a tacho the stated ``speed_Hz`` is refined from the record within
    ``speed_tolerance_percent`` (default engine.speed_estimate.TOLERANCE_PERCENT; 0: taken as
    exact): ``speed``, {"stated_Hz", "refined_Hz", ...}, and every result at the refined speed.
    ``baseline``: a record of the same gearbox when it was healthy (a file or samples;
    ``baseline_column``, ``baseline_rate_Hz``, ``baseline_speed_Hz`` default to the record's; a
    tacho for it, ``baseline_tacho`` / ``baseline_tacho_column``, when the record has one: the
    tacho column of the signal's file is looked for in the baseline's file too; its speed refined
    as the record's): "baseline" holds its samples, speed and per member the revolutions averaged,
    the alignment shift and the difference features (analysis.baseline), "signals" each member's
    "baseline_difference"; the inference and validation are then against it
    (analysis.inference.infer_baseline, validate(baseline=True))."""
    from gearfault.analysis import diagnosis_library, measured, tooth_location
    from gearfault.engine import condition, speed_estimate
    tooth_location.check_angle(tacho_angle_deg)
    tolerance = speed_estimate.check_tolerance(
        speed_estimate.TOLERANCE_PERCENT if speed_tolerance_percent is None else speed_tolerance_percent)
    mapper = library_mapper(workers, scheduler)
    if validate is not None:
        if snr_dB is None:
            raise StudyError("--validate: with a record it needs --snr-dB (snr_dB), the SNR of the records to validate on")
        validate = arguments.number("--records", validate, 1, 100000, kind="int")
    if report is not None:
        from gearfault.document import diagnosis_report
        diagnosis_report.check(report)
    member = study["pair.driving"] if tacho_member is None else tacho_member
    record = measured.read(study, signal, column, rate_Hz, speed_Hz, tacho, tacho_column, member, tolerance=tolerance)
    x, speed_Hz, tracker, tracked = record.x, record.speed_Hz, record.tracker, record.tracked(study)
    members, parts = {}, {}
    for m, (shaft_Hz, z) in diagnosis_library.members(study, speed_Hz).items():
        members[m], parts[m] = condition.analyse(x, rate_Hz, shaft_Hz, z, tracked=None if tracked is None else tracked[m])
    out = {"rate_Hz": float(rate_Hz), "speed_Hz": float(speed_Hz), "mesh_Hz": study.driving_teeth
           * speed_Hz, "samples": int(x.size), "duration_s": x.size / rate_Hz, "members": members, "signals": parts}
    if tracker is None:
        out["speed"] = record.refinement
    else:
        mean, slowest, fastest = record.tacho_speeds
        out["tacho"] = {"member": member, "pulses": int(tracker.times.size), "first_pulse_s": float(tracker.times[0]),
                        "speed_mean_Hz": float(mean), "speed_min_Hz": float(slowest), "speed_max_Hz": float(fastest),
                        "period_change_max": float(condition.period_change(tracker.times).max())}
    pair = None
    if baseline is not None:
        base, out["baseline"], differences = measured.read_baseline(
            study, record, baseline, column if baseline_column is None else baseline_column,
            rate_Hz if baseline_rate_Hz is None else baseline_rate_Hz, baseline_speed_Hz, baseline_tacho,
            baseline_tacho_column, tacho_column if tacho is None and tracker is not None else None, tolerance)
        for m, d in differences.items():
            out["signals"][m]["baseline_difference"] = d
        pair = record.as_tuple(study), base.as_tuple(study)
    if snr_dB is not None:
        from gearfault.analysis import inference
        if pair is None:
            out["inference"] = inference.infer(study, x, rate_Hz, speed_Hz, snr_dB, draws=draws, tracked=tracked,
                                               progress=progress, tacho_member=None if tracker is None else member,
                                               tacho_angle_deg=tacho_angle_deg, mapper=mapper)
        else:
            out["inference"] = inference.infer_baseline(study, *pair, snr_dB, draws=draws, progress=progress,
                                                        tacho_member=None if tracker is None else member,
                                                        tacho_angle_deg=tacho_angle_deg, mapper=mapper)
            out["inference"].pop("difference")
        if validate is not None:
            at = study.with_values({"dynamics.input_speed_Hz": inference.library_speed(study, speed_Hz)})
            out["validation"] = inference.validate(at, records=validate, snr=snr_dB, rate_Hz=rate_Hz,
                                                   window_s=out["inference"]["window_s"], draws=draws, progress=progress,
                                                   mapper=mapper, speed_tolerance_percent=0.0 if tracker else tolerance,
                                                   baseline=pair is not None,
                                                   matched_speed=out["inference"].get("baseline_speed_matched", False))
    if report is not None:
        simulated = _best_match(study, out) if "inference" in out else None
        source = os.fspath(signal) if measured.is_file(signal) else "(array)"
        out["report"] = str(diagnosis_report.write(report, study, out, x, source, simulated,
                                                   progress=progress or (lambda message: None)))
    return out


def library_mapper(workers=None, scheduler=None):
    """The diagnosis library's build mapper: None (serial) without ``workers`` and ``scheduler``,
    else sweep.cluster.mapper (Dask); ``workers`` checked (an integer in [1, MAX_WORKERS])."""
    if workers is None and scheduler is None:
        return None
    from gearfault.sweep import cluster
    if workers is not None:
        workers = arguments.number("--workers", workers, 1, cluster.MAX_WORKERS, kind="int")
    return cluster.mapper(workers or 1, scheduler)


def _best_match(study, diagnosis):
    """(label, samples, rate) of the acceleration the most probable hypothesis' best match
    (inference "best_match": study values) simulates over two revolutions of the slower member at
    the record's speed and rate; None, with a warning, if it cannot be simulated."""
    inf = diagnosis["inference"]
    name = inf["most_probable"]
    values = {"dynamics.input_speed_Hz": diagnosis["speed_Hz"], **inf["hypotheses"][name].get("best_match", {}),
              "measurement.sample_rate_Hz": diagnosis["rate_Hz"]}
    slowest = min(m["shaft_Hz"] for m in diagnosis["members"].values())
    try:
        acc = simulate(study.with_values(values), duration_s=min(diagnosis["duration_s"], 2 / slowest)).measured[
            "acceleration"]
    except StudyError as err:
        warnings.warn(f"--report: the best match of {name!r} is not shown: it cannot be simulated ({err})")
        return None
    shown_values = ", ".join(f"{k} = {v:g}" if isinstance(v, (int, float)) else f"{k} = {v}"
                             for k, v in inf["hypotheses"][name].get("best_match", {}).items())
    return (f"{name}" + (f" ({shown_values})" if shown_values else ""), acc.to_numpy(),
            1.0 / (acc.index[1] - acc.index[0]))
