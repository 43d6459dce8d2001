"""Synthetic truth, Monte-Carlo: the default estimator is unbiased and reaches the CRLB; the paper's is not.

Sized for the test budget (60 records per case, 3000 samples each); bench/identify_vs_crlb.py runs the big
study. With 60 records the standard deviation itself is known to about 9 %, so "within 1.2 x the CRLB" has two
standard errors of margin for an efficient estimator (measured ratios 1.00-1.04 with 200 records).
"""

from __future__ import annotations

import pytest

from flexdyn.identify import synthetic
from flexdyn.identify.synthetic import monte_carlo

RUNS = 60


def _single(noise):
    return lambda rng: synthetic.free_decay(39.4, 0.0142, 1.0, fs=2000.0, duration=1.5, noise=noise, seed=rng)


def _two_modes(noise):
    return lambda rng: synthetic.free_decay([39.4, 180.0], [0.0142, 0.02], [1.0, 0.3], fs=2000.0, duration=1.5,
                                            noise=noise, seed=rng, pulse_width=2e-3, pre_trigger=0.02)


@pytest.mark.parametrize(
    ("make", "label"),
    [(_single(0.01), "one mode, 1 %"), (_single(0.05), "one mode, 5 %"), (_two_modes(0.05), "two modes, 5 %")],
)
def test_default_estimator_is_unbiased_and_efficient(make, label):
    stats = monte_carlo(make, methods=("nls",), runs=RUNS, seed=11)["nls"]
    assert stats["failures"] == 0, label
    # bias below 0.5 %, and the Monte-Carlo bias is resolved well below that (standard error < 0.15 %)
    assert abs(stats["bias"]) < 0.005, label
    assert stats["bias_std_error"] < 0.0015, label
    assert stats["ratio"] < 1.2, label
    # the estimator cannot beat the bound by more than the sampling error of a 60-record std (about 9 %)
    assert stats["ratio"] > 0.8, label


def test_paper_estimator_is_far_worse_on_the_same_records():
    # the paper's test emulated at 1 % noise; the single-period log decrement against NLS on identical records
    def make(rng):
        return synthetic.paper_record("after", noise=0.01, fs=2000.0, duration=1.5, seed=rng)

    stats = monte_carlo(make, methods=("nls", "logdec-paper"), runs=40, seed=3)
    assert stats["nls"]["ratio"] < 1.2
    # measured: about 30-40 x the bound (error of two noisy peaks, and the 180 Hz mode riding on them)
    assert stats["logdec-paper"]["ratio"] > 10 * stats["nls"]["ratio"]
