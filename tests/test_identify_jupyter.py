"""The identification results as a user sees them: a short repr with the numbers, an escaped HTML table in Jupyter,
plots that leave the backend alone, use the project's "(unit)" labels and compare like with like."""

from __future__ import annotations

import re
import subprocess
import sys
from dataclasses import replace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest
from _figures import figure_problems

from flexdyn.identify import compare_treatments, identify, stabilisation, summarize, synthetic

NAME = "<b>x</b>&.csv"
MAX_LINES = 12  # as for the model results: a head line, a few modes, the warnings and the first assumption
MAX_CHARS = 1200


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def before():
    return [identify(synthetic.paper_record("before", seed=s)) for s in range(2)]


@pytest.fixture(scope="module")
def after():
    return [identify(synthetic.paper_record("after", seed=10 + s)) for s in range(2)]


@pytest.fixture(scope="module")
def hostile(before):
    """A result whose record has a name with HTML in it, a warning and an assumption with markup."""
    result = before[0]
    record = replace(result.record, source=NAME)
    return replace(result, record=record, warnings=("<script>w</script>",), assumptions=("a < b & c",))


def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text)]


def _contains(text: str, value: float, digits: int) -> bool:
    """``value`` is in ``text`` to the ``digits`` significant digits shown (half a unit in the last one)."""
    return any(np.isclose(x, value, rtol=0.5 * 10.0 ** (1 - digits), atol=0) for x in _numbers(text))


def _short(text: str) -> None:
    assert len(text.splitlines()) <= MAX_LINES and len(text) <= MAX_CHARS, text
    assert "array(" not in text and "[[" not in text, text


def test_result_repr_is_short_and_holds_the_numbers(before):
    result = before[0]
    text = repr(result)
    _short(text)
    assert text.startswith("IdentificationResult (nls) of 'synthetic[acceleration]': 2 modes")
    for m in result.modes:
        assert _contains(text, m.frequency, 6) and _contains(text, m.damping_ratio, 5)
        assert _contains(text, m.damping_ratio_std, 2) and _contains(text, m.frequency_std, 2)
    assert "Hz" in text and "m/s^2" in text and "±" in text
    assert f"assumptions ({len(result.assumptions)})" in text and result.assumptions[0][:40] in text
    # the record shows as one line, not its samples
    assert len(repr(result.record).splitlines()) == 1 and "10000 samples" in repr(result.record)


def test_every_result_type_has_a_short_repr_with_its_numbers(before, after):
    mode = before[0].modes[0]
    summary = summarize(before)[0]
    comparison = compare_treatments(before, after)
    estimators = synthetic.paper_vs_ours(before[0].record)
    diagram = stabilisation(before[0].record, max_modes=6)
    texts = {name: repr(obj) for name, obj in (("mode", mode), ("summary", summary), ("comparison", comparison),
                                               ("estimators", estimators), ("diagram", diagram))}
    for text in texts.values():
        _short(text)
    assert texts["mode"].startswith("IdentifiedMode") and _contains(texts["mode"], mode.damping_ratio, 5)
    assert _contains(texts["summary"], summary.damping_ratio, 5) and "2 records" in texts["summary"]
    assert _contains(texts["summary"], summary.damping_ratio_ci[1], 4)
    assert _contains(texts["comparison"], comparison.zeta_ratio, 4)
    assert _contains(texts["comparison"], comparison.zeta_ratio_ci[0], 4) and "welch" in texts["comparison"]
    assert all(row["method"] in texts["estimators"] for row in estimators.rows())
    # the 39.4 Hz mode is a stable column over most orders of the diagram
    assert re.search(r"39\.4\d* Hz \([4-6]\)", texts["diagram"]), texts["diagram"]
    assert repr(summarize(before)).startswith("(ModeSummary")


def test_html_escapes_the_record_name_warnings_and_assumptions(hostile):
    text = repr(hostile)
    assert NAME in text and "warnings (1)" in text  # plain text: as given
    page = hostile._repr_html_()
    assert "<b>x</b>" not in page and "<script>" not in page and "a < b" not in page
    assert html_escaped(NAME) in page and "&lt;script&gt;w&lt;/script&gt;" in page and "a &lt; b &amp; c" in page
    assert page.count("<table>") == page.count("</table>") == 2
    assert f"{hostile.modes[0].frequency:.6g}" in page


def html_escaped(text: str) -> str:
    import html

    return html.escape(text)


def test_every_result_type_has_an_html_table(before, after):
    for obj in (before[0].modes[0], summarize(before)[0], compare_treatments(before, after),
                synthetic.paper_vs_ours(before[0].record), stabilisation(before[0].record, max_modes=6)):
        page = obj._repr_html_()
        assert page.startswith("<div>") and "<table>" in page and page.count("<tr>") == page.count("</tr>")


def test_the_plots_module_leaves_the_backend_alone():
    """Importing the plots must not switch a notebook's inline backend to Agg."""
    code = ("import matplotlib; matplotlib.use('svg'); import flexdyn.identify.plots; "
            "print(matplotlib.get_backend())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "svg"


def test_fit_plot_labels_units_and_legend_outside(before):
    fig = before[0].plot("fit")
    assert figure_problems(fig, "fit") == []
    top, bottom = fig.axes
    assert top.get_ylabel() == "acceleration (m/s^2)" and bottom.get_ylabel() == "residual (m/s^2)"
    assert bottom.get_xlabel() == "time (s)" and fig.get_layout_engine() is not None
    legend = top.get_legend()
    fig.draw_without_rendering()
    # outside the data: the legend starts right of the axes
    assert legend.get_window_extent().x0 >= top.get_window_extent().x1
    labels = [t.get_text() for t in legend.get_texts()]
    assert any("2 modes" in label for label in labels)
    one = replace(before[0], modes=before[0].modes[:1])
    assert any("(nls, 1 mode)" in t.get_text() for t in one.plot("fit").axes[0].get_legend().get_texts())


def test_fit_plot_with_a_band_compares_the_band_passed_record_with_the_band_passed_model():
    """With a band around the 39.4 Hz mode the 180 Hz mode is filtered out of the record shown: the residual is
    then at the noise passed by the band (std 0.01 times sqrt(band / Nyquist) = 0.0028 for 20-100 Hz at 5 kHz),
    where the unfiltered record against the in-band model would leave the 180 Hz mode (amplitude 0.2) in it."""
    record = synthetic.paper_record("before", seed=0)
    result = identify(record, band=(20.0, 100.0))
    fig = result.plot("fit")
    assert figure_problems(fig, "fit with band") == []
    top, bottom = fig.axes
    residual = bottom.get_lines()[0].get_ydata()
    noise = record.noise_std * np.sqrt(80.0 / 2500.0)
    assert np.std(residual) < 3 * noise  # 3 x: the modes' own fit error and the filter's edges
    assert "band-passed" in top.get_legend().get_texts()[0].get_text()


def test_envelope_plot_range_is_the_data_and_the_model_stops_at_the_noise(before):
    result = before[0]
    fig = result.plot("envelope")
    assert figure_problems(fig, "envelope") == []
    ax = fig.axes[0]
    low, high = ax.get_ylim()
    assert low >= result.noise_std / 10 * (1 - 1e-9)
    measured = ax.get_lines()[0].get_ydata()
    assert high <= 2.0 * max(measured.max(), max(m.amplitude for m in result.modes)) * (1 + 1e-9)
    for line in ax.get_lines()[1:1 + len(result.modes)]:
        y = np.asarray(line.get_ydata(), dtype=float)
        assert np.nanmin(y) >= result.noise_std and np.isnan(y).any()


@pytest.mark.parametrize("kind", ["spectrum"])
def test_other_figures_have_units_and_no_doubled_words(before, after, kind):
    figures = {"spectrum": before[0].plot(kind), "treatments": compare_treatments(before, after).plot(),
               "estimators": synthetic.paper_vs_ours(before[0].record).plot(),
               "diagram": stabilisation(before[0].record, max_modes=6).plot(modes=before[0].modes),
               "mode": before[0].modes[0].plot().figure, "summary": summarize(before)[0].plot().figure}
    problems = [p for name, fig in figures.items() for p in figure_problems(fig, name)]
    assert problems == []
