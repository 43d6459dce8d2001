"""flexdyn analyze says where the revolute PRB is measurably off for the mechanism at hand (prb.model_warnings).

References, independent of the warning code: the PRB with each hinge's full compliance (prb.build(...,
"compliance")) for the series-compliance check, and flexdyn's plane-stress FE fit of the neck
(hinges.fitted.fit_stiffness) against Lobontiu's closed form (hinges.stiffness) for the neck check.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flexdyn import prb
from flexdyn.cli import main
from flexdyn.hinges import stiffness
from flexdyn.hinges.fitted import fit_stiffness
from flexdyn.mechanism import load, load_example, template

STACK = Path(__file__).parent / "mechanisms" / "piezo-lever-stiff-stack.toml"


def test_a_stiff_actuator_in_series_with_a_hinge_is_warned_with_the_compliance_models_frequency():
    mech = load(STACK)
    result = prb.analyze(mech)
    full = prb.modal(prb.build(mech, hinge_model="compliance")).frequencies[0]
    # the stack (30 N/um) is 99.7 % of K_eq: the revolute PRB's 1516 Hz is the hinge's axial compliance away from
    # the full-compliance 852 Hz (the FE gives 743 Hz)
    assert full / result.modes.frequencies[0] - 1 < -0.4
    # the figures docs/prb.md and the file's comment quote: pins 1516 Hz, full compliance 852 Hz
    assert (round(result.modes.frequencies[0]), round(full)) == (1516, 852)
    [series] = [w for w in result.warnings if "full compliance" in w]
    assert f"{full:.4g} Hz" in series and "compliance" in series
    # with the compliance model asked for, nothing is left to warn about
    assert prb.analyze(mech, "compliance").warnings == ()


@pytest.mark.parametrize(("R", "t", "warned"), [("4.7 mm", "4.7 mm", True), ("4.7 mm", "0.3 mm", False)])
def test_a_stubby_neck_is_warned_with_the_fe_fit(R, t, warned):
    """t/R = 1: Lobontiu is +16 % stiff against the plane-stress FE with rigid end sections (docs/hinges.md);
    t/R = 0.064: about +2.6 %, below the 5 % threshold."""
    mech = template("single-hinge-lever").load({"R": R, "t": t})
    hinge = mech.hinges[0]
    used = stiffness(hinge.profile, mech.material.E, mech.thickness, model=hinge.model)
    fe = float(fit_stiffness(hinge.profile, mech.material.E, mech.thickness, mech.material.nu, "plane-stress"))
    found = [w for w in prb.analyze(mech).warnings if "plane-stress FE of the neck" in w]
    assert bool(found) == warned == bool(used / fe - 1 > 0.05)
    if warned:
        assert f"{used / fe - 1:+.0%}" in found[0] and f"'{hinge.name}'" in found[0]


@pytest.mark.parametrize("name", ["single-hinge-lever", "lever-1-3", "paper-lumped"])
def test_shipped_examples_within_five_percent_are_not_warned(name):
    # their hinges are within 5 % of the FE fit (t/R 0.13 and below) and no actuator dominates. (The bridge
    # amplifier was here while only the first mode was checked; its working mode and output stiffness are 32 % and
    # 58 % off as pins, and it is warned: test_an_amplifiers_working_mode_and_output_stiffness_are_warned.)
    assert prb.analyze(load_example(name)).warnings == ()


def test_the_command_line_prints_the_warnings_and_the_json_carries_them(capsys):
    assert main(["analyze", str(STACK), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert any("full compliance" in w for w in data["warnings"])
    assert main(["analyze", str(STACK)]) == 0
    assert "warning: with each hinge's full compliance" in capsys.readouterr().out


def test_the_parallelogram_necks_quoted_in_docs_prb():
    # docs/prb.md quotes the shipped parallelogram's necks as +6 % stiff against the plane-stress FE fit
    [neck] = prb.analyze(load_example("parallelogram")).warnings
    assert "+6% off flexdyn's plane-stress FE of the neck" in neck and neck.startswith("hinges 'upper-left'")


def test_the_stiff_stacks_fe_frequency_quoted_in_docs_prb():
    # docs/prb.md: plane-stress FE 743 Hz (default mesh), below the full-compliance PRB's 852 Hz: the bodies'
    # elasticity and the neck ends, which no PRB has, make up the rest
    from flexdyn import fem

    assert round(fem.analyze(load(STACK), n_modes=1).modes.frequencies[0]) == 743


# ------------------------------------------------------------------------------------ every headline number (H28)

MECHANISMS = Path(__file__).parent / "mechanisms"


def _smallest_mass_mode(modes, port: str) -> int:
    """The mode with the smallest effective mass at ``port``: the working mode, found here on its own."""
    mass = np.asarray(modes.effective_mass[port], dtype=float)
    return int(np.argmin(np.where(np.isfinite(mass), mass, np.inf)))


@pytest.mark.parametrize("source", [MECHANISMS / "piezo-amplifier-1-5.toml", "bridge-amplifier",
                                    MECHANISMS / "half-bridge-leaves.toml"])
def test_an_amplifiers_working_mode_and_output_stiffness_are_warned(source):
    """Pins are rigid along the hinges, which carry an amplifier's working mode: the compliance model (within
    about 10 % of plane-stress FE on all three, docs/prb.md and `flexdyn compare`) is 32-56 % lower in the working
    mode and 58-84 % softer at the output. The reference is the compliance model, built and read here."""
    mech = load_example(source) if isinstance(source, str) else load(source)
    result = prb.analyze(mech)
    full = prb.build(mech, hinge_model="compliance")
    modes, statics = prb.modal(full), prb.static(full)
    f_pins = result.modes.frequencies[_smallest_mass_mode(result.modes, "output")]
    f_full = modes.frequencies[_smallest_mass_mode(modes, "output")]
    k_pins, k_full = result.static.port_stiffness["output"], statics.port_stiffness["output"]
    assert f_full / f_pins - 1 < -0.3 and k_full / k_pins - 1 < -0.5  # far beyond the 5 % of the rule
    [moving] = [w for w in result.warnings if "the modes move" in w]
    assert "the working mode" in moving and f"{f_pins:.4g} -> {f_full:.4g} Hz" in moving
    [ports] = [w for w in result.warnings if "port statics" in w]
    assert "port output stiffness" in ports and f"{k_full / 1e3:.4g} kN/m" in ports  # 257.2, 202.1, 142.4
    assert all("hinge_model='compliance'" in w and "flexdyn compare" in w for w in (moving, ports))
    # with the compliance model asked for, nothing is left to warn about
    assert prb.analyze(mech, "compliance").warnings == ()


def test_the_half_bridges_modes_are_paired_by_shape_not_by_order():
    """The half bridge's compliance model swaps modes 3 and 4 (`flexdyn compare`: PRB 3 -> compliance 4, MAC 0.98;
    PRB 4 -> compliance 3, MAC 0.82): the warning compares each with its partner of the same shape."""
    result = prb.analyze(load(MECHANISMS / "half-bridge-leaves.toml"))
    [moving] = [w for w in result.warnings if "the modes move" in w]
    assert "mode 3 1853 -> 1719 Hz" in moving and "at 'output') 2643 -> 1695 Hz" in moving
    assert "mode 1 820.2 -> 778.2 Hz (-5%)" in moving                 # -5.1 %: the first mode as before


@pytest.mark.parametrize("overrides", [{"R": "3 mm", "t": "0.15 mm"}, {"R": "2 mm", "t": "0.2 mm", "L": "40 mm"},
                                       {"R": "1 mm", "t": "0.08 mm"}])
def test_a_lever_on_a_slender_circular_notch_is_not_warned(overrides):
    """t/R 0.05-0.1 (the shipped lever is t/R 0.13): pins and full compliance agree in every number (the
    reference, computed here), within the 5 % of the rule, and the neck is within 5 % of the plane-stress FE fit."""
    mech = template("single-hinge-lever").load(overrides)
    pins = prb.analyze(mech)
    full = prb.analyze(mech, "compliance")
    assert abs(full.modes.frequencies[0] / pins.modes.frequencies[0] - 1) < 0.05
    for port, k in pins.static.port_stiffness.items():
        assert abs(full.static.port_stiffness[port] / k - 1) < 0.05
        assert abs(full.static.stroke[port] / pins.static.stroke[port] - 1) < 0.05
    assert pins.warnings == ()


def test_the_command_line_names_its_flag_in_the_new_warnings(capsys):
    assert main(["analyze", str(MECHANISMS / "piezo-amplifier-1-5.toml")]) == 0
    out = " ".join(capsys.readouterr().out.split())  # rich wraps long lines
    assert "warning: with each hinge's full compliance" in out and "2250 -> 993 Hz" in out
    assert "use --hinge-model compliance for these numbers" in out and "hinge_model=" not in out


# ------------------------------------------------------------------------ a neck beyond the fitted range (H28)


@pytest.mark.parametrize("t", ["2.4 mm", "6 mm"])
def test_a_neck_stubbier_than_the_fitted_range_is_still_warned(t):
    """t/R 1.2 and 3 (fitted 0.02-1): beam theory does not hold there. The figure is the fit held at t/R = 1
    (Lobontiu +16 %), and the PRB is stiffer than the whole part by more: its bodies deform around such a neck
    (FE of the part: PRB K_eq +65 % at t/R 1.2, bench/stubby_necks.py has the table)."""
    mech = template("single-hinge-lever").load({"R": "2 mm", "t": t})
    hinge = mech.hinges[0]
    used = stiffness(hinge.profile, mech.material.E, mech.thickness, model=hinge.model)
    # the figure: Lobontiu against the fit at the range's end, t/R = 1, inside the range
    end = template("single-hinge-lever").load({"R": "2 mm", "t": "2 mm"}).hinges[0].profile
    figure = (stiffness(end, mech.material.E, mech.thickness, model=hinge.model)
              / float(fit_stiffness(end, mech.material.E, mech.thickness, mech.material.nu, "plane-stress")) - 1)
    assert used > 0 and 0.1 < figure < 0.2
    [neck] = [w for w in prb.analyze(mech).warnings if "outside the range" in w]
    assert f"t/R = {float(t.split()[0]) / 2:g} outside 0.02-1" in neck and "beam theory is not valid" in neck
    assert f"{figure:+.0%} off" in neck and "by at least that" in neck
    assert "flexdyn compare FILE" in neck and "fe-plane-stress" in neck


def test_the_stubby_necks_figure_is_a_lower_bound_on_the_parts_error():
    """What "at least" claims, against the FE of the whole part (plane stress, default mesh)."""
    from flexdyn import fem

    mech = template("single-hinge-lever").load({"R": "2 mm", "t": "2.4 mm"})
    hinge = mech.hinges[0]
    used = stiffness(hinge.profile, mech.material.E, mech.thickness, model=hinge.model)
    held = float(fit_stiffness(hinge.profile, mech.material.E, mech.thickness, mech.material.nu, "plane-stress"))
    f_prb = prb.analyze(mech).modes.frequencies[0]
    f_fe = fem.analyze(mech, n_modes=1).modes.frequencies[0]
    # the first mode's stiffness ratio (f_prb / f_fe)^2 - 1: +65 % against the figure's +16 %. The PRB leaves the
    # neck's own mass out (the FE has it), which raises the ratio by about that mass's share of J, a few percent
    # at most at this neck (0.4 g, near the axis, on a 16 g lever), far inside the margin
    assert (f_prb / f_fe) ** 2 - 1 > 2 * (used / held - 1) > 0.2


# ----------------------------------------------------------- the large-rotation refusal in each caller's words (H28)


@pytest.mark.parametrize("argv", [["--hinge-model", "compliance"], ["--hinge-model", "fe-plane-stress"]])
def test_simulate_nonlinear_with_another_hinge_model_names_the_flag(capsys, argv):
    code = main(["simulate", "single-hinge-lever", *argv, "--excite", "step:tip:1 N", "--nonlinear"])
    err = " ".join(capsys.readouterr().err.split())
    assert code == 2 and f"--nonlinear: the large-rotation simulation is of the PRB (revolute) model; the {argv[1]}" \
        " hinge model has no large-rotation form here: use --hinge-model prb" in err
    assert "hinge_model=" not in err and "Traceback" not in err


def test_the_python_api_names_its_parameter_for_the_same_refusal():
    from flexdyn.errors import InputError
    from flexdyn.prb import Excitation, simulate_ports

    model = prb.build(load_example("single-hinge-lever"), hinge_model="compliance")
    with pytest.raises(InputError, match=r"build it with hinge_model='prb'"):
        simulate_ports(model, [Excitation("step", "tip", 1.0)], samples=50, nonlinear=True)


def test_the_amplifier_table_of_docs_prb():
    # docs/prb.md ("When the PRB model is not enough") quotes pins -> compliance from these warnings
    quoted = {MECHANISMS / "piezo-amplifier-1-5.toml": ("2250 -> 993 Hz", "1.602 MN/m -> 257.2 kN/m"),
              "bridge-amplifier": ("1771 -> 1205 Hz", "475.9 kN/m -> 202.1 kN/m"),
              MECHANISMS / "half-bridge-leaves.toml": ("2643 -> 1695 Hz", "565.2 kN/m -> 142.4 kN/m")}
    for source, (mode, stiff) in quoted.items():
        mech = load_example(source) if isinstance(source, str) else load(source)
        text = " ".join(prb.analyze(mech).warnings)
        assert mode in text and stiff in text, source
