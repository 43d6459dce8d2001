"""CAD in and out as a new user meets it (H29 item 11): what an export drops and an import overrides is said, and
files land where and as named.

- the CalculiX deck says in ``**`` comments what its thin plane-stress section scales, and a load added by those
  words gives the plate's displacement (ccx against flexdyn's own FE on the same mesh);
- ``export`` names what the file cannot carry (actuators, point masses, damping, ...), and what it names is
  indeed missing when the file is read back, while what it carries comes back;
- ``import --units`` against the drawing's $INSUNITS warns, naming both units and the factor;
- an ``--out`` whose suffix is another format's is refused, naming both; the format follows the suffix;
- errors name the drawing; a STEP file OpenCASCADE cannot parse gives one message, none of OpenCASCADE's lines.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import ezdxf
import pytest
from _require import missing

import flexdyn as fd
from flexdyn import fem
from flexdyn.cad.export import dropped, format_for, step_volume, write_dxf, write_inp
from flexdyn.cli import main
from flexdyn.errors import InputError
from flexdyn.fem import calculix as cx

#: A lever on one circular hinge with everything a drawing cannot carry: a point mass, an actuator, damping; and a
#: sensor, which the DXF does carry (its mass in the label).
AMPLIFIER = """\
name = "amplifier"
length_unit = "mm"
material = "Al 7075-T6"

[plate]
thickness = "8 mm"

[[body]]
name = "ground"
fixed = true
outline = [[-18, -20], [-3, -20], [-3, 20], [-18, 20]]

[[body]]
name = "lever"
outline = [[3, -5], [65, -5], [65, 5], [3, 5]]

[[hinge]]
name = "pivot"
between = ["ground", "lever"]
at = [0, 0]
profile = { type = "circular", R = "3 mm", t = "0.5 mm" }

[[port]]
name = "input"
body = "lever"
at = [10, -5]
direction = [0, 1]

[[port]]
name = "output"
body = "lever"
at = [60, 5]
direction = [0, 1]

[[sensor]]
name = "acc"
port = "output"
mass = "2 g"

[[point_mass]]
name = "payload"
body = "lever"
at = [40, 0]
mass = "10 g"

[[actuator]]
name = "stack"
port = "input"
stiffness = "20 N/um"
moving_mass = "3 g"

[damping]
modal = [0.02]
"""


@pytest.fixture()
def amplifier(tmp_path):
    path = tmp_path / "amp.toml"
    path.write_text(AMPLIFIER)
    return path


def test_deck_comments_say_the_section_scaling_and_a_load_added_by_them_gives_the_plates_displacement(tmp_path):
    exe = cx.ccx_path()
    if exe is None:
        missing("CalculiX (ccx)", "the deck check needs it: ./setup.sh --test installs calculix-ccx")
    mech = fd.load_example("single-hinge-lever")
    text = write_inp(mech, tmp_path / "lever.inp", n_modes=2, elements_across_neck=3).read_text()
    comments = " ".join(line[3:] for line in text.splitlines() if line.startswith("**"))
    # the deck states the plate, the section it writes, and the factor a user's force takes
    assert re.search(r"the plate is b = 1\.000000e-02 m thick", comments)
    section = float(text.split("*SOLID SECTION, ELSET=EALL, MATERIAL=MAT\n")[1].splitlines()[0])
    assert f"the section below is {section:.6e} m" in comments
    factor = float(re.search(r"a force F on the plate is written as F \* (\S+) \(\*CLOAD\)", comments)[1])
    assert factor == pytest.approx(section / mech.thickness, rel=1e-6)  # 6 digits printed
    # follow the words: 1 N on the tip as CLOAD = 1 N x factor, in place of the frequency step
    m = fem.mesh(mech, elements_across_neck=3)  # the mesh write_inp made (gmsh is deterministic)
    tip = m.points["tip"]
    static = (f"*STEP\n*STATIC\n*CLOAD\n{tip + 1}, 2, {1.0 * factor:.12e}\n*NSET, NSET=NOUT\n{tip + 1}\n"
              "*NODE PRINT, NSET=NOUT\nU\n*END STEP\n")
    deck = tmp_path / "user.inp"
    deck.write_text(text.replace("*STEP\n*FREQUENCY\n2\n*END STEP\n", static))
    u = cx.run(deck, ccx=exe).displacements[tip]
    k = fem.static(fem.build(mech, m, "plane-stress")).port_stiffness["tip"]
    # ccx's plane-stress wedges against our CPS6 on the same mesh: the cross-check's 1e-4 (docs/fem.md); without
    # the factor the displacement would be b / section = 1000 times this
    assert 1.0 / u[1] == pytest.approx(k, rel=1e-4)


def test_plane_strain_deck_says_its_section_is_the_plate(tmp_path):
    mech = fd.load_example("single-hinge-lever")
    text = write_inp(mech, tmp_path / "l.inp", idealization="plane-strain", n_modes=1,
                     elements_across_neck=1.5).read_text()
    assert "** The section is the plate thickness b = 1.000000e-02 m" in text


def test_export_names_what_the_file_cannot_carry_and_the_read_back_lacks_exactly_that(amplifier, tmp_path, capsys):
    out = tmp_path / "amp.dxf"
    assert main(["export", str(amplifier), "--out", str(out)]) == 0  # the format from the suffix
    shown = capsys.readouterr().out
    notes = [line for line in shown.splitlines() if line.startswith("note: not in the DXF")]
    assert any("'payload'" in n for n in notes) and any("'stack'" in n and "2e+07 N/m" in n for n in notes)
    assert any("modal damping ratios 0.02" in n for n in notes) and any("Al 7075-T6" in n for n in notes)
    assert not any("acc" in n for n in notes)  # the sensor is drawn (its mass in the label)
    back = tmp_path / "back.toml"
    assert main(["import", str(out), "--thickness", "8mm", "--material", "Al 7075-T6", "--no-figure",
                 "--out", str(back)]) == 0
    capsys.readouterr()
    read = fd.load(back)
    assert not read.point_masses and not read.actuators and read.damping.modal is None  # dropped, as said
    assert [(s.name, s.mass) for s in read.sensors] == [("acc", pytest.approx(2e-3, rel=1e-12))]  # carried
    for fmt, must in (("step", "'payload'"), ("svg", "'input', 'output'")):
        assert main(["export", str(amplifier), "--format", fmt, "--out", str(tmp_path / f"a.{fmt}"), "--json"]) == 0
        assert any(must in n for n in json.loads(capsys.readouterr().out)["notes"])
    assert dropped(read, "inp") == ()  # nothing in it a modal deck would lose


def test_import_units_against_the_drawings_unit_warns(tmp_path, capsys):
    drawing = tmp_path / "lever.dxf"
    write_dxf(fd.load_example("single-hinge-lever"), drawing)  # $INSUNITS = 4 (mm)
    args = ["import", str(drawing), "--thickness", "10mm", "--material", "AISI 1045", "--no-figure"]
    assert main([*args, "--units", "in", "--out", str(tmp_path / "in.toml")]) == 0
    err = capsys.readouterr().err
    assert "warning: lever.dxf declares its unit as mm ($INSUNITS = 4); --units in overrides it" in err
    assert "read 25.4 times" in err
    assert "# warning: lever.dxf declares its unit as mm" in (tmp_path / "in.toml").read_text()
    assert main([*args, "--units", "mm", "--out", str(tmp_path / "mm.toml")]) == 0
    assert "warning" not in capsys.readouterr().err  # the drawing's own unit: nothing to say
    # the override is taken, as warned: every length 25.4 times the drawing's
    radius = [fd.load(tmp_path / f"{u}.toml").hinges[0].profile.params["R"] for u in ("in", "mm")]
    assert radius[0] / radius[1] == pytest.approx(25.4, rel=1e-9)


@pytest.mark.parametrize(("args", "said"), [
    (["export", "single-hinge-lever", "--format", "svg", "--out", "{tmp}/x.dxf"],
     "ends in .dxf, a DXF file's name, but the format is svg"),
    (["export", "single-hinge-lever", "--out", "{tmp}/x.txt"], "ends in .txt, no format's name"),
    (["export", "single-hinge-lever", "--format", "inp", "--out", "{tmp}/x"], "has no suffix"),
    (["import", "{tmp}/l.dxf", "--thickness", "10mm", "--material", "AISI 1045", "--out", "{tmp}/x.dxf"],
     "flexdyn import writes a TOML description, whose name ends in .toml (.dxf given): name it x.toml"),
])
def test_an_out_whose_suffix_is_not_the_formats_is_refused(args, said, tmp_path, capsys):
    write_dxf(fd.load_example("single-hinge-lever"), tmp_path / "l.dxf")
    assert main([a.format(tmp=tmp_path) for a in args]) == 2
    assert said in capsys.readouterr().err
    # nothing written (the claim's lock file goes when the process ends, outputs.py)
    assert [p.name for p in tmp_path.iterdir() if not p.name.startswith(".")] == ["l.dxf"]


def test_format_follows_the_suffix_and_missing_folders_are_made(tmp_path):
    assert [format_for(p) for p in ("a.dxf", "a.SVG", "a.stp", "a.step", "a.inp")] == \
        ["dxf", "svg", "step", "step", "inp"]
    out = tmp_path / "new" / "deeper" / "lever.svg"  # as outputs.check_file does for every --out
    assert main(["export", "single-hinge-lever", "--out", str(out)]) == 0
    assert out.read_text().lstrip().startswith("<")
    with pytest.raises(InputError, match="is a folder"):
        format_for(tmp_path, "dxf")


def test_import_errors_name_the_drawing(tmp_path, capsys):
    doc = ezdxf.new(units=4)
    for a, b in [((0, 0), (30, 0)), ((30, 0), (30, 10)), ((30, 10), (0, 10))]:
        doc.modelspace().add_line(a, b)
    doc.saveas(tmp_path / "open.dxf")
    doc.header["$INSUNITS"] = 0
    doc.saveas(tmp_path / "bare.dxf")
    for name, said in (("open.dxf", "the outline is open"), ("bare.dxf", "states no length unit")):
        assert main(["import", str(tmp_path / name), "--thickness", "10mm", "--material", "AISI 1045",
                     "--out", str(tmp_path / "o.toml")]) == 2
        err = capsys.readouterr().err
        assert f"{tmp_path / name}: " in err and said in err and len(err.strip().splitlines()) == 1


def test_an_unparsable_step_file_gives_one_message_and_none_of_opencascades(tmp_path, capfd):
    bad = tmp_path / "bad.step"
    bad.write_text("ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\nENDSEC;\nEND-ISO-10303-21;\n")
    with pytest.raises(InputError, match="no solid"):
        step_volume(bad)
    assert main(["fem", str(bad), "--material", "AISI 1045", "--fix", "x<0"]) == 2
    shown = capfd.readouterr()
    assert "StepFile" not in shown.out + shown.err
    assert len(shown.err.strip().splitlines()) == 1 and "no solid" in shown.err


def test_a_neck_the_drawing_does_not_name_as_a_hinge_is_warned(tmp_path):
    # a new user's folded-leaf stage (H38): exported and imported back, the 8 mm stage between the inner leaves'
    # roots read as a ninth hinge, a leaf t 8 mm, exit 0 and silent (its first mode 228.8 -> 273.5 Hz). The DXF
    # names its 8 hinges on the layer 'hinges'; the neck it does not name is warned. The shipped round trips,
    # every neck named, stay silent (tests/test_cad_import.py).
    from flexdyn.cad.importer import import_dxf

    mech = fd.load(Path(__file__).parent / "mechanisms" / "double-compound-stage-8mm.toml")
    path = tmp_path / "stage.dxf"
    write_dxf(mech, path)
    result = import_dxf(path, thickness=mech.thickness, material="Al 7075-T6")
    warned = [n for n in result.notes if n.startswith("warning: the neck at")]
    assert len(result.mechanism.hinges) == 9 and len(warned) == 1
    assert "(0, 0) mm (leaf, l 19.5 mm, t 8 mm) is read as hinge 'H5'" in warned[0]
    assert "names its 8 hinges on the layer 'hinges'" in warned[0]
    lever = fd.load_example("lever-1-3")
    write_dxf(lever, tmp_path / "lever.dxf")
    assert not [n for n in import_dxf(tmp_path / "lever.dxf", thickness=lever.thickness,
                                      material="AISI 1045").notes if "warning" in n]
