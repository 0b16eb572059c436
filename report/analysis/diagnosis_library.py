"""The severity space of a study's pair mapped by the model: per fault hypothesis a severity
grid, and at each grid node simulated records with nuisance draws, reduced to their feature
vectors; cached per study under the user's cache.

* Hypotheses (``hypotheses``): healthy; a crack of the pinion or of the gear (tooth 0), its
  length ``fault.crack_mm`` at CRACK_NODES of the member's q_max (faults.crack_max); pitting of
  either member at the preset levels slight, moderate, severe (``fault.pitting``; Liang, Zuo &
  Pandey 2014 layouts); crack + pitting of either member (``compound_hypotheses``: the same tooth
  cracked, ``fault.crack_mm`` at COMPOUND_CRACK_NODES of q_max, and pitted at each preset level, a
  2-D severity; ``compound_draws`` records per node), cached as its own part (``load_or_build``).
* The crack start (``start_hypotheses``; only for model.root = trochoid, where a crack can start
  elsewhere than the fillet's root point): the crack hypotheses get a second severity, the start
  (CRACK_STARTS: the root point, then fault.crack_start = tangent at START_TANGENTS_DEG, the 30 deg
  of ISO 6336-3:2006's critical section among them), a grid [crack mm, start index] whose
  tangent-start nodes (START_CRACK_NODES of q_max, ``draws`` records each) are a cached part of
  their own; a classical study's library is unchanged.
* Nuisance draws (``nuisance``), each record its own: driving speed x U(1 -+ SPEED_TOLERANCE)
  (each record analysed at its own speed: the speed is measured), driving torque x
  U(1 -+ LOAD_TOLERANCE), dynamics.mesh_damping_ratio x U(DAMPING_RANGE), the tooth errors of the
  study's ISO 1328 grade with their own errors.seed, the sensor's bandwidth and mounted resonance
  x U(SENSOR_RANGE) (a sensor other than ideal), white noise at an SNR uniform over the record's
  SNR bin (SNR_BIN dB wide) with its own seed; resampled to the record's rate.
* Features (``features``), per member, of the synchronous average over the record's first
  ``window_s`` (engine.condition; Lebold et al. 2000; Zakrajsek, Townsend & Decker 1993): log FM4,
  log NA4, log M6A, log energy ratio, log sideband level factor and log RMS(residual) /
  RMS(average) (all scale-free: no sensor gain is assumed).
* Build (``build``): one task per record (``draw``), mapped serially or by the caller's mapper
  (e.g. sweep.cluster.mapper, on Dask): each record's seed is fixed by its place in the library,
  so the result does not depend on where it ran.
* Cache (``load_or_build``): one .npz per (study physics, rate, window, SNR bin, grid, draws,
  code: the generated source hash and LIBRARY_VERSION) under <cache root>/diagnosis/, written
  atomically (a temporary file renamed).
"""
import hashlib
import json
import math
import time
import warnings

import numpy as np

from gearfault.engine import atomic, condition, dynamics, errors, faults, signals
from gearfault.engine.keys import StudyError

#: bump when the records or features change: cached libraries of another version are rebuilt
LIBRARY_VERSION = 1
MEMBERS = ("pinion", "gear")
#: crack nodes, fractions of the member's q_max (faults.crack_max)
CRACK_NODES = tuple(round(0.05 * i, 2) for i in range(1, 15))
PITTING_LEVELS = ("slight", "moderate", "severe")
#: crack nodes of the compound (crack + pitting) hypotheses, fractions of q_max, at every PITTING_LEVELS
COMPOUND_CRACK_NODES = tuple(round(0.1 * i, 1) for i in range(1, 8))
#: fault.crack_start_tangent_deg of the tangent crack starts of a trochoid study (30: ISO 6336-3:2006)
START_TANGENTS_DEG = (30.0, 60.0)
#: the crack starts, by their index in the crack hypotheses' second severity (0: the fillet's root point)
CRACK_STARTS = ("root",) + tuple(f"tangent {a:g} deg" for a in START_TANGENTS_DEG)
#: crack nodes of the tangent starts, fractions of q_max (the span of CRACK_NODES: one severity grid)
START_CRACK_NODES = (0.05, 0.15, 0.3, 0.45, 0.6, 0.7)
SPEED_TOLERANCE, LOAD_TOLERANCE = 0.01, 0.10
DAMPING_RANGE, SENSOR_RANGE = (0.7, 1.4), (0.8, 1.25)
SNR_BIN = 5.0
FEATURES = ("fm4", "na4", "m6a", "energy_ratio", "sideband_level_factor", "residual_ratio")
#: library seeds lie below 2**40, held-out (validation) seeds at and above it: never shared
HELD_OUT_SEEDS = 2 ** 40


#: the fault keys of the healthy pair: the library's base (a study's own fault is not assumed)
HEALTHY = {"fault.crack_mm": 0.0, "fault.crack_percent": 0.0, "fault.pitting": "none"}


def snr_bin(snr):
    """(low, high) dB of the SNR bin holding snr: SNR_BIN wide, centred on a multiple of it."""
    centre = SNR_BIN * round(snr / SNR_BIN)
    return centre - SNR_BIN / 2, centre + SNR_BIN / 2


def members(study, speed_Hz):
    """{member: (shaft Hz, teeth)} with the driving member at speed_Hz."""
    z = study.driving_teeth
    return {m: (speed_Hz * z / t, t) for m, t in study.teeth.items()}


def feature_names():
    return [f"{name} ({m})" for m in MEMBERS for name in FEATURES]


def features(x, rate_Hz, study, speed_Hz, tracked=None):
    """The feature vector (module doc) of a record, members in MEMBERS order; ``tracked``:
    {member: condition.analyse's ``tracked``} for an order-tracked record (speed_Hz its mean)."""
    out = []
    for m in MEMBERS:
        shaft, teeth = members(study, speed_Hz)[m]
        ind, parts = condition.analyse(x, rate_Hz, shaft, teeth, tracked=None if tracked is None else tracked[m])
        centred = parts["average"] - parts["average"].mean()
        ind["residual_ratio"] = math.sqrt(np.mean(parts["residual"] ** 2) / max(np.mean(centred ** 2), 1e-300))
        out += [math.log(max(ind[name], 1e-300)) if math.isfinite(ind[name]) else math.log(1e-300) for name in FEATURES]
    return np.array(out)


def windowed(tracked, study, speed_Hz, window_s):
    """condition.analyse's ``tracked`` per member ({member: (tracker, ratio)}) limited to the
    whole revolutions a record of window_s at the driving speed speed_Hz holds (the library's
    records' averages), None for None."""
    if tracked is None:
        return None
    shafts = members(study, speed_Hz)
    return {m: (*t, max(1, math.floor(window_s * shafts[m][0] + 1e-9))) for m, t in tracked.items()}


def crack_max_mm(study, member):
    """q_max (mm) of the member's crack percentages."""
    return 1e3 * faults.crack_max(study.with_values({"fault.gear": member}))


def hypotheses(study, crack_nodes=CRACK_NODES):
    """[(name, kind, member, severity key, [(severity, study values)])]: the healthy pair, a crack
    of each member at crack_nodes (fractions) of its q_max, pitting of each member at PITTING_LEVELS."""
    out = [("healthy", "healthy", None, None, [(0.0, {})])]
    for m in MEMBERS:
        q = crack_max_mm(study, m)
        out.append((f"crack ({m})", "crack", m, "fault.crack_mm",
                    [(round(f * q, 4), {"fault.gear": m, "fault.crack_mm": round(f * q, 4)}) for f in crack_nodes]))
    for m in MEMBERS:
        out.append((f"pitting ({m})", "pitting", m, "fault.pitting",
                    [(float(i + 1), {"fault.gear": m, "fault.pitting": lvl}) for i, lvl in enumerate(PITTING_LEVELS)]))
    return out


def _crack_by_second(study, name, kind, crack_nodes, seconds):
    """[(name with the member, kind, member, "fault.crack_mm", [([crack mm, second], study
    values)])] of each member: block by block of ``seconds`` [(second severity, its study
    values)], at each the crack at crack_nodes (fractions) of the member's q_max."""
    out = []
    for m in MEMBERS:
        q = crack_max_mm(study, m)
        out.append((f"{name} ({m})", kind, m, "fault.crack_mm",
                    [([round(f * q, 4), second], {"fault.gear": m, "fault.crack_mm": round(f * q, 4), **values})
                     for second, values in seconds for f in crack_nodes]))
    return out


def compound_hypotheses(study, crack_nodes=COMPOUND_CRACK_NODES):
    """[(name, "compound", member, "fault.crack_mm", [([crack mm, level], study values)])]: crack
    + pitting of one tooth of each member, its nodes level by level (PITTING_LEVELS 1, 2, 3), at
    each the crack at crack_nodes (fractions) of the member's q_max."""
    return _crack_by_second(study, "crack + pitting", "compound", crack_nodes,
                            [(float(i + 1), {"fault.pitting": level}) for i, level in enumerate(PITTING_LEVELS)])


def start_values(index):
    """The study values of crack start CRACK_STARTS[index]."""
    if index == 0:
        return {"fault.crack_start": "root"}
    return {"fault.crack_start": "tangent", "fault.crack_start_tangent_deg": START_TANGENTS_DEG[index - 1]}


def start_hypotheses(study, crack_nodes=START_CRACK_NODES):
    """[(name, "crack", member, "fault.crack_mm", [([crack mm, start index], study values)])]: the
    tangent-start nodes of each member's crack hypothesis, start by start (CRACK_STARTS 1, 2, ...),
    at each the crack at crack_nodes (fractions) of the member's q_max; [] unless model.root =
    trochoid (the classical tooth's crack starts at its root by construction)."""
    if study["model.root"] != "trochoid":
        return []
    return _crack_by_second(study, "crack", "crack", crack_nodes,
                            [(float(i), start_values(i)) for i in range(1, len(CRACK_STARTS))])


def compound_draws(draws):
    """Records per compound node: two thirds of a crack or pitting node's ``draws`` (at least 3)."""
    return max(3, -(-2 * draws // 3))


def nuisance(study, rate_Hz, snr_range, seed):
    """(study of one nuisance draw, its driving speed): module doc."""
    rng = np.random.default_rng(seed)
    speed = study["dynamics.input_speed_Hz"] * rng.uniform(1 - SPEED_TOLERANCE, 1 + SPEED_TOLERANCE)
    values = {"dynamics.input_speed_Hz": speed,
              "load.driving_torque_Nm": study["load.driving_torque_Nm"] * rng.uniform(1 - LOAD_TOLERANCE,
                                                                                     1 + LOAD_TOLERANCE),
              "dynamics.mesh_damping_ratio": min(1.0, study["dynamics.mesh_damping_ratio"] * rng.uniform(*DAMPING_RANGE)),
              "measurement.sample_rate_Hz": float(rate_Hz), "measurement.seed": int(rng.integers(2 ** 62))}
    errors_seed = int(rng.integers(HELD_OUT_SEEDS))
    if study["errors.iso1328_grade"] > 0:
        values["errors.seed"] = errors_seed + (HELD_OUT_SEEDS if seed >= HELD_OUT_SEEDS else 0)
    if study["measurement.sensor"] != "ideal":
        values["measurement.bandwidth_Hz"] = study["measurement.bandwidth_Hz"] * rng.uniform(*SENSOR_RANGE)
        values["measurement.resonance_Hz"] = study["measurement.resonance_Hz"] * rng.uniform(*SENSOR_RANGE)
    snr = rng.uniform(*snr_range)
    values.update({"measurement.noise": "white" if math.isfinite(snr) else "none",
                   "measurement.snr_dB": float(min(snr, 200.0))})
    return study.with_values(values), speed


def record(study, window_s):
    """(acceleration samples, rate) of the study over whole revolutions of its faulty member
    covering window_s (the periodic steady state: engine.dynamics)."""
    t = dynamics.timing(study)
    revolutions = max(1, math.ceil(window_s / t["fault_revolution_s"]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", errors.ShortRecordWarning)   # a slice of the hunting period: intended
        response = dynamics.simulate(study, revolutions * t["fault_revolution_s"])
    dt, y = signals.sampled(response, study)["acceleration"]
    return y, 1.0 / dt


def first(x, rate_Hz, window_s):
    """The samples of x within its first window_s (one more than window_s rate_Hz rounded up, so
    that a window of whole revolutions holds them all)."""
    return x[:min(x.size, math.ceil(window_s * rate_Hz) + 1)]


def draw_features(study, rate_Hz, window_s, snr_range, seed):
    """The feature vector of one nuisance draw of the study."""
    st, speed = nuisance(study, rate_Hz, snr_range, seed)
    y, rate = record(st, window_s)
    return features(first(y, rate, window_s), rate, st, speed)


def draw(task):
    """(feature vector, CPU s) of one library record: task = (study, rate_Hz, window_s, snr_range,
    seed), ``draw_features``'s arguments (a picklable task: it may run on another process)."""
    return timed(draw_features, task)


def timed(fn, task):
    """(fn(*task), its CPU s)."""
    start = time.process_time()
    return fn(*task), time.process_time() - start


def serial(fn, tasks, progress=None):
    """[fn(task)] in order, ``progress(message)`` every twentieth: ``build``'s default mapper."""
    out, step = [], max(1, len(tasks) // 20)
    for i, task in enumerate(tasks):
        out.append(fn(task))
        if progress and ((i + 1) % step == 0 or i + 1 == len(tasks)):
            progress(f"diagnosis library: record {i + 1}/{len(tasks)}")
    return out


def build(study, rate_Hz, window_s, snr, draws=12, healthy_draws=None, seed=0, selected=None, progress=None,
          crack_nodes=CRACK_NODES, mapper=None, compound=None, draw_fn=draw, starts=None):
    """{"names", "kinds", "members", "keys", "nodes": [[severity]], "features": [array (nodes,
    draws, p)], "draws", "cpu_s" (the records' CPU time, wherever they ran)}: the library of the
    study (module doc), ``draws`` records per node (``healthy_draws``, default 3 draws, at the
    healthy node); ``selected``: the hypothesis names to build (default all); ``crack_nodes``:
    fractions of q_max; ``mapper(fn, tasks, progress)``: [fn(task)] in order (default ``serial``);
    ``compound``: crack nodes (fractions) of the compound hypotheses to build instead
    (``compound_draws(draws)`` per node, their seeds numbered after the others'); ``draw_fn(task)``:
    (feature vector, CPU s) of one library draw (default ``draw``); ``starts``: crack nodes
    (fractions) of the tangent-start crack nodes to build instead (``start_hypotheses``, ``draws``
    per node, their seeds numbered after the compound ones')."""
    snr_range = snr_bin(snr)
    first = 0
    hyps = hypotheses(study, crack_nodes)
    if compound:
        first, hyps, draws = len(hyps), compound_hypotheses(study, compound), compound_draws(draws)
    elif starts:
        first, hyps = len(hyps) + len(MEMBERS), start_hypotheses(study, starts)
    hyps = [h for h in hyps if selected is None or h[0] in selected]
    out = {"names": [], "kinds": [], "members": [], "keys": [], "nodes": [], "features": []}
    tasks, shapes = [], []
    for h, (name, kind, member, key, nodes) in enumerate(hyps, first):
        n = (healthy_draws or 3 * draws) if kind == "healthy" else draws
        for k, (_, values) in enumerate(nodes):
            st = study.with_values(values) if values else study
            tasks += [(st, rate_Hz, window_s, snr_range, seed * 1_000_003 + h * 10_007 + k * 101 + d) for d in range(n)]
        shapes.append((len(nodes), n))
        for field, value in zip(("names", "kinds", "members", "keys"), (name, kind, member, key)):
            out[field].append(value)
        out["nodes"].append([s for s, _ in nodes])
    results = (mapper or serial)(draw_fn, tasks, progress)
    at = 0
    for nodes, n in shapes:
        out["features"].append(np.array([r[0] for r in results[at:at + nodes * n]]).reshape(nodes, n, -1))
        at += nodes * n
    out.update({"draws": len(tasks), "cpu_s": float(sum(r[1] for r in results))})
    return out


def cache_key(study, rate_Hz, window_s, snr, draws, healthy_draws, seed, selected, crack_nodes, variant=None):
    """sha256 of what the library depends on (module doc; ``variant``: the name of another kind of
    draw, e.g. analysis.baseline's pairs)."""
    from gearfault import generated
    values = {k: v for k, v in study.values.items() if not k.startswith("fault.") or k in (
        "fault.crack_angle_deg", "fault.crack_convention", "fault.crack_rule", "fault.crack_fillet",
        "fault.crack_start", "fault.crack_max", "fault.pit_diameter_mm", "fault.pit_depth_mm")}
    text = json.dumps({"study": values, "rate": float(rate_Hz), "window": round(float(window_s), 9),
                       "snr_bin": snr_bin(snr), "draws": draws, "healthy_draws": healthy_draws, "seed": seed,
                       "selected": sorted(selected) if selected else None, "crack_nodes": list(crack_nodes),
                       "version": LIBRARY_VERSION, "code": generated.SOURCE_HASH,
                       **({"variant": variant} if variant else {})}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def cache_path(key):
    from gearfault import generated
    return generated.cache_root() / "diagnosis" / f"{key[:24]}.npz"


def _save(path, lib):
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {k: lib[k] for k in ("names", "kinds", "members", "keys", "nodes", "draws", "cpu_s")}

    def save(tmp):
        with open(tmp, "wb") as out:
            np.savez(out, meta=json.dumps(meta), **{f"f{i}": f for i, f in enumerate(lib["features"])})
    atomic.write(path, save)


def _load(path):
    with np.load(path) as z:
        lib = json.loads(str(z["meta"]))
        lib["features"] = [z[f"f{i}"] for i in range(len(lib["names"]))]
    return lib


def load_or_build(study, rate_Hz, window_s, snr, draws=12, healthy_draws=None, seed=0, selected=None, progress=None,
                  cache=True, crack_nodes=CRACK_NODES, mapper=None, compound_nodes=COMPOUND_CRACK_NODES, variant=None,
                  draw_fn=draw, start_nodes=START_CRACK_NODES):
    """(library, {"path", "cached", "draws", "cpu_s"}): the cached library of these settings, or
    a new one built (``build``, on ``mapper``, of ``draw_fn``'s draws: ``variant`` names them in
    the cache key) and cached; ``cache=False`` builds without reading or writing. The study's own
    fault keys are reset to HEALTHY first (and a trochoid study's crack start to its root). Parts,
    each cached on its own: the healthy, crack and pitting hypotheses, the compound ones (their
    key: the first part's and ``compound_nodes``) and, for a trochoid study, the tangent-start
    crack nodes (``start_nodes``; key: the first part's, the nodes and START_TANGENTS_DEG), joined
    (the crack hypotheses' nodes then [crack mm, start index], the root's start 0); "path" is the
    first part's."""
    if not isinstance(draws, int) or isinstance(draws, bool) or not 3 <= draws <= 1000:
        raise StudyError(f"draws = {draws!r}: must be an integer in [3, 1000] (records per severity node)", value=draws)
    study = study.with_values(HEALTHY)
    if study["model.root"] == "trochoid":
        study = study.with_values({"fault.crack_start": "root"})
    compound = [name for name, *_ in compound_hypotheses(study, compound_nodes) if selected is None or name in selected]
    first = None if selected is None else tuple(name for name in selected if name not in compound)
    key = cache_key(study, rate_Hz, window_s, snr, draws, healthy_draws, seed, first, crack_nodes, variant)
    lib, info = _part(cache_path(key), cache, lambda: build(study, rate_Hz, window_s, snr, draws, healthy_draws, seed,
                                                            first, progress, crack_nodes, mapper, draw_fn=draw_fn))
    starts = [name for name, *_ in start_hypotheses(study, start_nodes) if name in lib["names"]]
    if starts:
        start_key = _part_key(key, "crack start", list(start_nodes), list(START_TANGENTS_DEG))
        more, more_info = _part(cache_path(start_key), cache, lambda: build(
            study, rate_Hz, window_s, snr, draws, healthy_draws, seed, starts, progress, crack_nodes, mapper,
            draw_fn=draw_fn, starts=start_nodes))
        for h, name in enumerate(more["names"]):
            i = lib["names"].index(name)
            lib["nodes"][i] = [[c, 0.0] for c in lib["nodes"][i]] + more["nodes"][h]
            lib["features"][i] = np.concatenate([lib["features"][i], more["features"][h]])
        info = _joined(lib, info, more, more_info)
    if compound:
        compound_key = _part_key(key, list(compound_nodes))
        more, more_info = _part(cache_path(compound_key), cache, lambda: build(
            study, rate_Hz, window_s, snr, draws, healthy_draws, seed, selected, progress, crack_nodes, mapper,
            compound_nodes, draw_fn=draw_fn))
        for field in ("names", "kinds", "members", "keys", "nodes", "features"):
            lib[field] = lib[field] + more[field]
        info = _joined(lib, info, more, more_info)
    return lib, info


def _part_key(key, *what):
    """The cache key of a library part joined to the part of cache key ``key``: sha256 of [key, *what]."""
    return hashlib.sha256(json.dumps([key, *what]).encode()).hexdigest()


def _joined(lib, info, more, more_info):
    """``info`` of lib once the part ``more`` joined it: the records' count and CPU added to lib's,
    cached if both parts were."""
    lib["draws"] += more["draws"]
    lib["cpu_s"] += more["cpu_s"]
    return {**info, "cached": info["cached"] and more_info["cached"], "draws": lib["draws"], "cpu_s": lib["cpu_s"]}


def _part(path, cache, make):
    """(library part, info) read from path, or ``make()`` and written there (``cache``)."""
    if cache and path.exists():
        try:
            lib = _load(path)
            return lib, {"path": str(path), "cached": True, "draws": lib["draws"], "cpu_s": lib["cpu_s"]}
        except (OSError, ValueError, KeyError):
            warnings.warn(f"diagnosis library {path} unreadable: rebuilt")
    lib = make()
    if cache:
        _save(path, lib)
    return lib, {"path": str(path) if cache else "", "cached": False, "draws": lib["draws"], "cpu_s": lib["cpu_s"]}
