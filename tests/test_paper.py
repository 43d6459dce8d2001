"""flexdyn paper: the seed paper's corrected numbers, Table 5 against hand-written closed forms, the errata
coverage, and the command line (JSON keys, figures, all-or-nothing output)."""

import json
import math

import numpy as np
import pytest
from _figures import checking_figures

from flexdyn import paper
from flexdyn.cli import main
from flexdyn.errors import InputError
from flexdyn.paper import report as report_module
from flexdyn.paper.table5 import PEAKS


def lobontiu_by_hand(E, b, R, t):
    """Lobontiu (2002) circular hinge, K = 1 / C_thz,Mz, written out independently of the hinge library."""
    big = (t * (4 * R + t) * (6 * R**2 + 4 * R * t + t**2)
           + 6 * R * (2 * R + t) ** 2 * math.sqrt(t * (4 * R + t)) * math.atan(math.sqrt(1 + 4 * R / t)))
    compliance = 24 * R / (E * b * t**3 * (2 * R + t) * (4 * R + t) ** 3) * big
    return 1 / compliance


@pytest.fixture(scope="module")
def full_report():
    return paper.reproduce(paper.LUMPED_KEYS)


def test_json_gives_the_corrected_numbers_and_out_writes_figures(tmp_path, capsys):
    out = tmp_path / "report"
    with checking_figures() as found:
        assert main(["paper", "--out", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    # every figure of the study: units on every axis, no doubled word, no clipped title (tests/_figures.py)
    assert len(found) >= 12 and [p for problems in found.values() for p in problems] == []
    # reference values (paper-numbers.md) are printed to 5 significant digits: compare to half a unit of the
    # last digit
    assert data["hinge_stiffness"] == pytest.approx(18.961, abs=5e-4)
    assert data["hinge_stiffness"] == pytest.approx(lobontiu_by_hand(205e9, 10e-3, 4.7e-3, 0.6e-3), rel=1e-10)
    assert data["K_eq"] == pytest.approx(417.14, abs=5e-3)
    assert data["K_eq"] == pytest.approx(22 * data["hinge_stiffness"], rel=1e-14)
    assert data["J_eq"] == 1.83e-3
    assert data["omega_n"] == pytest.approx(477.44, abs=5e-3)
    assert data["f_n"] == pytest.approx(75.99, abs=5e-3)
    assert data["c_c"] == pytest.approx(1.7474, abs=5e-5)
    zetas = [case["zeta"] for case in data["cases"]]
    assert zetas == [0.0088, 0.0142]
    assert [case["c"] for case in data["cases"]] == pytest.approx([0.015377, 0.024813], abs=5e-7)
    for case in data["cases"]:
        assert case["omega_d"] == pytest.approx(data["omega_n"] * math.sqrt(1 - case["zeta"] ** 2), rel=1e-14)
        assert case["f_d"] == pytest.approx(case["omega_d"] / (2 * math.pi), rel=1e-14)
    assert data["accelerometer"]["J_eff_over_J_eq"] == pytest.approx(3.72, abs=5e-3)
    assert data["accelerometer"]["paper_omega_hz"] == pytest.approx(39.34, abs=5e-3)

    for name in ("fig16_velocity", "displacement", "acceleration"):
        svg = out / f"{name}.svg"
        assert b"<svg" in svg.read_bytes()[:1000] and svg.stat().st_size > 20_000
        assert not (out / f"{name}.png").exists()  # the report embeds SVG; PNG only with --png (issue 13)
        # drawn once: the lumped figures are the bytes the HTML report embeds, not a second drawing
        assert svg.read_bytes() == (out / "figures" / f"paper-{name}.svg").read_bytes()
    study = data.pop("study")  # the whole study beyond the lumped level (issue 6)
    assert {"lever", "loaded_lever", "accelerometer", "experiment", "lumped_dynamics", "versions"} <= set(study)
    assert json.loads((out / "paper.json").read_text()) == data
    assert (out / "report.html").stat().st_size > 100_000 and (out / "results.json").exists()
    assert "Errata" in (out / "report.md").read_text()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no staging folder left behind


def test_output_is_all_or_nothing(tmp_path, monkeypatch):
    from flexdyn.paper import figures, sections

    calls = []

    def figure_then_failure(*args, **kwargs):
        calls.append(args[0])
        if len(calls) > 1:
            raise RuntimeError("simulated failure while drawing")
        return figures.response_figure(*args, **kwargs)

    monkeypatch.setattr(sections, "response_figure", figure_then_failure)
    monkeypatch.setenv("FLEXDYN_DEBUG", "1")  # let the internal error through instead of its one-line report
    out = tmp_path / "report"
    with pytest.raises(RuntimeError, match="simulated"):
        main(["paper", "--out", str(out)])
    assert len(calls) == 2  # the first figure was written to the staging folder before the failure
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_out_that_is_a_file_is_a_user_error(tmp_path, capsys):
    target = tmp_path / "taken"
    target.write_text("not a folder")
    assert main(["paper", "--out", str(target)]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err
    assert target.read_text() == "not a folder"


def test_table_output_names_the_numbers_and_the_errata(full_report, capsys):
    # the printing half of `flexdyn paper` without --json (the writing half is tested above)
    from flexdyn.cli.paper import _print_report

    _print_report(full_report, "paper-report")
    text = capsys.readouterr().out
    for word in ("417.14", "477.44", "Errata", "247.17", "peak 39", "J_eff"):
        assert word in text


def test_table5_peaks_against_hand_written_closed_form(full_report):
    # Eq. 15 with phi0 = pi: v = Y0 wn e^(-zeta wn t) [zeta cos(wd t) + s sin(wd t)], s = sqrt(1 - zeta^2);
    # its maxima are where a = 0: tan(wd t) = (1 - 2 zeta^2) / (2 zeta s), then every damped period
    for system in full_report["table5"].result.systems:
        z, wn = system.zeta, system.omega_n
        s = math.sqrt(1 - z**2)
        wd = wn * s
        theta1 = math.atan((1 - 2 * z**2) / (2 * z * s))
        for n, t, v in zip(system.periods, system.times, system.velocities, strict=True):
            t_hand = (theta1 + 2 * math.pi * (n - 1)) / wd
            v_hand = system.Y0 * wn * math.exp(-z * wn * t_hand) * (z * math.cos(wd * t_hand)
                                                                    + s * math.sin(wd * t_hand))
            assert t == pytest.approx(t_hand, rel=1e-12)
            assert v == pytest.approx(v_hand, rel=1e-10)
        assert system.velocities[0] == pytest.approx(44.79e-3, rel=1e-12)
        # matrix exponential: exact, so round-off only; DOP853 at rtol 1e-10: a small, bounded phase error
        assert system.expm_time_error < 1e-9 and system.expm_velocity_error < 1e-8
        assert system.dop853_time_error < 1e-5 and system.dop853_velocity_error < 1e-5


def test_table5_printed_decay_is_zeta_1_and_last_column_is_peak_39(full_report):
    t5 = full_report["table5"].result
    assert t5.implied["last_column_peak_index"] == {"am": 39, "ansys": 39}
    assert t5.implied["zeta_at_paper_omega"]["am"] == pytest.approx(0.0088, abs=3e-4)
    assert t5.implied["zeta_at_paper_omega"]["ansys"] == pytest.approx(0.0088, abs=3e-4)
    loaded_z2, loaded_z1 = t5.systems[0], t5.systems[1]
    printed_am = dict(zip((1, 10, 39), paper.TABLE5["velocity_am"], strict=True))
    for n in (10, 39):
        # zeta_1 reproduces the printed AM peaks to within 2 %; zeta_2 misses them by more than 25 %
        assert loaded_z1.velocity_at(n) == pytest.approx(printed_am[n], rel=0.02)
        assert abs(loaded_z2.velocity_at(n) / printed_am[n] - 1) > 0.25
    # ANSYS's printed times are T_d/4 + (n - 1) T_d at 247.17 rad/s, within the rounding of the table
    quarter = t5.implied["quarter_period_times_at_paper_omega"]
    assert quarter == pytest.approx(list(paper.TABLE5["time_ansys"]), abs=1e-4)
    assert PEAKS == (1, 10, 32, 39)


def test_errata_cover_every_printed_number(full_report):
    rows = full_report["errata"].tables[0].rows
    printed = " ".join(row[1] for row in rows)
    numbers = ["205 GPa", "0.29", "10 mm", "4.7 mm", "0.6 mm", "18961", "1.83e-3", "76 Hz", "76.6 Hz",
               "247.17", "0.0088", "0.0142", "0.0254", "39 Hz", "78", "1.28"]
    for key in ("time_ansys", "time_am", "velocity_ansys", "velocity_am", "time_error_percent",
                "velocity_error_percent"):
        scale = 1e3 if key.startswith("velocity_a") else 1
        numbers += [f"{v * scale:g}" for v in paper.TABLE5[key]]
    missing = [n for n in numbers if n not in printed]
    assert not missing
    for eq in ("Eq. 11", "Eq. 12", "Eq. 13", "Eq. 14", "Eq. 15", "Eq. 16", "Eq. 17", "Eq. 18"):
        assert any(row[0].startswith(eq) for row in rows), eq


def test_formula_checks_find_the_eq16_error(full_report):
    from flexdyn.paper.errata import formula_checks

    checks = formula_checks(full_report["lumped"].result)
    assert checks["eq16_printed_error"] > 0.5  # the printed velocity is not the derivative of Eq. 15
    assert checks["eq16_corrected_error"] < 1e-12 and checks["eq17_error"] < 1e-12
    assert checks["two_K_omega"] == pytest.approx(2 * 417.1418 * 477.4373, rel=1e-6)
    # the misprinted (4H+h)^3 against the hand evaluation with H in place of R in that one factor
    assert checks["lobontiu_printed_ratio"] == pytest.approx((40.6 / 19.4) ** 3, rel=1e-12)


def test_accelerometer_round_trip(full_report):
    a = full_report["accelerometer"].result
    for arm, mass in a.mass_for_arm:
        assert mass * arm**2 == pytest.approx(a.added_inertia, rel=1e-12)
        assert a.round_trip_frequency(arm) == pytest.approx(39.4, rel=1e-12)
    K_eq = full_report["lumped"].result.K_eq
    assert np.sqrt(K_eq / a.J_eff) / (2 * np.pi) == pytest.approx(39.4, rel=1e-12)


def test_sections_can_be_added(monkeypatch):
    monkeypatch.setattr(report_module, "SECTIONS", list(report_module.SECTIONS))

    def extra(previous):
        return paper.Section("extra", "Extra", data={"twice_f_n": 2 * previous["lumped"].result.f_n})

    paper.register_section("extra", extra, after="lumped")
    built = paper.reproduce(["lumped", "extra"])
    assert [s.key for s in built.sections] == ["lumped", "extra"]
    assert built.to_json()["extra"]["twice_f_n"] == pytest.approx(2 * 75.9865, rel=1e-5)
    with pytest.raises(InputError, match="does not exist"):
        paper.reproduce(["nonsense"])


def test_bad_hinge_geometry_is_an_input_error():
    bad = (paper.HINGES[0].__class__("1", 10e-3, 4.7e-3, 0.7e-3), *paper.HINGES[1:])
    with pytest.raises(InputError, match="hinge '1': H = 10 mm"):
        paper.lumped_model(bad)
