"""The faulty tooth located on a tacho-referenced synchronous average: a matched filter (Turin
1960, "An introduction to matched filters", IRE Trans. Inf. Theory 6(3)) of the envelope of the
member's residual against the model's signature of the fault, shifted tooth by tooth.

* Angles: in the model tooth 0 of each member engages at shaft angle 0 (engine.tvms.fault_in_mesh:
  it is in mesh in mesh cycles 0 and 1), tooth j a fraction j / z of a revolution later (teeth
  numbered in the order they come into mesh). The tacho triggers when its member has turned alpha
  (``tacho_angle_deg``) past the engagement of its tooth 0, so sample q of the member's
  order-tracked average (whole revolutions from the first pulse; Q per revolution) lies at the
  angle alpha + q / Q revolutions.
* Signature s (``signature``): the envelope (engine.condition.envelope: band-passed about the
  mesh harmonics, its analytic signal's magnitude) of the residual of one revolution of the
  member simulated with the hypothesis' best-match fault (on tooth 0) less the healthy pair's
  residual (what the other member leaves in one revolution's average cancels); noise-free, the
  study's sensor, at the record's rate. Envelopes, not the residual itself: the
  residual rings at the mesh resonance, and a tacho's trigger a fraction of that period late would
  decorrelate it; the envelope only moves with it.
* Score of tooth j: e the record's envelope and s, both less their means; c_j = sum_q e_q
  s(q - tau_j), tau_j = (j / z - alpha) Q, the shift applied to s's Fourier series (exact for a
  band-limited average). For e = a s_j + white Gaussian noise of variance sigma^2 per independent
  sample and a uniform prior over the z teeth, log p(j | e) = a c_j / (sigma^2 Q / (2 z)) + const
  (||s_j|| is the same for every j; the envelope of a band Z wide holds 2 Z independent samples
  per revolution of its Q); a = c_j* / ||s||^2 and sigma^2 the variance of e - a s_j* that the
  best-placed signature leaves (noise and model mismatch both).
* Identifiable on the tacho's member only: the other member turns z_tacho / z_member times per
  tacho revolution, so its angle at the pulses is not known. Healthy: no tooth.
"""
import numpy as np

from gearfault.analysis import diagnosis_library as lib_mod
from gearfault.engine import condition
from gearfault.engine.keys import StudyError


def check_angle(angle_deg):
    """StudyError unless the tacho angle is a number in [0, 360) degrees."""
    if isinstance(angle_deg, bool) or not isinstance(angle_deg, (int, float)) or not 0 <= angle_deg < 360:
        raise StudyError(f"--tacho-angle-deg = {angle_deg!r}: must be a number in [0, 360) degrees (the tacho "
                         f"member's angle at its pulse, past the engagement of its tooth 0)", value=angle_deg)


def signature(study, values, member, rate_Hz, samples):
    """s (``samples`` per revolution): the envelope of the residual of one revolution of
    ``member`` with the fault ``values`` (study values, on tooth 0) less the healthy pair's
    (module doc)."""
    from scipy import signal as sp
    shaft, teeth = lib_mod.members(study, study["dynamics.input_speed_Hz"])[member]
    residual = []
    for fault in (values, {}):
        st = study.with_values({**lib_mod.HEALTHY, **fault, "measurement.sample_rate_Hz": float(rate_Hz),
                                "measurement.noise": "none"})
        y, rate = lib_mod.record(st, 1.0 / shaft)
        _, parts = condition.analyse(y, rate, shaft, teeth)
        residual.append(parts["residual"])
    s = condition.envelope(residual[0] - residual[1], teeth)
    return s if s.size == samples else sp.resample(s, samples)


def shifted(s, shifts):
    """s(q - tau) for each tau of ``shifts`` (samples, fractional), from its Fourier series
    (the Nyquist bin dropped: a fractional shift keeps the signal real)."""
    q = s.size
    S = np.fft.rfft(s)
    S[-1] = 0.0 if q % 2 == 0 else S[-1]
    k = np.arange(S.size)
    return np.fft.irfft(S * np.exp(-2j * np.pi * np.outer(shifts, k) / q), n=q, axis=1)


def locate(envelope, s, teeth, tacho_angle_deg=0.0):
    """{"index", "angle_deg" (tooth index's engagement past tooth 0's), "from_pulse_deg" (where,
    past the tacho's pulse, it engages), "confidence", "posterior" (z teeth)}: the matched filter
    of the record's residual envelope against the signature s (module doc)."""
    e = np.asarray(envelope, dtype=float)
    e = e - e.mean()
    q = e.size
    alpha = tacho_angle_deg / 360.0
    candidates = shifted(s - s.mean(), (np.arange(teeth) / teeth - alpha) * q)
    c = candidates @ e
    best = int(np.argmax(c))
    a = max(float(c[best]) / float(candidates[best] @ candidates[best]), 0.0)
    sigma2 = max(float(np.mean((e - a * candidates[best]) ** 2)), 1e-300)
    log_p = a * c / (sigma2 * q / (2 * teeth))
    p = np.exp(log_p - log_p.max())
    p /= p.sum()
    return {"index": best, "angle_deg": 360.0 * best / teeth, "from_pulse_deg": (360.0 * (best / teeth - alpha)) % 360.0,
            "confidence": float(p[best]), "posterior": p.tolist()}


def hypotheses(study, hyps, rate_Hz, tracked, tacho_member, tacho_angle_deg=0.0):
    """({hypothesis name: tooth entry}, notes): ``locate`` on the tacho member's order-tracked
    average for each faulty hypothesis of that member (``hyps``: inference.posterior's entries,
    their "best_match"; ``tracked``: {member: (condition.OrderTracker, revolutions per tacho
    revolution)} or None; ``study`` at the library's speed); {"index": None, "reason"} where the
    tooth is not identifiable (module doc)."""
    out = {}
    if tracked is None:
        reason = "no tacho: the synchronous average has no angle origin (--tacho locates the tooth)"
        return ({n: {"index": None, "reason": reason} for n, h in hyps.items() if h["kind"] != "healthy"},
                [f"The faulty tooth is not identified: {reason}."])
    tracker, ratio = tracked[tacho_member]
    teeth = study[f"{tacho_member}.teeth"]
    _, average = tracker.average(ratio)
    envelope = condition.envelope(condition.components(average, teeth)["residual"], teeth)
    for name, h in hyps.items():
        if h["kind"] == "healthy":
            continue
        if h["member"] != tacho_member:
            out[name] = {"index": None, "reason": f"the tacho is on the {tacho_member}: the {h['member']}'s angle at "
                                                  f"its pulses is not known"}
            continue
        values = {k: v for k, v in h["best_match"].items() if k.startswith("fault.")}
        s = signature(study, values, h["member"], tracker.rate_Hz, envelope.size)
        out[name] = locate(envelope, s, teeth, tacho_angle_deg)
    notes = [f"The faulty tooth (tacho on the {tacho_member}, its pulse {tacho_angle_deg:g} deg past the engagement of "
             f"tooth 0): located on the {tacho_member} only, by a matched filter of its residual's envelope against the model's "
             f"signature of each hypothesis; teeth are numbered in the order they come into mesh."]
    best = max(hyps, key=lambda n: hyps[n]["probability"])
    if hyps[best]["kind"] == "healthy":
        notes.append("The most probable hypothesis is healthy: a faulty hypothesis' tooth is where its fault would best "
                     "fit the record, not evidence of a fault.")
    return out, notes
