"""``flexdyn damping`` in-process: JSON keys, figures, before/after, synthetic records to files."""

from __future__ import annotations

import json

import pytest
from _realdata import shared_data

from flexdyn.cli import main


def _json(capsys):
    return json.loads(capsys.readouterr().out)


def test_synthetic_before_after_to_files_and_back(tmp_path, capsys):
    target = tmp_path / "paper.csv"
    assert main(["damping", "--synthetic", "before,after", "--save", str(target), "--json"]) == 0
    capsys.readouterr()
    after = tmp_path / "paper-after.csv"
    assert target.is_file() and after.is_file()
    out = tmp_path / "figures"
    assert main(["damping", str(target), "--after", str(after), "--json", "--out", str(out)]) == 0
    data = _json(capsys)
    assert set(data) >= {"records", "summary", "after", "comparison"}
    mode = data["records"][0]["modes"][0]
    assert set(mode) >= {"frequency", "damping_ratio", "frequency_std", "damping_ratio_std", "amplitude"}
    assert mode["frequency"] == pytest.approx(39.4, abs=0.05)
    comparison = data["comparison"]
    # the emulated treatment raises zeta from 0.0088 to 0.0142: ratio 1.61 inside its interval
    lo, hi = comparison["damping_ratio_ratio_ci"]
    assert lo < 0.0142 / 0.0088 < hi
    assert comparison["settling_time_reduction"] > 0.3
    names = {p.name for p in out.iterdir()}
    assert {"paper_fit.png", "paper_envelope.svg", "paper_spectrum.png", "before_after.png", "damping.json"} <= names


def test_methods_and_options(capsys):
    assert main(["damping", "--synthetic", "after", "--method", "logdec-paper", "--json"]) == 0
    data = _json(capsys)
    assert data["records"][0]["method"] == "logdec-paper"
    assert data["records"][0]["modes"][0]["uncertainty"].startswith("bootstrap")
    assert main(["damping", "--synthetic", "after", "--modes", "1", "--json"]) == 0
    data = _json(capsys)
    modes = data["records"][0]["modes"]
    assert len(modes) == 1 and modes[0]["frequency"] == pytest.approx(39.4, abs=0.05)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--band", "900"], "LO:HI"),
        (["--method", "magic"], "--method"),
        (["--modes", "0"], "--modes"),
        (["--after"], "--after needs"),
    ],
)
def test_bad_options_exit_2(args, message, capsys):
    command = ["damping", "x.csv", "--after"] if args == ["--after"] else ["damping", "--synthetic", "before", *args]
    assert main(command) == 2
    assert message in capsys.readouterr().err


def test_real_records_table_and_summary(capsys):
    files = [str(shared_data(f"pyfrf-impacts/measurements_{k}.npy")) for k in (1, 2)]
    assert main(["damping", *files, "--band", "780:960", "--json"]) == 0
    data = _json(capsys)
    assert len(data["records"]) == 2
    assert any(abs(s["frequency"] - 851.6) < 1 and s["records"] == 2 for s in data["summary"])
