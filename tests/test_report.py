"""The HTML report: self-contained, complete, and rendered by a real headless browser the way a person sees it."""

import base64
import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from _figures import checking_figures, doubled, figure_problems
from _require import missing

from flexdyn.cli import main
from flexdyn.report import HtmlDocument, format_number, jsonable, versions

ARTIFACTS = Path(__file__).resolve().parents[1] / "test-artifacts"
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def chromium(which=shutil.which, candidates=("/usr/bin/chromium",), environ=os.environ) -> str:
    """The browser, or skip; on CI (CI=true) a missing browser is a failure, not a skip."""
    path = which("chromium") or next((c for c in candidates if Path(c).exists()), None)
    if path is None:
        missing("chromium", "./setup.sh --test installs it (apt-get install chromium)", environ)
    return path


def run_chromium(args, timeout=60) -> subprocess.CompletedProcess:
    profile = tempfile.mkdtemp(prefix="flexdyn-chromium-")
    try:
        return subprocess.run([chromium(), *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *args],
                              capture_output=True, text=True, timeout=timeout, check=False)
    finally:
        shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    """`flexdyn report` on the single-hinge lever with a measured record, as a user runs it."""
    from flexdyn.identify import synthetic

    folder = tmp_path_factory.mktemp("report")
    record = synthetic.free_decay(80.2, 0.0088, fs=5000, duration=1.0, noise=0.01, seed=7)
    csv = folder / "decay.csv"
    np.savetxt(csv, np.column_stack([record.time, record.signal]), delimiter=",",
               header="time [s],acceleration [m/s^2]", comments="")
    out = folder / "out"
    with checking_figures() as found:
        status = main(["report", "single-hinge-lever", "--measured", str(csv), "--out", str(out),
                       "--elements-across-neck", "2", "--duration", "0.42", "--coarse-step", "1e-3"])
    assert status == 0
    FIGURES.update(found)
    return out


#: the figures `report_dir` rendered, with their problems (tests/_figures.py)
FIGURES: dict[str, list[str]] = {}


def test_every_report_figure_has_units_and_clean_titles(report_dir):
    assert len(FIGURES) >= 8  # mechanism, hinges, frequencies, PRB and FE shapes, velocity, errors, record
    problems = [p for found in FIGURES.values() for p in found]
    assert problems == []


def test_the_figure_checks_can_fail():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(layout="constrained")
    ax.plot([0, 1], [0, 1])
    ax.set_xlabel("time")
    ax.set_ylabel("velocity (mm/s)")
    ax.set_title("free decay of the output output port")
    found = figure_problems(fig, "bad")
    plt.close(fig)
    assert any("x axis labelled 'time'" in p for p in found)
    assert any("repeats 'output output'" in p for p in found)
    assert not any("y axis" in p for p in found)
    assert doubled("FE: FE transient: FE transient: modal superposition") == "FE transient: FE transient:"
    assert doubled("mode 1: 80.064 Hz") is None


def test_report_is_self_contained_and_complete(report_dir):
    html = (report_dir / "report.html").read_text()
    # no network needed: every image is a data: URI, no external script, style sheet or font
    sources = re.findall(r"<img[^>]*src='([^']*)'", html)
    assert len(sources) >= 7 and all(s.startswith("data:image/svg+xml;base64,") for s in sources)
    assert not re.search(r"(src|href)=['\"]https?://", html)
    assert "<link" not in html and "@import" not in html
    # every embedded SVG decodes to an SVG of a real size, the same bytes as figures/NAME.svg
    figures = report_dir / "figures"
    for source in sources:
        data = base64.b64decode(source.split(",", 1)[1])
        assert data.startswith(b"<?xml") and b"<svg" in data[:1000] and len(data) > 5000
        assert any(data == svg.read_bytes() for svg in figures.glob("*.svg"))
    assert not list(figures.glob("*.png"))  # no PNG unless asked for (--png): the page embeds the SVG
    for heading in ("The mechanism", "Hinge stiffness by every model", "Natural frequencies and mode shapes",
                    "Damped free responses", "Dynamic comparison per period", "Identification from measurement",
                    "Every assumption", "Versions"):
        assert heading in html, heading
    # the hinge table lists every closed form of the library for the circular notch, and the quadrature
    from flexdyn.hinges import applicable_models

    for model in applicable_models("circular"):
        assert f"{model} (N m/rad)" in html
    assert "Newmark" in html and "DOP853" in html and "FE transient" in html
    assert "plane stress" in html.lower() and "plane strain" in html.lower()


def test_report_json_has_every_result(report_dir):
    data = json.loads((report_dir / "results.json").read_text())
    mode = data["modes"][0]
    assert {"prb", "prb_compliance", "fem", "fem_plane_strain", "measured"} <= set(mode)
    assert mode["measured"]["damping_ratio"] == pytest.approx(0.0088, rel=0.05)
    assert data["versions"]["flexdyn"] and data["versions"]["numpy"] == np.__version__
    assert data["hinges"]["stiffness"]["H1"]["quadrature"] > 0
    assert data["identification"][0]["modes"][0]["damping_ratio_std"] > 0
    periods = data["periods"]
    assert {p["integrator"].split()[0] for p in periods} >= {"scipy", "Newmark"}
    assert (report_dir / "figures" / "mechanism.svg").exists()


@pytest.mark.browser
def test_report_renders_in_a_real_browser_with_figures_and_tables(report_dir):
    """Open the report in headless chromium: every image decoded, tables present, and a screenshot kept."""
    page = (report_dir / "report.html").resolve().as_uri()
    dom = run_chromium(["--virtual-time-budget=10000", "--dump-dom", page])
    assert dom.returncode == 0, dom.stderr[-2000:]
    body = re.search(r"<body([^>]*)>", dom.stdout)
    assert body, dom.stdout[:500]
    attributes = dict(re.findall(r'([\w-]+)="([^"]*)"', body.group(1)))
    images = int(attributes["data-images"])
    assert images >= 7
    assert int(attributes["data-rendered"]) == images  # every figure decoded (naturalWidth > 0)
    assert int(attributes["data-tables"]) >= 8
    ARTIFACTS.mkdir(exist_ok=True)
    shot = ARTIFACTS / "report-single-hinge-lever.png"
    shot.unlink(missing_ok=True)
    capture = run_chromium(["--window-size=1200,3000", "--hide-scrollbars", f"--screenshot={shot}", page])
    assert capture.returncode == 0, capture.stderr[-2000:]
    assert shot.exists() and shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image

    pixels = matplotlib.image.imread(shot)
    assert pixels.shape[:2] == (3000, 1200)
    # not a blank page: a good share of the pixels is not white (text, tables, the mechanism figure)
    assert np.mean(pixels[..., :3].mean(axis=2) < 0.9) > 0.03


@pytest.mark.browser
def test_a_broken_image_is_detected_by_the_render_check(tmp_path):
    # The check is not vacuous: an image that cannot be decoded is not counted.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    doc = HtmlDocument("check")
    section = doc.section("figures")
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    section.figure(fig, "good", "a line")
    bad = section.figure(plt.subplots()[0], "bad", "corrupted")
    bad.svg = b"not an svg"
    path = doc.write(tmp_path)
    dom = run_chromium(["--virtual-time-budget=5000", "--dump-dom", path.resolve().as_uri()])
    attributes = dict(re.findall(r'([\w-]+)="([^"]*)"', re.search(r"<body([^>]*)>", dom.stdout).group(1)))
    assert attributes["data-images"] == "2" and attributes["data-rendered"] == "1"


def test_html_escapes_text_and_formats_numbers(tmp_path):
    doc = HtmlDocument("a <b> & c")
    section = doc.section("s")
    section.paragraph("x < y & <script>alert(1)</script>")
    section.table(["k", "value"], [["tiny", 1.2e-13], ["nan", float("nan")], ["big", 2.5e7]])
    html = doc.html()
    assert "<script>alert" not in html and "&lt;script&gt;" in html
    assert "1.2e-13" in html and "2.5e+7" in html and "–" in html
    assert format_number(75.98634) == "75.986"


def test_jsonable_and_versions():
    data = jsonable({"a": np.float64(1.5), "b": np.array([1, 2]), "c": (np.nan, 3), "d": Path("x")})
    assert json.dumps(data) == '{"a": 1.5, "b": [1, 2], "c": [null, 3], "d": "x"}'
    found = versions()
    assert {"flexdyn", "numpy", "scipy", "matplotlib", "scikit-fem", "gmsh", "python"} <= set(found)


def test_cli_report_needs_out_and_rejects_bad_input(tmp_path, capsys):
    assert main(["report", "single-hinge-lever"]) == 2
    assert main(["report", "no-such-example", "--out", str(tmp_path / "r")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()  # nothing half-written


def test_a_missing_browser_fails_on_ci_and_skips_elsewhere(tmp_path):
    nowhere = {"which": lambda name: None, "candidates": (str(tmp_path / "no-chromium"),)}
    with pytest.raises(pytest.fail.Exception, match="CI=true"):
        chromium(**nowhere, environ={"CI": "true"})
    with pytest.raises(pytest.skip.Exception):
        chromium(**nowhere, environ={})


# ------------------------------------------------------------------------------------------- figure content
def test_hinge_stiffness_is_drawn_as_percent_from_quadrature():
    import matplotlib.pyplot as plt

    from flexdyn.report.figures import hinge_stiffness_figure

    # two hinges of the same geometry (one marker for both) and one other: deviations by hand
    table = {"A": {"quadrature": 20.0, "m1": 21.0, "m2": 19.5}, "B": {"quadrature": 20.0, "m1": 21.0, "m2": 19.5},
             "C": {"quadrature": 10.0, "m1": 10.0, "m2": 9.0}}
    fig = hinge_stiffness_figure(table)
    ax = fig.axes[0]
    points = {line.get_label(): list(line.get_xdata()) for line in ax.get_lines() if line.get_marker() == "o"}
    plt.close(fig)
    assert points == {"A, B: quadrature 20 N m/rad": pytest.approx([5.0, -2.5], abs=1e-12),
                      "C: quadrature 10 N m/rad": pytest.approx([0.0, -10.0], abs=1e-12)}
    assert [t.get_text() for t in ax.get_yticklabels()] == ["m1", "m2"]  # quadrature is the zero line
    assert not [p for p in ax.patches if p.get_width() > 0]  # no bars


def test_frequencies_are_dots_with_their_values_not_bars():
    import matplotlib.pyplot as plt

    from flexdyn.compare.modes import compare_modes
    from flexdyn.report.figures import frequency_figure
    from flexdyn.results import ModalResult

    table = compare_modes({"prb": ModalResult(np.array([82.111, 7098.2]), np.zeros(2), model="prb"),
                           "fem": ModalResult(np.array([80.064, 5372.9]), np.zeros(2), model="fem")})
    fig = frequency_figure(table)
    ax = fig.axes[0]
    texts = [t.get_text() for t in ax.texts]
    assert ax.get_xscale() == "log" and not ax.patches
    # values and differences written by the dots: (82.111 - 80.064) / 80.064 = +2.557 %
    assert "82.111 Hz (+2.56 %)" in texts and "80.064 Hz" in texts and "7098.2 Hz (+32.11 %)" in texts
    assert figure_problems(fig) == []
    plt.close(fig)


def test_the_actuator_is_drawn_at_its_port_along_its_direction():
    import matplotlib.pyplot as plt

    from flexdyn.mechanism import load
    from flexdyn.report.figures import mechanism_figure

    mech = load(Path(__file__).parent / "mechanisms" / "piezo-amplifier-1-5.toml")
    actuator = mech.actuators[0]
    port = next(p for p in mech.ports if p.name == actuator.port)
    fig = mechanism_figure(mech)
    ax = fig.axes[0]
    spring = max((line for line in ax.get_lines() if line.get_color() == "#6c3483"), key=lambda l: len(l.get_xdata()))
    xy = np.column_stack([spring.get_xdata(), spring.get_ydata()])
    at = np.asarray(port.at) * 1e3
    assert np.allclose(xy[-1], at)  # it pushes on the port
    lead = (xy[0] - xy[-1]) / np.hypot(*(xy[0] - xy[-1]))
    assert np.allclose(lead, -np.asarray(port.direction), atol=1e-9)  # from behind, along the direction
    assert any(t.get_text().startswith(f"{actuator.name}: k = ") for t in ax.texts)
    assert figure_problems(fig) == []
    plt.close(fig)


def test_labels_of_a_crowded_drawing_do_not_overlap():
    import matplotlib.pyplot as plt

    from flexdyn.mechanism import load_example
    from flexdyn.report.figures import mechanism_figure

    fig = mechanism_figure(load_example("lever-1-3"))
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in fig.axes[0].texts if t.get_text()]
    plt.close(fig)
    assert len(boxes) >= 10  # 6 bodies, 4 hinges, 1 port
    overlapping = [(i, j) for i in range(len(boxes)) for j in range(i) if boxes[i].overlaps(boxes[j])]
    assert overlapping == []


class _Decay:
    """The part of a DynamicComparison the error figure reads: exact agreement (zero error) and an FE drift."""

    count, zeta, label = 20, 0.01, "DOP853"
    fem = object()

    def time_errors(self, which):
        return np.zeros(self.count) if which == "numerical" else 0.01 * np.arange(1, self.count + 1)

    def velocity_errors(self, which):
        return np.zeros(self.count) if which == "numerical" else np.full(self.count, 0.02)


def test_error_figure_range_stops_at_round_off_and_legend_is_outside():
    import matplotlib.pyplot as plt

    from flexdyn.report.figures import period_error_figure

    fig = period_error_figure([_Decay()])
    for ax in fig.axes:
        low, high = ax.get_ylim()
        assert 1e-17 <= low <= 1e-16 and high <= 1.0  # not autoscaled to 1e-40, no empty decades on top
        assert ax.get_legend() is None
    assert len(fig.legends) == 1
    assert figure_problems(fig) == []
    plt.close(fig)


def test_a_figure_is_laid_out_once_for_both_formats(monkeypatch):
    import matplotlib.pyplot as plt
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    from flexdyn.report.figures import render, velocity_figure

    runs = []
    original = ConstrainedLayoutEngine.execute
    monkeypatch.setattr(ConstrainedLayoutEngine, "execute", lambda self, fig: runs.append(1) or original(self, fig))
    fig = velocity_figure({"zeta = 0.01": (np.linspace(0, 1, 50), np.sin(np.linspace(0, 20, 50)))})
    svg, png = render(fig)
    assert len(runs) == 1
    assert svg.startswith(b"<?xml") and png[:8] == b"\x89PNG\r\n\x1a\n"
    assert not plt.fignum_exists(fig.number)  # closed
