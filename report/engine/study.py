"""Studies: load a TOML study (embedded name or path), apply overrides, validate every key
(``keys.KEYS``) with a one-line error naming the key and its allowed range, and turn the result
into the SI parameter vectors of the generated functions.

Units live in the key names (``module_mm``, ``youngs_modulus_Pa``); everything past this module
is SI. A study may also carry reference values and notes (``references``).
"""
import math
import os
import tomllib
import warnings
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

import numpy as np

from gearfault import generated
from gearfault.engine import faults, loaded_contact, references, validity
from gearfault.engine.keys import KEYS, PAIR_KEYS, StudyError, as_list, key_table, shown, starter_study  # noqa: F401 (re-exported)
from gearfault.engine.lambda_sources import LAMBDA_SOURCES

#: Largest study file read (bytes): a study is a page of keys, not data.
MAX_STUDY_BYTES = 4_000_000

_CODES = {
    "pair.driving": {"pinion": 0, "gear": 1},
    "fault.gear": {"pinion": 0, "gear": 1},
    "fault.crack_convention": {"length": 0, "depth": 1},
    "fault.crack_rule": {"mohammed": 0, "wu": 1},
    "fault.crack_start": {"root": 0, "tangent": 1, "radius": 2},
    "fault.crack_fillet": {"none": 0, "ligament": 1},
    "model.hertz": {"linear": 0, "nonlinear": 1, "thesis": 2},
    "model.fillet_uf": {"centreline": 0, "contact": 1, "radial": 2, "root_circle": 3},
    "model.fillet_foundation": {"sainsot": 0, "none": 1},
    "model.root": {"classical": 0, "trochoid": 1},
    "model.plane": {"stress": 0, "strain": 1},
}


def _flatten(table, prefix="", flat=None):
    """Sections to dotted keys; a key given twice (e.g. a dotted top-level key beside the same
    key in its section) is an error."""
    flat = {} if flat is None else flat
    for k, v in table.items():
        if isinstance(v, dict):
            _flatten(v, f"{prefix}{k}.", flat)
        elif f"{prefix}{k}" in flat:
            raise StudyError(f"{prefix}{k}: given twice in the study (once as a dotted key, once in its section)")
        else:
            flat[f"{prefix}{k}"] = v
    return flat


def parse_assignment(text):
    """KEY=VALUE (VALUE a TOML value, or a bare word taken as a string) -> (key, value)."""
    key, sep, raw = text.partition("=")
    key, raw = key.strip(), raw.strip()
    if not sep or not key or not raw:
        raise StudyError(f"--set expects KEY=VALUE (e.g. pair.module_mm=3.2), got {text[:60]!r}")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def embedded_studies():
    """Names of the studies shipped with the toolkit (gearfault/engine/studies/)."""
    return sorted(p.name[:-5] for p in resources.files("gearfault.engine").joinpath("studies").iterdir()
                  if p.name.endswith(".toml"))


def _read_text(name_or_path):
    """(text, label) of a study file or an embedded study; one-line errors naming the file."""
    path = Path(name_or_path)
    try:
        exists = path.exists()
    except (OSError, ValueError):              # a name too long for the file system, or with a NUL byte
        raise StudyError(f"--study {str(name_or_path)[:80]!r}: not a usable file name") from None
    if path.suffix == ".toml" or exists:
        if not path.is_file():
            raise StudyError(f"--study {name_or_path}: no such study file")
        try:
            if path.stat().st_size > MAX_STUDY_BYTES:
                raise StudyError(f"--study {name_or_path}: {path.stat().st_size} bytes; a study file must be under "
                                 f"{MAX_STUDY_BYTES} bytes")
            return path.read_text(encoding="utf-8"), str(path)
        except UnicodeDecodeError:
            raise StudyError(f"--study {name_or_path}: not a text (UTF-8) file") from None
        except OSError as err:
            raise StudyError(f"--study {name_or_path}: cannot be read ({err.strerror})") from None
    res = resources.files("gearfault.engine").joinpath("studies", f"{name_or_path}.toml")
    if not res.is_file():
        raise StudyError(f"--study {' '.join(str(name_or_path).split())[:80]}: not a file and not an embedded study "
                         f"({', '.join(embedded_studies())})")
    return res.read_text(encoding="utf-8"), str(name_or_path)


def parse_text(text, label):
    """(flat key values, references, notes) of a study's TOML text; its [[citation]] tables
    are notes with a "citation" field (``references.parse_citations``)."""
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise StudyError(f"study {label}: not valid TOML ({err})") from None
    refs = references.parse(table.pop("reference", []))
    notes = references.parse_notes(table.pop("note", [])) + tuple(
        {"text": c["description"], "source": "", "citation": c} for c in references.parse_citations(table.pop("citation", [])))
    return _flatten(table), refs, notes


def _default_tip_radius(values):
    """ISO 53 profile A's rho* = 0.38, or the full round c*/(1 - sin a0) where that is smaller."""
    c = values.get("pair.clearance_coefficient", KEYS["pair.clearance_coefficient"].default)
    a0 = values.get("pair.pressure_angle_deg", 20.0)
    a0 = a0 if isinstance(a0, (int, float)) and not isinstance(a0, bool) and 10 <= a0 <= 35 else 20.0
    c = c if isinstance(c, (int, float)) and not isinstance(c, bool) and 0 <= c <= 1 else 0.25
    return min(0.38, c / (1 - math.sin(math.radians(a0))))


class UndercutWarning(UserWarning):
    """The rack's straight flank undercuts the tooth, which the classical root does not model."""


class Study:
    """A validated study: ``values`` maps every key of ``KEYS`` to its (study-unit) value;
    ``references`` and ``notes`` are the reference data it carries (``engine.references``);
    ``teeth`` the tooth count of each member (``driving_teeth``, ``fault_teeth``), ``geometry`` the
    pair's (SI) and ``fault`` its fault."""

    def __init__(self, values, label="custom", references=(), notes=()):
        if not isinstance(values, Mapping):
            raise StudyError(f"values = {shown(values)}: must be a dict of study keys and values", key="values")
        if not isinstance(label, str):
            raise StudyError(f"label = {shown(label)}: must be a str", key="label")
        self.label = label
        self.references, self.notes = tuple(references), tuple(notes)
        unknown = sorted(set(values) - set(KEYS))
        if unknown:
            raise StudyError(f"{' '.join(str(unknown[0]).split())[:80]}: unknown study key (`gearfault keys` lists them)")
        merged = {k: key.default for k, key in KEYS.items() if key.default is not None}
        merged["pair.cutter_tip_radius_coefficient"] = _default_tip_radius(values)
        merged.update(values)
        missing = [k for k in KEYS if k not in merged]
        if missing:
            raise StudyError(f"{missing[0]}: missing from study {label}; must be {KEYS[missing[0]].allowed()} "
                             f"(a study states at least {', '.join(PAIR_KEYS)})")
        self.values = {k: KEYS[k].check(k, merged[k]) for k in KEYS}
        self._fem_lambda = None
        source = self.values["model.lambda_source"]
        if source != "value" and LAMBDA_SOURCES[source][0] is None:
            raise StudyError(f'model.lambda_source = "{source}": {LAMBDA_SOURCES[source][1]}')
        self.teeth = {"pinion": self.values["pinion.teeth"], "gear": self.values["gear.teeth"]}
        self.geometry = self._pair_geometry()
        self._check_pair()
        self.fault = faults.fault_of(self)
        validity.warn(self)

    @classmethod
    def load(cls, name_or_path="thesis", overrides=()):
        """A study from an embedded name (``Study.load("thesis")``) or a TOML path, with
        KEY=VALUE strings or (key, value) pairs applied, validated once."""
        name_or_path = os.fspath(name_or_path) if isinstance(name_or_path, os.PathLike) else name_or_path
        if not isinstance(name_or_path, str):
            raise StudyError(f"name_or_path = {shown(name_or_path)}: must be an embedded study's name or a path (str or "
                             f"pathlib.Path): {', '.join(embedded_studies())} or a .toml file", key="name_or_path")
        values, refs, notes = parse_text(*_read_text(name_or_path))
        return cls(_apply(values, overrides), name_or_path, refs, notes)

    @classmethod
    def from_text(cls, text, label="custom"):
        """A study from TOML text (as in a study file)."""
        if not isinstance(text, str):
            raise StudyError(f"text = {shown(text)}: must be the TOML text of a study (str)", key="text")
        if not isinstance(label, str):
            raise StudyError(f"label = {shown(label)}: must be a str", key="label")
        values, refs, notes = parse_text(text, label)
        return cls(values, label, refs, notes)

    def with_values(self, changes):
        """A new, validated study with these keys changed: ``{"pair.module_mm": 2.0, ...}``."""
        if not isinstance(changes, Mapping):
            raise StudyError(f"with_values: changes = {shown(changes)}: must be a dict of study keys and values",
                             key="changes")
        return self.with_overrides(list(changes.items()))

    def __getitem__(self, key):
        return self.values[key]

    def starter_text(self, origin=""):
        """The study as a commented study file (``keys.starter_study``): the pair keys and every
        key that differs from its default written as TOML, so that ``Study.from_text`` of it has
        the same values (its references and notes are not written)."""
        values = {k: v for k, v in self.values.items() if k in PAIR_KEYS or v != KEYS[k].default}
        return starter_study(values, origin)

    def with_overrides(self, assignments):
        """A new study with KEY=VALUE strings (or (key, value) pairs) applied; it keeps the
        references and notes."""
        pairs = _pairs(assignments)
        return Study(_apply(self.values, pairs), self.label + (" (modified)" if pairs else ""),
                     self.references, self.notes)

    @property
    def driving_teeth(self):
        """Teeth of the driving member (its speed times them is the mesh frequency)."""
        return self.teeth[self.values["pair.driving"]]

    @property
    def fault_teeth(self):
        """Teeth of the fault member (fault.gear): its tooth 0 carries the fault."""
        return self.teeth[self.values["fault.gear"]]

    def option_codes(self):
        return {k: _CODES[k][self.values[k]] for k in _CODES}

    def fillet_lambda(self):
        """lambda of the double-contact foundation correction: model.lambda, or with
        model.lambda_source = "fem" the value implied by the 2-D FEM coupling of two teeth
        (report.fem.stiffness.implied_lambda), computed once."""
        if self.values["model.lambda_source"] == "value":
            return self.values["model.lambda"]
        if self._fem_lambda is None:
            self._fem_lambda = LAMBDA_SOURCES[self.values["model.lambda_source"]][0](self)
        return self._fem_lambda

    def named_parameters(self, load_N, lam=None):
        """The study in SI under the names of the generated pair functions (mesh_stiffness,
        pair_geometry), with the line-of-action load given (and lambda, default fillet_lambda())."""
        v, codes = self.values, self.option_codes()
        return {
            "z1": v["pinion.teeth"], "z2": v["gear.teeth"], "m": v["pair.module_mm"] * 1e-3,
            "alpha0": math.radians(v["pair.pressure_angle_deg"]), "L": v["pair.face_width_mm"] * 1e-3,
            "E": v["material.youngs_modulus_Pa"], "nu": v["material.poisson_ratio"],
            "r_int1": self.foundation_bore_m("pinion"), "r_int2": self.foundation_bore_m("gear"),
            "ha": v["pair.addendum_coefficient"], "cc": v["pair.clearance_coefficient"],
            "rho": v["pair.cutter_tip_radius_coefficient"],
            "F": load_N,
            "lam": self.fillet_lambda() if lam is None else lam, "driving": codes["pair.driving"], "hertz_form": codes["model.hertz"],
            "uf_convention": codes["model.fillet_uf"], "plane_strain": codes["model.plane"],
            "fillet_foundation": codes["model.fillet_foundation"], "root_profile": codes["model.root"],
        }

    def foundation_bore_m(self, member):
        """The hub bore radius (m) the fillet-foundation term sees: the study's, or, for a bore
        so small that h_f = R_f / r_int exceeds the upper end of the Sainsot fit (7), the bore at
        that end — beyond it the fitted polynomials fall off unphysically (a smaller bore would
        make the tooth softer), while a solid body's foundation no longer depends on the bore.
        ``tvms.check_foundation_domain`` warns where this applies."""
        bore = self.values[f"{member}.hub_bore_radius_mm"] * 1e-3
        z = self.values[f"{member}.teeth"]
        m = self.values["pair.module_mm"] * 1e-3
        r_f = m * (z / 2 - self.values["pair.addendum_coefficient"] - self.values["pair.clearance_coefficient"])
        return max(bore, r_f / generated.MANIFEST["sainsot_validity"]["h_f"][1])

    def mesh_parameters(self, lam=None):
        """The SI parameter vector of generated ``mesh_stiffness`` (lambda: the study's, or ``lam``)."""
        named = self.named_parameters(self.line_of_action_load(), lam)
        return np.array([named[n] for n in generated.spec("mesh_stiffness")["parameters"]], dtype=float)

    def line_of_action_load(self):
        """F = T / R_b of the driving member (N)."""
        member = 2 if self.values["pair.driving"] == "gear" else 1
        return self.values["load.driving_torque_Nm"] / self.geometry[f"base_radius{member}"]

    def _pair_geometry(self):
        named = self.named_parameters(0.0, lam=1.0)   # the geometry depends on neither
        vec = np.array([named[n] for n in generated.spec("pair_geometry")["parameters"]], dtype=float)
        out = generated.evaluate("pair_geometry", [0.0], vec)[0]
        return dict(zip(generated.spec("pair_geometry")["outputs"], out))

    def _check_pair(self):
        g, v = self.geometry, self.values
        for member, i in (("pinion", 1), ("gear", 2)):
            z = v[f"{member}.teeth"]
            if z < g["undercut_limit"]:
                raise StudyError(f"{member}.teeth = {z}: the rack undercuts below {g['undercut_limit']:.2f} teeth "
                                 f"(allowed: {_teeth_from(g['undercut_limit'])} for this rack)")
            if z < g["form_undercut_limit"]:
                limit = (f"the rack's straight flank undercuts below {g['form_undercut_limit']:.2f} teeth "
                         "(z_min = 2 (h_a* + c* - rho* (1 - sin a0)) / sin^2 a0)")
                if v["model.root"] == "trochoid":
                    raise StudyError(f"{member}.teeth = {z}: with model.root = trochoid {limit} (allowed: "
                                     f"{_teeth_from(g['form_undercut_limit'])}, or model.root = classical, which "
                                     "ignores the undercut)")
                warnings.warn(f"{member}.teeth = {z}: {limit}; the tooth is undercut, which model.root = classical "
                              "does not model (its involute runs down to the base circle)", UndercutWarning, stacklevel=3)
            if g[f"tip_thickness{i}"] <= 0:
                raise StudyError(f"{member}.teeth = {z}: the tooth is pointed at the tip (reduce pair.addendum_coefficient)")
            r_root = g[f"root_radius{i}"] * 1e3
            bore = v[f"{member}.hub_bore_radius_mm"]
            rim = 0.5 * v["pair.module_mm"]
            if bore > r_root - rim:
                raise StudyError(f"{member}.hub_bore_radius_mm = {bore:g}: must lie inside the root circle and leave a rim "
                                 f"of at least half a module: (0, {r_root - rim:.3f}] mm (root radius {r_root:.3f} mm)")
        rho_max = g["full_round_tip_radius"]
        if v["pair.cutter_tip_radius_coefficient"] > rho_max * 1.001:
            raise StudyError(f"pair.cutter_tip_radius_coefficient = {v['pair.cutter_tip_radius_coefficient']:g}: "
                             f"must be in [0, {rho_max:.4f}] (full-round c*/(1 - sin a0))")
        h = v["fem.element_size_mm"]
        if h and h < 0.02 * v["pair.module_mm"]:
            raise StudyError(f"fem.element_size_mm = {h:g}: must be 0 (0.1 module) or at least 0.02 module "
                             f"({0.02 * v['pair.module_mm']:.4g} mm); finer meshes do not fit in memory")
        if h > v["pair.module_mm"]:
            raise StudyError(f"fem.element_size_mm = {h:g}: must be at most one module ({v['pair.module_mm']:g} mm) "
                             "to resolve the tooth")
        loaded_contact.check(self)
        eps = g["contact_ratio"]
        if not 1.0 < eps < 2.0:
            raise StudyError(f"pair.addendum_coefficient = {v['pair.addendum_coefficient']:g}: contact ratio {eps:.3f}; "
                             "the model needs 1 < epsilon_alpha < 2 (one or two pairs in contact)")


def _pairs(assignments):
    """KEY=VALUE strings or (key, value) pairs (any iterable of them) as a list of pairs."""
    refused = StudyError(f"overrides = {shown(assignments)}: must be a list of KEY=VALUE strings or (key, value) pairs",
                         key="overrides")
    if isinstance(assignments, (str, bytes, Mapping)):
        raise refused
    try:
        items = list(assignments)
    except TypeError:                           # not iterable (a number, a 0-d array)
        raise refused from None
    pairs = []
    for a in items:
        pair = a if isinstance(a, str) else as_list(a)
        if not isinstance(pair, str) and not (isinstance(pair, list) and len(pair) == 2 and isinstance(pair[0], str)):
            raise StudyError(f"overrides: {shown(a)}: must be a KEY=VALUE string or a (key, value) pair", key="overrides")
        pairs.append(parse_assignment(pair) if isinstance(pair, str) else tuple(pair))
    return pairs


def _apply(values, assignments):
    """``values`` with the ``assignments`` (``_pairs``) applied."""
    values = dict(values)
    for key, value in _pairs(assignments):
        if key not in KEYS:
            raise StudyError(f"{' '.join(str(key).split())[:80]}: unknown study key (`gearfault keys` lists them)")
        values[key] = value
    return values


def load(name_or_path="thesis", overrides=()):
    """Read a study, apply KEY=VALUE overrides, then validate it once (``Study.load``)."""
    return Study.load(name_or_path, overrides)


def _teeth_from(limit):
    """'an integer >= N' for a finite undercut limit, or what a limit without bound means."""
    return f"an integer >= {math.ceil(limit)}" if math.isfinite(limit) else "no number of teeth: every tooth is undercut"
