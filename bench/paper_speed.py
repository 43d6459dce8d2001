"""How long `flexdyn paper` makes a user wait: the whole process (CPU beside wall), then its stages.

Run:  .venv/bin/python bench/paper_speed.py                    (5 runs of each measure, about 3 minutes)
      .venv/bin/python bench/paper_speed.py --against OTHER/src (the same, alternating with another source tree)

Every run is a fresh process, so imports are paid as a user pays them. ``process`` runs ``flexdyn paper --out``
(and ``--lumped-only``) and reads the child's CPU time (user + system, ``getrusage``) beside its wall time.
``imports`` is the floor under it that no change in flexdyn can remove: a process that only imports the
third-party modules a ``flexdyn paper`` process has loaded at its end (numpy, scipy, matplotlib, gmsh, ...;
found once, by a child that runs the study).
``stages`` runs ``flexdyn.paper.paper_study`` in a child that times each registered section, every figure
rendering (``flexdyn.report.figures.render``) and the imports. With ``--against``, the other tree (e.g. a
``git archive`` of an older commit) is put first on ``PYTHONPATH`` and its runs alternate with this tree's, so
that both see the same machine load. The table gives the median and the range; the load average before and
after is printed, because CPU time too grows on a loaded machine (shared caches, frequency).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# The child of ``stages``: imports timed, each section builder and each rendering wrapped in a timer.
_STAGES_CHILD = r"""
import json, sys, time
c0, w0 = time.process_time(), time.perf_counter()
from flexdyn.paper import paper_study
from flexdyn.paper import report as sections
from flexdyn.report import figures
found = {"imports": [time.process_time() - c0, time.perf_counter() - w0]}
def timed(name, function):
    def wrapper(*args, **kwargs):
        c, w = time.process_time(), time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            entry = found.setdefault(name, [0.0, 0.0])
            entry[0] += time.process_time() - c
            entry[1] += time.perf_counter() - w
    return wrapper
sections.SECTIONS[:] = [(key, timed(f"section {key}", builder)) for key, builder in sections.SECTIONS]
figures.render = timed("render (12 figures)", figures.render)
c, w = time.process_time(), time.perf_counter()
paper_study(sys.argv[1])
found["paper_study (all)"] = [time.process_time() - c, time.perf_counter() - w]
print(json.dumps(found))
"""


# The child that lists the third-party modules a whole study leaves loaded (not flexdyn's, not the standard
# library's, no private submodule: importing the public ones loads those)
_MODULES_CHILD = r"""
import sys, sysconfig
from flexdyn.cli import main
main(["paper", "--out", sys.argv[1]])
stdlib = sysconfig.get_paths()["stdlib"]
found = []
for name, module in list(sys.modules.items()):
    path = getattr(module, "__file__", None) or ""
    if (path and not path.startswith(stdlib) or "site-packages" in path) and not name.startswith("flexdyn") \
            and not any(part.startswith("_") for part in name.split(".")):
        found.append(name)
print(" ".join(sorted(found)))
"""


def paper_modules(scratch: str) -> list[str]:
    """The public third-party modules loaded at the end of a ``flexdyn paper`` process."""
    done = subprocess.run([sys.executable, "-c", _MODULES_CHILD, str(Path(scratch) / "modules")], check=True,
                          capture_output=True, text=True)
    return done.stdout.strip().splitlines()[-1].split()  # the last line: the study prints its summary first


def run_imports(modules: list[str]) -> tuple[float, float]:
    """CPU and wall time of a process that imports ``modules`` and does nothing else, s."""
    code = "import importlib, sys\nfor name in sys.argv[1:]:\n    importlib.import_module(name)"
    cpu, wall = _child_cpu(), time.perf_counter()
    subprocess.run([sys.executable, "-c", code, *modules], check=True)
    return _child_cpu() - cpu, time.perf_counter() - wall


def _child_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _environment(tree: str | None) -> dict:
    env = dict(os.environ)
    if tree:
        env["PYTHONPATH"] = tree + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def run_process(args: list[str], tree: str | None) -> tuple[float, float]:
    """CPU (user + system) and wall time of one ``flexdyn`` process, s."""
    code = "import sys; from flexdyn.cli import main; sys.exit(main(sys.argv[1:]))"
    cpu, wall = _child_cpu(), time.perf_counter()
    subprocess.run([sys.executable, "-c", code, *args], env=_environment(tree), check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return _child_cpu() - cpu, time.perf_counter() - wall


def run_stages(out: str, tree: str | None) -> dict[str, list[float]]:
    """``{stage: [cpu, wall]}`` of one ``paper_study`` in a fresh process, s."""
    done = subprocess.run([sys.executable, "-c", _STAGES_CHILD, out], env=_environment(tree), check=True,
                          capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _spread(values: list[float]) -> str:
    return f"{statistics.median(values):6.2f} ({min(values):.2f}-{max(values):.2f})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="runs of each measure (default 5)")
    parser.add_argument("--against", help="another source tree (its src folder), run alternately with this one")
    parser.add_argument("--skip", nargs="*", default=(), choices=("process", "lumped", "imports", "stages"),
                        help="measures to leave out")
    options = parser.parse_args()
    trees = {"this tree": None, **({f"other: {options.against}": options.against} if options.against else {})}
    print(f"{os.cpu_count()} CPUs, load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    measures = {"process": ["paper"], "lumped": ["paper", "--lumped-only"]}
    results: dict[tuple[str, str], list] = {}
    with tempfile.TemporaryDirectory() as scratch:
        modules = [] if "imports" in options.skip else paper_modules(scratch)
        for run in range(options.runs):
            if modules:
                results.setdefault(("dependencies", "imports"), []).append(run_imports(modules))
            for name, tree in trees.items():
                for measure, args in measures.items():
                    if measure not in options.skip:
                        out = str(Path(scratch) / f"{measure}-{run}-{len(results)}")
                        results.setdefault((name, measure), []).append(run_process([*args, "--out", out], tree))
                if "stages" not in options.skip:
                    out = str(Path(scratch) / f"stages-{run}-{len(results)}")
                    results.setdefault((name, "stages"), []).append(run_stages(out, tree))
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"\nmedian (range) of {options.runs} runs, s")
    for (name, measure), found in results.items():
        if measure == "stages":
            continue
        label = {"lumped": "flexdyn paper --lumped-only", "imports": f"import of {len(modules)} modules"}.get(
            measure, "flexdyn paper")
        print(f"{name:<40} {label:<30} CPU {_spread([c for c, _ in found])}   wall {_spread([w for _, w in found])}")
    for name in trees:
        found = results.get((name, "stages"))
        if not found:
            continue
        print(f"\nstages of paper_study, {name} (in-process CPU / wall)")
        for stage in found[0]:
            print(f"  {stage:<32} CPU {_spread([f[stage][0] for f in found])}   "
                  f"wall {_spread([f[stage][1] for f in found])}")


if __name__ == "__main__":
    main()
