"""The gearfault console script: output forms and one-line errors with exit status 2."""
import json

import pytest

from gearfault_cli import assert_one_line_error, minimal_study, run
from gearfault import cli
from gearfault.engine import study as study_mod


def test_json_output_has_equal_length_angle_and_stiffness_lists():
    done = run("tvms", "--at-deg", "1.94", "5.24", "--json")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["angle_deg"] == [1.94, 5.24]
    assert len(out["stiffness_N_per_m"]) == 2
    assert out["options"]["hertz"] == "thesis" and out["options"]["driving"] == "gear"
    assert {"single_stiffness_N_per_m", "mesh_stiffness_N_per_m", "resonance_pinion_Hz", "resonance_ratio_low_load",
            "resonance_regime_low_load"} <= set(out["summary"]["iso6336"])


def test_points_sample_one_revolution(capsys):
    assert cli.main(["tvms", "--points", "96", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["angle_deg"]) == 96 and out["angle_deg"][1] == pytest.approx(3.75)


def test_readable_table_and_set_override(capsys):
    assert cli.main(["tvms", "--set", "model.hertz=linear", "--at-deg", "1.94"]) == 0
    text = capsys.readouterr().out
    assert "model.hertz = linear" in text and "ISO 6336-1" in text and "double" in text
    # the header lists every model option in force (tvms.options_in_force)
    assert "model.root = classical" in text and "model.fillet_foundation = sainsot" in text


@pytest.mark.parametrize("args,needle", [
    (["--set", "pinion.teeth=12"], "pinion.teeth = 12"),
    (["--set", "gear.teeth=0"], "gear.teeth = 0"),
    (["--set", "pair.module_mm=-3"], "pair.module_mm = -3"),
    (["--set", "pair.face_width_mm=0"], "pair.face_width_mm = 0"),
    (["--set", "material.poisson_ratio=0.5"], "material.poisson_ratio = 0.5: must be a number in (0, 0.5)"),
    (["--set", "material.poisson_ratio=0"], "material.poisson_ratio"),
    (["--set", "gear.hub_bore_radius_mm=80"], "gear.hub_bore_radius_mm = 80: must lie inside the root circle"),
    (["--set", "pinion.colour=red"], "pinion.colour: unknown study key"),
    (["--set", "pair.module_mm"], "--set expects KEY=VALUE"),
    (["--set", "model.hertz=quadratic"], 'model.hertz = \'quadratic\': must be one of "linear", "nonlinear", "thesis"'),
    (["--set", "pair.addendum_coefficient=0.3"], "contact ratio"),
    (["--study", "nonexistent"], "--study nonexistent"),
    (["--points", "0"], "--points = 0"),
    (["--points", "1000000000"], "--points = 1000000000: must be an integer in [1, 2000000]"),
    (["--at-deg", "nan"], "--at-deg = nan"),
    (["--at-deg", "inf"], "--at-deg = inf"),
    (["--set", "model.lambda=3"], "model.lambda = 3: must be a number in [0.5, 1.5]"),
])
def test_bad_input_gives_one_line_and_exit_2(args, needle):
    assert_one_line_error(run("tvms", *args), needle)


MINIMAL = minimal_study(25, 60, 2.5, 12.0, 25.0)


def test_study_file_needs_only_the_pair_and_names_a_missing_key(tmp_path):
    """A study states the pair, material and load; every model key has a documented default.
    A missing pair key is a one-line error naming it."""
    path = tmp_path / "mine.toml"
    path.write_text(MINIMAL.replace("face_width_mm = 15.0\n", ""))
    assert_one_line_error(run("tvms", "--study", str(path)), "pair.face_width_mm: missing from study")
    path.write_text(MINIMAL)
    done = run("tvms", "--study", str(path), "--json")
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["options"]["lambda"] == 1.0 and out["options"]["hertz"] == "linear"
    assert out["double_contact"] == [True, False]          # default angles: its own zone midpoints


def test_a_key_given_twice_is_refused(tmp_path):
    path = tmp_path / "twice.toml"
    path.write_text('"pair.module_mm" = 2.0\n' + MINIMAL)
    assert_one_line_error(run("tvms", "--study", str(path)), "pair.module_mm: given twice")


def test_version_and_module_entry_point():
    import subprocess
    import sys
    import gearfault
    done = subprocess.run([sys.executable, "-m", "gearfault", "--version"], capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.strip() == f"gearfault {gearfault.__version__}"


def test_keys_command_prints_the_key_table_as_data():
    done = run("keys", "--json")
    assert done.returncode == 0, done.stderr
    rows = {r["name"]: r for r in json.loads(done.stdout)["keys"]}
    assert set(rows) == set(study_mod.KEYS)
    assert rows["pair.module_mm"]["unit"] == "mm" and rows["pair.module_mm"]["required"]
    assert rows["model.lambda"]["default"] == 1.0 and not rows["model.lambda"]["required"]


def test_sainsot_extrapolation_is_warned_in_one_line():
    done = run("tvms", "--at-deg", "1.0")
    assert "gearfault: warning: Sainsot fillet-foundation fit extrapolated: pinion: theta_f" in done.stderr


def test_readme_key_table_is_generated_from_the_key_definitions():
    """The README's key table is `gearfault keys --markdown` verbatim (`invoke readme` rewrites it)."""
    from pathlib import Path
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    start, end = "<!-- keys: begin (generated by `gearfault keys --markdown`) -->\n", "<!-- keys: end -->"
    assert start in readme and end in readme
    table = readme[readme.index(start) + len(start):readme.index(end)]
    done = run("keys", "--markdown")
    assert done.returncode == 0 and table == done.stdout


def test_fem_without_the_extra_names_it(tmp_path):
    """With scikit-fem hidden, `gearfault fem` and model.lambda_source = "fem" say which extra to
    install, in one line."""
    (tmp_path / "sitecustomize.py").write_text("import sys\nsys.modules['skfem'] = None\n")
    import os
    import subprocess
    import sys
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])}
    for args in (["fem"], ["tvms", "--set", "model.lambda_source=fem"]):
        done = subprocess.run([sys.executable, "-m", "gearfault", *args], capture_output=True, text=True, env=env)
        assert_one_line_error(done, "[fem] extra", ignore_warnings=True)


def test_strict_json_names_the_first_non_finite_number():
    """The --json output's check (cli._non_finite): the path of the first non-finite number in
    nested data, None when every number is finite (ints, bools, strings and None pass)."""
    import math

    from gearfault import cli
    ok = {"a": [1.0, 2, True, None, "x"], "b": {"c": [[1.0, -0.0], []]}, "d": 1e308}
    assert cli._non_finite(ok) is None
    assert cli._non_finite({**ok, "b": {"c": [[1.0, math.nan]]}}) == "b.c[0][1]"
    assert cli._non_finite({"a": [0.5, -math.inf]}) == "a[1]"
    assert cli._non_finite(math.inf) == "value" and cli._non_finite([1.0, math.nan]) == "1"
