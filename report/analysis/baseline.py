"""Diagnosis against a baseline record of the same gearbox, taken when it was known healthy: the
record's synchronous averages less the baseline's, aligned, and features of what the fault adds.

A condition-monitoring engineer compares a record with one of the same gears taken when they were
known healthy, and trends what changed (Zakrajsek, Townsend & Decker 1993, "An analysis of gear
fault detection methods as applied to pitting fatigue failure data", NASA TM-105950; Večeř,
Kreidl & Šmíd 2005, "Condition indicators for gearbox condition monitoring systems", Acta
Polytechnica 45(6)): the teeth's own errors are a property of the gears, the same in both
records, so in the linear limit (the same operating point) they cancel in the difference of the
synchronous averages.

* Alignment (``align``): the baseline member's average b is rotated to the record's a by the
  shift phi (revolutions) maximising the circular cross-correlation
  c(phi) = sum_q a(theta_q) b(theta_q - phi), computed by FFT on a grid of 1/(ALIGN_UPSAMPLE Q)
  revolution (the cross-spectrum zero-padded) and refined by the parabola through the peak and
  its neighbours; the rotation is the phase ramp B_k exp(-2 pi i k phi). With a tacho on both
  records the tacho member's averages both start at a pulse: aligned by the tacho (phi = 0).
* Revolutions (``counts``): each member's average is of the whole revolutions the window holds,
  at most one hunting period's, lcm(z_1, z_2) / z_m (over it every tooth meets every tooth of the
  other member once, so the other member's errors average out of it alike in both records).
* Features (``FEATURES``, per member) of d = a - b_aligned, scaled by s = RMS(b - mean b) (no
  sensor gain assumed), with condition.components of d: log RMS(residual)/s, log
  RMS(difference)/s, log RMS(first sidebands)/s (residual less difference), log RMS(shaft orders
  1-3 and mesh harmonics)/s (d less its mean and residual), log kurtosis(residual), log
  kurtosis(difference), log M6A(difference). The levels grow with the fault's size, the
  kurtoses and M6A with how local it is in angle (a crack's stiffness loss spans the tooth's
  whole mesh, pitting a part of it), and a member's fault is synchronous with that member's
  average only: the other member's average holds it spread over its angle.
* Library pairs (``draw``): a library record is a pair, a healthy baseline and a record of the
  hypothesis, with the same errors.seed (the same gears) and each its own nuisance draw
  (diagnosis_library.nuisance: speed, torque, damping, sensor, noise; the baseline's seed is the
  record's plus BASELINE_SEED) and its own start, uniform over one hunting period (the records
  start at unrelated shaft angles). The teeth's errors excite the pair at every shaft order, and
  their response to a speed 1 % away is not the same (the dynamics' resonances): a second library
  (``draw_matched``) draws the baseline's speed within MATCHED_SPEED of the record's, and a
  record and baseline whose speeds agree that well are diagnosed on it (``library``).
"""
import math

import numpy as np

from gearfault.analysis import diagnosis_library as lib_mod
from gearfault.engine import condition, errors

FEATURES = ("residual_level", "difference_level", "sideband_level", "mesh_level", "residual_kurtosis",
            "difference_kurtosis", "difference_m6a")
#: the cross-correlation's grid: 1 / (ALIGN_UPSAMPLE Q) revolution before the parabolic refinement
ALIGN_UPSAMPLE = 16
#: a baseline's nuisance seed is its record's plus this (library seeds and held-out seeds keep their side of HELD_OUT_SEEDS)
BASELINE_SEED = 2 ** 39
#: the baseline path's default window: one hunting period of the nominal speed times this (every
#: record of the speed tolerance then holds one hunting period's revolutions)
WINDOW_MARGIN = 1.0 + 2 * lib_mod.SPEED_TOLERANCE
#: the library variant (diagnosis_library.cache_key) of pairs
VARIANT = "baseline"
#: a baseline within this fraction of the record's driving speed is "at the record's speed"
MATCHED_SPEED = 0.001


def feature_names():
    return [f"{name} ({m})" for m in lib_mod.MEMBERS for name in FEATURES]


def hunting_s(study, speed_Hz):
    """The hunting period (s) at the driving speed speed_Hz (engine.errors.hunting_period_s)."""
    return errors.hunting_period_s(study, study.driving_teeth * speed_Hz)


def window(study, speed_Hz):
    """The default window (s) at the driving speed speed_Hz: WINDOW_MARGIN hunting periods."""
    return WINDOW_MARGIN * hunting_s(study, speed_Hz)


def counts(study, speed_Hz, window_s):
    """{member: revolutions averaged}: those window_s holds at speed_Hz, at most lcm(z_1, z_2) / z_m."""
    hunting = math.lcm(study["pinion.teeth"], study["gear.teeth"])
    return {m: max(1, min(hunting // z, math.floor(window_s * f + 1e-9)))
            for m, (f, z) in lib_mod.members(study, speed_Hz).items()}


def averages(x, rate_Hz, study, speed_Hz, window_s, tracked=None):
    """{member: (revolutions, average)} of a record (``counts`` revolutions each); ``tracked``:
    {member: (condition.OrderTracker, revolutions per tacho revolution)} of an order-tracked one."""
    out = {}
    for m, n in counts(study, speed_Hz, window_s).items():
        shaft, _ = lib_mod.members(study, speed_Hz)[m]
        if tracked is None:
            part = x[:min(x.size, math.ceil(n * rate_Hz / shaft) + 1)]
            out[m] = condition.synchronous_average(part, rate_Hz, shaft)
        else:
            out[m] = tracked[m][0].average(tracked[m][1], None, n)
    return out


def resampled(b, q):
    """b at q samples per revolution (Fourier resampling, scipy.signal.resample), as it is if it has them."""
    from scipy import signal as sp
    return b if b.size == q else sp.resample(b, q)


def align(a, b):
    """(b rotated to a, phi in revolutions [0, 1)): module doc; b is first resampled (Fourier) to a's length."""
    q = a.size
    b = resampled(b, q)
    A, B = np.fft.rfft(a - a.mean()), np.fft.rfft(b - b.mean())
    n = ALIGN_UPSAMPLE * q
    c = np.fft.irfft(A * np.conj(B), n=n)
    j = int(np.argmax(c))
    lo, mid, hi = c[j - 1], c[j], c[(j + 1) % n]
    curve = lo - 2 * mid + hi
    phi = ((j + (0.5 * (lo - hi) / curve if curve < 0 else 0.0)) / n) % 1.0
    return rotate(b, phi), phi


def rotate(b, phi):
    """b(theta - phi), phi in revolutions, by the phase ramp of its spectrum (the Nyquist bin dropped)."""
    q = b.size
    B = np.fft.rfft(b) * np.exp(-2j * math.pi * np.arange(q // 2 + 1) * phi)
    if q % 2 == 0:
        B[-1] = 0.0
    return np.fft.irfft(B, n=q)


def difference_features(a, b, teeth):
    """The FEATURES of d = a - b (b aligned to a already), scaled by RMS(b - mean b)."""
    d = a - b
    parts = condition.components(d, teeth)
    scale = math.sqrt(np.mean((b - b.mean()) ** 2))
    rms = lambda v: math.sqrt(np.mean(v ** 2))
    centred = d - d.mean()
    values = [rms(parts["residual"]) / scale, rms(parts["difference"]) / scale,
              rms(parts["residual"] - parts["difference"]) / scale, rms(centred - parts["residual"]) / scale,
              condition.normalised_moment(parts["residual"], 4), condition.normalised_moment(parts["difference"], 4),
              condition.normalised_moment(parts["difference"], 6)]
    return [math.log(max(v, 1e-300)) if math.isfinite(v) else math.log(1e-300) for v in values]


def features(record, baseline, study, window_s, tacho_member=None):
    """(feature vector, {member: {"revolutions", "baseline_revolutions", "shift_deg", "aligned_by",
    "difference"}}) of a record against its baseline; record and baseline: (x, rate_Hz, speed_Hz,
    tracked or None), both tracked or neither; ``tacho_member``: the tracked records' tacho member
    (its averages aligned by the tacho; the other member's by cross-correlation)."""
    rec = averages(record[0], record[1], study, record[2], window_s, record[3])
    base = averages(baseline[0], baseline[1], study, baseline[2], window_s, baseline[3])
    out, info = [], {}
    for m in lib_mod.MEMBERS:
        (n, a), (nb, b) = rec[m], base[m]
        if tacho_member == m:
            aligned, phi, how = resampled(b, a.size), 0.0, "tacho"
        else:
            (aligned, phi), how = align(a, b), "cross-correlation"
        teeth = lib_mod.members(study, record[2])[m][1]
        out += difference_features(a, aligned, teeth)
        info[m] = {"revolutions": int(n), "baseline_revolutions": int(nb), "shift_deg": 360.0 * phi, "aligned_by": how,
                   "difference": a - aligned}
    return np.array(out), info


def pair(study, rate_Hz, snr_range, seed, matched=False):
    """((record study, speed), (baseline study, speed), (record start, baseline start) s): module
    doc; ``matched``: the baseline's speed within MATCHED_SPEED of the record's (uniform)."""
    rec, speed = lib_mod.nuisance(study, rate_Hz, snr_range, seed)
    base, base_speed = lib_mod.nuisance(study.with_values(lib_mod.HEALTHY), rate_Hz, snr_range, seed + BASELINE_SEED)
    if matched:
        base_speed = speed * np.random.default_rng([seed, 2]).uniform(1 - MATCHED_SPEED, 1 + MATCHED_SPEED)
        base = base.with_values({"dynamics.input_speed_Hz": base_speed})
    if study["errors.iso1328_grade"] > 0:
        base = base.with_values({"errors.seed": rec["errors.seed"]})
    starts = np.random.default_rng([seed, 1]).uniform(0.0, hunting_s(study, study["dynamics.input_speed_Hz"]), 2)
    return (rec, speed), (base, base_speed), tuple(float(s) for s in starts)


def started(st, window_s, start_s):
    """(samples, rate) of the study's record from start_s on, window_s long (diagnosis_library.record)."""
    y, rate = lib_mod.record(st, window_s + start_s)
    return lib_mod.first(y[int(round(start_s * rate)):], rate, window_s), rate


def draw_features(study, rate_Hz, window_s, snr_range, seed, matched=False):
    """The feature vector of one library pair (module doc) of the study's hypothesis (``pair``)."""
    (rec, speed), (base, base_speed), (start, base_start) = pair(study, rate_Hz, snr_range, seed, matched)
    x, rate = started(rec, window_s, start)
    xb, rate_b = started(base, window_s, base_start)
    return features((x, rate, speed, None), (xb, rate_b, base_speed, None), study, window_s)[0]


def draw(task):
    """(feature vector, CPU s) of one library pair: diagnosis_library.draw for ``draw_features``."""
    return lib_mod.timed(draw_features, task)


def draw_matched(task):
    """``draw`` of a pair whose baseline is at the record's speed (within MATCHED_SPEED)."""
    return lib_mod.timed(draw_features, (*task, True))


def matched(speed_Hz, baseline_speed_Hz):
    """Whether a baseline's driving speed is the record's within MATCHED_SPEED."""
    return abs(baseline_speed_Hz / speed_Hz - 1) <= MATCHED_SPEED


def library(matched_speed):
    """diagnosis_library.load_or_build's ``variant`` and ``draw_fn`` of the pairs' library (its
    baselines at the record's speed when ``matched_speed``)."""
    if matched_speed:
        return {"variant": f"{VARIANT}, speed within {MATCHED_SPEED:g}", "draw_fn": draw_matched}
    return {"variant": VARIANT, "draw_fn": draw}
