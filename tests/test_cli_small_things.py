"""Small things a new user hit (issue 10), through ``flexdyn.cli.main`` on mechanisms written here.

- a bare number above 1 m for a length option of ``flexdyn hinge`` is refused (as the TOML loader refuses it);
- a generic material word ("steel", "aluminium") is refused with the candidates, on the command line and in a file;
- ``check`` lists ports, actuators, sensors and point masses with their values and units (and in ``--json``);
- one unit per quantity in ``hinge`` and ``analyze``: hinge stiffness in N m/rad, effective masses labelled by the
  port's kind (g at a translational port, kg m^2 at a rotational one), no "nan"/"inf" in a table.

The references are independent of the code under test: the numbers written in the files below, the hinge library's
stiffness (checked against quadrature in test_hinges.py) and rigid-body inertia sums by hand.
"""

from __future__ import annotations

import json
import re

import pytest

from flexdyn.cli import main
from flexdyn.hinges import make_profile, stiffness
from flexdyn.materials import PRESETS

# A 1:5 lever amplifier in Al 7075-T6 (by its alias "7075"), coordinates in cm: a circular hinge (R 3 mm, t 0.5 mm,
# so 6 mm long and 6.5 mm tall) at the origin joins a ground block and a 60 x 10 mm lever; a piezo stack pushes the
# lever 1 cm from the hinge centre (25 N/um, moving mass 2 g, 5 N s/m), a 2 g accelerometer reads it 5 cm from the
# hinge centre, and a 3 g screw with its own inertia sits at 6 cm.
LEVER = """
name = "lever 1:5 with a piezo"
length_unit = "cm"
material = "7075"

[plate]
thickness = "10 mm"

[[body]]
name = "ground"
fixed = true
outline = [[-2.3, -1.5], [-0.3, -1.5], [-0.3, 1.5], [-2.3, 1.5]]

[[body]]
name = "lever"
outline = [[0.3, -0.5], [6.3, -0.5], [6.3, 0.5], [0.3, 0.5]]

[[hinge]]
name = "pivot"
between = ["ground", "lever"]
at = [0, 0]
axis = "0 deg"
profile = { type = "circular", R = "3 mm", t = "0.5 mm" }
model = "lobontiu"

[[port]]
name = "input"
body = "lever"
at = [1, 0]
direction = [0, 1]

[[port]]
name = "output"
body = "lever"
at = [5, 0]
direction = [0, 1]

[[actuator]]
name = "stack"
port = "input"
stiffness = "25 N/um"
moving_mass = "2 g"
damping = "5 N s/m"

[[sensor]]
name = "accelerometer"
port = "output"
mass = "2 g"

[[point_mass]]
name = "screw"
body = "lever"
at = [6, 0.2]
mass = "3 g"
inertia = "1e-7 kg m^2"
"""

# A lumped one-coordinate model: its only "port" is the rotation phi itself.
LUMPED = """
name = "lumped rotor"
material = "Ti-6Al-4V"

[plate]
thickness = "8 mm"

[[hinge]]
name = "k"
stiffness = "12 N m/rad"

[lumped]
coordinate = "phi"
inertia = "2.5e-4 kg m^2"
springs = [ { hinge = "k", coefficient = 4 } ]
"""

SEED = ["circular", "--R", "4.7 mm", "--t", "0.6 mm", "--b", "10 mm"]
#: Every length option of `flexdyn hinge`, with a type that takes it and the other options it needs.
LENGTH_OPTIONS = {
    "R": ["circular", "--t", "0.6 mm", "--b", "10 mm"],
    "t": ["circular", "--R", "4.7 mm", "--b", "10 mm"],
    "b": ["circular", "--R", "4.7 mm", "--t", "0.6 mm"],
    "l": ["leaf", "--t", "0.5 mm", "--b", "5 mm"],
    "r": ["corner-filleted", "--l", "10 mm", "--t", "0.6 mm", "--b", "10 mm"],
    "a": ["elliptical", "--c", "4 mm", "--t", "0.6 mm", "--b", "10 mm"],
    "c": ["elliptical", "--a", "6 mm", "--t", "0.6 mm", "--b", "10 mm"],
    "H": ["parabolic", "--l", "8 mm", "--t", "0.5 mm", "--b", "6 mm"],
}
GOOD = {"R": "0.0047", "t": "0.0006", "b": "0.01", "l": "0.005", "r": "0.001", "a": "0.006", "c": "0.004",
        "H": "0.004"}


def write(tmp_path, text, name="mech.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def refused(capsys, argv, *fragments):
    """Exit status 2 and one message holding every fragment, no traceback."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("error") == 1, err
    for fragment in fragments:
        assert fragment in err, (fragment, err)
    return err


def output(capsys, argv):
    assert main(argv) == 0
    return capsys.readouterr().out


def row(out, first):
    """The cells of the table row whose first cell is ``first``."""
    for line in out.splitlines():
        cells = [c.strip() for c in re.split(r"[│┃]", line) if c.strip()]
        if cells and cells[0] == first:
            return cells
    raise AssertionError(f"no row {first!r} in\n{out}")


# ------------------------------------------------------------------------------------- 1. bare lengths in `hinge`
@pytest.mark.parametrize("option", sorted(LENGTH_OPTIONS))
def test_a_bare_length_over_a_metre_is_refused_for_every_option(capsys, option):
    base = LENGTH_OPTIONS[option]
    refused(capsys, ["hinge", *base, f"--{option}", "2"], f"--{option} = 2 means 2 m", "bare numbers are SI",
            f'--{option} "2 mm"')
    refused(capsys, ["hinge", *base, f"--{option}", "1.5e0"], f"--{option} = 1.5e0 means 1.5 m")


@pytest.mark.parametrize("option", sorted(LENGTH_OPTIONS))
def test_bare_si_lengths_below_a_metre_stay_accepted(capsys, option):
    base = LENGTH_OPTIONS[option]
    bare = json.loads(output(capsys, ["hinge", *base, f"--{option}", GOOD[option], "--json"]))
    millimetres = f"{float(GOOD[option]) * 1e3:g} mm"
    with_unit = json.loads(output(capsys, ["hinge", *base, f"--{option}", millimetres, "--json"]))
    assert bare["stiffness"] == pytest.approx(with_unit["stiffness"], rel=1e-12)  # same length, written two ways


def test_a_length_with_its_unit_is_not_second_guessed(capsys):
    # "2 m" says what it means: the bare-number rule does not apply (whatever the geometry rules make of it).
    assert main(["hinge", "circular", "--R", "2 m", "--t", "0.3 mm", "--b", "10 mm", "--json"]) == 0
    capsys.readouterr()


def test_the_cli_bound_is_the_loaders():
    from flexdyn.cli import hinge
    from flexdyn.mechanism import schema

    assert hinge._LARGEST_HINGE == schema._LARGEST_HINGE


# ------------------------------------------------------------------------------------- 2. ambiguous material names
@pytest.mark.parametrize("word, candidates", [
    ("aluminium", ["Al 7075-T6"]), ("Aluminum", ["Al 7075-T6"]), ("steel", ["AISI 1045", "50CrV4 spring steel"]),
    ("titanium", ["Ti-6Al-4V"]), ("spring steel", ["50CrV4 spring steel"]), ("beryllium-copper", ["CuBe2 (C17200)"]),
])
def test_a_generic_material_word_is_refused_with_the_candidates(capsys, word, candidates):
    err = refused(capsys, ["hinge", *SEED, "--material", word], f"--material = {word!r} is ambiguous", "--E")
    for name in candidates:
        assert repr(name) in err
    # only the family's presets are offered
    for name in set(PRESETS) - set(candidates):
        assert repr(name) not in err


@pytest.mark.parametrize("name, preset", [
    ("7075", "Al 7075-T6"), ("ti6al4v", "Ti-6Al-4V"), ("1045", "AISI 1045"), ("Al 7075-T6", "Al 7075-T6"),
    ("aisi-1045", "AISI 1045"), ("50CrV4", "50CrV4 spring steel"), ("C17200", "CuBe2 (C17200)"),
])
def test_exact_names_and_unambiguous_aliases_keep_working(capsys, name, preset):
    data = json.loads(output(capsys, ["hinge", *SEED, "--material", name, "--json"]))
    assert data["material"]["name"] == preset
    assert data["material"]["E"] == PRESETS[preset].E


def test_a_generic_material_word_in_a_file_names_the_file_and_the_entry(tmp_path, capsys):
    path = write(tmp_path, LEVER.replace('material = "7075"', 'material = "steel"'))
    refused(capsys, ["check", str(path)], str(path), "[material]", "'steel'")
    # the same word with every constant given is a custom material called "steel": nothing is guessed
    custom = LEVER.replace('material = "7075"',
                           'material = { name = "steel", E = "200 GPa", nu = 0.3, rho = "7900 kg/m^3" }')
    data = json.loads(output(capsys, ["check", str(write(tmp_path, custom, "custom.toml")), "--json"]))
    assert data["material"]["E"] == 200e9


def test_a_generic_material_word_in_a_file_lists_the_candidates(tmp_path, capsys):
    path = write(tmp_path, LEVER.replace('material = "7075"', 'material = "steel"'))
    refused(capsys, ["check", str(path)], "ambiguous", "'50CrV4 spring steel'")


# ------------------------------------------------------------------------------------- 3. `check` lists everything
def test_check_lists_actuators_sensors_point_masses_and_ports_with_units(tmp_path, capsys):
    out = output(capsys, ["check", str(write(tmp_path, LEVER))])
    assert "material Al 7075-T6" in out
    for header in ("stiffness (N/um)", "moving mass (g)", "damping (N s/m)", "mass (g)", "inertia (kg m^2)",
                   "at (cm)", "centroid (cm)"):
        assert header in out, header
    # the values written in the file, in the units of the headers
    assert row(out, "stack") == ["stack", "input", "25", "2", "5"]
    assert row(out, "accelerometer") == ["accelerometer", "output", "2"]
    assert row(out, "screw") == ["screw", "lever", "3", "1.0000e-07", "(6, 0.2)"]
    assert row(out, "input") == ["input", "lever", "(1, 0)", "(0, 1)"]
    assert row(out, "output") == ["output", "lever", "(5, 0)", "(0, 1)"]
    # the lever's mass: 6 x 1 x 1 cm of 7075 (2810 kg/m^3) = 16.86 g; its centroid (3.3, 0) cm
    assert row(out, "lever")[1:] == ["16.86", "(3.3, 0)", row(out, "lever")[-1]]


def test_check_reads_the_length_unit_of_a_file_with_a_byte_order_mark(tmp_path, capsys):
    path = tmp_path / "bom.toml"
    path.write_text("\ufeff" + LEVER, encoding="utf-8")
    assert row(output(capsys, ["check", str(path)]), "screw")[-1] == "(6, 0.2)"


def test_check_json_gives_the_same_entries_in_si(tmp_path, capsys):
    data = json.loads(output(capsys, ["check", str(write(tmp_path, LEVER)), "--json"]))
    assert data["actuators"] == [{"name": "stack", "port": "input", "stiffness": pytest.approx(25e6),
                                  "moving_mass": pytest.approx(2e-3), "damping": pytest.approx(5.0)}]
    assert data["sensors"] == [{"name": "accelerometer", "port": "output", "mass": pytest.approx(2e-3)}]
    (screw,) = data["point_masses"]
    assert screw["body"] == "lever" and screw["at"] == pytest.approx([0.06, 0.002], rel=1e-12)
    assert screw["mass"] == pytest.approx(3e-3) and screw["inertia"] == pytest.approx(1e-7)
    assert [p["name"] for p in data["ports"]] == ["input", "output"]
    assert data["ports"][1]["at"] == pytest.approx([0.05, 0.0]) and data["ports"][1]["direction"] == [0, 1]
    assert data["units"]["mass"] == "kg" and data["units"]["position"] == "m"


def test_check_of_a_mechanism_without_extras_prints_no_empty_tables(tmp_path, capsys):
    out = output(capsys, ["check", str(write(tmp_path, LUMPED))])
    assert "Actuators" not in out and "Sensors" not in out and "Point masses" not in out
    assert row(out, "k")[-1] == "12"                  # the given stiffness, N m/rad


# ------------------------------------------------------------------------------------- 4. one unit per quantity
def test_hinge_stiffness_is_printed_in_n_m_per_rad_first(capsys):
    out = output(capsys, ["hinge", *SEED])
    assert "K (N m/rad)" in out and "K (N mm/rad)" in out
    assert out.index("K (N m/rad)") < out.index("K (N mm/rad)")
    K = float(stiffness(make_profile("circular", R=4.7e-3, t=0.6e-3), E=205e9, b=10e-3, nu=0.29, model="lobontiu"))
    cells = row(out, "lobontiu")
    assert float(cells[1]) == pytest.approx(K, rel=1e-6)          # printed to 7 significant digits
    assert float(cells[2].replace(" ", "")) == pytest.approx(K * 1e3, abs=0.005)
    # moments in N m too
    out = output(capsys, ["hinge", *SEED, "--moment", "50 N mm"])
    assert "M = 0.05 N m" in out and "N mm," not in out


def _lever_inertia() -> float:
    """J of the lever, sensor, screw and stack about the hinge centre, by hand (kg m^2)."""
    rho, b = PRESETS["Al 7075-T6"].rho, 0.01
    m = rho * 0.06 * 0.01 * b
    J = m * (0.06**2 + 0.01**2) / 12 + m * 0.033**2        # the lever block, centroid 33 mm from the hinge
    J += 2e-3 * 0.05**2                                     # sensor at the output, 50 mm
    J += 3e-3 * (0.06**2 + 0.002**2) + 1e-7                 # screw at (60, 2) mm with its own inertia
    J += 2e-3 * 0.01**2                                     # stack moving mass along y at the input, 10 mm
    return J


def test_analyze_labels_effective_mass_by_the_port_kind(tmp_path, capsys):
    path = str(write(tmp_path, LEVER))
    out = output(capsys, ["analyze", path])
    assert "m_eff[input] (g)" in out and "m_eff[output] (g)" in out and "(kg)" not in out
    cells = row(out, "1")
    J = _lever_inertia()
    # a rigid lever about its hinge: m_eff at a port r from the hinge is J / r^2 (printed to 4 digits)
    assert float(cells[3]) == pytest.approx(J / 0.01**2 * 1e3, rel=6e-4)
    assert float(cells[4]) == pytest.approx(J / 0.05**2 * 1e3, rel=6e-4)
    data = json.loads(output(capsys, ["analyze", path, "--json"]))
    assert data["effective_mass_units"] == {"input": "kg", "output": "kg"}     # --json stays SI
    assert data["modes"][0]["effective_mass"]["output"] == pytest.approx(J / 0.05**2, rel=1e-9)


def test_analyze_of_a_rotational_coordinate_shows_kg_m2_not_kg(tmp_path, capsys):
    path = str(write(tmp_path, LUMPED))
    out = output(capsys, ["analyze", path])
    assert "J_eff[phi] (kg m^2)" in out and "(kg)" not in out and "m_eff" not in out
    assert float(row(out, "1")[3]) == pytest.approx(2.5e-4, rel=1e-12)
    # K_eq = 4 x 12 N m/rad, all of it from the one spring
    assert "K_eq = 48 N m/rad" in out and row(out, "hinge k")[-1] == "100.0 %"
    data = json.loads(output(capsys, ["analyze", path, "--json"]))
    assert data["effective_mass_units"] == {"phi": "kg m^2"}


def test_tables_show_no_nan_or_inf(tmp_path, capsys):
    # the bridge's antisymmetric modes do not move its output: a dash there, said below the table
    out = output(capsys, ["analyze", "bridge-amplifier"])
    assert "does not move that port" in " ".join(out.split())      # the console wraps long lines
    assert row(out, "1")[-1] == "-"
    for argv in (["analyze", "bridge-amplifier"], ["analyze", str(write(tmp_path, LEVER))],
                 ["check", str(write(tmp_path, LEVER))], ["hinge", *SEED, "--E", "205 GPa"]):
        text = output(capsys, argv).lower()
        assert not re.search(r"\bnan\b|\binf\b|nan ?%|p = 0\b", text), argv
