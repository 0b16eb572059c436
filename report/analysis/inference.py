"""Inference of the fault and its severity from a record's condition indicators, on the study's
severity library (analysis.diagnosis_library), and its validation on held-out records.

Method: Bayesian synthetic likelihood (Price, Drovandi, Lee & Nott 2018, "Bayesian synthetic
likelihood", J. Comput. Graph. Stat. 27; after Wood 2010, "Statistical inference for noisy
nonlinear ecological systems", Nature 466), its Gaussian replaced by the posterior predictive of
a Gaussian of unknown mean and covariance, so that a few draws per node are not over-confident:

* At node k of a hypothesis (D draws, features F, mean m_k, sample covariance S_k), the covariance
  has a normal-inverse-Wishart prior centred on S_0, the hypothesis' pooled within-node
  covariance S_h (n_h degrees of freedom) with p pseudo-degrees of freedom of the library's
  pooled one, (n_h S_h + p S_all) / (n_h + p) (``prior_scales``), worth nu_0 = 2p degrees of
  freedom (p - 1 pseudo-draws); the predictive of a new record's features is
  the Student t with nu = p + D + 1 degrees of freedom, location m_k and scale
  c Lambda_k (D + 1) / (D nu), Lambda_k = (p - 1) S_0 + (D - 1) S_k (Murphy 2007, "Conjugate
  Bayesian analysis of the Gaussian distribution", eq. 258; Gelman et al. 2013, Bayesian Data
  Analysis, 3rd ed., sec. 3.6).
* Calibration (``calibrate``): the inflation c is the smallest of INFLATIONS at which the 90 %
  intervals of the library's own draws, each left out of its node, hold the draw's severity in
  at least 90 % of them (the coverage property: Prangle, Blum, Popovic & Sisson 2014).
* Surrogate in severity: location and scale interpolated linearly between the nodes onto
  GRID_POINTS severities (a convex mix of positive-definite scales stays one); uniform prior over
  the nodes' span; the posterior density on that grid, its MAP estimate and equal-tailed 90 %
  interval; pitting: its three levels are the grid; crack + pitting: at each level the crack
  interpolated so, the grid their product, the crack's marginal (estimate, interval) and the
  level's posterior reported; a trochoid study's crack [crack, start] (diagnosis_library.
  start_hypotheses) likewise: the crack's marginal and the start's posterior.
* Hypotheses: uniform prior; evidence = the likelihood averaged over the severity prior;
  hypotheses whose evidence is within INDISTINCT of the most probable one's are listed as
  indistinguishable (a Bayes factor below 3, "not worth more than a bare mention": Kass &
  Raftery 1995, "Bayes factors", J. Am. Stat. Assoc. 90).
* Drivers: each feature's z-score against the healthy node's location and scale.
* Against a baseline record of the same gearbox (``infer_baseline``; ``validate(baseline=True)``):
  the features of analysis.baseline (the record's averages less the baseline's, aligned) on its
  library of pairs, with the same predictive, calibration and posterior.
"""
import math
import time

import numpy as np

from gearfault.analysis import baseline as bl
from gearfault.analysis import diagnosis_library as lib_mod
from gearfault.engine import condition
from gearfault.engine.keys import StudyError

GRID_POINTS = 141
#: a refined speed further than this (relative) from the true one is counted wrong by ``validate``
WRONG_SPEED = 1e-3
INDISTINCT = 3.0
#: the options a validation's mismatch study sets on its records (the library assumes the study's)
MISMATCH = (("model.contact_extent", "extended"), ("model.root", "trochoid"), ("dynamics.friction", "constant"),
            ("dynamics.contact", "backlash"))


def snr_dB(x, rate_Hz, speed_Hz, tracked=None):
    """SNR (dB) of x about its part synchronous with the driving member: its N revolutions y_r
    (condition.shaft_angle, or order-tracked: ``tracked`` as condition.analyse's) and their
    average a give the noise variance s^2 = sum_r |y_r - a|^2 / (Q (N - 1)) (unbiased) and the
    synchronous power P_s = var(a) - s^2 / N; 10 log10(P_s / s^2) (inf for a single revolution or
    no noise)."""
    if tracked is None:
        revolutions, y = condition.shaft_angle(x, rate_Hz, speed_Hz)
    else:
        revolutions, y = tracked[0].revolutions(tracked[1], None, *tracked[2:])
    if revolutions < 2:
        return math.inf
    a = y.mean(axis=0)
    noise = float(np.sum((y - a) ** 2) / (y.shape[1] * (revolutions - 1)))
    power = float(np.var(a)) - noise / revolutions
    return 10 * math.log10(power / noise) if noise > 0 and power > 0 else math.inf


def _node_predictive(f, S0, inflation=1.0):
    """(location, scale, dof) of the Student-t predictive of one node's draws f (D, p) with the
    prior scale S0 (module doc), the scale times ``inflation``."""
    D, p = f.shape
    m = f.mean(axis=0)
    r = f - m
    nu = p + D + 1
    return m, inflation * ((p - 1) * S0 + r.T @ r) * (D + 1) / (D * nu) + 1e-12 * np.eye(p), float(nu)


def _scatter(f):
    """(within-node scatter matrix, its degrees of freedom) of a hypothesis' draws f (K, D, p)."""
    r = f - f.mean(axis=1, keepdims=True)
    return np.einsum("kdi,kdj->ij", r, r), f.shape[0] * (f.shape[1] - 1)


def prior_scales(feats):
    """Per hypothesis S_0: its pooled within-node covariance, with p pseudo-degrees of freedom
    of the library's pooled one, (n_h S_h + p S_all) / (n_h + p) (module doc; a hypothesis of
    few draws takes the library's)."""
    parts = [_scatter(f) for f in feats]
    p = feats[0].shape[2]
    S_all = sum(a for a, _ in parts) / sum(n for _, n in parts)
    return [(a + p * S_all) / (n + p) for a, n in parts]


def predictive(lib, inflation=None):
    """Per hypothesis (location (K, p), scale (K, p, p), dof (K,)): the Student-t predictive of
    each node (module doc), the scales times ``inflation`` (a number; default: the library's
    per-node inflations, ``calibrate``, or 1)."""
    out = []
    for h, (f, S0) in enumerate(zip(lib["features"], prior_scales(lib["features"]))):
        c = np.full(f.shape[0], inflation) if inflation is not None else np.asarray(
            lib["inflation"][h] if "inflation" in lib else np.ones(f.shape[0]), dtype=float)
        nodes = [_node_predictive(f[k], S0, c[k]) for k in range(f.shape[0])]
        out.append(tuple(np.array(a) for a in zip(*nodes)))
    return out


def log_t(y, loc, scale, nu):
    """log of the multivariate Student t density t_nu(y; loc, scale), vectorised over the leading axis."""
    p = y.size
    maha, logdet = _quadratic(y, loc, scale)
    return _log_t_of(maha, logdet, nu, p)


def _quadratic(y, loc, scale):
    """(r' scale^-1 r, log det scale), r = y - loc, over the leading axis."""
    L = np.linalg.cholesky(scale)
    z = np.linalg.solve(L, (y - loc)[..., None])[..., 0]
    return np.sum(z * z, axis=-1), 2 * np.sum(np.log(np.diagonal(L, axis1=-2, axis2=-1)), axis=-1)


def _log_t_of(maha, logdet, nu, p):
    from scipy.special import gammaln
    return (gammaln((nu + p) / 2) - gammaln(nu / 2) - p / 2 * np.log(nu * math.pi) - logdet / 2
            - (nu + p) / 2 * np.log1p(maha / nu))


#: the covariance inflations ``calibrate`` chooses from (geometric, 1/2 to 8)
INFLATIONS = tuple(float(v) for v in np.geomspace(0.5, 8.0, 25))


def calibrate(lib, mass=0.9):
    """(per hypothesis the inflation of each node, leave-one-out coverage): the smallest of
    INFLATIONS at which the ``mass`` interval of each faulty hypothesis, computed without one of
    its draws (that node's predictive from the other D - 1), holds the draw's severity for at
    least ``mass`` of the library's faulty draws (the coverage property of Prangle, Blum, Popovic
    & Sisson 2014, "Diagnostic tools for approximate Bayesian computation using the coverage
    property", Aust. N. Z. J. Stat. 56, applied to the library's own draws; no held-out record
    is used), one inflation for every node."""
    inside, count = np.zeros(len(INFLATIONS)), 0
    pred = predictive(lib, 1.0)
    for h, (f, S0) in enumerate(zip(lib["features"], prior_scales(lib["features"]))):
        kind = lib["kinds"][h]
        if kind == "healthy":
            continue
        K, D, p = f.shape
        base = pred[h]
        for k in range(K):
            for d in range(D):
                loc, scale, nu = (a.copy() for a in base)
                loc[k], scale[k], nu[k] = _node_predictive(np.delete(f[k], d, axis=0), S0)
                grid, gl, gs, gn = surrogate(lib["nodes"][h], loc, scale, nu, kind)
                maha, logdet = _quadratic(f[k, d], gl, gs)
                truth = np.ravel(lib["nodes"][h][k])[0]
                for i, c in enumerate(INFLATIONS):
                    logL = _log_t_of(maha / c, logdet + p * math.log(c), gn, p)
                    w = np.exp(logL - logL.max())
                    lo, hi = interval(*marginal(grid, w / w.sum()), mass)
                    inside[i] += lo <= truth <= hi
                count += 1
    share = inside / max(count, 1)
    i = next((i for i, v in enumerate(share) if v >= mass), len(INFLATIONS) - 1)
    return [[INFLATIONS[i]] * f.shape[0] for f in lib["features"]], float(share[i])


def prepare(lib):
    """The library with its covariance inflation and leave-one-out coverage (``calibrate``) set."""
    if "inflation" not in lib:
        lib["inflation"], lib["loo_coverage90"] = calibrate(lib)
    return lib


def surrogate(nodes, loc, scale, nu, kind):
    """(grid, location, scale, dof) on the severity grid: the nodes themselves (healthy, pitting)
    or GRID_POINTS severities over their span, linearly interpolated (module doc); 2-D nodes
    (crack + pitting [crack, level], a trochoid study's crack [crack, start], block by block of the
    second): per value of the second the crack so, the grid's rows [crack, second]."""
    nodes = np.asarray(nodes, dtype=float)
    if nodes.ndim == 2:
        levels = np.unique(nodes[:, 1])
        parts = [surrogate(nodes[nodes[:, 1] == v, 0], *(a[nodes[:, 1] == v] for a in (loc, scale, nu)), "crack")
                 for v in levels]
        grid = np.concatenate([np.column_stack([g, np.full(g.size, v)]) for (g, *_), v in zip(parts, levels)])
        return (grid, *(np.concatenate([part[i] for part in parts]) for i in (1, 2, 3)))
    if kind != "crack":
        return nodes, loc, scale, nu
    grid = np.linspace(nodes[0], nodes[-1], GRID_POINTS)
    j = np.clip(np.searchsorted(nodes, grid, side="right") - 1, 0, len(nodes) - 2)
    w = (grid - nodes[j]) / (nodes[j + 1] - nodes[j])
    mix = lambda a: (1 - w).reshape(-1, *[1] * (a.ndim - 1)) * a[j] + w.reshape(-1, *[1] * (a.ndim - 1)) * a[j + 1]
    return grid, mix(loc), mix(scale), mix(nu)


def marginal(grid, density):
    """(crack grid, its marginal density) of a 2-D grid (rows [crack, level or start], block by
    block of the second: the density summed over it); a 1-D grid as it is."""
    if grid.ndim == 1:
        return grid, density
    levels = np.unique(grid[:, 1]).size
    return grid[:grid.shape[0] // levels, 0], density.reshape(levels, -1).sum(axis=0)


def second_marginal(grid, density):
    """The probabilities of a 2-D grid's second severity (level or start), in increasing order:
    the density summed over the crack."""
    return density.reshape(np.unique(grid[:, 1]).size, -1).sum(axis=1)


def interval(grid, density, mass=0.9):
    """Equal-tailed interval of a density on a grid: the first grid values where the cumulative
    reaches (1 - mass)/2 and (1 + mass)/2."""
    c = np.cumsum(density)
    lo = grid[min(np.searchsorted(c, (1 - mass) / 2), grid.size - 1)]
    hi = grid[min(np.searchsorted(c, (1 + mass) / 2), grid.size - 1)]
    return [float(lo), float(hi)]


SEVERITY_LABELS = {"crack": ("crack length", "mm"), "pitting": ("pitting level (1 slight, 2 moderate, 3 severe)", "level"),
                   "compound": ("crack length (with pitting)", "mm")}


def posterior(lib, y, pred=None):
    """The hypotheses' probabilities and severity posteriors of feature vector y on the library
    (module doc): ({name: entry as in ``infer``}, {name: log evidence})."""
    pred = pred or predictive(lib)
    out, log_ev = {}, {}
    for h, name in enumerate(lib["names"]):
        kind, member, key = lib["kinds"][h], lib["members"][h], lib["keys"][h]
        grid, loc, scale, nu = surrogate(lib["nodes"][h], *pred[h], kind)
        logL = np.array([log_t(y, loc[i], scale[i], nu[i]) for i in range(len(grid))])
        top = logL.max()
        w = np.exp(logL - top)
        log_ev[name] = float(top + math.log(w.mean()))
        entry = {"kind": kind, "member": member, "severity": None}
        if kind != "healthy":
            sev_grid, density = marginal(grid, w / w.sum())
            i = int(np.argmax(density))
            label, unit = SEVERITY_LABELS[kind]
            estimate = float(sev_grid[i])
            entry["severity"] = {"key": key, "label": label, "unit": unit, "grid": sev_grid.tolist(),
                                 "density": density.tolist(), "estimate": estimate,
                                 "interval90": interval(sev_grid, density)}
            value = lib_mod.PITTING_LEVELS[int(round(estimate)) - 1] if kind == "pitting" else round(estimate, 4)
            entry["best_match"] = {**lib_mod.HEALTHY, "fault.gear": member, key: value}
            if kind == "compound":
                levels = second_marginal(grid, w) / w.sum()
                level = lib_mod.PITTING_LEVELS[int(np.argmax(levels))]
                entry["pitting"] = {"levels": list(lib_mod.PITTING_LEVELS), "probabilities": levels.tolist(),
                                    "estimate": level}
                entry["best_match"]["fault.pitting"] = level
            elif grid.ndim == 2:
                starts = second_marginal(grid, w) / w.sum()
                names = [lib_mod.CRACK_STARTS[int(i)] for i in np.unique(grid[:, 1])]
                best = int(np.unique(grid[:, 1])[np.argmax(starts)])
                entry["crack_start"] = {"starts": names, "probabilities": starts.tolist(),
                                        "estimate": lib_mod.CRACK_STARTS[best]}
                entry["best_match"].update(lib_mod.start_values(best))
        else:
            entry["best_match"] = dict(lib_mod.HEALTHY)
        out[name] = entry
    top = max(log_ev.values())
    total = sum(math.exp(v - top) for v in log_ev.values())
    for name, v in log_ev.items():
        out[name]["probability"] = math.exp(v - top) / total
    return out, log_ev


def drivers(lib, y, pred, names=None):
    """[{"feature", "member", "observed", "healthy_mean", "healthy_sd", "z"}] by |z|, largest first
    (log features ``names``, default diagnosis_library.feature_names(); the healthy node's
    predictive location and scale)."""
    h = lib["kinds"].index("healthy")
    loc, scale = pred[h][0][0], pred[h][1][0]
    sd = np.sqrt(np.diag(scale))
    rows = []
    for i, name in enumerate(names or lib_mod.feature_names()):
        feature, member = name.split(" (")
        rows.append({"feature": f"log {feature}", "member": member.rstrip(")"), "observed": float(y[i]),
                     "healthy_mean": float(loc[i]), "healthy_sd": float(sd[i]), "z": float((y[i] - loc[i]) / sd[i])})
    return sorted(rows, key=lambda r: -abs(r["z"]))


def indistinguishable(log_ev):
    """Pairs of hypotheses both within INDISTINCT (in evidence) of the most probable."""
    top = max(log_ev.values())
    near = [n for n, v in sorted(log_ev.items(), key=lambda kv: -kv[1]) if v >= top - math.log(INDISTINCT)]
    return [[a, b] for i, a in enumerate(near) for b in near[i + 1:]]


NOTES = (f"Crack + pitting hypotheses: one tooth cracked and pitted, the crack at {len(lib_mod.COMPOUND_CRACK_NODES)} "
         f"lengths ({100 * lib_mod.COMPOUND_CRACK_NODES[0]:.0f}-{100 * lib_mod.COMPOUND_CRACK_NODES[-1]:.0f} % of q_max) "
         "and the pitting at the three presets; the crack starts at the fillet's root point.",
         "Pitting levels are the presets (slight 4, moderate 7, severe 14 pits): the pitting posterior is over those "
         "three levels.")


def window_of(study, x, rate_Hz, speed_Hz, window_s=None):
    """The analysed window (s): window_s or two revolutions of the slower member at speed_Hz (the
    library's: ``library_speed``), at most the record; StudyError below one revolution of the
    slower member."""
    slow = min(f for f, _ in lib_mod.members(study, speed_Hz).values())
    window = min(x.size / rate_Hz, window_s or 2.0 / slow)
    if window * slow < 1:
        raise StudyError(f"window_s = {window:g}: shorter than one revolution of the slower member ({1 / slow:.4g} s)")
    return window


def library_speed(study, speed_Hz):
    """The driving speed the library is built about: the study's dynamics.input_speed_Hz when
    speed_Hz is within its tolerance (SPEED_TOLERANCE), else speed_Hz to 3 significant digits
    (within the tolerance too), so that records of one operating point share a library."""
    nominal = study["dynamics.input_speed_Hz"]
    if abs(speed_Hz / nominal - 1) <= lib_mod.SPEED_TOLERANCE:
        return float(nominal)
    return float(f"{speed_Hz:.3g}")


def _check_snr(snr):
    if isinstance(snr, bool) or not isinstance(snr, (int, float)) or not -20 <= snr <= 200:
        raise StudyError(f"--snr-dB = {snr!r}: must be a number in [-20, 200] dB", value=snr)


def infer(study, x, rate_Hz, speed_Hz, snr, window_s=None, draws=12, seed=0, tracked=None, selected=None, progress=None,
          cache=True, crack_nodes=lib_mod.CRACK_NODES, tacho_member=None, tacho_angle_deg=0.0, mapper=None):
    """The fault hypotheses' probabilities, severity posteriors and drivers of a record at
    rate_Hz, driving speed speed_Hz, stated SNR ``snr`` dB (module doc; the returned dict is the
    diagnosis interface: "most_probable", "probability_healthy", "hypotheses", "drivers",
    "indistinguishable", "notes", "snr_dB", "window_s", "method", "library"; "posterior":
    {name: probability}; "snr_driving_dB": ``snr_dB`` of the record about the driving member, a
    lower bound; None without noise). ``tracked``: {member: (condition.OrderTracker, revolutions
    per tacho revolution)} of an order-tracked record (speed_Hz its mean): each member's average is
    then of the whole revolutions the window holds at speed_Hz, as in the library; the faulty
    tooth (analysis.tooth_location, on all the tacho's revolutions of ``tacho_member``, its pulse
    ``tacho_angle_deg`` past its tooth 0) is each faulty hypothesis' "tooth"; ``mapper``: the
    library's build mapper (diagnosis_library.build; e.g. sweep.cluster.mapper, on Dask)."""
    from gearfault.analysis import tooth_location
    _check_snr(snr)
    tooth_location.check_angle(tacho_angle_deg)
    x = np.asarray(x, dtype=float).ravel()
    speed_lib = library_speed(study, speed_Hz)
    window = window_of(study, x, rate_Hz, speed_lib, window_s)
    part = lib_mod.first(x, rate_Hz, window)
    windowed = lib_mod.windowed(tracked, study, speed_Hz, window)
    y = lib_mod.features(part, rate_Hz, study, speed_Hz, windowed)
    base = study.with_values({"dynamics.input_speed_Hz": speed_lib})
    lib, info = lib_mod.load_or_build(base, rate_Hz, window, snr, draws, seed=seed, selected=selected,
                                      progress=progress, cache=cache, crack_nodes=crack_nodes, mapper=mapper)
    out = result(prepare(lib), info, y, snr, window, snr_dB(part, rate_Hz, speed_Hz,
                                                         None if windowed is None else windowed[study["pair.driving"]]))
    return _locate(out, base, rate_Hz, tracked, tacho_member or study["pair.driving"], tacho_angle_deg)


def baseline_window(study, record, baseline, window_s=None):
    """The window (s) of a record and its baseline (``infer_baseline``'s): window_s or
    analysis.baseline.window at the library's speed, at most either record (``window_of``)."""
    x, rate_Hz, speed_Hz = record[:3]
    speed_lib = library_speed(study, speed_Hz)
    return window_of(study, np.asarray(x), rate_Hz, speed_lib,
                     min(np.asarray(baseline[0]).size / baseline[1], window_s or bl.window(study, speed_lib)))


def _locate(out, study, rate_Hz, tracked, tacho_member, tacho_angle_deg):
    """``out`` with each faulty hypothesis' "tooth" and the notes of analysis.tooth_location."""
    from gearfault.analysis import tooth_location
    teeth, notes = tooth_location.hypotheses(study, out["hypotheses"], rate_Hz, tracked, tacho_member, tacho_angle_deg)
    for name, tooth in teeth.items():
        out["hypotheses"][name]["tooth"] = tooth
    out["notes"] = notes + out["notes"]
    return out


def infer_baseline(study, record, baseline, snr, window_s=None, draws=12, seed=0, selected=None, progress=None,
                   cache=True, crack_nodes=lib_mod.CRACK_NODES, tacho_member=None, tacho_angle_deg=0.0, mapper=None):
    """``infer`` of a record against a baseline record of the same gearbox taken when it was
    healthy (analysis.baseline: the features of the record's averages less the baseline's,
    aligned; its library of pairs): ``record`` and ``baseline`` are (x, rate_Hz, driving speed_Hz,
    tracked or None: as ``infer``'s ``tracked``); the window (default analysis.baseline.window,
    at most either record) is the same for both. Adds "baseline": {member: {"revolutions",
    "baseline_revolutions", "shift_deg", "aligned_by"}} and "baseline_speed_matched" (the
    baseline's speed within analysis.baseline.MATCHED_SPEED of the record's: the library of such
    pairs is used); the differences of the averages are in "difference": {member: samples}."""
    from gearfault.analysis import tooth_location
    _check_snr(snr)
    tooth_location.check_angle(tacho_angle_deg)
    x, rate_Hz, speed_Hz, tracked = record
    record = (np.asarray(x, dtype=float).ravel(), rate_Hz, speed_Hz, tracked)
    baseline = (np.asarray(baseline[0], dtype=float).ravel(), *baseline[1:])
    speed_lib = library_speed(study, speed_Hz)
    window = baseline_window(study, record, baseline, window_s)
    y, info = bl.features(record, baseline, study, window, tacho_member if tracked is not None else None)
    base = study.with_values({"dynamics.input_speed_Hz": speed_lib})
    same_speed = bl.matched(speed_Hz, baseline[2])
    lib, lib_info = lib_mod.load_or_build(base, rate_Hz, window, snr, draws, seed=seed, selected=selected,
                                          progress=progress, cache=cache, crack_nodes=crack_nodes, mapper=mapper,
                                          **bl.library(same_speed))
    part = lib_mod.first(record[0], rate_Hz, window)
    out = result(prepare(lib), lib_info, y, snr, window,
                 snr_dB(part, rate_Hz, speed_Hz, None if tracked is None else tracked[study["pair.driving"]]),
                 names=bl.feature_names())
    out["difference"] = {m: i.pop("difference") for m, i in info.items()}
    out["baseline"] = info
    out["baseline_speed_matched"] = same_speed
    out["method"] += "; features of the record's averages less the baseline's, aligned (analysis.baseline)"
    return _locate(out, base, rate_Hz, tracked, tacho_member or study["pair.driving"], tacho_angle_deg)


def result(lib, info, y, snr, window, snr_driving=None, names=None):
    """The ``infer`` dict of feature vector y on a loaded library (``prepare``d: else uninflated);
    ``names``: the features' (``drivers``)."""
    pred = predictive(lib)
    hyps, log_ev = posterior(lib, y, pred)
    post = {n: e["probability"] for n, e in hyps.items()}
    near = indistinguishable(log_ev)
    notes = list(NOTES)
    if any(k == "crack" and np.ndim(n) == 2 for k, n in zip(lib["kinds"], lib["nodes"])):
        notes.append(f"Crack hypotheses (model.root = trochoid): the crack starts at {', '.join(lib_mod.CRACK_STARTS)} "
                     "(fault.crack_start), a second severity: the crack length's marginal and the start's posterior.")
    if near:
        notes.append(f"{', '.join(sorted({n for pair in near for n in pair}))}: evidence within a factor "
                     f"{INDISTINCT:g} of the most probable; the record cannot tell them apart")
    return {"most_probable": max(post, key=post.get), "probability_healthy": post.get("healthy", 0.0),
            "hypotheses": hyps, "posterior": post, "drivers": drivers(lib, y, pred, names) if "healthy" in lib["kinds"] else [],
            "indistinguishable": near, "notes": notes, "snr_dB": float(snr),
            "snr_driving_dB": snr_driving if snr_driving is not None and math.isfinite(snr_driving) else None,
            "window_s": window, "draws": info["draws"],
            "calibration": {"inflation": dict(zip(lib["names"], lib.get("inflation", ()))),
                            "loo_coverage90": lib.get("loo_coverage90")},
            "method": "Bayesian synthetic likelihood (Price et al. 2018): a Student-t predictive per severity node, "
                      "interpolated in severity, its scale inflated to 90 % leave-one-out coverage of the library "
                      "(Prangle et al. 2014); uniform priors",
            "library": info}


def acceptance_cases(study, crack_mm=1.6, pitting="moderate"):
    """[(truth hypothesis, study values)] of a validation: the healthy pair, a crack of crack_mm,
    ``pitting`` and both on one tooth of the study's faulty member (fault.gear); with model.root =
    trochoid the crack from the root point and, a case more, from the 30 deg tangent point (ISO
    6336-3:2006's critical section)."""
    m = study["fault.gear"]
    crack = [(f"crack ({m})", {"fault.gear": m, "fault.crack_mm": crack_mm})]
    if study["model.root"] == "trochoid":
        crack = [(f"crack ({m})", {**crack[0][1], **lib_mod.start_values(i)})
                 for i in (0, lib_mod.START_TANGENTS_DEG.index(30.0) + 1)]
    return [("healthy", {}), *crack, (f"pitting ({m})", {"fault.gear": m, "fault.pitting": pitting}),
            (f"crack + pitting ({m})", {"fault.gear": m, "fault.crack_mm": crack_mm, "fault.pitting": pitting})]


def truth_start(values):
    """The CRACK_STARTS label of a crack's study values."""
    if values.get("fault.crack_start") == "tangent":
        return lib_mod.CRACK_STARTS[1 + lib_mod.START_TANGENTS_DEG.index(values["fault.crack_start_tangent_deg"])]
    return lib_mod.CRACK_STARTS[0]


def truth_severity(kind, values):
    if kind in ("crack", "compound"):
        return values["fault.crack_mm"]
    return float(lib_mod.PITTING_LEVELS.index(values["fault.pitting"]) + 1) if kind == "pitting" else None


def held_out_record(study, values, rate_Hz, window, snr, seed):
    """(samples of the window, their rate, the draw's study, its driving speed) of a held-out
    record: the library's nuisance distribution, seeds at and above HELD_OUT_SEEDS (noise, tooth
    errors, sensor, speed and load values the library was not built with)."""
    st, speed = lib_mod.nuisance(study.with_values(values) if values else study, rate_Hz, lib_mod.snr_bin(snr),
                                 lib_mod.HELD_OUT_SEEDS + seed)
    y, rate = lib_mod.record(st, window)
    return lib_mod.first(y, rate, window), rate, st, speed


def held_out(study, values, rate_Hz, window, snr, seed):
    """(feature vector, measured speed) of a held-out record (``held_out_record``) at its speed."""
    part, rate, st, speed = held_out_record(study, values, rate_Hz, window, snr, seed)
    return lib_mod.features(part, rate, st, speed), speed


def stated_speed(speed_Hz, tolerance, seed):
    """A stated speed off the true speed_Hz by a uniform draw within +- tolerance (a fraction),
    its own random stream (not the record's nuisance draws)."""
    return speed_Hz * (1 + np.random.default_rng([lib_mod.HELD_OUT_SEEDS + seed, 1]).uniform(-tolerance, tolerance))


def _tally(lib, study, judged):
    """{"records", "confusion", "accuracy", "severity_mae", "coverage90", "coverage90_by_kind"[,
    "crack_start": {start: {"records", "start_right", "crack_mae_mm", "coverage90"}}: the crack
    records of a crack hypothesis over the start, by their true start]} of judged records [(truth,
    most probable, kind, severity entry, true severity, inside, pitting entry, truth's study
    values, crack start entry)]."""
    labels = list(lib["names"])
    confusion = np.zeros((len(labels), len(labels)), dtype=int)
    errors, covered, levels, starts = {}, {}, [], {}
    for truth, best, kind, sev, true_value, inside, pitting, values, start in judged:
        confusion[labels.index(truth), labels.index(best)] += 1
        if start is not None:
            starts.setdefault(truth_start(values), []).append(
                (start["estimate"] == truth_start(values), abs(sev["estimate"] - true_value), inside))
        if sev is not None:
            errors.setdefault(kind, []).append(abs(sev["estimate"] - true_value))
            covered.setdefault(kind, []).append(inside)
        if pitting is not None:
            levels.append(abs(lib_mod.PITTING_LEVELS.index(pitting["estimate"])
                              - lib_mod.PITTING_LEVELS.index(values["fault.pitting"])))
    mae = {}
    for kind, e in errors.items():
        h = lib["kinds"].index(kind)
        top = len(lib_mod.PITTING_LEVELS) if kind == "pitting" else lib_mod.crack_max_mm(study, study["fault.gear"])
        mae[kind] = {"value": float(np.mean(e)), "unit": SEVERITY_LABELS[kind][1],
                     "percent_of_max": float(100 * np.mean(e) / top), "records": len(e),
                     "max_label": "severe (level 3)" if kind == "pitting" else "q_max (fault.crack_max)",
                     "grid_span": [float(np.ravel(lib["nodes"][h][0])[0]), float(np.ravel(lib["nodes"][h][-1])[0])]}
        if kind == "compound":
            mae[kind]["pitting_level_mae"] = float(np.mean(levels))
    every = [c for v in covered.values() for c in v]
    out = {"records": len(judged), "confusion": confusion.tolist(),
           "accuracy": float(np.trace(confusion) / max(len(judged), 1)), "severity_mae": mae,
           "coverage90": float(np.mean(every)) if every else None,
           "coverage90_by_kind": {k: float(np.mean(v)) for k, v in covered.items()}}
    if starts:
        out["crack_start"] = {name: {"records": len(r), "start_right": float(np.mean([a for a, _, _ in r])),
                                     "crack_mae_mm": float(np.mean([e for _, e, _ in r])),
                                     "coverage90": float(np.mean([c for _, _, c in r]))}
                              for name, r in sorted(starts.items(), key=lambda kv: lib_mod.CRACK_STARTS.index(kv[0]))}
    return out


def validate(study, records=30, snr=20.0, rate_Hz=50000.0, window_s=None, draws=12, seed=1, cases=None,
             mismatch_records=3, progress=None, cache=True, crack_nodes=lib_mod.CRACK_NODES, healthy_draws=None,
             mapper=None, speed_tolerance_percent=None, selected=None, compound_nodes=lib_mod.COMPOUND_CRACK_NODES,
             baseline=False, matched_speed=False):
    """Held-out validation of ``infer`` on the study's library (``records`` records spread over
    ``cases``, default ``acceptance_cases``; SNR drawn in snr's bin): {"records", "labels",
    "confusion" (rows: truth, columns: most probable, in "labels" order), "accuracy",
    "severity_mae": {kind: {"value", "unit", "percent_of_max", "records"}}, "coverage90" (share
    of the faulty records whose true hypothesis' 90 % interval holds the true severity; None
    without one),
    "coverage90_by_kind"[, "crack_start": per true start of a trochoid study's cracks, _tally's],
    "mismatch": [{"option" ("key = value"), "truth", "true_severity",
    "most_probable", "probability_truth", "estimate", "interval90", "covered"}] (``mismatch_records``
    records per MISMATCH option of the crack case), "seeds", "snr_dB", "snr_bin_dB", "window_s",
    "cases", "library", "calibration", "cpu_s"[, "baseline": True]}; ``mapper``: as ``infer``'s.
    "stated_speed": the same records analysed at a stated speed off theirs by a uniform draw within
    ``speed_tolerance_percent`` (``stated_speed``; default engine.speed_estimate.TOLERANCE_PERCENT,
    0: none; not with ``baseline``), refined from the record (engine.speed_estimate.refine):
    "tolerance_percent", "refined" (as the fields above, of the records analysed at the refined
    speed), "refused" (records whose refinement found no mesh line), "speed_error_max" and
    "speed_error_rms" (relative, refined vs true), "speed_wrong" (records refined more than
    WRONG_SPEED off: locked on another line), "unrefined_accuracy" (analysed at the stated speed).
    ``selected``, ``compound_nodes``: the library's (diagnosis_library.load_or_build). ``baseline``:
    each held-out record is a pair, a baseline and a record of the same held-out gears
    (analysis.baseline.draw_features at held-out seeds), on the library of pairs (window default
    analysis.baseline.window); ``matched_speed``: the pairs' baselines at the record's speed
    (analysis.baseline.MATCHED_SPEED)."""
    from gearfault.engine import speed_estimate
    start = time.process_time()
    _check_snr(snr)
    if isinstance(records, bool) or not isinstance(records, int) or not 1 <= records <= 100000:
        raise StudyError(f"--records = {records!r}: must be an integer in [1, 100000]", value=records)
    tolerance = speed_estimate.check_tolerance(speed_estimate.TOLERANCE_PERCENT if speed_tolerance_percent is None
                                               else speed_tolerance_percent) / 100
    tolerance = 0.0 if baseline else tolerance
    study = study.with_values(lib_mod.HEALTHY)
    speed = study["dynamics.input_speed_Hz"]
    window = window_s or (bl.window(study, speed) if baseline
                          else 2.0 / min(f for f, _ in lib_mod.members(study, speed).values()))
    pairs = bl.library(matched_speed) if baseline else {}
    lib, info = lib_mod.load_or_build(study, rate_Hz, window, snr, draws, healthy_draws, seed=0, progress=progress,
                                      cache=cache, crack_nodes=crack_nodes, mapper=mapper, selected=selected,
                                      compound_nodes=compound_nodes, **pairs)
    pred = predictive(prepare(lib))
    cases = cases or acceptance_cases(study)
    teeth = study.driving_teeth
    seeds = []

    def classify(f, values, truth):
        hyps, _ = posterior(lib, f, pred)
        best = max(hyps, key=lambda n: hyps[n]["probability"])
        kind = hyps[truth]["kind"]
        sev = hyps[truth]["severity"]
        true_value = truth_severity(kind, values)
        inside = None if sev is None else bool(sev["interval90"][0] <= true_value <= sev["interval90"][1])
        return best, hyps, kind, sev, true_value, inside

    def paired(values, s):
        """The features of a held-out pair (baseline and record of the same held-out gears)."""
        return bl.draw_features(study.with_values(values) if values else study, rate_Hz, window, lib_mod.snr_bin(snr),
                                lib_mod.HELD_OUT_SEEDS + s, matched_speed)

    def judge(values, truth, s):
        f = paired(values, s) if baseline else held_out(study, values, rate_Hz, window, snr, s)[0]
        return classify(f, values, truth)

    def row(classified, values, truth):
        """A judged record as ``_tally`` reads it."""
        best, hyps, kind, sev, true_value, inside = classified
        return (truth, best, kind, sev, true_value, inside, hyps[truth].get("pitting"), values,
                hyps[truth].get("crack_start"))

    judged, refined, unrefined, speed_errors, refused = [], [], [], [], 0
    for r in range(records):
        truth, values = cases[r % len(cases)]
        s = seed * 1_000_003 + r
        seeds.append(lib_mod.HELD_OUT_SEEDS + s)
        if baseline:
            judged.append(row(judge(values, truth, s), values, truth))
        else:
            part, rate, st, true_speed = held_out_record(study, values, rate_Hz, window, snr, s)
            judged.append(row(classify(lib_mod.features(part, rate, st, true_speed), values, truth), values, truth))
        if tolerance:
            stated = stated_speed(true_speed, tolerance, s)
            unrefined.append(classify(lib_mod.features(part, rate, st, stated), values, truth)[0] == truth)
            try:
                estimate = speed_estimate.refine(part, rate, stated, teeth, 100 * tolerance)["refined_Hz"]
            except StudyError:
                refused += 1
                continue
            speed_errors.append(estimate / true_speed - 1)
            refined.append(row(classify(lib_mod.features(part, rate, st, estimate), values, truth), values, truth))
        if progress:
            progress(f"validation: record {r + 1}/{records}")
    mismatch = []
    crack = next((c for c in cases if c[1].get("fault.crack_mm")), None)
    for key, value in (MISMATCH if crack and mismatch_records else ()):
        for r in range(mismatch_records):
            s = seed * 1_000_003 + 500_000 + r
            best, hyps, kind, sev, true_value, inside = judge({**crack[1], key: value}, crack[0], s)
            mismatch.append({"option": f"{key} = {value}", "truth": crack[0], "true_severity": true_value,
                             "most_probable": best, "probability_truth": hyps[crack[0]]["probability"],
                             "estimate": sev["estimate"], "interval90": sev["interval90"], "covered": inside})
            if progress:
                progress(f"mismatch: {key} = {value}, record {r + 1}/{mismatch_records}")
    out = {"records": records, "labels": list(lib["names"]), **_tally(lib, study, judged),
           "mismatch": mismatch, "seeds": {"first": seeds[0], "last": seeds[-1], "library_below": lib_mod.HELD_OUT_SEEDS},
           "snr_dB": float(snr), "snr_bin_dB": list(lib_mod.snr_bin(snr)), "window_s": window,
           "cases": [{"truth": t, "values": v} for t, v in cases], "library": info,
           "calibration": {"inflation": dict(zip(lib["names"], lib["inflation"])),
                           "loo_coverage90": lib["loo_coverage90"]}}
    if tolerance:
        errors = np.abs(speed_errors) if speed_errors else np.array([math.nan])
        out["stated_speed"] = {"tolerance_percent": 100 * tolerance, "refined": _tally(lib, study, refined),
                               "refused": refused, "speed_error_max": float(errors.max()),
                               "speed_error_rms": float(np.sqrt(np.mean(errors ** 2))),
                               "speed_wrong": int(np.sum(errors > WRONG_SPEED)),
                               "unrefined_accuracy": float(np.mean(unrefined))}
    if baseline:
        out.update(baseline=True, matched_speed=bool(matched_speed))
    out["cpu_s"] = time.process_time() - start
    return out


def _span(inflation):
    """'lo–hi' of the per-node inflations {hypothesis: [c]}."""
    values = [c for cs in inflation.values() for c in cs]
    return f"{min(values):.2f}–{max(values):.2f}"


def summary_markdown(runs):
    """The README's validation table of {label: ``validate`` result}: one row per run, and one of
    its records analysed at a stated speed off theirs, refined (``validate``'s "stated_speed")."""
    lines = ["| study (held-out records) | fault type right | crack MAE | pitting level MAE | crack + pitting: crack MAE, "
             "level MAE | 90 % interval holds the truth | library: records, CPU; inflations c |",
             "|---|---|---|---|---|---|---|"]
    for label, run in runs.items():
        rows = [(f"{label} ({run['records']})", run,
                 f"{run['library']['draws']}, {run['library']['cpu_s']:.0f} s; " + _span(run['calibration']['inflation']))]
        if "stated_speed" in run:
            sp = run["stated_speed"]
            rows.append((f"{label}, stated speed off by up to {sp['tolerance_percent']:g} %, refined "
                         f"({sp['refined']['records']} of {run['records']})", sp["refined"],
                         f"speed error ≤ {sp['speed_error_max']:.1e} (RMS {sp['speed_error_rms']:.1e}), over "
                         f"{WRONG_SPEED:g} in {sp['speed_wrong']}; not refined: {100 * sp['unrefined_accuracy']:.1f} % right"))
        for name, v, last in rows:
            if "crack_start" in v:
                last += "; crack start right: " + ", ".join(
                    f"{start} {100 * r['start_right']:.0f} % of {r['records']} (crack MAE {r['crack_mae_mm']:.3f} mm, "
                    f"interval {100 * r['coverage90']:.0f} %)"
                    for start, r in v["crack_start"].items())
            crack, pit, both = (v["severity_mae"].get(k) for k in ("crack", "pitting", "compound"))
            lines.append(f"| {name} | {100 * v['accuracy']:.1f} % | "
                         + (f"{crack['value']:.3f} mm ({crack['percent_of_max']:.2f} % of q_max)" if crack else "–") + " | "
                         + (f"{pit['value']:.2f}" if pit else "–") + " | "
                         + (f"{both['value']:.3f} mm, {both['pitting_level_mae']:.2f}" if both else "–") + " | "
                         + ", ".join(f"{'crack + pitting' if kind == 'compound' else kind} {100 * c:.1f} %"
                                     for kind, c in v["coverage90_by_kind"].items()) + f" | {last} |")
    return "\n".join(lines) + "\n"


def mismatch_markdown(runs):
    """The README's model-mismatch table: per run and option, the records' most probable
    hypotheses, the mean crack estimate and how many 90 % intervals hold the truth."""
    lines = ["| study | records made with | most probable | crack estimate (truth 1.6 mm) | interval holds the truth |",
             "|---|---|---|---|---|"]
    for label, v in runs.items():
        options = dict.fromkeys(m["option"] for m in v["mismatch"])
        for option in options:
            rows = [m for m in v["mismatch"] if m["option"] == option]
            names = ", ".join(f"{n} ×{sum(r['most_probable'] == n for r in rows)}"
                              for n in dict.fromkeys(r["most_probable"] for r in rows))
            lines.append(f"| {label} | `{option}` | {names} | {np.mean([r['estimate'] for r in rows]):.2f} mm | "
                         f"{sum(bool(r['covered']) for r in rows)}/{len(rows)} |")
    return "\n".join(lines) + "\n"
