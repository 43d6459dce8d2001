"""Real data: five hammer impacts (pyFRF), analysed as a user would, checked for consistency.

Nobody knows the truth of this structure, so the checks are the ones the data allow: different estimators agree
on a well separated mode, the close pair near 900 Hz comes out as two modes in every impact, and the
repeat-to-repeat scatter is reported (and, as usual for real tests, exceeds the CRLB).
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest
from _realdata import shared_data

from flexdyn.identify import identify, read_record, summarize

BAND = (700.0, 1000.0)


@pytest.fixture(scope="module")
def files():
    found = sorted(shared_data("pyfrf-impacts").glob("measurements_*.npy"))
    assert len(found) == 5, f"the pyFRF folder holds {len(found)} of its 5 impacts"
    return found


@pytest.fixture(scope="module")
def results(files):
    return [identify(read_record(path), band=BAND) for path in files]


def _near(result, frequency, tolerance):
    modes = [m for m in result.modes if abs(m.frequency - frequency) < tolerance]
    return min(modes, key=lambda m: abs(m.frequency - frequency)) if modes else None


def test_reader_finds_time_force_and_response(files):
    record = read_record(files[0])
    assert record.fs == pytest.approx(25600.0, rel=1e-9)
    assert record.force is not None and record.channel == "2"


def test_estimators_agree_on_a_well_separated_mode(files, results):
    # 851.6 Hz lies 28 Hz from its neighbours, 20 half-power bandwidths: single-mode estimators can isolate it.
    reference = _near(results[0], 851.6, 1.0)
    assert reference is not None
    record = read_record(files[0])
    narrow = (835.0, 870.0)
    values = {m: _near(identify(record, method=m, band=narrow, bootstrap=10), 851.6, 1.0) for m in
              ("logdec", "logdec-regression", "hilbert", "half-power")}
    # the pencil is a multi-mode estimator like NLS: same wide band
    values["pencil"] = _near(identify(record, method="pencil", band=BAND), 851.6, 1.0)
    for method, mode in values.items():
        assert mode is not None, method
        assert mode.frequency == pytest.approx(851.6, abs=0.5), method
    # time-domain estimators and the pencil: within 15 % of the NLS value (their bias near the noise floor is
    # -3 ... -15 %)
    for method in ("logdec", "logdec-regression", "hilbert", "pencil"):
        assert values[method].damping_ratio == pytest.approx(reference.damping_ratio, rel=0.15), method
    # half-power: 1 s record, ~2 native lines in the band: biased high (+8 % or more), and says so
    assert values["half-power"].damping_ratio == pytest.approx(reference.damping_ratio, rel=0.35)
    hp = identify(record, method="half-power", band=narrow, bootstrap=0)
    assert any("native spectral lines" in w for w in hp.warnings)


def test_close_pair_near_900_hz_is_two_modes_in_every_impact(results):
    for result in results:
        low = _near(result, 900.0, 1.5)
        high = _near(result, 906.8, 2.0)
        assert low is not None and high is not None, result.record.name
        separation = high.frequency - low.frequency
        assert separation > 5 * np.hypot(low.frequency_std, high.frequency_std)
        # both are lightly damped resonances, the weaker one about a tenth of the stronger
        assert 0 < low.damping_ratio < 0.01 and 0 < high.damping_ratio < 0.01
        assert 0.02 < high.amplitude / low.amplitude < 0.5


def test_scatter_across_the_five_impacts_is_reported(results):
    summaries = summarize(results)
    by_frequency = {round(s.frequency): s for s in summaries}
    for f in (852, 900):
        s = by_frequency[f]
        assert s.records == 5
        relative = s.damping_ratio_std / s.damping_ratio
        # real repeat-to-repeat scatter: a few percent (1-17 % is typical of repeated hammer impacts)
        assert 0.001 < relative < 0.3
        assert s.damping_ratio_ci[0] < s.damping_ratio < s.damping_ratio_ci[1]
        # and far above what white noise alone would allow
        assert s.scatter_over_bound > 1.0


@pytest.mark.parametrize(("ci", "outcome"), [("true", pytest.fail.Exception), ("", pytest.skip.Exception)])
def test_absent_shared_data_skips_locally_and_fails_under_ci(monkeypatch, ci, outcome):
    """The one rule for real data (tests/_realdata.py): a developer without it skips, the CI run (which always has
    it) fails rather than skipping a check silently."""
    monkeypatch.setenv("CI", ci)
    with pytest.raises(outcome, match="no-such-data"):
        shared_data("no-such-data")


# ------------------------------------------------------------------------------------------ docs/damping.md
DOCS = Path(__file__).resolve().parents[1] / "docs" / "damping.md"


def _bench():
    """bench/damping_doc_numbers.py as a module (the script that prints the numbers the docs quote)."""
    path = Path(__file__).resolve().parents[1] / "bench" / "damping_doc_numbers.py"
    spec = importlib.util.spec_from_file_location("damping_doc_numbers", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _numbers(text: str) -> list[tuple[float, float]]:
    """Every number in ``text`` with one unit of its last printed digit (the tolerance of a quoted number)."""
    found = []
    for token in re.findall(r"\d+\.\d+|\d+", text):
        decimals = len(token.split(".")[1]) if "." in token else 0
        found.append((float(token), 10.0**-decimals))
    return found


def _assert_same_numbers(quoted: str, computed: str) -> None:
    # One unit in the last digit shown: a number on a rounding boundary may print either way on another machine
    # (BLAS round-off), anything more is drift.
    a, b = _numbers(quoted), _numbers(computed)
    assert len(a) == len(b), (quoted, computed)
    for (x, unit), (y, _) in zip(a, b, strict=True):
        assert abs(x - y) <= unit * 1.000001, f"docs say {x}, the code prints {y}:\n{quoted}\n---\n{computed}"


def test_five_impact_table_in_the_docs_is_what_the_code_prints(results):
    text = DOCS.read_text()
    start = text.index("<!-- five-impact table: bench/damping_doc_numbers.py -->")
    quoted = text[start:text.index("<!-- end of five-impact table -->")].split("\n", 1)[1].strip()
    computed = _bench().markdown_table(_bench().five_impact_rows(results))
    assert quoted.splitlines()[:2] == computed.splitlines()[:2]  # the same columns
    _assert_same_numbers(quoted, computed)


def test_estimator_values_quoted_in_the_docs_are_what_the_code_prints(files, results):
    bench = _bench()
    values = bench.estimator_values(read_record(files[0]), results[0])
    text = " ".join(DOCS.read_text().split())
    names = {"nls": "NLS", "pencil": "pencil", "logdec": "n-period log decrement", "logdec-regression":
             "peak regression", "hilbert": "Hilbert", "half-power": "half-power", "logdec-paper": "single period"}
    for method, words in names.items():
        match = re.search(re.escape(words) + r" (0\.\d+)", text)
        assert match, f"docs/damping.md no longer quotes {words} on the 851.6 Hz mode"
        _assert_same_numbers(match.group(1), f"{values[method]:.5f}")
