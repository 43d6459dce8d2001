"""The examples/ notebooks run top to bottom in this environment's Python and give the right numbers.

Each notebook prints, in its cell tagged ``result``, one JSON line of its key numbers; each test checks them against
a reference computed here without flexdyn's models (scipy quadrature of the beam integral, a two-degree-of-freedom
Lagrange model written out by hand, the truth of an emulated record). The kernel is this interpreter
(``sys.executable``) through a kernel spec written for the session, so a user's own "python3" kernel cannot stand in.
``pytest --nbmake examples`` runs the same notebooks without the checks.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient
from scipy.integrate import quad
from scipy.linalg import eigh

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
NOTEBOOKS = sorted(EXAMPLES.glob("*.ipynb"))
KERNEL = "flexdyn-test-venv"


@pytest.fixture(scope="session")
def kernel(tmp_path_factory):
    """A kernel spec running ipykernel in this interpreter, first on JUPYTER_PATH for the session."""
    root = tmp_path_factory.mktemp("jupyter")
    spec = root / "kernels" / KERNEL
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "flexdyn tests", "language": "python"}))
    previous = os.environ.get("JUPYTER_PATH")
    os.environ["JUPYTER_PATH"] = os.pathsep.join([str(root), *([previous] if previous else [])])
    yield KERNEL
    if previous is None:
        os.environ.pop("JUPYTER_PATH")
    else:
        os.environ["JUPYTER_PATH"] = previous


def _run(name: str, kernel: str, folder: Path) -> dict:
    """Execute ``examples/<name>.ipynb`` in ``folder``; the JSON its ``result`` cell printed."""
    nb = nbformat.read(EXAMPLES / f"{name}.ipynb", as_version=4)
    NotebookClient(nb, kernel_name=kernel, timeout=120, resources={"metadata": {"path": str(folder)}}).execute()
    cells = [c for c in nb.cells if "result" in c.metadata.get("tags", [])]
    assert len(cells) == 1, f"{name}: one cell tagged 'result'"
    text = "".join(o.get("text", "") for o in cells[0].outputs if o.output_type == "stream")
    return json.loads(text.strip().splitlines()[-1])


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebooks_are_stored_small_and_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    assert path.stat().st_size < 20_000
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.outputs == [] and c.execution_count is None for c in code)
    assert nb.metadata["kernelspec"]["language"] == "python"


def test_there_are_the_three_notebooks():
    assert {p.stem for p in NOTEBOOKS} == {"hinge_study", "mechanism_prb_to_fe", "damping_from_a_record"}


def _circular_stiffness(E: float, b: float, R: float, t: float) -> float:
    """K = E b / (12 int dx / h^3), h = t + 2 R - 2 sqrt(R^2 - x^2) over the notch [-R, R] (Euler-Bernoulli)."""
    integral, _ = quad(lambda x: (t + 2 * R - 2 * np.sqrt(R * R - x * x)) ** -3, -R, R, epsabs=0, epsrel=1e-12,
                       points=[0.0], limit=200)
    return E * b / (12 * integral)


def test_hinge_study(kernel, tmp_path):
    r = _run("hinge_study", kernel, tmp_path)
    E, b, R, t = 205e9, 10e-3, 4.7e-3, 0.6e-3  # the notebook's AISI 1045 and the seed paper's hinge
    reference = _circular_stiffness(E, b, R, t)
    assert r["t_over_R"] == pytest.approx(t / R, rel=1e-12)
    assert r["quadrature_N_m_per_rad"] == pytest.approx(reference, rel=1e-8)  # two quadratures of one integral
    simplified = 2 * E * b * t**2.5 / (9 * np.pi * R**0.5)  # Paros-Weisbord's thin-neck limit
    deviation = r["deviation_percent"]
    assert deviation["paros-weisbord-simplified"] == pytest.approx(100 * (simplified / reference - 1), abs=1e-5)
    for exact in ("lobontiu", "paros-weisbord", "wu-zhou"):  # closed forms of the same integral
        assert abs(deviation[exact]) < 1e-8
    # FE is softer than beam theory (stress concentration, strain spreading into the blocks): a few percent here
    assert -10.0 < r["fe_deviation_percent"] < -1.0


def _two_stage_lever() -> tuple[np.ndarray, float]:
    """Natural frequencies (Hz) of the notebook's two-stage lever by hand, and its output / input ratio.

    Rigid rectangles, revolute joints at the hinge centres with K = E b / (12 int dx / h^3), the accelerometer as a
    point mass; coordinates phi_1 (lever about the pivot at 0) and phi_2 (output link about the tip hinge at 43 mm).
    """
    E, rho, b = 71.7e9, 2810.0, 8e-3  # the Al 7075-T6 preset
    K = _circular_stiffness(E, b, 3e-3, 0.5e-3)
    h = 6.5e-3

    def rect(x0, x1):
        m = rho * b * (x1 - x0) * h
        return m, (x0 + x1) / 2, m * ((x1 - x0) ** 2 + h**2) / 12

    m1, c1, J1 = rect(3e-3, 40e-3)
    m2, c2, J2 = rect(46e-3, 66e-3)
    joint, tip, sensor = 43e-3, 66e-3, 2e-3
    # y-velocity of a point at x on the output link: joint * phi_1' + (x - joint) * phi_2'
    arm = lambda x: np.array([joint, x - joint])  # noqa: E731
    M = np.diag([J1 + m1 * c1**2, J2]) + m2 * np.outer(arm(c2), arm(c2)) + sensor * np.outer(arm(tip), arm(tip))
    Kmat = K * np.array([[2.0, -1.0], [-1.0, 1.0]])  # K phi_1^2 / 2 + K (phi_2 - phi_1)^2 / 2
    w2 = eigh(Kmat, M, eigvals_only=True)
    return np.sqrt(w2) / (2 * np.pi), 66.0 / 10.0


def test_mechanism_prb_to_fe(kernel, tmp_path):
    r = _run("mechanism_prb_to_fe", kernel, tmp_path)
    f_ref, ratio = _two_stage_lever()
    assert r["prb_Hz"] == pytest.approx(list(f_ref), rel=1e-9)  # the same model, assembled two ways
    assert r["prb_amplification"] == pytest.approx(ratio, rel=1e-9)  # rigid links: 66 mm / 10 mm
    # FE (2 elements across the neck, plane stress) against the PRB: the first two modes are the PRB's motions,
    # softer in FE (neck compliance beyond beam theory, bending links); within 10 % on this stocky design
    fe = np.array(r["fe_Hz"])
    assert len(fe) == 4 and r["fe_ndof"] > 1000
    assert np.all(np.abs(fe[:2] / f_ref - 1) < 0.10), (fe, f_ref)


def test_damping_from_a_record(kernel, tmp_path):
    r = _run("damping_from_a_record", kernel, tmp_path)
    # the estimate is unbiased at the Cramer-Rao bound: within 4 standard deviations of the truth, std small
    assert abs(r["damping_ratio"] - r["true_damping_ratio"]) < 4 * r["damping_ratio_std"]
    assert 0 < r["damping_ratio_std"] < 0.1 * r["true_damping_ratio"]
    assert abs(r["frequency_Hz"] - r["true_frequency"]) < 4 * r["frequency_std_Hz"]
    assert r["true_damping_ratio"] == 0.012 and r["true_frequency"] == 81.5  # the notebook's emulated truth
