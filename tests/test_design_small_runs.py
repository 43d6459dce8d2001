"""Small design-loop runs stay in this process (H27): a local cluster's start and shutdown cost seconds, more than
a few PRB designs take. The in-process path is the workers' own ``evaluate_chunk``, so its rows must equal a
cluster's bit for bit; a cluster asked for (a client, ``--scheduler``, ``--workers``) is still used; tolerance
counts every design it runs, the Sobol' ones included.
"""

from __future__ import annotations

import json
import math

import pytest

from flexdyn.cli import main
from flexdyn.design import engine
from flexdyn.design.sweep import _executed, sweep
from flexdyn.design.tolerance import tolerance

EXAMPLE = "single-hinge-lever"
NECK = "hinge.H1.profile.t"
VARY = ["t=0.4 mm:0.8 mm:3"]   # the parameter t: the bodies follow the neck


@pytest.fixture(scope="module")
def client():
    with engine.cluster(workers=2) as c:
        yield c


def test_three_designs_run_in_process_and_equal_the_clusters_rows(client, capsys):
    alone = sweep(EXAMPLE, VARY, outputs="f1,K_eq,J_eq")
    assert alone.executed.startswith("in-process, 3 designs") and alone.to_dict()["executed"] == alone.executed
    on_cluster = sweep(EXAMPLE, VARY, outputs="f1,K_eq,J_eq", client=client, chunk=1)
    assert on_cluster.executed.startswith("on the given dask client")
    assert alone.rows() == on_cluster.rows()   # bit for bit: the same code on the same numbers, one BLAS thread
    for row in alone.rows():   # and right: f1 = sqrt(K_eq / J_eq) / (2 pi) for the one-DOF lever
        o = row["outputs"]
        assert math.isclose(o["f1"], math.sqrt(o["K_eq"] / o["J_eq"]) / (2 * math.pi), rel_tol=1e-9)
    f1 = alone.column("f1")
    assert f1[0] < f1[1] < f1[2]   # a thicker neck is stiffer
    # an explicit --scheduler is used even for 3 designs, with the same rows
    address = client.scheduler.address
    assert main(["sweep", EXAMPLE, "--vary", VARY[0], "--outputs", "f1,K_eq,J_eq", "--scheduler", address,
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["executed"].startswith(f"on the scheduler {address}")
    assert data["rows"] == alone.to_dict()["rows"]


def test_the_choice_follows_the_estimate_and_what_was_asked():
    assert _executed(3, 3, "prb", None, None, None).startswith("in-process")
    assert _executed(3, 3, "prb", None, None, 1).startswith("on a local cluster of 1 workers (asked for)")
    assert _executed(3, 3, "prb", None, "tcp://h:8786", None).startswith("on the scheduler tcp://h:8786")
    assert _executed(0, 5, "prb", None, None, None) == "nothing computed: all 5 designs from an earlier run"
    # at the boundary: the budget's worth of PRB designs stays, one more goes to a cluster; FE designs cost more
    n = int(engine.IN_PROCESS_BUDGET / engine.estimated_serial_time(1, "prb"))
    assert engine.in_process(n, "prb") and not engine.in_process(n + 1, "prb")
    assert engine.estimated_serial_time(1, "fem") > 100 * engine.estimated_serial_time(1, "prb")
    assert _executed(20_000, 20_000, "prb", None, None, None).startswith("on a local cluster, one worker per core")


def test_tolerance_counts_every_design_it_runs(capsys):
    seen = []
    result = tolerance(EXAMPLE, [f"{NECK}=5 um"], samples=8, sobol_samples=8,
                       progress=lambda done, failed, total: seen.append(total))
    # D = 1: 1 nominal, 2 central differences, 8 Monte-Carlo, 8 (D + 2) = 24 Sobol' designs; the total is what ran
    assert result.designs == {"nominal": 1, "differences": 2, "monte_carlo": 8, "sobol": 24, "total": 35}
    assert set(seen) == {35} and result.to_dict()["designs"]["total"] == 35
    assert result.executed.startswith("in-process, 35 designs")
    again = tolerance(EXAMPLE, [f"{NECK}=5 um"], samples=8, sobol_samples=8)
    assert again.sobol == result.sobol   # the bootstrap confidence half-widths too (seed 0 is seeded)
    assert main(["tolerance", EXAMPLE, "--tol", f"{NECK}=5 um", "--samples", "8", "--sobol-samples", "8"]) == 0
    header = " ".join(capsys.readouterr().out.split())
    assert "35 designs (prb): 1 nominal, 2 central differences, 8 Monte-Carlo, 24 Sobol'" in header
    assert "--sobol-samples 0 leaves them out" in header and "executed in-process, 35 designs" in header
    assert main(["tolerance", EXAMPLE, "--tol", f"{NECK}=5 um", "--samples", "8", "--sobol-samples", "0"]) == 0
    header = " ".join(capsys.readouterr().out.split())
    assert "11 designs (prb): 1 nominal, 2 central differences, 8 Monte-Carlo, no Sobol' designs" in header
