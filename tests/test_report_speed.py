"""Speed where users wait (issue 13), without changing a number or a drawing: a figure is laid out once and drawn
twice (PNG, then SVG from the frozen layout), no backend is switched, the fast zero search and dense output of a
free decay give the same bits as scipy's brentq and OdeSolution, and the long commands show their stages with
times on a terminal only."""

import json
import re
import subprocess
import sys

import numpy as np
import pytest
import scipy.integrate
import scipy.optimize

from flexdyn.cli import main
from flexdyn.compare.responses import ExactLinearResponse, _brent, _DenseOutput

EPS4 = 4 * np.finfo(float).eps


def test_a_figure_is_drawn_twice_and_laid_out_once(monkeypatch):
    from matplotlib.figure import Figure
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    from flexdyn.report.figures import render, velocity_figure

    draws, layouts = [], []
    draw, execute = Figure.draw, ConstrainedLayoutEngine.execute
    monkeypatch.setattr(Figure, "draw", lambda self, renderer: draws.append(1) or draw(self, renderer))
    monkeypatch.setattr(ConstrainedLayoutEngine, "execute", lambda self, fig: layouts.append(1) or execute(self, fig))
    fig = velocity_figure({"zeta = 0.01": (np.linspace(0, 1, 50), np.sin(np.linspace(0, 20, 50)))})
    svg, png = render(fig)
    # before: a layout pass, then savefig drew each format twice (a placeholder layout engine made it lay out
    # nothing once more): five drawings
    assert len(draws) == 2 and len(layouts) == 1
    assert svg.startswith(b"<?xml") and png[:8] == b"\x89PNG\r\n\x1a\n"
    assert fig.get_layout_engine() is None  # frozen: what the SVG shows is the PNG's placement


def test_an_svg_only_figure_is_laid_out_once_and_drawn_once(monkeypatch):
    from matplotlib.figure import Figure
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    from flexdyn.report.figures import render, velocity_figure

    curves = {"zeta = 0.01": (np.linspace(0, 1, 50), np.sin(np.linspace(0, 20, 50)))}
    both_svg, _ = render(velocity_figure(curves))
    draws, layouts = [], []
    draw, execute = Figure.draw, ConstrainedLayoutEngine.execute
    monkeypatch.setattr(Figure, "draw", lambda self, renderer: draws.append(1) or draw(self, renderer))
    monkeypatch.setattr(ConstrainedLayoutEngine, "execute", lambda self, fig: layouts.append(1) or execute(self, fig))
    fig = velocity_figure(curves)
    svg, png = render(fig, png=False)
    assert len(draws) == 1 and len(layouts) == 1 and png is None
    assert fig.get_layout_engine() is None
    # the same placement as with the PNG drawn first: the axes' frame (patch_2) where it was, within a pixel
    # (0.72 pt at 100 dpi): the layout now runs at the figure's 100 dpi, not the PNG's 110, and text boxes are
    # whole pixels (measured: 0.19 pt)
    frames = [[float(v) for v in re.search(r'<g id="patch_2">\s*<path d="M ([\d.]+) ([\d.]+)\s*L ([\d.]+) ',
                                           text.decode()).groups()] for text in (svg, both_svg)]
    assert frames[0] == pytest.approx(frames[1], abs=0.72) and frames[0][0] > 20  # not the figure's corner


def test_html_figures_have_a_png_only_when_asked_for(tmp_path):
    from flexdyn.report.figures import velocity_figure
    from flexdyn.report.html import HtmlDocument

    curves = {"zeta = 0.01": (np.linspace(0, 1, 50), np.sin(np.linspace(0, 20, 50)))}
    for png in (False, True):
        doc = HtmlDocument("t", png=png)
        doc.section("s").figure(lambda: velocity_figure(curves), "decay", "A decay")
        page = doc.write(tmp_path / str(png)).read_text()
        written = sorted(p.name for p in (tmp_path / str(png) / "figures").iterdir())
        assert written == (["decay.png", "decay.svg"] if png else ["decay.svg"])
        assert ("figures/decay.png" in page) is png  # no link to a file that is not there


def test_paper_png_option_writes_each_lumped_figure_in_both_formats(tmp_path):
    out = tmp_path / "p"
    assert main(["paper", "--lumped-only", "--png", "--json", "--out", str(out)]) == 0
    for name in ("fig16_velocity", "displacement", "acceleration"):
        png = (out / f"{name}.png").read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and (out / f"{name}.svg").stat().st_size > 20_000
        assert int.from_bytes(png[16:20], "big") == 8 * 150  # an 8-inch figure at the PNG's 150 dpi


def test_report_figures_switch_no_backend_and_need_no_pyplot():
    # in a notebook the inline backend must survive importing and using the report's figures (STYLE.md 4)
    code = """
import sys, matplotlib
matplotlib.use("svg")
import numpy as np
import flexdyn as fd
from flexdyn.report import figures
fig = figures.mechanism_figure(fd.load_example("lever-1-3"))
svg, png = figures.render(fig)
print(matplotlib.get_backend(), "matplotlib.pyplot" in sys.modules, len(svg) > 1000, png[:4] == b"\\x89PNG")
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["svg", "False", "True", "True"]


def test_vectorised_brent_gives_brentq_zeros_bit_for_bit():
    rng = np.random.default_rng(3)
    for _ in range(50):
        w, phase, zeta, c = rng.uniform(1, 50), rng.uniform(0, 6), rng.uniform(0, 0.3), rng.uniform(-0.5, 0.5)

        def f(t, w=w, phase=phase, zeta=zeta, c=c):
            return np.exp(-zeta * t) * np.cos(w * t + phase) + c * np.exp(-t) * np.sin(3 * w * t)

        grid = np.linspace(0.0, 3.0, 400)
        values = f(grid)
        change = np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)
        a, b = grid[change], grid[change + 1]
        found = _brent(f, a, b, f(a), f(b), 1e-15, EPS4)
        expected = [scipy.optimize.brentq(f, x, y, xtol=1e-15, rtol=EPS4, maxiter=200)
                    for x, y in zip(a, b, strict=True)]
        assert found.tolist() == expected  # exactly, not approximately
    # looser tolerances take more interpolation steps and a bisection now and then
    for k in rng.uniform(0.5, 5.0, 20):
        def g(t, k=k):
            return np.tanh(k * (t - 0.3)) + 0.1 * t**3

        a, b = np.array([-1.0, -2.0, 0.0]), np.array([2.0, 1.0, 5.0])
        assert _brent(g, a, b, g(a), g(b), 1e-6, 1e-3).tolist() == [
            scipy.optimize.brentq(g, x, y, xtol=1e-6, rtol=1e-3) for x, y in zip(a, b, strict=True)]


def test_dense_output_in_one_pass_is_odesolution_bit_for_bit():
    rng = np.random.default_rng(0)
    for size in (1, 2, 5):
        A = rng.normal(size=(2 * size, 2 * size)) - 3 * np.eye(2 * size)
        solution = scipy.integrate.solve_ivp(lambda t, z, A=A: A @ z, (0.0, 2.0), rng.normal(size=2 * size),
                                             method="DOP853", rtol=1e-10, atol=1e-12, dense_output=True).sol
        fast = _DenseOutput.of(solution)
        # inside steps, on step boundaries (each belongs to the step OdeSolution gives it) and beyond the ends
        times = np.concatenate([rng.uniform(-0.1, 2.1, 300), solution.ts])
        assert np.array_equal(fast(times), solution(times))
        assert np.array_equal(fast(times[:5]), np.column_stack([solution(np.array([t])) for t in times[:5]]))
    other = scipy.integrate.solve_ivp(lambda t, z: -z, (0.0, 1.0), [1.0], method="RK45", dense_output=True).sol
    assert _DenseOutput.of(other) is other  # only DOP853's interpolants are stacked


def test_exact_response_accelerations_are_one_point_evaluations():
    exact = ExactLinearResponse.from_matrices(np.diag([1.0, 2.0]), np.diag([0.02, 0.1]), [[50.0, -10.0],
                                              [-10.0, 400.0]], x0=[1.0, -0.5], v0=[0.0, 0.0], output=[1.0, 3.0])
    times = np.linspace(0.0, 3.0, 101)
    one_by_one = [float(exact.acceleration(np.array([t]))[0]) for t in times]
    assert exact._accelerations(times).tolist() == one_by_one


def test_zeros_of_an_integrated_decay_are_brentq_zeros_bit_for_bit():
    from flexdyn.compare.responses import integrate

    # three coupled coordinates: the products of the acceleration are real matrix products here
    M, K = np.diag([1.0, 2.0, 0.5]), np.array([[900.0, -300.0, 0.0], [-300.0, 2500.0, -400.0], [0.0, -400.0, 800.0]])
    C = 1e-3 * K + 0.2 * M
    response = integrate(M, C, K, [1e-3, 0.0, -5e-4], [0.0, 0.0, 0.0], [1.0, -2.0, 0.5], 1.0)
    dt = response.shortest_period / 32
    grid = np.linspace(0.0, 1.0, int(np.ceil(1.0 / dt)) + 1)
    sign = np.sign(response.acceleration(grid))

    def one(t):
        return float(response.acceleration(np.array([t]))[0])

    expected = [scipy.optimize.brentq(one, grid[i], grid[i + 1], xtol=1e-15, rtol=EPS4, maxiter=200)
                for i in np.flatnonzero(sign[:-1] * sign[1:] < 0) if np.sign(one(grid[i])) != np.sign(one(grid[i + 1]))]
    assert len(expected) > 5 and response.acceleration_zeros(1.0).tolist() == expected


@pytest.mark.parametrize("terminal", [True, False])
def test_report_shows_each_stage_with_its_time_on_a_terminal_only(terminal, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("TTY_COMPATIBLE", "1" if terminal else "0")
    assert main(["report", "paper-lumped", "--duration", "0.2", "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    assert ("PRB model: " in out and "figure frequencies: " in out and " s\n" in out) is terminal
    assert "wrote " in out
    # --json: standard output is the JSON alone; the stages go to standard error, when that is a terminal
    assert main(["report", "paper-lumped", "--duration", "0.2", "--out", str(tmp_path / "b"), "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["report"].endswith("report.html")
    assert ("report.html, results.json and figures/: " in captured.err) is terminal


@pytest.mark.parametrize("terminal", [True, False])
def test_paper_shows_each_stage_with_its_time_on_a_terminal_only(terminal, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("TTY_COMPATIBLE", "1" if terminal else "0")
    assert main(["paper", "--lumped-only", "--json", "--out", str(tmp_path / "p")]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["K_eq"] == pytest.approx(417.14, abs=5e-3)
    assert ("lumped reproduction: " in captured.err and "paper.json: " in captured.err) is terminal
