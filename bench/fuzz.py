"""Fuzz the command line with generated mechanism descriptions and measurement records (issue 9).

Draws ``--n`` mechanism descriptions (built valid, broken by one rule, broken in the text, at the edge of sense,
in equal shares) and ``--n`` measurement records from the strategies in ``tests/strategies.py``, runs each
through the public entry point ``flexdyn.cli.main`` in this process and checks every outcome: exit status 0
or 2, with 2 exactly one ``flexdyn: error:`` message naming the file and no traceback, valid input accepted and
broken input refused, within ``--timeout`` seconds per command. Prints the counts of exit statuses per
command and expectation, the number of tracebacks (must be 0), of rule violations and of commands that ran out
of time, with the first reproducers, the time per command and the elapsed time.

Each description goes through ``check``; ``analyze --json`` and ``simulate`` run on the descriptions that
``check`` accepted (with either hinge model; simulate with each kind of excitation, 1 in 8
``--nonlinear``); the FE commands (``fem --modes 1 --elements-across-neck 1``, ``compare`` on the same coarse
mesh) run on a random sample of the accepted drawn descriptions: ``--fe-fraction`` of them (default 0.01,
1 in 100). Each record goes through ``damping``.

Usage::

    .venv/bin/python bench/fuzz.py --n 2000 [--seed 0] [--fe-fraction 0.01] [--show 5]
"""

from __future__ import annotations

import argparse
import random
import signal
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import strategies as S


def _simulate_argv(path: str, desc, rng: random.Random) -> list[str]:
    """A simulate run at the description's first port, with one of the excitation kinds."""
    port = desc.ports[0] if desc.ports else "no-such-port"
    force, motion = ("1 mN m", "1 mrad") if desc.lumped else ("1 mN", "1 um")
    excite = rng.choice([f"pulse:{port}:{force}:1 ms", f"step:{port}:{force}", f"harmonic:{port}:{force}:50 Hz",
                         f"initial-displacement:{port}:{motion}", f"initial-velocity:{port}:{motion}/s"])
    extra = rng.choice([[]] * 5 + [["--hinge-model", "compliance"]] * 2 + [["--nonlinear", "--duration", "5 ms"]])
    return ["simulate", path, "--excite", excite, "--samples", "201", *extra]


class CommandTimeout(BaseException):
    """A command ran longer than ``--timeout`` (raised in it by SIGALRM)."""


def _alarm(signum, frame):
    raise CommandTimeout("the command ran longer than the --timeout")


class Tally:
    """Counts of outcomes per (command, expectation, exit status) and the first reproducers of each failure."""

    def __init__(self, show: int, timeout: float):
        self.timeout = timeout
        self.timeouts = 0
        self.counts: Counter = Counter()
        self.seconds: Counter = Counter()  # time per command
        self.tracebacks = 0
        self.violations = 0
        self.examples: dict[str, str] = {}  # first reproducer of each distinct failure
        self.show = show

    def run(self, argv: list[str], expect: str, name: str, text: str, why: str) -> S.Outcome:
        """Run ``argv``, time it and record its outcome."""
        start = time.perf_counter()
        try:
            signal.setitimer(signal.ITIMER_REAL, self.timeout)
            try:
                outcome = S.run_command(argv)
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
        except CommandTimeout:  # raised outside the command's own frames (a gc callback, the finally above)
            outcome = S.Outcome(None, "", "", "CommandTimeout: the command ran longer than the --timeout")
        self.seconds[argv[0]] += time.perf_counter() - start
        self.add(argv[0], expect, outcome, name, argv, text, why)
        return outcome

    def add(self, command: str, expect: str, outcome: S.Outcome, name: str, argv: list[str], text: str,
            why: str) -> None:
        code = "traceback" if outcome.traceback is not None else outcome.code
        problems = S.outcome_problems(outcome, name, expect)
        if outcome.traceback is not None and "CommandTimeout" in outcome.traceback.strip().splitlines()[-1]:
            code, problems = "timeout", [f"ran longer than {self.timeout:g} s"]
            self.timeouts += 1
        self.counts[(command, expect, code)] += 1
        if not problems:
            return
        if code == "timeout":
            pass
        elif outcome.traceback is not None:
            self.tracebacks += 1
        else:
            self.violations += 1
        detail = outcome.traceback.strip().splitlines()[-3:] if outcome.traceback and code != "timeout" else []
        key = f"{argv[0]}: " + (" | ".join(detail[-3:-1] + detail[-1:]) if detail else
                                f"{why}: {problems[0][:80]}")
        if key not in self.examples and len(self.examples) < self.show:
            self.examples[key] = (f"--- {' '.join(argv[:1])} ({why}): {'; '.join(problems)}\n"
                                  + "\n".join(detail) + f"\nargv: {argv}\ninput:\n{text[:2500]}")


def _run_description(desc, folder: Path, tally: Tally, rng: random.Random, fe_fraction: float) -> None:
    path = folder / "mechanism.toml"
    path.write_text(desc.text, encoding="utf-8", errors="surrogatepass")
    name = str(path)
    outcome = tally.run(["check", name], desc.expect, name, desc.text, desc.why)
    if outcome.code != 0:
        return
    model = rng.choice([[], [], ["--hinge-model", "compliance"]])
    runs = [["analyze", name, "--json", *model], _simulate_argv(name, desc, rng)]
    if desc.drawn and rng.random() < fe_fraction:
        runs += [["fem", name, "--modes", "1", "--elements-across-neck", "1"],
                 ["compare", name, "--modes", "1", "--elements-across-neck", "1"]]
    for argv in runs:
        # a file check accepted must not be refused for its content by the PRB commands: "either" there
        tally.run(argv, "either", name, desc.text, desc.why)


def _run_record(record, folder: Path, tally: Tally) -> None:
    path = folder / record.name
    path.write_bytes(record.data)
    tally.run(["damping", str(path)], record.expect, path.name, repr(record.data[:600]), record.why)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=10_000, help="descriptions and records to draw (each)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fe-fraction", type=float, default=0.01,
                        help="share of the accepted drawn descriptions also run through fem and compare")
    parser.add_argument("--show", type=int, default=5, help="reproducers to print")
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds one command may take")
    parser.add_argument("--only", choices=["descriptions", "records"], default=None)
    args = parser.parse_args(argv)
    import warnings

    warnings.simplefilter("ignore")
    tally = Tally(args.show, args.timeout)
    signal.signal(signal.SIGALRM, _alarm)
    rng = random.Random(args.seed)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        if args.only != "records":
            share = [args.n // len(S.KINDS) + (k < args.n % len(S.KINDS)) for k in range(len(S.KINDS))]
            for k, (kind, count) in enumerate(zip(S.KINDS, share, strict=True)):
                S.for_each_example(S.descriptions(kind), count, args.seed + k,
                                   lambda d: _run_description(d, folder, tally, rng, args.fe_fraction))
        if args.only != "descriptions":
            S.for_each_example(S.records(), args.n, args.seed,
                               lambda r: _run_record(r, folder, tally))
    elapsed = time.perf_counter() - start
    print(f"{'command':<10} {'expected':<8} {'exit':>9} {'count':>7}")
    for (command, expect, code), count in sorted(tally.counts.items(), key=lambda kv: tuple(map(str, kv[0]))):
        print(f"{command:<10} {expect:<8} {code!s:>9} {count:>7}")
    print(f"tracebacks: {tally.tracebacks} (must be 0); other rule violations: {tally.violations}; "
          f"commands longer than {args.timeout:g} s: {tally.timeouts}")
    print(f"FE commands on a random {args.fe_fraction:.2%} of the accepted drawn descriptions")
    print("time per command: " + ", ".join(f"{c} {t:.0f} s" for c, t in tally.seconds.most_common()))
    print(f"elapsed: {elapsed:.1f} s")
    for example in tally.examples.values():
        print(example)
    return 1 if tally.tracebacks or tally.violations or tally.timeouts else 0


if __name__ == "__main__":
    sys.exit(main())
