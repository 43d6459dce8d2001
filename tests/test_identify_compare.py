"""Before/after statistics and the summary over repeated records, on synthetic truth."""

from __future__ import annotations

import numpy as np
import pytest

from flexdyn.errors import InputError
from flexdyn.identify import compare_treatments, identify, summarize, synthetic
from flexdyn.identify.synthetic import paper_vs_ours


@pytest.fixture(scope="module")
def states():
    # four repeated "impacts" per state; the repeat-to-repeat scatter is only the noise here
    before = [identify(synthetic.paper_record("before", fs=2000.0, duration=1.5, seed=s)) for s in range(4)]
    after = [identify(synthetic.paper_record("after", fs=2000.0, duration=1.5, seed=100 + s)) for s in range(4)]
    return before, after


@pytest.mark.parametrize("interval", ["welch", "bootstrap"])
def test_ratio_interval_covers_the_truth(states, interval):
    before, after = states
    c = compare_treatments(before, after, interval=interval)
    truth = 0.0142 / 0.0088
    assert c.zeta_ratio == pytest.approx(truth, rel=0.03)
    assert c.zeta_ratio_ci[0] < truth < c.zeta_ratio_ci[1]
    # 4 + 4 records at 5 % noise: the interval is a few percent wide, not a factor
    assert c.zeta_ratio_ci[1] / c.zeta_ratio_ci[0] < 1.15
    assert c.p_value < 1e-4
    # no mass change in the emulation: the frequency shift interval holds zero
    assert c.frequency_shift_ci[0] < 0 < c.frequency_shift_ci[1]
    # settling time scales as 1/zeta: 1 - 0.0088/0.0142 = 38 % shorter
    assert c.settling_time_reduction == pytest.approx(1 - 0.0088 / 0.0142, abs=0.02)


def test_single_records_fall_back_to_the_crlb_and_say_so(states):
    before, after = states
    c = compare_treatments(before[:1], after[:1])
    assert any("lower bound" in a for a in c.assumptions)
    assert c.zeta_ratio_ci[0] < c.zeta_ratio < c.zeta_ratio_ci[1]


def test_summary_statistics_match_numpy(states):
    before, _ = states
    s = next(m for m in summarize(before) if abs(m.frequency - 39.4) < 0.1)
    values = np.array([min(r.modes, key=lambda m: abs(m.frequency - 39.4)).damping_ratio for r in before])
    assert s.records == 4
    assert s.damping_ratio == pytest.approx(values.mean())
    assert s.damping_ratio_std == pytest.approx(values.std(ddof=1))
    # scatter of records that differ only by noise is consistent with the CRLB (a factor 3 covers 4 samples)
    assert 0.2 < s.scatter_over_bound < 3.0


def test_mode_missing_after_is_an_input_error(states):
    before, _ = states
    far = [identify(synthetic.free_decay(400.0, 0.01, fs=2000.0, duration=1.0, noise=0.01, seed=0))]
    with pytest.raises(InputError, match="no mode within 25 %"):
        compare_treatments(before, far)


def test_paper_vs_ours_api():
    comparison = paper_vs_ours(synthetic.paper_record("after", seed=5))
    rows = {r["method"]: r for r in comparison.rows()}
    assert set(rows) == {"logdec-paper", "nls"}
    assert abs(comparison.error("nls")) < 0.03
    assert rows["nls"]["damping_ratio_std"] < rows["logdec-paper"]["damping_ratio_std"] / 10
