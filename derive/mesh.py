"""Tooth-pair compliance, load sharing and the time-varying mesh stiffness (TVMS).

One pair in contact is a series of springs (thesis §2.2; Tian 2004):

    1/k_pair = delta_h(F_i)/F_i + sum over pinion and gear tooth of (1/k_b + 1/k_s + 1/k_a + 1/K_f)

with K_f = lambda k_f in double contact (thesis §2.2). In double contact both pairs deflect
equally and carry the whole load:

    C_1 F_1 + b F_1^p = C_2 F_2 + b F_2^p,   F_1 + F_2 = F,

solved for F_1 (an implicit equation, solved to convergence by codegen); the mesh stiffness is
k = F / delta = sum_i F_i / delta (thesis §2.2, k_total). With a linear Hertz law the shares
are the familiar F_i = F k_i / sum k.

The driving-gear rotation theta is measured from the instant a tooth pair engages; over a
mesh period 2 pi / z_drive that pair sits at s = R_b,drive theta on the path of contact and the
preceding pair at s + p_b while s + p_b <= g_alpha (double contact).
"""
from collections import OrderedDict
from dataclasses import dataclass, field

import sympy as sp

from derive import beam, foundation, geometry, hertz
from derive.symbols import sym

# per-tooth symbols
alpha1, z, r_int = sym("alpha1"), sym("z"), sym("r_int")
m, alpha0, ha, cc, rho = sym("m"), sym("alpha0"), sym("ha"), sym("cc"), sym("rho")
E, nu, L = sym("E"), sym("nu"), sym("L")
uf, ps, hz, drv = sym("uf_convention"), sym("plane_strain"), sym("hertz_form"), sym("driving")
Rb, Rf, alpha2, alpha3, alpha5 = sym("Rb"), sym("Rf"), sym("alpha2"), sym("alpha3"), sym("alpha5")
theta_f = sym("theta_f")
# pair symbols
theta, z1, z2, r_int1, r_int2 = sym("theta"), sym("z1"), sym("z2"), sym("r_int1"), sym("r_int2")
F, Fi, lam = sym("F"), sym("Fi"), sym("lam")

COMPONENTS = ("bending", "shear", "axial", "fillet")

TOOTH_PARAMETERS = OrderedDict([
    ("z", z), ("r_int", r_int), ("m", m), ("alpha0", alpha0), ("ha", ha), ("cc", cc), ("rho", rho),
    ("E", E), ("nu", nu), ("L", L), ("uf_convention", uf), ("plane_strain", ps),
])
MESH_PARAMETERS = OrderedDict([
    ("z1", z1), ("z2", z2), ("m", m), ("alpha0", alpha0), ("L", L), ("E", E), ("nu", nu),
    ("r_int1", r_int1), ("r_int2", r_int2), ("ha", ha), ("cc", cc), ("rho", rho), ("F", F),
    ("lam", lam), ("driving", drv), ("hertz_form", hz), ("uf_convention", uf), ("plane_strain", ps),
])

#: Compliance components of one tooth, called from the mesh model as c(alpha1, z, r_int).
TOOTH_FUNCTIONS = {name: sp.Function(f"c_{name}") for name in COMPONENTS}


@dataclass
class Model:
    """A symbolic model for codegen: a point variable (evaluated many times per call), named
    parameters (shared by the points), ordered intermediate definitions, optionally one
    implicit unknown with its residual and bracket, and named outputs."""
    name: str
    point: sp.Symbol
    parameters: OrderedDict
    definitions: OrderedDict
    outputs: OrderedDict
    unknown: sp.Symbol = None
    residual: sp.Expr = None
    bracket: tuple = None
    guess: sp.Expr = None
    calls: dict = field(default_factory=dict)


def tooth_definitions():
    """Geometry of one tooth from its tooth count and the rack (derive.geometry)."""
    return OrderedDict([
        (Rb, geometry.base_radius(z, m, alpha0)),
        (Rf, geometry.root_radius(z, m, ha, cc)),
        (alpha2, geometry.half_tooth_angle_base(z, alpha0)),
        (alpha3, sp.asin(Rb * sp.sin(alpha2) / Rf)),
        # alpha_5 = alpha_2 when R_f <= R_b: the root circle is then below the involute start
        (alpha5, alpha2 - sp.sqrt(sp.Max((Rf / Rb) ** 2 - 1, 0))),
        (theta_f, geometry.root_half_angle(z, alpha0, ha, rho)),
    ])


def tooth_model():
    """Bending, shear, axial (derive.beam) and fillet-foundation (derive.foundation) compliance
    of one tooth loaded at load angle alpha_1."""
    E_tooth = sp.Piecewise((E / (1 - nu ** 2), ps > sp.Rational(1, 2)), (E, True))
    outs = OrderedDict(beam.tooth_compliances(E_tooth=E_tooth))
    d, h = beam.contact_point()
    x_root = sp.Piecewise((Rf * sp.cos(alpha3), Rf < Rb), (beam.involute_centre_coordinate(alpha5), True))
    r_contact = Rb * sp.sqrt(1 + (alpha1 + alpha2) ** 2)
    u_f = foundation.load_line_offset(d, h, x_root, r_contact, Rf, uf)
    outs["fillet"] = foundation.foundation_compliance(u_f, 2 * Rf * theta_f, Rf / r_int, theta_f)
    return Model("tooth_compliance", alpha1, TOOTH_PARAMETERS, tooth_definitions(), outs)


def _pair(s_pos):
    """Load angles (pinion, gear) of the pair at path position s_pos."""
    l1, l2 = geometry.tangent_distances(s_pos, z1, z2, drv, m, alpha0, ha)
    return geometry.load_angle(l1, z1, alpha0), geometry.load_angle(l2, z2, alpha0)


def _tooth_sum(a_pinion, a_gear, fillet_factor):
    """Tooth-side compliance of a pair: both teeth, fillet term scaled by fillet_factor."""
    total = 0
    for name, fn in TOOTH_FUNCTIONS.items():
        factor = fillet_factor if name == "fillet" else 1
        total += factor * (fn(a_pinion, z1, r_int1) + fn(a_gear, z2, r_int2))
    return total


def mesh_model():
    """TVMS at the driving-gear rotation theta (one mesh period, repeated)."""
    z_drv = sp.Piecewise((z2, drv > sp.Rational(1, 2)), (z1, True))
    period = 2 * sp.pi / z_drv
    pb = geometry.base_pitch(m, alpha0)
    g_alpha = geometry.contact_path_length(z1, z2, m, alpha0, ha)
    s, double = sym("s"), sp.Symbol("n_2", real=True)
    a1p, a1g, a2p, a2g = sp.symbols("alpha_1^{p1} alpha_1^{g1} alpha_1^{p2} alpha_1^{g2}", real=True)
    C1, C2, b, p = sp.symbols("C_1 C_2 b_h p_h", positive=True)
    defs = OrderedDict()
    # angles within 1e-9 of a period below a period boundary count as the boundary (engagement)
    cycles = sp.floor(theta / period + sp.Rational(1, 10 ** 9))
    defs[s] = geometry.base_radius(z_drv, m, alpha0) * sp.Max(theta - period * cycles, 0)
    defs[double] = sp.Piecewise((1, s + pb <= g_alpha), (0, True))
    defs[a1p], defs[a1g] = _pair(s)
    defs[a2p], defs[a2g] = _pair(sp.Min(s + pb, g_alpha))
    factor = foundation.double_contact_factor(double)
    defs[C1], defs[C2] = _tooth_sum(a1p, a1g, factor), _tooth_sum(a2p, a2g, factor)
    defs[b], defs[p] = hertz.deflection_law(hz)
    F1 = sym("Fi")
    F2 = F - F1
    residual = C1 * F1 + b * F1 ** p - (C2 * F2 + b * F2 ** p)
    share1 = sp.Piecewise((F1, double > sp.Rational(1, 2)), (F, True))
    delta = C1 * share1 + b * share1 ** p
    outs = OrderedDict()
    outs["stiffness"] = F / delta
    outs["pair1_stiffness"] = share1 / delta
    outs["pair2_stiffness"] = (F - share1) / delta
    outs["pair1_load"] = share1
    outs["pair2_load"] = F - share1
    outs["double_contact"] = double
    outs["path_position"] = s
    outs["alpha1_pinion_pair1"], outs["alpha1_gear_pair1"] = a1p, a1g
    outs["alpha1_pinion_pair2"], outs["alpha1_gear_pair2"] = a2p, a2g
    for pair, (ap, ag, load) in {1: (a1p, a1g, share1), 2: (a2p, a2g, F - share1)}.items():
        for name, fn in TOOTH_FUNCTIONS.items():
            k = factor if name == "fillet" else 1
            outs[f"pair{pair}_{name}_compliance"] = k * (fn(ap, z1, r_int1) + fn(ag, z2, r_int2))
        outs[f"pair{pair}_hertz_compliance"] = b * sp.Max(load, F * sp.Rational(1, 10**6)) ** (p - 1)
    return Model("mesh_stiffness", theta, MESH_PARAMETERS, defs, outs,
                 unknown=F1, residual=residual, bracket=(0, F), guess=F * C2 / (C1 + C2),
                 calls={"tooth_compliance": TOOTH_FUNCTIONS})


def geometry_model():
    """Derived pair geometry used for validation, tables and the angle conventions."""
    z_drv = sp.Piecewise((z2, drv > sp.Rational(1, 2)), (z1, True))
    pb = geometry.base_pitch(m, alpha0)
    g_alpha = geometry.contact_path_length(z1, z2, m, alpha0, ha)
    outs = OrderedDict()
    for i, (zi, ri) in {1: (z1, r_int1), 2: (z2, r_int2)}.items():
        outs[f"base_radius{i}"] = geometry.base_radius(zi, m, alpha0)
        outs[f"root_radius{i}"] = geometry.root_radius(zi, m, ha, cc)
        outs[f"tip_radius{i}"] = geometry.tip_radius(zi, m, ha)
        outs[f"pitch_radius{i}"] = geometry.pitch_radius(zi, m)
        outs[f"alpha2_{i}"] = geometry.half_tooth_angle_base(zi, alpha0)
        outs[f"theta_f{i}"] = geometry.root_half_angle(zi, alpha0, ha, rho)
        outs[f"h_f{i}"] = geometry.root_radius(zi, m, ha, cc) / ri
        # normalised tooth thickness at the tip: (alpha1 + alpha2) cos(alpha1) - sin(alpha1) > 0
        a1_tip = geometry.tip_reach(zi, m, alpha0, ha) / geometry.base_radius(zi, m, alpha0) - geometry.half_tooth_angle_base(zi, alpha0)
        outs[f"tip_thickness{i}"] = 2 * geometry.base_radius(zi, m, alpha0) * (
            (a1_tip + geometry.half_tooth_angle_base(zi, alpha0)) * sp.cos(a1_tip) - sp.sin(a1_tip))
    outs["contact_ratio"] = g_alpha / pb
    outs["contact_path_length"] = g_alpha
    outs["base_pitch"] = pb
    outs["line_of_action_length"] = geometry.line_of_action_length(z1, z2, m, alpha0)
    outs["mesh_period"] = 2 * sp.pi / z_drv
    outs["double_zone_angle"] = (g_alpha - pb) / geometry.base_radius(z_drv, m, alpha0)
    outs["tooth_count_boundary"] = geometry.tooth_count_boundary(ha, cc, alpha0)
    outs["undercut_limit"] = geometry.undercut_limit(ha, alpha0)
    outs["full_round_tip_radius"] = geometry.full_round_tip_radius(cc, alpha0)
    return Model("pair_geometry", None, MESH_PARAMETERS, OrderedDict(), outs)


MODELS = (tooth_model, mesh_model, geometry_model)
