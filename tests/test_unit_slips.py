"""Unit slips a new user makes, and nonsense input that must not pass silently (H28, H29 findings).

Each test states the hand conversion or the rule it checks against.
"""

import math

import pytest

from flexdyn.design.update import measurement
from flexdyn.errors import InputError
from flexdyn.identify.readers import sampling_rate
from flexdyn.units import to_si

TWO_PI = 2.0 * math.pi


# -------------------------------------------------------------------------- frequencies written with an angle

@pytest.mark.parametrize(("text", "hertz"), [
    ("30 rad/s", 30 / TWO_PI),          # omega = 2 pi f
    ("60 rpm", 1.0),                    # 60 revolutions a minute = 1 a second
    ("30 cycle/s", 30.0),               # a cycle per second is a hertz
    ("1 revolution/s", 1.0),
    ("1 turn/s", 1.0),
    ("360 deg/s", 1.0),
    ("120 revolution/min", 2.0),
    ("30 Hz", 30.0), ("0.25 kHz", 250.0), ("30 /s", 30.0),   # no angle: as written
])
def test_frequency_with_an_angle_converts_by_two_pi(text, hertz):
    # Hand conversions; 1e-12 relative is float round-off of one multiplication by pi.
    assert to_si(text, "Hz") == pytest.approx(hertz, rel=1e-12)


def test_angular_rate_written_in_hertz_is_cycles():
    # 1 Hz of rotation is one turn a second, 2 pi rad/s; rpm and deg/s were right before and stay so.
    assert to_si("10 Hz", "rad/s") == pytest.approx(10 * TWO_PI, rel=1e-12)
    assert to_si("60 rpm", "rad/s") == pytest.approx(TWO_PI, rel=1e-12)
    assert to_si("180 deg/s", "rad/s") == pytest.approx(math.pi, rel=1e-12)


def test_a_rate_that_is_not_a_frequency_keeps_its_reading():
    # Rayleigh's alpha is in 1/s (alpha = 2 zeta omega): "1 rad/s" and "1 Hz" are 1 /s as pint has them.
    assert to_si("1 rad/s", "1/s") == 1.0
    assert to_si("1 Hz", "1/s") == 1.0


def test_an_angle_squared_is_not_a_frequency():
    with pytest.raises(InputError, match="angle to the power 2"):
        to_si("5 rad Hz", "Hz")


def test_entries_that_take_a_frequency():
    # update --measured, damping --fs, simulate --excite harmonic and optimize --constraint read through to_si.
    assert measurement("f1=188.5 rad/s").value == pytest.approx(188.5 / TWO_PI, rel=1e-12)   # 30.0007 Hz
    assert measurement("f1 = 1800 rpm +- 6 rpm").std == pytest.approx(0.1, rel=1e-12)
    assert sampling_rate("12566.37 rad/s", "--fs") == pytest.approx(12566.37 / TWO_PI, rel=1e-12)  # 2 kHz


# ------------------------------------------------------------------ material constants and plate without units

LEVER = '''
name = "lever"
[material]
name = "my 7075"
E = "71.7 GPa"
nu = 0.33
rho = "2810 kg/m^3"
yield_strength = "503 MPa"
[plate]
thickness = "8 mm"
[[body]]
name = "ground"
fixed = true
outline = [[-20, -10], [-5, -10], [-5, 10], [-20, 10]]
[[body]]
name = "lever"
outline = [[5, -5], [60, -5], [60, 5], [5, 5]]
[[hinge]]
name = "H"
between = ["ground", "lever"]
at = [0, 0]
profile = { type = "leaf", l = "10 mm", t = "0.5 mm" }
[[port]]
name = "tip"
body = "lever"
at = [60, 0]
direction = "90 deg"
'''


def _with(old: str, new: str) -> str:
    assert old in LEVER
    return LEVER.replace(old, new)


@pytest.mark.parametrize(("old", "new", "said"), [
    ('rho = "2810 kg/m^3"', "rho = 2.81", "rho = 2.81 has no unit, so it is 2.81 kg/m^3 (bare numbers are SI)"),
    ('rho = "2810 kg/m^3"', 'rho = "2.81"', "e.g. '2.81 g/cm^3'"),
    ('rho = "2810 kg/m^3"', "rho = 28100", "22 590 kg/m^3 (osmium)"),
    ('E = "71.7 GPa"', "E = 71.7", "E = 71.7 has no unit, so it is 71.7 Pa (bare numbers are SI)"),
    ('E = "71.7 GPa"', "E = 71700", "e.g. '71700 GPa'"),      # MPa meant: 71.7 kPa, softer than any solid used
    ('yield_strength = "503 MPa"', "yield_strength = 503", "e.g. '503 MPa'"),
    ('thickness = "8 mm"', "thickness = 8", "thickness = 8 means 8 m (bare numbers are SI)"),
    ('thickness = "8 mm"', 'thickness = "80"', "e.g. '80 mm'"),
    ('t = "0.5 mm"', 't = "5"', "t = 5 means 5 m (bare numbers are SI)"),           # text, as a number was
])
def test_a_bare_constant_no_solid_has_is_refused(old, new, said):
    from flexdyn.mechanism import loads

    with pytest.raises(InputError, match=r"m\.toml: ") as error:
        loads(_with(old, new), source="m.toml")
    assert said in str(error.value)


@pytest.mark.parametrize(("old", "new"), [
    ('rho = "2810 kg/m^3"', "rho = 2810"), ('rho = "2810 kg/m^3"', 'rho = "2.81 g/cm^3"'),
    ('E = "71.7 GPa"', "E = 71.7e9"), ('thickness = "8 mm"', "thickness = 0.008"),
    ('E = "71.7 GPa"', 'E = "71.7 MPa"'),     # written with a unit: taken as written
])
def test_a_bare_constant_a_solid_has_and_any_written_unit_pass(old, new):
    from flexdyn.mechanism import loads

    loads(_with(old, new), source="m.toml")


def test_a_bare_plate_many_times_thicker_than_the_drawing_is_refused():
    from flexdyn.mechanism import loads

    # The drawing spans x -20..60 mm = 80 mm: 0.8 m is 10 times that (refused), 0.3 m 3.75 times (taken as given).
    with pytest.raises(InputError, match=r"thickness = 0\.8 means 0\.8 m .* 10 times the drawing's size \(80 mm "
                                         r"across\).* e\.g\. '0\.8 mm'"):
        loads(_with('thickness = "8 mm"', "thickness = 0.8"), source="m.toml")
    assert loads(_with('thickness = "8 mm"', "thickness = 0.3"), source="m.toml").thickness == 0.3
    assert loads(_with('thickness = "8 mm"', 'thickness = "800 mm"'), source="m.toml").thickness == 0.8


def test_overrides_and_python_materials_follow_the_rule():
    from flexdyn.materials import Material
    from flexdyn.mechanism import loads

    for override, said in [({"plate.thickness": 8}, "thickness = 8 means 8 m"),
                           ({"plate.thickness": "8"}, "thickness = 8 means 8 m"),
                           ({"material.rho": 2.81}, "'2.81 g/cm^3'"), ({"material.E": "71.7"}, "'71.7 GPa'")]:
        with pytest.raises(InputError, match=r"m\.toml") as error:
            loads(LEVER, source="m.toml", overrides=override)
        assert said in str(error.value), override
    # --set plate.thickness=8mm and the SI float both give 8 mm: the plate's mass is rho t A (hand: 2810 * 0.008 *
    # 55 mm * 10 mm), to round-off.
    for value in ("8mm", 0.008):
        lever = loads(LEVER, source="m.toml", overrides={"plate.thickness": value}).body("lever")
        assert lever.mass == pytest.approx(2810 * 0.008 * 0.055 * 0.010, rel=1e-12)
    with pytest.raises(InputError, match=r"'71.7 GPa'"):       # flexdyn hinge --E 71.7
        Material.from_quantities("given by --E", E="71.7", nu=0.33)
    assert Material.from_quantities("x", E=71.7e9, nu=0.33, rho="2.81 g/cm^3").rho == pytest.approx(2810.0)



def test_the_hinge_command_judges_a_bare_yield_strength(capsys):
    # flexdyn hinge --material 7075 --yield-strength 503 was 503 Pa silently (the stroke then ~1e-6 of the real one)
    from flexdyn.cli import main

    argv = ["hinge", "circular", "--R", "2mm", "--t", "0.4mm", "--b", "7mm", "--material", "7075", "--json"]
    assert main([*argv, "--yield-strength", "503"]) == 2
    assert "--yield-strength: yield_strength = 503 has no unit" in capsys.readouterr().err
    for written in ("503 MPa", "503e6"):
        assert main([*argv, "--yield-strength", written]) == 0
        assert '"yield_strength": 503000000.0' in capsys.readouterr().out

# ------------------------------------------------------------------------------------------ bare angles

@pytest.mark.parametrize(("old", "new", "said"), [
    ('direction = "90 deg"', "direction = 90",
     "direction = 90 has no unit, so it is 90 rad = 5156.62 deg (bare angles are radians)"),   # 90 * 180 / pi
    ('direction = "90 deg"', 'direction = "-45"', "for degrees write '-45 deg'"),
    ('at = [0, 0]\nprofile', 'at = [0, 0]\naxis = 90\nprofile', "axis = 90 has no unit"),
])
def test_a_bare_angle_beyond_one_turn_is_refused(old, new, said):
    from flexdyn.mechanism import loads

    with pytest.raises(InputError, match=r"a bare angle beyond one turn \(2 pi\) is a likely unit slip") as error:
        loads(_with(old, new), source="m.toml")
    assert said in str(error.value)


def test_a_bare_angle_within_one_turn_is_radians_and_named_in_geometry_messages():
    from flexdyn.mechanism import loads

    port = loads(_with('direction = "90 deg"', "direction = 1.5707963267948966"), source="m.toml").port("tip")
    assert port.direction == pytest.approx([0.0, 1.0], abs=1e-15)           # pi/2 rad, cos and sin to round-off
    with pytest.raises(InputError) as error:      # 1.5 rad = 85.94 deg: the leaf's end faces miss both bodies
        loads(_with("at = [0, 0]\nprofile", "at = [0, 0]\naxis = 1.5\nprofile"), source="m.toml")
    assert "(axis = 1.5 has no unit: read as 1.5 rad = 85.9437 deg; for degrees write '1.5 deg')" in str(error.value)


# ------------------------------------------------------------------------- --set of a coordinate, bare number

@pytest.mark.parametrize("written", ["at = [60, 0]", "at = [60.0, 0]"])
def test_a_bare_coordinate_override_is_metres_however_the_file_wrote_it(written):
    from flexdyn.mechanism import loads

    text = LEVER.replace("at = [60, 0]", written)
    for value in (0.05, "0.05", "50 mm", "50"):   # "50": the same rule, 50 m, off the lever (refused below)
        if value == "50":
            with pytest.raises(InputError) as error:
                loads(text, source="m.toml", overrides={"port.tip.at.0": value}, override_option="--set")
            assert ("m.toml: note: --set port.tip.at.0=50 is 50 m: a bare number given as an override is SI"
                    in str(error.value)) and "write '50 mm'" in str(error.value)
            continue
        port = loads(text, source="m.toml", overrides={"port.tip.at.0": value}).port("tip")
        assert port.at[0] == pytest.approx(0.05, rel=1e-12), value


def test_an_integer_entry_stays_an_integer_under_an_override():
    from flexdyn.mechanism import loads

    text = LEVER.replace('outline = [[5, -5], [60, -5], [60, 5], [5, 5]]',
                         'outline = [[5, -5], [60, -5], [60, 5], [5, 5]]\n'
                         'holes = [{ center = [30, 0], radius = 2, segments = 16 }]')
    lever = loads(text, source="m.toml", overrides={"body.lever.holes.0.segments": "32"}).body("lever")
    assert len(lever.holes[0]) == 32


# --------------------------------------------------------------------------------- a material per body

def test_a_material_inside_a_body_says_the_one_material_rule():
    from flexdyn.mechanism import loads

    text = LEVER.replace('name = "lever"\noutline', 'name = "lever"\nmaterial = "Ti-6Al-4V"\noutline')
    with pytest.raises(InputError) as error:
        loads(text, source="m.toml")
    said = str(error.value)
    assert "body 'lever' ([[body]] #2) has material = ..., a top-level key of the file that [[body]] does not take" \
        in said and "give its mass, inertia and centroid in its [[body]]" in said
    assert "move [[body]] below" not in said     # it is below them already


# ------------------------------------------------------------------------------------ a port on the ground

def test_a_port_on_a_fixed_body_is_refused_naming_the_port_and_the_body():
    from flexdyn.mechanism import loads

    text = LEVER + ('[[port]]\nname = "gp"\nbody = "ground"\nat = [-10, 0]\ndirection = [0, 1]\n'
                    '[[actuator]]\nname = "stack"\nport = "gp"\nstiffness = "20 N/um"\n')
    with pytest.raises(InputError) as error:
        loads(text, source="m.toml")
    said = str(error.value)
    assert said.count("\n") == 0, said        # one problem: the port; the actuator is named in it
    assert said.startswith("m.toml: port 'gp' (port #2): is on the fixed body 'ground': a force there goes into "
                           "the ground and moves nothing") and "actuator 'stack' at it" in said
    assert "moving bodies: lever" in said


# ------------------------------------------------------------------------------- coordinates in messages

def test_message_coordinates_drop_the_round_off_of_a_rotation():
    from flexdyn.mechanism import loads

    # axis 90 deg: the leaf's end faces are at (5 mm cos 90 deg, -+5 mm) = (3.1e-19 m, -+5 mm), off both bodies.
    with pytest.raises(InputError) as error:
        loads(_with("at = [0, 0]\nprofile", 'at = [0, 0]\naxis = "90 deg"\nprofile'), source="m.toml")
    said = str(error.value)
    assert "(centre [0, -5] mm, 0.5 mm long, across the axis)" in said and "e-1" not in said, said


def test_a_bare_length_parameter_override_that_fails_a_check_says_how_it_was_read():
    # flexdyn analyze lever.toml --set t=0.6 (a new user's leaf lever, t = "0.5 mm" in [parameters]): the leaf's
    # end faces no longer met the bodies, and nothing said that 0.6 was read as 0.6 m
    from flexdyn.mechanism import loads

    text = LEVER.replace('[plate]', '[parameters]\nt = "0.5 mm"\n\n[plate]', 1).replace(
        'l = "10 mm", t = "0.5 mm"', 'l = "10 mm", t = "t"')
    with pytest.raises(InputError) as error:
        loads(text, source="m.toml", overrides={"t": 0.6}, override_option="--set")
    assert ("m.toml: note: --set t=0.6 is 0.6 m: a bare number given as an override is SI (metres for the length "
            "t, whose default is '0.5 mm'); for 0.6 mm write '0.6 mm'") in str(error.value)
    assert loads(text, source="m.toml", overrides={"t": "0.6 mm"}).hinges[0].profile.t == pytest.approx(6e-4)
