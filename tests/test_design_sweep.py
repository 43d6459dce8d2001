"""flexdyn sweep on a real dask.distributed cluster (a scheduler and two worker processes on localhost, no mocks).

One local cluster serves the module. The rows must equal the serial evaluation of the same designs in this
process bit for bit (the same code on the same numbers; the workers run one BLAS thread, and these models are
small enough that the thread count does not change a sum). Invalid designs are rows with the loader's reason. A
run interrupted after its first chunks leaves its finished designs in the partial results beside ``--out`` and
no published folder; the rerun computes only the missing ones.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

import flexdyn as fd
from flexdyn.cli import main
from flexdyn.design import engine
from flexdyn.design.outputs import OUTPUTS, evaluate
from flexdyn.design.space import design_points, parse_vary
from flexdyn.design.sweep import sweep
from flexdyn.errors import InputError

EXAMPLE = "single-hinge-lever"


def _neck(template) -> str:
    """The neck thickness: the parameter ``t`` of a parametric example, else the entry path."""
    return "t" if "t" in template.parameters else "hinge.H1.profile.t"


@pytest.fixture(scope="module")
def client():
    with engine.cluster(workers=2) as c:
        yield c


@pytest.fixture(scope="module")
def template():
    return engine.template_of(EXAMPLE)


def test_rows_equal_serial_evaluation_and_the_physics(client, template):
    t = _neck(template)
    result = sweep(EXAMPLE, [f"{t}=0.4 mm:0.8 mm:5"], outputs="f1,stroke,K_eq,J_eq", client=client, chunk=2)
    assert result.failed == 0 and len(result.results) == 5 and result.computed == 5
    for row in result.rows():
        mech = template.load(row["parameters"])
        assert row["outputs"] == evaluate(mech, ["f1", "stroke", "K_eq", "J_eq"])   # bit for bit
        # f1 = sqrt(K_eq / J_eq) / (2 pi) for the one-DOF lever (independent of the modal solver)
        o = row["outputs"]
        assert math.isclose(o["f1"], math.sqrt(o["K_eq"] / o["J_eq"]) / (2 * math.pi), rel_tol=1e-9)
    f1 = result.column("f1")
    assert np.all(np.diff(f1) > 0)   # a thicker neck is stiffer: f1 rises with t
    # Lobontiu's circular hinge: K ~ t^(5/2) / R^(1/2) for t << R, so f1 ~ t^1.25; the log slope between
    # 0.4 and 0.8 mm is within 10 % of 1.25 (t/R up to 0.17 bends it a little)
    slope = np.polyfit(np.log(result.column(t)), np.log(f1), 1)[0]
    assert abs(slope - 1.25) < 0.125


def test_invalid_designs_are_rows_with_the_reason(client, template):
    t = _neck(template)
    result = sweep(EXAMPLE, [f"{t}=-0.2 mm:0.6 mm:3"], outputs="f1", client=client)
    rows = result.to_dict()["rows"]
    assert [r["error"] is None for r in rows] == [False, True, True]   # -0.2, 0.2, 0.6 mm
    assert "-0.0002" in rows[0]["error"] and "must be > 0" in rows[0]["error"]   # the loader names t
    assert rows[0]["outputs"] == {} and result.failed == 1
    with pytest.raises(InputError, match="needs an output port"):   # no design can: refused before the run
        sweep(EXAMPLE, [f"{t}=0.4 mm:0.8 mm:2"], outputs="amplification", client=client)


def test_resume_computes_only_the_missing_designs_and_the_tables(client, template, tmp_path):
    t = _neck(template)
    out = tmp_path / "run"
    args = dict(vary=[f"{t}=0.4 mm:0.8 mm:8"], outputs="f1,max_stress", client=client, chunk=2, out=out,
                figures=False)

    def kill_after_two_chunks(done, failed, total):
        if done >= 4:
            raise KeyboardInterrupt   # as a Ctrl-C after the first chunks have been written

    with pytest.raises(KeyboardInterrupt):
        sweep(EXAMPLE, progress=kill_after_two_chunks, **args)
    assert not out.exists()                                   # nothing published half-way
    partial = [p for p in tmp_path.iterdir() if ".sweep-" in p.name]
    assert len(partial) == 1 and (partial[0] / "rows.jsonl").exists()
    kept = len((partial[0] / "rows.jsonl").read_text().splitlines())
    assert 4 <= kept < 8
    resumed = sweep(EXAMPLE, **args)
    assert resumed.computed == 8 - kept and resumed.reused == kept
    fresh = sweep(EXAMPLE, [f"{t}=0.4 mm:0.8 mm:8"], outputs="f1,max_stress", client=client)
    assert resumed.rows() == fresh.rows()
    assert not any(".sweep-" in p.name for p in tmp_path.iterdir())   # partial results dropped once published
    again = sweep(EXAMPLE, **args)                                     # a published study counts as done
    assert again.computed == 0 and again.rows() == fresh.rows()

    import pyarrow.parquet as pq

    table = pq.read_table(out / "rows.parquet").to_pydict()
    assert table["index"] == list(range(8)) and table["f1"] == list(fresh.column("f1"))
    with open(out / "rows.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [float(r["max_stress"]) for r in rows] == pytest.approx(fresh.column("max_stress"), rel=1e-15)
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["units"]["max_stress"] == "Pa" and meta["key"] == fresh.key and meta["designs"] == 8


def test_sampled_designs_fill_the_box():
    varies = [parse_vary("t=0.4 mm:0.8 mm", "m"), parse_vary("R=2 mm:6 mm", "m")]
    for design in ("lhs", "sobol"):
        points = np.array([[p["t"], p["R"]] for p in design_points(varies, design, samples=64, seed=1)])
        assert points.shape == (64, 2)
        assert np.all((points >= [4e-4, 2e-3]) & (points <= [8e-4, 6e-3]))
        # LHS puts one point in each of the 64 strata of every axis; Sobol' (64 = 2^6) does too
        strata = np.floor((points - [4e-4, 2e-3]) / ([4e-4, 4e-3]) * 64).astype(int)
        assert all(len(set(strata[:, k])) == 64 for k in range(2))
    assert design_points(varies, "lhs", samples=8, seed=3) == design_points(varies, "lhs", samples=8, seed=3)


def test_cli_json_contract_on_an_existing_scheduler(client, template, capsys):
    t = _neck(template)
    address = client.scheduler.address
    code = main(["sweep", EXAMPLE, "--vary", f"{t}=0.5 mm:0.7 mm:3", "--outputs", "f1,stroke", "--scheduler",
                 address, "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and len(data["rows"]) == 3
    assert set(data["rows"][0]) == {"parameters", "outputs", "error"}
    assert set(data["rows"][0]["outputs"]) == {"f1", "stroke"} and data["units"]["stroke"] == OUTPUTS["stroke"].unit
    nominal = fd.prb.analyze(template.load({t: 6e-4})).modes.frequencies[0]
    assert data["rows"][1]["outputs"]["f1"] == pytest.approx(nominal, rel=1e-12)


@pytest.mark.parametrize(("args", "message"), [
    (["--vary", "t=1 mm"], "--vary 't=1 mm': write NAME=LOW:HIGH[:COUNT]"),
    (["--vary", "hinge.H1.profile.t=0.8 mm:0.4 mm:3"], "low 0.8 mm is above high 0.4 mm"),
    (["--vary", "hinge.H1.profile.t=0.4 mm:0.8 mm:0"], "COUNT '0' must be an integer >= 1"),
    (["--vary", "hinge.H1.profile.t=0.4 mm:0.8 mm"], "a grid needs a COUNT for hinge.H1.profile.t"),
    (["--vary", "hinge.H1.profile.t=0.4 mm:0.8 mm", "--design", "lhs"], "needs a number of samples"),
    (["--vary", "hinge.H1.profile.t=0.4 mm:0.8 mm:3", "--design", "random"], "--design 'random': use one of"),
    (["--vary", "hinge.H1.profile.t=0.4 mm:0.8 mm:3", "--outputs", "f1,fq"], "no output 'fq'"),
    (["--vary", "hinge.H1.profile.t=0.4 mm:0.8 mm:3", "--outputs", "K_eq", "--analysis", "fem"],
     "'K_eq' is not given by the fem analysis"),
    (["--vary", "hinge.H1.profile.t=0.4 mm:0.8 mm:3", "--set", "t"], "--set 't': expected NAME=VALUE"),
])
def test_cli_bad_input_is_one_line_and_exit_2(args, message, capsys):
    code = main(["sweep", EXAMPLE, *args])
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err and err.count("\n") == 1


def test_out_folder_has_the_figures_and_the_report_section(client, template, tmp_path):
    from _figures import figure_problems

    t = _neck(template)
    result = sweep(EXAMPLE, [f"{t}=0.5 mm:0.7 mm:3"], outputs="f1", client=client, out=tmp_path / "figs")
    names = {p.name for p in (tmp_path / "figs").iterdir()}
    assert {"outputs.svg", "scatter_matrix.png", "report.md", "rows.parquet", "rows.csv", "sweep.json"} <= names
    report = (tmp_path / "figs" / "report.md").read_text()
    assert "| f1 (Hz) |" in report
    assert f"executed: {result.executed}" in report and "dask client" in result.executed  # the client given
    for kind in ("outputs", "matrix"):
        assert figure_problems(result.plot(kind), kind) == []


def test_a_fresh_mechanism_in_micrometres_against_closed_forms(client):
    """A parametric description nobody shipped (tests/mechanisms/upright-lever-um.toml: drawn in um, the hinge
    axis vertical, the port on the arm's top edge), swept over R and t: every row's K_eq is Lobontiu's
    stiffness of that design's neck and its J_eq the arm's inertia about the neck centre, in closed form."""
    from pathlib import Path

    from flexdyn.hinges import make_profile, stiffness

    path = str(Path(__file__).parent / "mechanisms" / "upright-lever-um.toml")
    result = sweep(path, ["t=30 um:50 um:2", "R=150 um:250 um:2"], outputs="f1,K_eq,J_eq", client=client)
    assert result.failed == 0 and len(result.results) == 4
    steel, b, H = fd.materials.material("AISI 1045"), 100e-6, 2000e-6
    for row in result.rows():
        t, R = row["parameters"]["t"], row["parameters"]["R"]
        o, w = row["outputs"], 2 * R + t
        K = stiffness(make_profile("circular", R=R, t=t), steel.E, b, model="lobontiu")
        m = steel.rho * w * H * b
        J = m * (H**2 + w**2) / 12 + m * (R + H / 2) ** 2   # the arm from y = R to R + H, about the neck centre
        assert o["K_eq"] == pytest.approx(K, rel=1e-12) and o["J_eq"] == pytest.approx(J, rel=1e-9)
        assert o["f1"] == pytest.approx(math.sqrt(K / J) / (2 * math.pi), rel=1e-9)
