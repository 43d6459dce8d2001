"""``flexdyn damping``: frequency and damping from measured free decay, before and after a treatment."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.text import Text

from ..errors import InputError
from ..outputs import check_target, write_json
from ._common import console, print_json
from ._stages import stage_clock

__all__ = ["damping", "p_text", "register"]

_HELP = (
    "Identify frequency and damping of the modes in free-decay records (CSV, NPY, UFF 58, WAV).\n\n"
    "FILE... are records of one state, each a path or the name of a shipped record (measurements_1 ... "
    "measurements_5, see flexdyn examples --data); repeated impacts are summarized (mean, std, confidence "
    "interval); "
    "give --after FILE... for the state after a treatment to compare them (zeta ratio with a confidence "
    "interval).\n\n"
    "Default method: variable-projection least squares of damped sinusoids, CRLB uncertainties."
)


#: The flag of each Python parameter of the identification API that this command takes.
_FLAGS = {"band": "--band", "channel": "--channel", "detrend": "--detrend", "fs": "--fs", "interval": "--interval",
          "method": "--method", "modes": "--modes", "quantity": "--quantity", "start": "--start"}

#: The hint for command-line users some API messages end with: dropped once the flag replaces the parameter.
_CLI_HINT = re.compile(r" \(on the command line: [^)]*\)")


def _with_flags(error: InputError) -> InputError:
    """``error`` with the Python parameter it names shown as this command's flag.

    ``band=(10, 5): need 0 <= lo < hi`` becomes ``--band (10, 5): need 0 <= lo < hi``, also after a record's name
    (``r.csv[acc]: band=(...)``); the API's own hint for command-line users is then redundant and dropped. A
    message that does not name its parameter as ``name=`` is left as it is.

    >>> str(_with_flags(InputError("r.csv: band=(10, 5): need 0 <= lo < hi", parameter="band")))
    'r.csv: --band (10, 5): need 0 <= lo < hi'
    >>> str(_with_flags(InputError("modes=0: must be >= 1 (on the command line: --modes 0)", parameter="modes")))
    '--modes 0: must be >= 1'
    """
    flag = _FLAGS.get(error.parameter or "")
    named = re.compile(rf"(?<![\w.-]){re.escape(error.parameter or '')} ?= ?")
    text = str(error)
    if flag is None or not named.search(text):
        return error
    return InputError(named.sub(f"{flag} ", _CLI_HINT.sub("", text), count=1), parameter=error.parameter)


def _parse_band(text: str | None):
    if text is None:
        return None
    parts = text.split(":")
    if len(parts) != 2:
        raise InputError(f"--band {text!r}: write it as LO:HI in Hz, e.g. 700:1000")
    try:
        lo, hi = (float(p) if p.strip() else None for p in parts)
    except ValueError:
        raise InputError(f"--band {text!r}: LO and HI must be numbers in Hz") from None
    lo = 0.0 if lo is None else lo
    if hi is None:
        raise InputError(f"--band {text!r}: HI is missing; write it as LO:HI in Hz, e.g. 700:1000")
    if hi is None or not (0 <= lo < hi):
        raise InputError(f"--band {text!r}: need 0 <= LO < HI")
    return lo, hi


def _parse_modes(text: str | None) -> int | None:
    """--modes as an integer (the range is checked by identify); one plain message for anything else."""
    if text is None:
        return None
    try:
        return int(text)
    except ValueError:
        raise InputError(f"--modes {text!r}: must be a whole number of modes, e.g. --modes 2") from None


def _parse_start(text: str | None) -> float | None:
    """--start as seconds: a time with its unit ('0.1 s', '100 ms') or a bare number of seconds."""
    if text is None:
        return None
    from ..units import to_si

    return float(to_si(text, "s", name="--start"))


def _split_after(tokens: list[str]) -> tuple[list[str], list[str]]:
    before, after = [], []
    target = before
    for token in tokens:
        if token == "--after":
            if target is after:
                raise InputError("--after given twice")
            target = after
        elif token.startswith("--"):
            raise InputError(f"unknown option {token!r} (see flexdyn damping --help)")
        else:
            target.append(token)
    if target is after and not after:
        raise InputError("--after needs at least one FILE")
    return before, after


def _number(value, spec: str, missing: str = "-") -> str:
    """``value`` formatted, or ``missing`` when it is absent or not finite (a table never shows "nan")."""
    if value is None or not np.isfinite(value):
        return missing
    return format(value, spec)


def p_text(p: float) -> str:
    """A p-value as a table shows it: ``p < 1e-16`` below double precision's resolution of 1 - p, never 0."""
    if p is None or not np.isfinite(p):
        return "p not available"
    return "p < 1e-16" if p < 1e-16 else f"p = {p:.3g}"


def _mode_table(title, result):
    from rich.table import Table

    table = Table(title=title)
    for column in ("f_d [Hz]", "± std", "zeta", "± std", "std (CRLB)", "std (onset)", "amplitude", "uncertainty"):
        table.add_column(column, justify="right")
    for m in result.modes:
        table.add_row(_number(m.frequency, ".6g"), _number(m.frequency_std, ".2g"), _number(m.damping_ratio, ".5g"),
                      _number(m.damping_ratio_std, ".2g"), _number(m.damping_ratio_std_crlb, ".2g"),
                      _number(m.damping_ratio_std_onset, ".2g", missing="not assessed"),
                      _number(m.amplitude, ".4g"), m.uncertainty)
    return table


def _summary_table(title, summaries):
    from rich.table import Table

    table = Table(title=title)
    for column in ("f_d [Hz]", "std", "zeta mean", "std", "95 % CI", "std/mean", "scatter/CRLB", "records"):
        table.add_column(column, justify="right")
    clipped = False
    for s in summaries:
        rel = s.damping_ratio_std / s.damping_ratio if s.damping_ratio else float("nan")
        clipped |= s.damping_ratio_ci_clipped
        low = "0*" if s.damping_ratio_ci_clipped else _number(s.damping_ratio_ci[0], ".4g")
        table.add_row(_number(s.frequency, ".6g"), _number(s.frequency_std, ".2g"), _number(s.damping_ratio, ".5g"),
                      _number(s.damping_ratio_std, ".2g"), f"{low} .. {_number(s.damping_ratio_ci[1], '.4g')}",
                      _number(100 * rel, ".1f") + (" %" if np.isfinite(rel) else ""),
                      _number(s.scatter_over_bound, ".3g"), str(s.records))
    caption = ["std and scatter/CRLB need two records or more ('-' otherwise)"] if any(
        s.records < 2 for s in summaries) else []
    if clipped:
        caption.append("* lower limit clipped at 0 (a damping ratio is positive)")
    table.caption = "; ".join(caption) or None
    return table


def _not_reported(result) -> str:
    """One line: how many candidates were not reported, the out-of-band ones first."""
    counts = result.out_of_band
    other = len(result.dropped) - counts["fitted"] - counts["not_fitted"]
    parts = []
    if result.band is not None:
        parts.append(f"{counts['fitted']} out-of-band term(s) fitted jointly and not reported, "
                     f"{counts['not_fitted']} out-of-band candidate(s) not fitted")
    if other:
        parts.append(f"{other} other candidate(s) not reported")
    return "  " + "; ".join(parts) + " (reasons in --json 'dropped')" if parts else ""


def _print_results(label, results, summaries):
    from rich.markup import escape

    # assumptions shared by every record are printed once, after them; the others with their record
    shared = [a for a in results[0].assumptions if all(a in r.assumptions for r in results)] if results else []
    for result in results:
        console.print(_mode_table(f"{label}{result.record.name}: {result.method}, residual std "
                                  f"{result.residual_std:.3g}", result))
        for assumption in result.assumptions:
            if assumption not in shared:
                console.print(f"  assumed: {assumption}")
        if _not_reported(result):
            console.print(_not_reported(result))
        for warning in result.warnings:
            console.print(f"  [yellow]warning[/yellow]: {escape(warning)}", markup=True)
    if shared:
        console.print(f"{label}assumed{' for every record' if len(results) > 1 else ''}:")
        for assumption in shared:
            console.print(f"  {assumption}")
    if len(results) > 1:
        console.print(_summary_table(f"{label}across {len(results)} records", summaries))


def _print_comparison(c) -> None:
    console.rule(Text(f"before -> after, mode near {c.frequency:.5g} Hz", style="bold"))
    console.print(f"  zeta {sum(c.zeta_before) / len(c.zeta_before):.5g} -> "
                  f"{sum(c.zeta_after) / len(c.zeta_after):.5g}: ratio {_number(c.zeta_ratio, '.4g')}, "
                  f"{c.confidence:.0%} CI [{_number(c.zeta_ratio_ci[0], '.4g')}, "
                  f"{_number(c.zeta_ratio_ci[1], '.4g')}] ({c.interval}), {p_text(c.p_value)}")
    console.print(f"  frequency shift {_number(c.frequency_shift, '+.4g')} Hz, CI "
                  f"[{_number(c.frequency_shift_ci[0], '+.4g')}, {_number(c.frequency_shift_ci[1], '+.4g')}]")
    console.print(f"  2 % settling time {_number(c.settling_time_before, '.4g')} s -> "
                  f"{_number(c.settling_time_after, '.4g')} s (reduction "
                  f"{_number(100 * c.settling_time_reduction, '.1f')} %)")
    console.print(f"  peak amplitude {_number(c.peak_amplitude_before, '.4g')} -> "
                  f"{_number(c.peak_amplitude_after, '.4g')} (reduction "
                  f"{_number(100 * c.peak_amplitude_reduction, '.1f')} %)")
    for note in c.assumptions:
        console.print(f"  note: {note}")


def _render(study, out: Path | None) -> None:
    """The study as tables: each state's records and their summary, then the comparison."""
    _print_results("", list(study.before), study.summary_before)
    if study.after:
        _print_results("after: ", list(study.after), study.summary_after)
        _print_comparison(study.comparison)
    if out is not None:
        console.print(f"figures (fit, envelope, spectrum, stabilisation diagram with its poles as CSV) and "
                      f"damping.json written to {out}/")


def _synthetic_records(synthetic: str, files: list[str], seed: int, save: Path | None, quiet: bool):
    """(before, after) of the paper's emulated test (``--synthetic before,after``), written to ``--save``."""
    from ..identify import synthetic as synth
    from ..identify.writers import write_record

    states = [s.strip() for s in synthetic.split(",")]
    if any(s not in ("before", "after") for s in states) or not states or len(states) > 2:
        raise InputError(f"--synthetic {synthetic!r}: use before, after or before,after")
    if files:
        raise InputError("--synthetic replaces FILE...; give one or the other")
    generated = [synth.paper_record(s, seed=seed + k) for k, s in enumerate(states)]
    if save is not None:
        for k, record in enumerate(generated):
            target = save if k == 0 else save.with_name(f"{save.stem}-after{save.suffix}")
            write_record(record, target)
            if not quiet:
                console.print(f"wrote {target}")
    return generated[:1], generated[1:]


def _file_records(before_files, after_files, channel, fs, quantity):
    """(before, after) records read from the FILEs: paths, or names of shipped records (an existing path wins)."""
    from ..data import record_path
    from ..identify import read_record

    if not before_files:
        raise InputError("give at least one FILE (or --synthetic before)")

    def read(files):
        return [read_record(record_path(f), channel=channel, fs=fs, quantity=quantity) for f in files]

    return read(before_files), read(after_files)


def damping(
    files: Annotated[list[str] | None, typer.Argument(metavar="FILE... [--after FILE...]",
                                                      help="records (then --after and the treated ones)")] = None,
    channel: Annotated[str | None, typer.Option(help="response channel (name or column index)")] = None,
    method: Annotated[str, typer.Option(help="auto|nls|pencil|logdec|logdec-paper|logdec-regression|"
                                             "hilbert|half-power")] = "auto",
    band: Annotated[str | None, typer.Option(help="frequency band LO:HI in Hz")] = None,
    modes: Annotated[str | None, typer.Option(help="number of modes (default: automatic, BIC)")] = None,
    start: Annotated[str | None, typer.Option(
        "--start", metavar="TIME", help="onset of the free decay (the release or impact), from each record's first "
        "sample, e.g. '0.1 s' (default: found from the force or the response)")] = None,
    detrend: Annotated[str, typer.Option(
        help="auto|constant|linear|none: offset (constant), offset and a sensor's drift (linear), or the offset "
             "and the drift when the record drifts (auto)")] = "auto",
    fs: Annotated[str | None, typer.Option(help="sampling rate when the file has no time column")] = None,
    quantity: Annotated[str | None, typer.Option(help="acceleration|velocity|displacement")] = None,
    interval: Annotated[str, typer.Option(help="before/after interval: welch|bootstrap")] = "welch",
    synthetic: Annotated[str | None, typer.Option(
        help="analyse the paper's emulated test instead of files: before|after (or both: before,after)")] = None,
    seed: Annotated[int, typer.Option(help="seed of --synthetic records")] = 0,
    save: Annotated[Path | None, typer.Option(help="write the --synthetic record(s) to this file "
                                                   "(.npy/.csv/.uff/.wav; -after added for the second)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="machine-readable output (SI units)")] = False,
    out: Annotated[Path | None, typer.Option(help="folder for figures and damping.json")] = None,
) -> None:
    """``flexdyn damping``: parse the options, :func:`flexdyn.identify.damping_study`, render the study."""
    check_target(out, "--out")  # before the work, not after
    before_files, after_files = _split_after(list(files or []))
    band_hz = _parse_band(band)
    with stage_clock(as_json) as clock:
        try:
            clock("read records" if synthetic is None else "synthetic records")
            from ..identify import damping_study  # scipy: part of the first stage, not before it

            if synthetic is not None:
                before, after = _synthetic_records(synthetic, before_files + after_files, seed, save, quiet=as_json)
            else:
                before, after = _file_records(before_files, after_files, channel, fs, quantity)
            study = damping_study(before, after, method=method, band=band_hz, modes=_parse_modes(modes),
                                  start=_parse_start(start), detrend=detrend, interval=interval, progress=clock)
        except InputError as error:
            raise _with_flags(error) from None
        if out is not None:
            _write_out(out, study, clock)
    if as_json:
        print_json(study.to_dict())
        return
    _render(study, out)


def _write_out(out: Path, study, progress) -> None:
    """The study's figures and ``damping.json`` into the folder ``--out`` (all or nothing), a stage each."""
    import matplotlib

    matplotlib.use("Agg")  # files only: the identification's plots leave the backend to their caller

    from ..outputs import output_folder

    with output_folder(out, "--out") as staging:
        study.write_figures(staging, progress=progress)
        progress("files")
        write_json(staging / "damping.json", study.to_dict())


def register(app: typer.Typer) -> None:
    """Add ``flexdyn damping`` to ``app``."""
    app.command(help=_HELP, context_settings={"ignore_unknown_options": True, "allow_extra_args": False})(damping)
