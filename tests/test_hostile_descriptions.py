"""Hostile and unusual mechanism descriptions, as a new user writes them: every command gives a result or one exit-2
message that names the file, the entry, the value and the rule; never a traceback, never a silent wrong answer.

Each case here ended in a traceback (RecursionError, rich MarkupError, ARPACK error -9, "factor is exactly
singular", "array must not contain infs or NaNs") or in a wrong answer (a mirrored drawing for a negative length
unit, metres for an empty one, f1 = 1.8e146 Hz for a density of 1e-300 kg/m^3) before the fix it guards.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flexdyn.cli import main
from flexdyn.mechanism import schema

# the single-hinge lever as numbers (its shipped file is parametric): the text the edits below start from
BASE = (Path(__file__).parent / "mechanisms" / "single-hinge-lever-plain.toml").read_text()


def write(tmp_path: Path, text: str, name: str = "m.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def refused(capsys, argv: list[str], *words: str) -> str:
    """The command exits 2 with one ``flexdyn: error:`` message holding every word; no traceback."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.startswith("flexdyn: error: "), err
    assert err.count("flexdyn: error:") == 1
    for word in words:
        assert word in err, (word, err)
    return err


# ------------------------------------------------------------------------------------------------ TOML itself


@pytest.mark.parametrize("text", [
    "x = " + "[" * 5000 + "]" * 5000,                       # tomllib's own recursion
    "x = " + "{a = " * 3000 + "1" + "}" * 3000,
    "x = " + "[" * 40 + "]" * 40,                           # parses, but deeper than any description
])
def test_deep_nesting_is_refused_naming_the_file(tmp_path, capsys, text):
    path = write(tmp_path, text)
    refused(capsys, ["check", str(path)], f"{path}:", "nest")


def test_a_byte_order_mark_is_read(tmp_path, capsys):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + BASE.encode())
    assert main(["analyze", str(path), "--json"]) == 0
    with_bom = json.loads(capsys.readouterr().out)
    assert main(["analyze", "single-hinge-lever", "--json"]) == 0
    plain = json.loads(capsys.readouterr().out)
    assert with_bom["modes"] == plain["modes"]


# ------------------------------------------------------------------------------------- names are only text


MARKUP = (BASE.replace('name = "Single-hinge lever"', 'name = "[/] lever [bold]x"')
          .replace('"lever"', '"[/lever]"').replace('name = "H1"', 'name = "[red]H1[/]"')
          .replace('name = "tip"', 'name = "[/]tip"'))


@pytest.mark.parametrize("argv", [["check"], ["analyze"], ["simulate", "--excite", "pulse:[/]tip:10 N:2 ms"],
                                  ["fem", "--elements-across-neck", "1", "--modes", "2"]])
def test_names_with_rich_markup_are_printed_as_written(tmp_path, capsys, argv):
    """A valid file whose names look like rich markup crashed `check` and `fem` (MarkupError)."""
    path = write(tmp_path, MARKUP)
    assert main([argv[0], str(path), *argv[1:]]) == 0, capsys.readouterr().err
    out = capsys.readouterr().out
    assert "[/]tip" in out or "[red]H1[/]" in out or "[/lever]" in out


# --------------------------------------------------------------------------------- physically sensible bounds

CUSTOM = 'material = { name = "steel", E = "205 GPa", nu = 0.3, rho = "7850 kg/m^3" }'


@pytest.mark.parametrize(("old", "new", "words"), [
    ('material = "AISI 1045"', CUSTOM.replace("7850 kg/m^3", "1e-300 kg/m^3"), ("[material]", "rho", "0.1 kg/m^3")),
    ('material = "AISI 1045"', CUSTOM.replace("205 GPa", "1e300 Pa"), ("[material]", "E", "10 TPa")),
    ('material = "AISI 1045"', CUSTOM.replace("205 GPa", "1 Pa"), ("[material]", "E", "1 kPa")),
    ('thickness = "10 mm"', 'thickness = "1e300 mm"', ("[plate]", "thickness", "1e+297 m", "100 m")),
    ('thickness = "10 mm"', 'thickness = "1e-12 mm"', ("[plate]", "thickness", "1 nm")),
    ("[64.7, -5], [64.7, 5]", "[1e300, -5], [1e300, 5]", ("body 'lever'", "outline vertex 2", "100 m")),
    ('R = "4.7 mm"', 'R = "1e-300 mm"', ("hinge 'H1'", "R = 1e-300 mm", "1 nm")),
    ('axis = "0 deg"', 'axis = "1e30 deg"', ("hinge 'H1'", "axis", "1e4 rad")),
    ("[damping]", '[[sensor]]\nname = "acc"\nport = "tip"\nmass = "1e9 kg"\n[damping]', ("sensor 'acc'", "100 t")),
])
@pytest.mark.parametrize("command", ["check", "analyze"])
def test_magnitudes_outside_physical_ranges_are_refused(tmp_path, capsys, old, new, words, command):
    assert old in BASE
    path = write(tmp_path, BASE.replace(old, new, 1))
    refused(capsys, [command, str(path)], f"{path}:", *words)


def test_every_range_is_documented():
    text = (Path(__file__).resolve().parents[1] / "docs" / "mechanism.md").read_text()
    for unit, (_, _, words) in schema.RANGES.items():
        assert words in text, (unit, words)


@pytest.mark.parametrize(("unit", "words"), [
    ("(-1) * mm", "must be positive"),      # was a mirror image of the drawing
    ("0 * mm", "must be positive"),
    ("", "length_unit is empty"),           # was metres
    ("   ", "length_unit is empty"),
    ("1e300 * m", "between 1e-09 m"),
    ("kg", "is not a unit of length"),
])
def test_length_unit_must_be_a_positive_length(tmp_path, capsys, unit, words):
    path = write(tmp_path, BASE.replace('length_unit = "mm"', f'length_unit = "{unit}"'))
    refused(capsys, ["analyze", str(path)], f"{path}:", "length_unit", words)


def test_a_length_unit_in_parentheses_still_scales(tmp_path, capsys):
    """The unit is parsed as one factor, so "0.5 * mm" scales every coordinate by 0.5 mm, not by 0.5 then mm."""
    scaled = BASE.replace('length_unit = "mm"', 'length_unit = "1e-3 * m"')
    assert main(["analyze", str(write(tmp_path, scaled)), "--json"]) == 0
    one = json.loads(capsys.readouterr().out)
    assert main(["analyze", "single-hinge-lever", "--json"]) == 0
    assert one["modes"] == json.loads(capsys.readouterr().out)["modes"]


@pytest.mark.parametrize(("count", "words"), [(100_000_000, "at most 10000"), (7, ">= 8")])
def test_hole_segment_counts_are_bounded(tmp_path, capsys, count, words):
    """segments = 1e8 grew to 14 GB before a word was said."""
    hole = f'holes = [{{ center = [34.7, 0], radius = 2, segments = {count} }}]\n'
    text = BASE.replace('outline = [[4.7, -5], [64.7, -5], [64.7, 5], [4.7, 5]]',
                        'outline = [[4.7, -5], [64.7, -5], [64.7, 5], [4.7, 5]]\n' + hole)
    refused(capsys, ["check", str(write(tmp_path, text))], "hole #1 segments", words)


# ----------------------------------------------------------------------------- what analyze and fem cannot do

STIFFNESS_ONLY = (BASE.replace('profile = { type = "circular", R = "4.7 mm", t = "0.6 mm" }',
                               'stiffness = "18 N m/rad"').replace('model = "lobontiu"\n', ""))


def test_fe_of_a_stiffness_only_hinge_names_the_file(tmp_path, capsys):
    path = write(tmp_path, STIFFNESS_ONLY)
    assert main(["check", str(path)]) == 0        # a valid description: the PRB model needs no geometry
    capsys.readouterr()
    refused(capsys, ["fem", str(path)], f"{path}: hinge 'H1'", "notch geometry")


@pytest.mark.parametrize("argv", [["check"], ["analyze"]])
def test_compliance_model_without_a_profile_is_refused_by_check_too(tmp_path, capsys, argv):
    path = write(tmp_path, 'hinge_model = "compliance"\n' + STIFFNESS_ONLY)
    refused(capsys, [argv[0], str(path)], f"{path}: hinge 'H1'", 'hinge_model = "compliance"', "profile")


def test_the_flag_is_named_when_the_flag_asked_for_it(tmp_path, capsys):
    path = write(tmp_path, STIFFNESS_ONLY)
    refused(capsys, ["analyze", str(path), "--hinge-model", "compliance"], f"{path}:", "--hinge-model compliance")


# ----------------------------------------------------------------------------------------- the last resort


def test_an_internal_error_is_one_line_that_says_it_is_a_bug(tmp_path, capsys, monkeypatch):
    import flexdyn.cli.check as check

    def broken(file, hinge_model=None):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(check, "load_mechanism", broken)
    monkeypatch.delenv("FLEXDYN_DEBUG", raising=False)
    assert main(["check", "single-hinge-lever"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1
    assert "internal error" in err and "ZeroDivisionError" in err and "bug in flexdyn" in err


def test_numpy_warnings_do_not_come_before_the_message(tmp_path, capsys, monkeypatch):
    import flexdyn.cli.check as check
    from flexdyn.errors import InputError

    def noisy(file, hinge_model=None):
        np.log(np.zeros(3)) / np.zeros(3)     # divide-by-zero and invalid-value RuntimeWarnings
        raise InputError("m.toml: body 'b': rule")

    monkeypatch.setattr(check, "load_mechanism", noisy)
    err = refused(capsys, ["check", "x"], "m.toml: body 'b': rule")
    assert "RuntimeWarning" not in err


# ------------------------------------------------------------------------------------------- any drawing scale

SILICON = 'material = { name = "silicon", E = "169 GPa", nu = 0.22, rho = "2329 kg/m^3" }'


def _scaled(unit: str) -> str:
    return (BASE.replace('length_unit = "mm"', f'length_unit = "{unit}"').replace('material = "AISI 1045"', SILICON)
            .replace('R = "4.7 mm", t = "0.6 mm"', f'R = "4.7 {unit}", t = "0.6 {unit}"')
            .replace('thickness = "10 mm"', f'thickness = "10 {unit}"'))


def test_a_mems_device_drawn_in_um_is_the_mm_part_scaled(tmp_path, capsys):
    """The geometry checks had an absolute 1 um tolerance, so a 60 um lever had "coinciding" vertices; now the
    tolerance is 1e-4 of the drawing's size. Every length scaled by 1e-3 scales every frequency by 1e3 (same E, rho:
    f ~ sqrt(E / rho) / L), exactly for the PRB model and to the FE discretisation error (1e-3: the meshes are
    geometrically similar but gmsh's node placement is not bit-identical across scales)."""
    f = {}
    for unit in ("mm", "um"):
        path = write(tmp_path, _scaled(unit), f"{unit}.toml")
        assert main(["analyze", str(path), "--json"]) == 0
        prb = json.loads(capsys.readouterr().out)["modes"][0]["frequency"]
        assert main(["fem", str(path), "--modes", "1", "--json"]) == 0
        fem = json.loads(capsys.readouterr().out)["modes"][0]["frequency"]
        f[unit] = (prb, fem)
    assert f["um"][0] == pytest.approx(1e3 * f["mm"][0], rel=1e-9)
    assert f["um"][1] == pytest.approx(1e3 * f["mm"][1], rel=1e-3)


def test_measured_records_by_shipped_name_or_path(capsys, monkeypatch):
    """`compare --measured` takes a shipped record's name as `damping` does; a slip gets the closest name."""
    import flexdyn.compare.study as study
    from flexdyn.data import record_path

    seen = []

    def stop(mech, measured, **options):  # the comparison itself is tested elsewhere: only what it was given here
        seen.extend(measured)
        raise KeyboardInterrupt

    monkeypatch.setattr(study, "compare_mechanism", stop)
    assert main(["compare", "single-hinge-lever", "--no-fem", "--measured", "measurements_1"]) == 130
    assert seen == [str(record_path("measurements_1"))]
    capsys.readouterr()
    refused(capsys, ["compare", "single-hinge-lever", "--no-fem", "--measured", "measurments_1"],
            "--measured measurments_1", "did you mean the shipped record 'measurements_1'")


# ------------------------------------------------------------------------------ found by bench/fuzz.py --n 10000


def test_a_bare_unit_is_not_a_value(tmp_path, capsys):
    """pint reads "mm" as 1 mm: a plate thickness written as a bare unit was silently 1 mm."""
    path = write(tmp_path, BASE.replace('thickness = "10 mm"', 'thickness = "mm"'))
    refused(capsys, ["check", str(path)], "[plate]", "thickness = 'mm' has no number")


def test_a_duplicated_body_name_is_reported_not_a_traceback(tmp_path, capsys):
    """A drawn and a lumped body of one name: the hinge rules took the lumped one's missing outline (ValueError)."""
    lumped = '[[body]]\nname = "lever"\nmass = "10 g"\ninertia = "1e-6 kg m^2"\ncentroid = [30, 0]\n\n[[hinge]]'
    path = write(tmp_path, BASE.replace("[[hinge]]", lumped, 1))
    refused(capsys, ["check", str(path)], "the name 'lever' is used by 2 body entries")


# TOML integers are exact: 401 digits parse, and float() of them raised OverflowError (an "internal error")
HUGE = "1" + "0" * 400


@pytest.mark.parametrize("old, new, entry", [
    ('thickness = "10 mm"', f"thickness = {HUGE}", "plate.thickness"),
    ('material = "AISI 1045"', f"[material]\nE = {HUGE}\nnu = 0.29\ndensity = \"7850 kg/m^3\"", "material.E"),
    ("[plate]", f"[parameters]\nk = {HUGE}\n\n[plate]", "parameters.k"),
])
def test_an_integer_beyond_the_float_range_is_refused_by_its_entry(tmp_path, capsys, old, new, entry):
    assert old in BASE
    path = write(tmp_path, BASE.replace(old, new, 1))
    refused(capsys, ["check", str(path)], str(path), entry, "401 digits", "too large")


@pytest.mark.parametrize("value", [f"{HUGE} mm", HUGE, "1e400 mm", "1e308 km"])
def test_a_quantity_beyond_the_float_range_on_the_command_line_is_refused(capsys, value):
    err = refused(capsys, ["hinge", "circular", "--R", value, "--t", "0.6 mm", "--b", "10 mm", "--E", "205 GPa"],
                  "--R", "too large a number")
    assert len(err) < 200  # the 401 digits are not echoed
