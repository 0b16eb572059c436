"""Physics of the healthy TVMS: load sharing, lambda, Table 2, other pairs."""
import math

import numpy as np
import pytest

from gearfault.engine import calibration, references, study as study_mod, tvms

COMPONENTS = ("bending", "shear", "axial", "fillet")


def pair_deflections(r):
    d = []
    for pair in (1, 2):
        c = sum(r[f"pair{pair}_{n}_compliance"] for n in COMPONENTS) + r[f"pair{pair}_hertz_compliance"]
        d.append(c * r[f"pair{pair}_load"])
    return d


@pytest.mark.parametrize("hertz", ["linear", "nonlinear", "thesis"])
def test_double_contact_pairs_deflect_equally_and_carry_the_load(thesis, hertz):
    st = thesis.with_overrides([("model.hertz", hertz)])
    theta = np.linspace(0, tvms.zones(st)["double_zone_rad"] * 0.999, 50)
    r = tvms.mesh_stiffness(st, theta)
    assert np.all(r["double_contact"] == 1)
    np.testing.assert_allclose(r["pair1_load"] + r["pair2_load"], st.line_of_action_load(), rtol=1e-14)
    d1, d2 = pair_deflections(r)
    np.testing.assert_allclose(d1, d2, rtol=1e-12)
    np.testing.assert_allclose(r["stiffness"], st.line_of_action_load() / d1, rtol=1e-12)


def test_nonlinear_hertz_shares_differ_from_a_fixed_split(thesis):
    r = tvms.mesh_stiffness(thesis, [math.radians(0.3)])
    share = r["pair1_load"][0] / thesis.line_of_action_load()
    assert abs(share - 0.5) > 0.05          # not a 50/50 guess
    lin = tvms.mesh_stiffness(thesis.with_overrides([("model.hertz", "linear")]), [math.radians(0.3)])
    k1, k2 = lin["pair1_stiffness"][0], lin["pair2_stiffness"][0]
    assert lin["pair1_load"][0] / thesis.line_of_action_load() == pytest.approx(k1 / (k1 + k2), rel=1e-12)


def test_table2_at_its_claimed_deviation(thesis):
    """Table 2 beside the thesis study's references, as the README prints it: Q 3.6502 (+0.01 %,
    lambda is fitted on it), P 2.1651 (+0.23 %, independent of lambda)."""
    refs = {r.label: r for r in references.matching(thesis.references, "tvms_N_per_m")}
    assert set(refs) == {"Q", "P"}
    for point, printed, deviation in (("Q", 3.6502, 0.01), ("P", 2.1651, 0.23)):
        k = calibration.stiffness_at(thesis, refs[point].where["angle_deg"])
        assert round(k / 1e8, 4) == printed, point
        assert round(100 * (k / refs[point].value - 1), 2) == deviation, point


def test_study_lambda_is_the_calibrated_value(thesis):
    """The thesis study's lambda is what `gearfault calibrate` finds (rounded to 3 decimals)."""
    assert calibration.calibrate_lambda(thesis) == pytest.approx(thesis["model.lambda"], abs=6e-4)


def test_lambda_acts_in_double_contact_only(thesis):
    soft = thesis.with_overrides([("model.lambda", 0.8)])
    q, p = (math.radians(a) for a in thesis["evaluation.angles_deg"])
    a, b = tvms.mesh_stiffness(thesis, [q, p])["stiffness"], tvms.mesh_stiffness(soft, [q, p])["stiffness"]
    assert b[0] < a[0]
    assert b[1] == a[1]


def test_tvms_repeats_every_mesh_period(thesis):
    period = tvms.zones(thesis)["mesh_period_rad"]
    theta = np.linspace(0.001, period - 0.001, 37)
    k0 = tvms.mesh_stiffness(thesis, theta)["stiffness"]
    k5 = tvms.mesh_stiffness(thesis, theta + 5 * period)["stiffness"]
    np.testing.assert_allclose(k0, k5, rtol=1e-9)


def test_which_gear_drives_mirrors_the_path_of_contact(thesis):
    """Swapping the driver reverses the path: k_gear(s) = k_pinion(g_alpha - s) with the same
    load per pair (linear Hertz makes the equal-load comparison exact)."""
    lin = thesis.with_overrides([("model.hertz", "linear")])
    pin = lin.with_overrides([("pair.driving", "pinion"), ("load.driving_torque_Nm", 30.06 * 19 / 48)])
    g = lin.geometry
    s = np.linspace(0.0005, g["base_pitch"] - 0.0005, 9)
    k_gear = tvms.mesh_stiffness(lin, s / g["base_radius2"])["stiffness"]
    # mirrored position g - s, then shifted into the first mesh period
    mirrored = (g["contact_path_length"] - s) % g["base_pitch"]
    k_pin = tvms.mesh_stiffness(pin, mirrored / g["base_radius1"])["stiffness"]
    np.testing.assert_allclose(k_gear, k_pin, rtol=1e-12)


@pytest.mark.parametrize("z1,z2,module_mm", [(18, 30, 2.0), (25, 41, 3.0), (30, 42, 3.175), (40, 80, 5.0),
                                              (19, 48, 3.2), (50, 120, 1.5), (60, 61, 8.0)])
def test_other_pairs_give_sensible_stiffness(z1, z2, module_mm):
    rf = lambda z: module_mm * (z / 2 - 1.25)
    st = study_mod.load("thesis", [f"pinion.teeth={z1}", f"gear.teeth={z2}", f"pair.module_mm={module_mm}",
                                   f"pinion.hub_bore_radius_mm={0.5 * rf(z1)}", f"gear.hub_bore_radius_mm={0.5 * rf(z2)}"])
    s = tvms.summary(st)
    iso = s["iso6336"]
    assert s["double_zone_mean_N_per_m"] > 1.3 * s["single_zone_mean_N_per_m"]
    # ISO c_gamma_alpha is a plausibility band for the PE mean, not a target
    assert 0.5 < s["mean_N_per_m"] / iso["mesh_stiffness_N_per_m"] < 2.0


@pytest.mark.parametrize("plane", ["stress", "strain"])
def test_weber_approach_is_the_axis_strain_integral_under_hertz_pressure(plane):
    """Weber's term re-derived: the approach from the surface to depth d is the integral of the
    axis strain (sigma_z - nu' sigma_x)/E' under the Hertz pressure p0 sqrt(1 - x^2/b^2) (axis
    stresses: Johnson 1985 §4.2), exact in sympy, then expanded for d >> b."""
    import sympy as sp
    from gearfault.derive import hertz
    z, d, b, P, E_, nu_ = sp.symbols("z d b P E' nu'", positive=True)
    p0 = 2 * P / (sp.pi * b)                       # P = pi p0 b / 2 per unit face width
    sigma_z = -p0 * b / sp.sqrt(b ** 2 + z ** 2)
    sigma_x = -p0 * ((b ** 2 + 2 * z ** 2) / (b * sp.sqrt(b ** 2 + z ** 2)) - 2 * z / b)
    approach = -sp.integrate((sigma_z - nu_ * sigma_x) / E_, (z, 0, d))
    R, L, F = sp.symbols("R L F", positive=True)
    weber_one_body = hertz.weber_deflection(F, L, E_, nu_, 2 * R, 2 * R, d, d) / 2
    b_of_load = sp.sqrt(8 * F * R / (sp.pi * L * E_))          # 1/R = 1/(2R) + 1/(2R)
    exact = approach.subs(P, F / L).subs(b, b_of_load).rewrite(sp.log)
    assert sp.limit(sp.expand_log(exact - weber_one_body, force=True), d, sp.oo) == 0
    # and numerically at a finite depth: the neglected terms are O((b/d)^2)
    vals = {F: 400.0, L: 0.016, E_: 2.068e11 if plane == "stress" else 2.068e11 / 0.91,
            nu_: 0.3 if plane == "stress" else 0.3 / 0.7, R: 0.01, d: 3e-3}
    rel = float(((exact - weber_one_body) / weber_one_body).subs(vals))
    assert abs(rel) < 1e-3


def test_study_option_codes_are_the_codes_derive_branches_on():
    """engine.study maps option names to the integer codes of the generated functions without
    importing derive/ (the layer rule): its table must equal derive's."""
    from gearfault.derive import crack, foundation, hertz
    codes = study_mod._CODES
    assert codes["model.hertz"] == hertz.FORMS
    assert codes["model.fillet_uf"] == foundation.UF_CONVENTIONS
    assert codes["model.fillet_foundation"] == foundation.FOUNDATIONS
    assert codes["fault.crack_convention"] == crack.CRACK_CONVENTIONS
    assert codes["fault.crack_rule"] == crack.CRACK_RULES
    assert codes["fault.crack_fillet"] == crack.FILLET_EFFECTS


def test_kept_evaluations_are_the_generated_functions_own_and_private(thesis):
    """tvms keeps evaluations per process (tvms._outputs): a repeated curve equals the generated
    function called directly, a caller's change to one result reaches no other, and a study that
    differs in one value (load, crack) is evaluated anew."""
    from gearfault import generated
    theta = np.linspace(0.0, 2 * thesis.geometry["mesh_period"], 201)
    tvms._outputs.cache_clear()
    tvms.mesh_stiffness(thesis, theta)["stiffness"][:] = 0.0
    kept = tvms.mesh_stiffness(thesis, theta)
    direct = generated.evaluate("mesh_stiffness", theta, thesis.mesh_parameters())
    assert tvms._outputs.cache_info().hits == 1
    assert np.array_equal(kept["stiffness"], direct[:, tvms.OUTPUTS.index("stiffness")])
    heavier = tvms.mesh_stiffness(thesis.with_values({"load.driving_torque_Nm": 2 * thesis["load.driving_torque_Nm"]}), theta)
    assert not np.array_equal(heavier["stiffness"], kept["stiffness"])      # load-dependent Hertz stiffness
    cracks = [tvms.mesh_stiffness(thesis.with_values({"fault.crack_mm": mm}), theta)["stiffness"] for mm in (1.6, 2.66)]
    assert cracks[1].min() < cracks[0].min() < kept["stiffness"].min()
