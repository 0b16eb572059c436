"""analysis.inference and analysis.diagnosis_library: the SNR estimate against records of known
SNR; the Student-t density against scipy's; the interval of a known density; held-out seeds
disjoint from the library's; the cache; and a small library's answer on held-out thesis records
(the full validation, 200 records per pair, is the benchmark tests/test_bench_inference.py)."""
import math

import numpy as np
import pytest

from gearfault.analysis import diagnosis_library as library
from gearfault.analysis import inference

SMALL = {"draws": 4, "healthy_draws": 8, "crack_nodes": (0.1, 0.2, 0.3, 0.4), "selected": ("healthy", "crack (pinion)")}


def test_snr_of_a_periodic_record_in_white_noise():
    rate = 50000.0
    t = np.arange(int(0.5 * rate)) / rate
    x = np.cos(2 * np.pi * 960 * t) + 0.4 * np.cos(2 * np.pi * 1920 * t)
    for snr in (0.0, 20.0):
        sigma = np.sqrt(np.var(x)) / 10 ** (snr / 20)
        noisy = x + np.random.default_rng(int(snr)).normal(0, sigma, t.size)
        assert inference.snr_dB(noisy, rate, 20.0) == pytest.approx(snr, abs=0.3)


def test_student_t_density_is_scipys(rng):
    from scipy import stats
    p = 5
    A = rng.normal(size=(p, p))
    scale = A @ A.T + p * np.eye(p)
    loc, y = rng.normal(size=p), rng.normal(size=p) * 3
    for nu in (3.0, 17.0):
        assert inference.log_t(y, loc, scale, nu) == pytest.approx(stats.multivariate_t(loc, scale, df=nu).logpdf(y),
                                                                   rel=1e-10)


def test_equal_tailed_interval_of_a_gaussian():
    grid = np.linspace(-8, 8, 16001)
    density = np.exp(-grid ** 2 / 2)
    lo, hi = inference.interval(grid, density / density.sum())
    assert (lo, hi) == pytest.approx((-1.6449, 1.6449), abs=2e-3)


def test_held_out_seeds_are_not_the_librarys(thesis):
    st = thesis.with_values({"errors.iso1328_grade": 6, "measurement.sensor": "accelerometer"})
    for seed in (0, 12345):
        lib, _ = library.nuisance(st, 50000.0, (17.5, 22.5), seed)
        held, _ = library.nuisance(st, 50000.0, (17.5, 22.5), library.HELD_OUT_SEEDS + seed)
        assert lib["errors.seed"] < library.HELD_OUT_SEEDS <= held["errors.seed"]
        assert 17.5 <= held["measurement.snr_dB"] <= 22.5
        assert held["measurement.bandwidth_Hz"] != lib["measurement.bandwidth_Hz"]


@pytest.fixture(scope="module")
def small(thesis, tmp_path_factory):
    """A small cached library (healthy, pinion crack at 4 nodes) and four held-out records."""
    import os
    os.environ["GEARFAULT_CACHE"] = str(tmp_path_factory.mktemp("cache"))
    window = 0.1
    try:
        lib, info = library.load_or_build(thesis, 50000.0, window, 20.0, SMALL["draws"], SMALL["healthy_draws"],
                                          selected=SMALL["selected"], crack_nodes=SMALL["crack_nodes"])
        again, info2 = library.load_or_build(thesis, 50000.0, window, 20.0, SMALL["draws"], SMALL["healthy_draws"],
                                             selected=SMALL["selected"], crack_nodes=SMALL["crack_nodes"])
    finally:
        os.environ.pop("GEARFAULT_CACHE")
    records = [(truth, values, inference.held_out(thesis, values, 50000.0, window, 20.0, s)[0])
               for s, (truth, values) in enumerate(2 * [("healthy", {}), ("crack (pinion)", {"fault.crack_mm": 1.6})])]
    return inference.prepare(lib), info, again, info2, records


def test_library_is_cached(small):
    lib, info, again, info2, _ = small
    assert not info["cached"] and info2["cached"] and info2["path"] == info["path"]
    assert all(np.array_equal(a, b) for a, b in zip(lib["features"], again["features"]))
    assert info["draws"] == 8 + 4 * 4


def test_held_out_records_are_recognised_with_the_true_crack_inside_the_interval(small, thesis):
    lib, info, _, _, records = small
    q = library.crack_max_mm(thesis, "pinion")
    for truth, values, f in records:
        out = inference.result(lib, info, f, 20.0, 0.1)
        assert out["most_probable"] == truth
        assert sum(out["posterior"].values()) == pytest.approx(1.0)
        assert (out["probability_healthy"] > 0.5) == (truth == "healthy")
        sev = out["hypotheses"]["crack (pinion)"]["severity"]
        assert sum(sev["density"]) == pytest.approx(1.0)
        match = thesis.with_values(out["hypotheses"][truth]["best_match"])          # a study that re-simulates it
        assert (match["fault.crack_mm"] > 0) == (truth != "healthy") and match["fault.pitting"] == "none"
        if truth != "healthy":           # two records: each inside its 99 % interval (not both in the 90 %: 19 % miss)
            lo, hi = inference.interval(np.array(sev["grid"]), np.array(sev["density"]), 0.99)
            assert lo <= 1.6 <= hi and np.subtract(*sev["interval90"][::-1]) < 0.15 * q
            assert abs(sev["estimate"] - 1.6) < 0.1 * q
            assert out["drivers"][0]["member"] == "pinion" and abs(out["drivers"][0]["z"]) > 3


def test_validate_and_missing_record_are_refused_in_one_line():
    from gearfault_cli import assert_one_line_error, run
    assert_one_line_error(run("diagnose", "--validate", "--records", "0"), "--records = 0")
    assert_one_line_error(run("diagnose", "--validate", "--snr-dB", "500"), "--snr-dB = 500")
    assert_one_line_error(run("diagnose", "--rate-Hz", "5e4", "--speed-Hz", "20"), "--signal: required")


def test_readme_validation_tables_are_the_pinned_runs():
    """The README's validation and mismatch tables are those of the runs pinned in
    tests/pinned/diagnosis_validation.json (written by `invoke diagnosis-validation`,
    recomputed by tests/test_bench_inference.py)."""
    import json
    from pathlib import Path
    root = Path(__file__).resolve().parent
    runs = json.loads((root / "pinned" / "diagnosis_validation.json").read_text())
    readme = (root.parent / "README.md").read_text()
    assert inference.summary_markdown(runs) in readme
    assert inference.mismatch_markdown(runs) in readme


def test_the_23_57_pairs_cracks_are_mostly_read_as_crack_and_pitting():
    """The README's account of the 23/57 pair's run (Diagnosis): most of its pinion cracks are read
    as crack + pitting of the pinion, none as another member's fault or as healthy, and the crack
    hypothesis' own estimate is within 2 % of q_max."""
    import json
    from pathlib import Path
    run = json.loads((Path(__file__).resolve().parent / "pinned" / "diagnosis_validation.json").read_text())[
        "23/57 pair, pinion driving"]
    row = dict(zip(run["labels"], run["confusion"][run["labels"].index("crack (pinion)")]))
    assert row["crack + pitting (pinion)"] > sum(row.values()) / 2
    assert row["crack + pitting (pinion)"] + row["crack (pinion)"] == sum(row.values())
    assert run["severity_mae"]["crack"]["percent_of_max"] < 2.0


def test_records_of_one_operating_point_share_a_library(thesis):
    assert inference.library_speed(thesis, 20.13) == 20.0 == inference.library_speed(thesis, 19.81)
    assert inference.library_speed(thesis, 25.37) == 25.4
    x = np.zeros(50000)                       # 1 s: the window is two revolutions of the library's gear speed
    assert inference.window_of(thesis, x, 50000.0, inference.library_speed(thesis, 20.13)) == 0.1
