"""Per-mode comparison, the whole-mechanism comparison and ``flexdyn compare`` on the command line."""

import json
from pathlib import Path

import numpy as np
import pytest

from flexdyn.cli import main
from flexdyn.compare import combine_measured, compare_modes
from flexdyn.compare.study import compare_mechanism, free_decay_duration
from flexdyn.errors import InputError
from flexdyn.results import ModalResult


def modal(frequencies, zetas=None, model="x", **details):
    f = np.asarray(frequencies, dtype=float)
    z = np.zeros_like(f) if zetas is None else np.asarray(zetas, dtype=float)
    return ModalResult(f, z, model=model, assumptions=(f"{model} assumption",), details=details)


def test_relative_differences_are_against_measurement_first_then_fem():
    sources = {"prb": modal([80.0, 500.0]), "fem": modal([76.0, 400.0, 900.0]),
               "measured": modal([39.0, 75.0], [0.01, 0.02], frequency_std=[0.1, 0.2])}
    table = compare_modes(sources)
    assert table.reference == "measured" and table.base == "fem"
    rows = table.rows()
    assert len(rows) == 3
    # measured 75 Hz is matched to the FE's 76 Hz mode; 39 Hz is a factor 1.9 from every model mode, so it is
    # listed as unmatched instead of being forced onto a row
    assert rows[0]["measured"]["frequency"] == 75.0
    assert "measured" not in rows[1] and "measured" not in rows[2]
    assert table.unmatched == {"measured": [39.0]}
    assert rows[0]["measured"]["frequency_std"] == 0.2
    assert rows[0]["fem"]["relative_difference"] == pytest.approx(76 / 75 - 1)
    assert rows[0]["prb"]["relative_difference"] == pytest.approx(80 / 75 - 1)
    assert "prb" not in rows[2]  # the PRB model has only two modes
    assert rows[0]["prb"]["assumptions"] == ["x assumption"]


def test_without_measurement_or_fem_the_prb_is_its_own_reference():
    table = compare_modes({"prb": modal([76.0])})
    assert table.reference == "prb"
    assert table.rows()[0]["prb"]["relative_difference"] == 0.0
    with pytest.raises(InputError, match="reference"):
        compare_modes({"prb": modal([76.0])}, reference="fem")


def test_repeated_measurements_give_mean_and_spread():
    repeats = [modal([39.3, 180.0], [0.0140, 0.02]), modal([39.5], [0.0144]), modal([39.4, 181.0], [0.0142, 0.03])]
    combined = combine_measured(repeats)
    assert combined.frequencies[0] == pytest.approx(39.4)
    assert combined.details["frequency_std"][0] == pytest.approx(np.std([39.3, 39.5, 39.4], ddof=1))
    # the second mode is missing in one repeat: mean of the two that have it
    assert combined.frequencies[1] == pytest.approx(180.5)


def test_free_decay_duration_reaches_one_percent_within_bounds():
    f, zeta = 75.99, 0.0088
    t = free_decay_duration(f, zeta)
    assert np.exp(-zeta * 2 * np.pi * f * t) == pytest.approx(0.01)
    assert free_decay_duration(f, 0.0) == pytest.approx(300 / f)
    assert free_decay_duration(f, 0.5) == pytest.approx(40 / f)


@pytest.fixture(scope="module")
def lever_comparison():
    from flexdyn.mechanism import load

    mech = load("single-hinge-lever")
    # 2 elements across the neck: a coarse mesh, enough for the first mode within a few percent, fast
    return compare_mechanism(mech, fem_options={"elements_across_neck": 2}, modes=2, duration=0.42)


def test_mechanism_comparison_runs_every_method(lever_comparison):
    result = lever_comparison
    assert set(result.modal) == {"prb", "prb_compliance", "fem", "fem_plane_strain"}
    assert result.skipped == {}
    f = {name: r.frequencies[0] for name, r in result.modal.items()}
    # the same lever, four models: within 10 % of each other (FE plane stress is the softest, plane strain
    # the stiffest by about 1/(1 - nu^2) = 9 % in E)
    assert max(f.values()) / min(f.values()) < 1.1
    assert f["fem"] < f["fem_plane_strain"]
    data = result.to_json()
    assert {"prb", "prb_compliance", "fem"} <= set(data["modes"][0])
    dyn = result.dynamics[0]
    assert dyn.zeta == pytest.approx(0.0088)  # the file's modal damping ratio
    rows = {r["period"]: r for r in dyn.rows()}
    assert abs(rows[32]["time_error"]) < 1e-6 and abs(rows[32]["velocity_error"]) < 1e-6
    # the FE transient drifts by the frequency ratio of the two models, exactly
    assert dyn.drift("fem") == pytest.approx(f["prb"] / f["fem"] - 1, rel=1e-6)
    for key in ("period", "time_closed_form", "time_numerical", "velocity_closed_form", "velocity_numerical",
                "time_error", "velocity_error"):
        assert key in data["periods"][0]


def test_lumped_description_skips_what_needs_a_drawing():
    from flexdyn.mechanism import load

    result = compare_mechanism(load("paper-lumped"), duration=0.45)
    assert set(result.skipped) == {"prb_compliance", "fem", "fem_plane_strain"}
    assert "drawing" in result.skipped["fem"]
    assert result.modal["prb"].frequencies[0] == pytest.approx(75.9865, rel=1e-5)  # the corrected 76 Hz


def _write_record(path, frequency, zeta, seed):
    from flexdyn.identify import synthetic

    record = synthetic.free_decay(frequency, zeta, fs=5000, duration=1.0, noise=0.01, seed=seed)
    np.savetxt(path, np.column_stack([record.time, record.signal]), delimiter=",",
               header="time [s],acceleration [m/s^2]", comments="")


def test_cli_compare_json_with_measurement(tmp_path, capsys):
    for i, zeta in enumerate((0.0086, 0.0090)):
        _write_record(tmp_path / f"decay{i}.csv", 80.2, zeta, seed=i)
    status = main(["compare", "single-hinge-lever", "--measured", str(tmp_path / "decay0.csv"),
                   "--measured", str(tmp_path / "decay1.csv"), "--no-fem", "--modes", "2",
                   "--duration", "0.42", "--json", "--out", str(tmp_path / "out")])
    assert status == 0
    data = json.loads(capsys.readouterr().out)
    mode = data["modes"][0]
    assert {"prb", "prb_compliance", "measured"} <= set(mode)
    assert "fem" in data["skipped"]  # --no-fem: said, not silently missing
    # two synthetic records at 0.0086 and 0.0090: mean 0.0088, spread between them
    assert mode["measured"]["damping_ratio"] == pytest.approx(0.0088, abs=2e-4)
    assert mode["measured"]["damping_ratio_std"] == pytest.approx(np.std([0.0086, 0.0090], ddof=1), rel=0.3)
    assert data["reference"] == "measured"
    # the free decay uses the measured damping ratio
    assert data["periods"][0]["zeta"] == pytest.approx(mode["measured"]["damping_ratio"])
    assert [p["period"] for p in data["periods"]][:3] == [1, 10, 32]
    assert (tmp_path / "out" / "comparison.json").exists() and (tmp_path / "out" / "periods.csv").exists()
    assert (tmp_path / "out" / "period-errors.svg").exists()


def test_cli_compare_table_and_coarse_step(capsys):
    status = main(["compare", "paper-lumped", "--zeta", "0.0142", "--coarse-step", "1e-3", "--duration", "0.45"])
    out = capsys.readouterr().out
    assert status == 0
    assert "Newmark" in out and "DOP853" in out and "not run" in out


@pytest.mark.parametrize("argv, message", [
    (["compare", "no-such-file.toml"], "no such file"),
    (["compare", "paper-lumped", "--zeta", "1.5"], "--zeta"),
    (["compare", "paper-lumped", "--integrator", "euler"], "euler"),
    (["compare", "paper-lumped", "--integrator", "newmark"], "fixed step"),
    (["compare", "paper-lumped", "--measured", "missing.csv"], "--measured missing.csv"),
    (["compare", "paper-lumped", "--output", "nowhere"], "nowhere"),
])
def test_cli_compare_bad_input_exits_2_with_one_message(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_fe_modal_superposition_matches_the_fem_transient_module(lever_comparison):
    # Independent oracle for the FE transient: flexdyn.fem.transient.response (lsim per mode) released from
    # the static deflection under a tip force, against our eigen-decomposition modal superposition of the
    # same modes and initial modal coordinates q_r(0) = phi_r F / omega_r^2.
    from flexdyn.compare import modal_superposition
    from flexdyn.fem.transient import response

    model, modes = lever_comparison.models["fem"], lever_comparison.modal["fem"]
    force, zeta = 1.0, 0.0088
    t = np.linspace(0.0, 0.05, 2001)
    theirs = response(model, modes, t, initial_forces={"tip": force}, outputs=["tip"], modal=[zeta])
    phi = np.asarray(modes.port_shapes["tip"])
    ours = modal_superposition(modes.frequencies, zeta, phi, phi * force / modes.omega**2)
    scale = np.abs(theirs.velocity["tip"]).max()
    # both exact for a free decay; the difference is round-off of the matrix exponentials (1e-9 of the peak)
    np.testing.assert_allclose(ours.velocity(t), theirs.velocity["tip"], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(ours.displacement(t), theirs.displacement["tip"], rtol=0,
                               atol=1e-9 * np.abs(theirs.displacement["tip"]).max())


def test_3d_out_of_plane_modes_are_set_aside():
    # A plate 0 <= z <= 1 sampled on an irregular cloud: a membrane mode (u_x even in z), a torsion mode
    # (u_y odd in z, as large as a membrane one in the x-y components) and a bending mode (u_z): only the first
    # is comparable with the planar models.
    from types import SimpleNamespace

    from flexdyn.compare.study import in_plane_modes

    rng = np.random.default_rng(0)
    nodes = rng.uniform([0, 0, 0], [10, 2, 1], size=(4000, 3))
    x, z = nodes[:, 0], nodes[:, 2]
    membrane = np.stack([x / 10, 0 * x, 0 * x], axis=1)
    torsion = np.stack([0 * x, z - 0.5, 0.05 * x], axis=1)
    bending = np.stack([-(z - 0.5) * 0.1, 0 * x, (x / 10) ** 2], axis=1)
    # free-DOF vectors numbered 3 * node + component, as FEModel.expand expects them
    shapes = np.stack([torsion, membrane, bending], axis=2).reshape(3 * len(nodes), 3)
    model = SimpleNamespace(mesh=SimpleNamespace(nodes=nodes), expand=lambda s: s.reshape(len(nodes), 3, -1))
    result = ModalResult(np.array([50.0, 80.0, 120.0]), np.zeros(3), shapes, {"tip": np.array([0.1, 1.0, 0.0])},
                         {}, "fem", ("3d",), {})
    kept = in_plane_modes(model, result, 2)
    assert kept.frequencies.tolist() == [80.0]
    assert kept.details["out_of_plane_frequencies"] == [50.0, 120.0]
    assert kept.port_shapes["tip"].tolist() == [1.0]
    np.testing.assert_array_equal(kept.shapes[:, 0], membrane.ravel())


PIEZO = str(Path(__file__).parent / "mechanisms" / "piezo-amplifier-1-5.toml")


def test_cli_mode_chooses_the_decayed_mode_and_says_why(capsys):
    # the 1:5 piezo lever: by default the working mode 2 (the smallest effective mass at the output, 8 g against
    # 60 kg for the input block's parasitic rotation); --mode 1 releases the parasitic one instead
    assert main(["compare", PIEZO, "--no-fem", "--json", "--duration", "0.01"]) == 0
    dyn = json.loads(capsys.readouterr().out)["dynamics"][0]
    assert dyn["mode"] == 2 and "smallest effective mass" in dyn["mode_reason"]
    assert main(["compare", PIEZO, "--no-fem", "--json", "--duration", "0.01", "--mode", "1"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["dynamics"][0]["mode"] == 1 and "--mode 1" in data["dynamics"][0]["mode_reason"]
    # the closed form's damped period is that of PRB mode 1 now
    f1 = data["modes"][0]["prb"]["frequency"]
    assert data["dynamics"][0]["damped_period"] == pytest.approx(1 / (f1 * np.sqrt(1 - 0.01**2)), rel=1e-6)
    assert main(["compare", PIEZO, "--no-fem", "--duration", "0.01"]) == 0
    assert "free decay of PRB mode 2" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["compare", "report"])
@pytest.mark.parametrize("mode", ["0", "3", "-1"])
def test_cli_bad_mode_exits_2_naming_the_range(command, mode, tmp_path, capsys):
    out = tmp_path / "out"
    argv = [command, PIEZO, "--no-fem", "--mode", mode] + (["--out", str(out)] if command == "report" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert f"mode {mode}" in err and "1 to 2" in err and "Traceback" not in err
    assert not out.exists()


def test_a_measurement_that_matches_nothing_gets_a_note_not_a_column_nor_the_decay(capsys):
    from flexdyn.cli.compare import _print
    from flexdyn.mechanism import load

    # the lever runs at 82 Hz; a "measured" mode at 30 Hz (a factor 2.7 off) with zeta 0.05 matches nothing
    measured = ModalResult(np.array([30.0]), np.array([0.05]), model="measured")
    result = compare_mechanism(load("single-hinge-lever"), [measured], fem=False, modes=2, duration=0.3)
    table = result.modes
    assert table.unmatched == {"measured": [30.0]}
    assert "measured" not in table.columns and table.reference == "prb_compliance"
    # the free decay does not take the damping of a mode that matched nothing: the file's 0.0088
    assert result.dynamics[0].zeta == pytest.approx(0.0088)
    assert any("no measured mode matches PRB mode 1" in a for a in result.assumptions)
    _print(result)
    out = capsys.readouterr().out
    header = next(line for line in out.splitlines() if "┃" in line)
    assert "measured" not in header
    assert "measured: 30 Hz matches no model mode within a factor 1.5 in frequency" in out


def test_a_measured_mode_is_matched_to_its_row_and_damps_the_decay():
    from flexdyn.mechanism import load

    # measured at 81 Hz (the PRB's 82 Hz mode, within the factor 1.5) with zeta 0.0120: on row 1, and the decay
    # of PRB mode 1 takes its damping ratio
    measured = ModalResult(np.array([81.0]), np.array([0.0120]), model="measured")
    result = compare_mechanism(load("single-hinge-lever"), [measured], fem=False, modes=2, duration=0.3)
    assert result.modes.rows()[0]["measured"]["frequency"] == 81.0
    assert result.dynamics[0].zeta == pytest.approx(0.0120)
