"""Many pits on one flank (derive.pitting's entry array, CAPACITY entries, through the one
section formula of derive.compound): a 36-defect layout of ellipses and rectangles of their own
sizes and depths against the polygon of the notched section (Green's theorem) and the chord
widths against a raster of the face, and the generated tooth against the polygon-section beam of
tests/test_independent_tooth.py (scipy quad piece by piece between all pit edges, no derive/
code); the instances of the generated model (derive.pitting.CAPACITIES) against each other."""
import functools
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad
from scipy.optimize import brentq

import reference_model
from gearfault.derive import compound, pitting
from gearfault.derive.symbols import sym
from gearfault.engine import faults
from test_independent_tooth import (TEETH, _as_slots, defect_chords, faulty_parameters, notched, polygon_section,
                                    raster_width, toolkit)

PIECE_QUAD = dict(epsabs=0.0, epsrel=1e-12, limit=200)


def field(t, count=36, seed=3):
    """``count`` non-overlapping defects (S_k, a, b, depth, shape, [face centre]) within +-1.3 mm
    of the pitch point and across the face: semi-axes 0.25-0.7 mm, depths 0.15-0.6 mm, every
    sixth a rectangle; drawn by rejection on the defects' bounding boxes."""
    rng = np.random.default_rng(seed)
    S_p, out = t.arc(t.rp), []
    while len(out) < count:
        a, b = rng.uniform(0.25e-3, 0.7e-3, 2)
        S = S_p + rng.uniform(-1.3e-3 + a, 1.3e-3 - a)
        z = rng.uniform(b + 1e-5, t.L - b - 1e-5)
        if all(abs(S - o[0]) >= a + o[1] or abs(z - o[5][0]) >= b + o[2] for o in out):
            shape = "rectangle" if len(out) % 6 == 5 else "ellipse"
            out.append((S, a, b, rng.uniform(0.15e-3, 0.6e-3), shape, [z]))
    return out


def section_of(h, top, S, defects, L):
    """(A, I) of derive.compound.section with the defects' PitSums (derive.pitting) at arc S."""
    a, Rb, alpha2 = sp.Symbol("a_s"), 0.02, 0.1
    at = alpha2 - math.sqrt(2 * S / Rb)
    entries = [(S_k, a_k, b_k, d, 1 if shape == "rectangle" else 0, len(c)) for S_k, a_k, b_k, d, shape, c in defects]
    A, I = compound.section(h, top, (), pitting.removed_moments(a, h, top, entries))
    values = {sym("Rb"): Rb, sym("alpha2"): alpha2, sym("L"): L}
    return tuple(reference_model.compile_expression(sp.sympify(e).subs(values), [a])(at) for e in (A, I))


def test_section_of_many_defects_equals_the_polygon_and_the_chords_a_raster():
    """At flank positions across the pitted band and every regime of the crack-tip plane: A and I
    of the 36-defect section against the polygon of the strip with each defect's notch of its own
    depth; the width the defects take against a raster of the face."""
    t = TEETH["48T (from the root circle)"]
    defects = field(t)
    h, S_p = 2.4e-3, t.arc(t.rp)
    crossed = 0
    for S in S_p + np.linspace(-1.25e-3, 1.25e-3, 9):
        chords = [(z0, z1, dfc[3]) for dfc in defects for z0, z1 in defect_chords(S, dfc)]
        crossed = max(crossed, len(chords))
        assert sum(z1 - z0 for z0, z1, _ in chords) == pytest.approx(raster_width(S, defects, t.L), rel=1e-4, abs=1e-7)
        for top in (h, h - 0.3e-3, h - 0.7e-3, -0.2e-3):
            A, I = section_of(h, top, S, defects, t.L)
            Ap, _, Ip = polygon_section(notched(t.L, -h, top, [(z0, z1, max(top - (h - d), 0.0)) for z0, z1, d in chords]))
            assert A == pytest.approx(Ap, rel=1e-12, abs=0) and I == pytest.approx(Ip, rel=1e-10, abs=0), (S, top)
    assert crossed >= 5                      # sections cross several defects at once


def beam(t, rc, section, breaks):
    """(bending, shear, axial) compliance of the polar-involute beam (test_independent_tooth)
    with ``section(x, y, r)``, by quad on each piece between consecutive break radii. The three
    quads meet at the same nodes (two thirds of the calls): each radius's section is computed once."""
    dens = t.densities(rc)
    edges = [t.r_low] + sorted(b for b in set(breaks) if t.r_low < b < rc) + [rc]
    sections = {}

    def on_involute(r, k):
        x, y = t.point(r)
        if r not in sections:
            sections[r] = section(x, y, r)
        return dens(x, *sections[r])[k] * t.dpoint(r)[0]
    return np.array([sum(quad(on_involute, u, v, args=(k,), **PIECE_QUAD)[0] for u, v in zip(edges[:-1], edges[1:]))
                     for k in range(3)])


def in_lanes(slots):
    """The slots placed in the lanes of the laned instance (engine.faults.lane_order; empty slots
    repeat the first one with count 0), as engine.faults.padded_slots does for more than 16."""
    order = faults.lane_order([(s[0] - s[1], s[0] + s[1]) for s in slots])
    assert order is not None
    out = [None] * faults.CAPACITY
    for slot, k in zip(slots, order):
        out[k] = slot
    return [s if s is not None else (*slots[0][:5], 0) for s in out]


@functools.lru_cache(maxsize=None)
def polygon_beams(crack):
    """(radii, [(bending, shear, axial) at each]) of the 48T tooth with field()'s 36 defects and a
    30 deg crack of ``crack`` m (mohammed rule): the beam whose every section is the notched
    polygon, integrated by quad between all pit edges (and the crack's, and where the crack plane
    meets each defect's bottom). It does not depend on the slots' order: computed once per crack."""
    t = TEETH["48T (from the root circle)"]
    defects = field(t)
    h_q = t.point(t.Rf)[1] - crack * math.sin(math.radians(30.0))

    def section(x, y, r):
        top = min(y, h_q) if crack else y
        S = t.arc(r)
        chords = [(z0, z1, dfc[3]) for dfc in defects for z0, z1 in defect_chords(S, dfc)]
        A, _, I = polygon_section(notched(t.L, -y, top, [(z0, z1, max(top - (y - d), 0.0)) for z0, z1, d in chords]))
        return A, I, polygon_section(notched(t.L, -y, y, chords))[0]
    edges = [t.radius_at_arc(dfc[0] + sign * dfc[1]) for dfc in defects for sign in (-1, 1)]
    if crack:
        edges.append(brentq(lambda r: t.point(r)[1] - h_q, t.Rf, t.Ra))
        for dfc in defects:
            meets = lambda r: t.point(r)[1] - h_q - dfc[3]
            if meets(t.Rf) < 0 < meets(t.Ra):
                edges.append(brentq(meets, t.Rf, t.Ra))
    radii = [t.rp - 0.5 * t.m, t.radius_at_arc(t.arc(t.rp) - 0.4e-3), t.rp + 0.3 * t.m, t.rp + 0.8 * t.m]
    return radii, [beam(t, r, section, edges) for r in radii]


@pytest.mark.parametrize("crack", [0.0, 1.2e-3])
@pytest.mark.parametrize("order", ["drawn", "lanes"])
def test_many_pit_tooth_equals_the_beam_with_polygon_sections(crack, order):
    """The generated tooth with the 36 defects, with and without a 30 deg crack (mohammed rule),
    in the order drawn (the 64-entry instance sums every entry at every node) and placed in lanes
    (the laned instance: one entry per lane and piece), against the beam whose every section is
    the notched polygon (polygon_beams); the Hertz width lost at the contact point against a
    raster of the face."""
    t = TEETH["48T (from the root circle)"]
    defects = field(t)
    slots = _as_slots(defects) if order == "drawn" else in_lanes(_as_slots(defects))
    radii, expected = polygon_beams(crack)
    ours = toolkit("faulty_tooth_compliance", [t.load_angle(r) for r in radii],
                   faulty_parameters(t, crack, 30.0, "length", "mohammed", pits=slots))
    for i, r in enumerate(radii):
        for k, comp in enumerate(("bending", "shear", "axial")):
            assert ours[comp][i] == pytest.approx(expected[i][k], rel=1e-9, abs=0), (comp, r)
        assert ours["contact_lost_width"][i] == pytest.approx(raster_width(t.arc(r), defects, t.L), rel=1e-4, abs=1e-7)


def test_instances_agree_where_their_capacities_overlap():
    """Three defects run the 3-entry instance; the same three with a 4th (or 17th) entry that
    removes nothing measurable (count 1e-12, at the tip) run the 16- (64-) entry instance, whose
    quadrature pieces differ: the compliances agree to the quadrature's accuracy."""
    t = TEETH["48T (from the root circle)"]
    three = _as_slots(field(t, count=3, seed=1))
    tip = t.arc(t.Ra) - 0.3e-3
    faint = [(tip, 0.1e-3, 0.1e-3, 0.05e-3, 0, 1e-12)]
    radii = [t.rp - 0.4 * t.m, t.rp, t.rp + 0.6 * t.m]
    angles = [t.load_angle(r) for r in radii]
    for crack in (0.0, 1.2e-3):
        base = toolkit("faulty_tooth_compliance", angles, faulty_parameters(t, crack, 30.0, "length", "mohammed", pits=three))
        for pad in (1, 14):
            pits = three + [(0.0, 1e-3, 1e-3, 1e-3, 0, 0)] * (pad - 1) + faint
            more = toolkit("faulty_tooth_compliance", angles, faulty_parameters(t, crack, 30.0, "length", "mohammed", pits=pits))
            for comp in ("bending", "shear", "axial"):
                np.testing.assert_allclose(more[comp], base[comp], rtol=1e-11, atol=0, err_msg=f"{comp} {pad}")


def test_laned_instance_equals_the_full_array():
    """The 36 defects in lanes run the laned instance, the same slots in the order drawn (two
    overlapping defects share a lane) the full 64-entry one, on the same quadrature pieces: the
    compliances agree to rounding at contact points
    across and beyond the pitted band, with and without a crack; the lanes are those of
    derive.pitting."""
    assert faults.LANES == pitting.LANES and faults.CAPACITY == pitting.CAPACITY
    t = TEETH["48T (from the root circle)"]
    drawn = _as_slots(field(t))
    assert faults.lane_order([(s[0] - s[1], s[0] + s[1]) for s in drawn], lanes=4) is None     # more overlap than 4 lanes
    same = drawn + [(*drawn[0][:5], 0)] * (pitting.CAPACITY - len(drawn))     # in_lanes' slots, the order drawn
    entries = [pitting.entry_symbols(k + 1) for k in range(pitting.CAPACITY)]
    condition = pitting.lanes_apart(entries)
    padded = lambda slots: slots + [(0.0, 1e-3, 1e-3, 1e-3, 0, 0)] * (pitting.CAPACITY - len(slots))
    holds = lambda slots: bool(condition.xreplace({s: sp.Float(v) for e, slot in zip(entries, padded(slots)) for s, v in zip(e, slot)}))
    assert holds(in_lanes(drawn)) and not holds(drawn) and not holds(same)       # which instance runs
    angles = [t.load_angle(r) for r in np.linspace(t.rp - 0.6 * t.m, t.rp + 0.9 * t.m, 7)]
    for crack in (0.0, 1.2e-3):
        full = toolkit("faulty_tooth_compliance", angles, faulty_parameters(t, crack, 30.0, "length", "mohammed", pits=same))
        laned = toolkit("faulty_tooth_compliance", angles, faulty_parameters(t, crack, 30.0, "length", "mohammed",
                                                                             pits=in_lanes(drawn)))
        for comp in ("bending", "shear", "axial", "fillet", "contact_lost_width"):
            np.testing.assert_allclose(laned[comp], full[comp], rtol=1e-13, atol=0, err_msg=comp)
