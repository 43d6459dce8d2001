"""Read free-decay records from CSV, NPY, UFF type 58 (ASCII and binary, via pyuff) and WAV files.

Every reader returns a :class:`~.record.Record` after the same checks: uniform sampling, finite samples, no
clipping, enough samples. A file that breaks one raises :class:`flexdyn.errors.InputError` naming the file, the
value and the rule (the command line exits with status 2): never a silently wrong answer.

Channel roles. A time column is recognised by its name (``t``, ``time``), its unit (a time) or, for unnamed
arrays, by being strictly increasing. A force channel by its name (``force``, ``hammer``, ``F``), its unit (N),
its UFF data type (13, excitation force) or, unnamed, by being an impulse (99 % of its energy in 2 % of the
record). The response is ``channel`` when given, else the last remaining column; the reader's choices are
stated in ``Record.assumptions``.

Examples
--------
>>> import numpy as np, pathlib, tempfile
>>> path = pathlib.Path(tempfile.mkdtemp()) / "decay.csv"
>>> t = np.arange(2000) / 1000.0
>>> rows = "\\n".join(f"{a:.6f},{b:.9f}" for a, b in zip(t, np.exp(-2 * t) * np.cos(2 * np.pi * 40 * t)))
>>> _ = path.write_text("time [s],acc [m/s^2]\\n" + rows)
>>> record = read_record(path)
>>> record.quantity, record.unit, record.fs
('acceleration', 'm/s^2', 1000.0)
"""

from __future__ import annotations

import csv
import io
import os
import re
import struct
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..units import registry, to_si
from .record import QUANTITIES, Record

__all__ = [
    "FS_RANGE",
    "check_record",
    "check_sample_interval",
    "detect_clipping",
    "numeric_samples",
    "read_record",
    "record_from_array",
    "sampling_rate",
]

MIN_SAMPLES = 64
#: sampling rates (Hz) accepted; results are the same to 1e-9 at both ends as at 2 kHz (tests/test_records_hostile)
FS_RANGE = (1e-6, 1e15)

_TIME_NAMES = {"t", "time", "zeit", "time_s", "seconds"}
_FORCE_NAMES = ("force", "hammer", "excitation", "load")
_QUANTITY_WORDS = {
    "acceleration": ("acc", "accel", "acceleration", "a"),
    "velocity": ("vel", "velocity", "v", "speed", "vibrometer"),
    "displacement": ("disp", "displacement", "x", "y", "position", "d"),
}
_UFF_QUANTITY = {8: "displacement", 11: "velocity", 12: "acceleration"}
_UFF_FORCE = {9, 13}


# ---------------------------------------------------------------------------------------------- checks
def detect_clipping(x: np.ndarray, full_scale: float | None = None) -> str | None:
    """Describe clipping if the samples show it, else ``None``.

    A clipped trace sits for several samples at its extreme and is entered steeply, unlike a natural peak, whose
    neighbours differ from it by little (even after quantization). Criterion: a run of >= 3 samples at the
    global maximum (or minimum) with the samples just outside the run more than 2 % of the extreme below it;
    or, with ``full_scale`` (integer WAV), >= 2 consecutive samples at full scale.

    Parameters
    ----------
    x : array_like
        Samples.
    full_scale : float, optional
        The converter's full scale, in the unit of ``x`` (integer WAV: the largest integer).

    Returns
    -------
    str or None
        Where the trace is flat and how it was entered, or ``None`` when it is not clipped.

    Examples
    --------
    >>> detect_clipping([0.0, 0.5, 1.0, 1.0, 1.0, 0.5, -0.2]), detect_clipping([0.0, 0.9, 1.0, 0.9])
    ('3 consecutive samples flat at 1 from sample 2, entered with a step of 0.5', None)
    """
    x = np.asarray(x, dtype=float)
    for sign in (1.0, -1.0):
        y = sign * x
        extreme = float(np.max(y))
        if extreme <= 0:
            continue
        at = y == extreme
        if full_scale is not None and extreme >= full_scale and np.any(at[1:] & at[:-1]):
            return f"{int(at.sum())} samples at the converter's full scale {sign * full_scale:g}"
        edges = np.diff(np.concatenate([[0], at.astype(np.int8), [0]]))
        starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]
        for start, end in zip(starts, ends, strict=True):
            if end - start < 3:
                continue
            before = y[start - 1] if start > 0 else -np.inf
            after = y[end] if end < y.size else -np.inf
            if max(before, after) < extreme - 0.02 * abs(extreme):
                return (
                    f"{end - start} consecutive samples flat at {sign * extreme:.6g} from sample {start}, "
                    f"entered with a step of {extreme - max(before, after):.3g}"
                )
    return None


def check_sample_interval(dt: float, name: str) -> float:
    """Raise :class:`InputError` unless ``1/dt`` is a sampling rate within :data:`FS_RANGE`; return ``dt``.

    Outside that range (a sample every 12 days, or a femtosecond apart) a rate is a unit mistake rather than a
    measurement of a mechanism, and the fit's tolerances are no longer small against the record's time scale.

    Parameters
    ----------
    dt : float
        Sample interval, s.
    name : str
        Names the record in messages.

    Returns
    -------
    float
        ``dt``.
    """
    if not (np.isfinite(dt) and dt > 0):
        raise InputError(f"{name}: sample interval dt = {float(dt):g} s, must be > 0")
    lo, hi = FS_RANGE
    if not lo <= 1.0 / dt <= hi:
        raise InputError(f"{name}: sampling rate {1.0 / dt:.6g} Hz (dt = {dt:.6g} s) is outside {lo:g} .. {hi:g} "
                         f"Hz, where identification is verified; check the time unit or the sampling rate fs (--fs)")
    return dt


def check_record(record: Record) -> Record:
    """Raise :class:`InputError` for NaN/inf, too few samples, clipping or a bad sample interval.

    Parameters
    ----------
    record : Record
        The record.

    Returns
    -------
    Record
        ``record``, unchanged.
    """
    name = record.name
    x = record.signal
    if x.ndim != 1:
        raise InputError(f"{name}: the signal must be one-dimensional, got shape {x.shape}")
    bad = ~np.isfinite(x)
    if bad.any():
        first = int(np.argmax(bad))
        raise InputError(
            f"{name}: {int(bad.sum())} samples are NaN or infinite (first at sample {first}, "
            f"t = {record.t0 + first * record.dt:.6g} s); samples must be finite"
        )
    if x.size < MIN_SAMPLES:
        raise InputError(f"{name}: record too short: {x.size} samples, need at least {MIN_SAMPLES}")
    check_sample_interval(record.dt, name)
    if record.quantity not in QUANTITIES:
        raise InputError(f"{name}: quantity {record.quantity!r}, must be one of {', '.join(QUANTITIES)}")
    if np.all(x == x[0]):
        # a flat record is not an overload (nothing entered the flat run): a disconnected or dead sensor
        raise InputError(f"{name}: the signal is constant (all {x.size} samples = {x[0]:.6g}); no decay to analyse")
    clipping = detect_clipping(x)
    if clipping:
        raise InputError(f"{name}: the signal is clipped (overload): {clipping}; re-measure with more range")
    if record.force is not None and not np.all(np.isfinite(record.force)):
        raise InputError(f"{name}: the force channel holds NaN or infinite samples")
    return record


def _rounded_uniform(time: np.ndarray, dt: float) -> bool:
    """True when ``time`` is a uniform grid printed with a fixed number of decimals (e.g. 25.6 kHz to 1 us).

    The printed resolution ``q`` is the largest power of ten all times are multiples of; such a column is
    uniform when every time lies within ``q/2`` (plus 0.1 % of a step) of the straight line through it, and
    ``q`` is at most 5 % of a step (coarser print rounding would hide real jitter).
    """
    k = np.arange(time.size)
    for decimals in range(13):
        q = 10.0 ** -decimals
        if q > 0.05 * dt:
            continue
        if np.all(np.abs(time / q - np.round(time / q)) < 1e-3):
            t0 = float(np.mean(time - k * dt))
            return bool(np.max(np.abs(time - (t0 + k * dt))) <= 0.5 * q + 1e-3 * dt)
    return False


def _check_time(time: np.ndarray, source: str) -> float:
    if not np.all(np.isfinite(time)):
        raise InputError(f"{source}: the time column holds NaN or infinite values")
    step = np.diff(time)
    if step.size == 0:
        raise InputError(f"{source}: record too short: 1 sample, need at least {MIN_SAMPLES}")
    if np.any(step <= 0):
        k = int(np.argmax(step <= 0))
        raise InputError(f"{source}: time is not increasing at sample {k + 1} (t = {float(time[k + 1]):.7g} s after "
                         f"{float(time[k]):.7g} s); time must increase strictly")
    dt = float((time[-1] - time[0]) / (time.size - 1))
    worst = int(np.argmax(np.abs(step - dt)))
    # 0.1 % of a step: far above float rounding of stored times, far below a genuine jitter or gap
    if abs(step[worst] - dt) > 1e-3 * dt and not _rounded_uniform(time, dt):
        raise InputError(
            f"{source}: non-uniform sampling: step {step[worst]:.6g} s at sample {worst + 1}, mean step "
            f"{dt:.6g} s (tolerance 0.1 %); resample to a uniform grid first"
        )
    return dt


def sampling_rate(value, where: str) -> float:
    """A sampling rate in Hz from ``value`` (``25600``, ``"25600"``, ``"25.6 kHz"``), checked finite and > 0.

    Parameters
    ----------
    value : float or str
        A number (Hz) or a number with a frequency unit.
    where : str
        Names the value for messages (``"fs"``, ``"r.csv: sampling rate in the header"``).

    Returns
    -------
    float
        The rate, Hz.

    Examples
    --------
    >>> sampling_rate("25.6 kHz", "fs"), sampling_rate(1000, "fs")
    (25600.0, 1000.0)
    """
    text = str(value).strip()
    try:
        rate = float(text)  # a bare number is Hz (float() also reads nan and inf: refused below)
    except ValueError:
        rate = float(to_si(text, "Hz", name=where))
    if not (np.isfinite(rate) and rate > 0 and np.isfinite(1.0 / rate)):
        raise InputError(f"{where} = {text}: a sampling rate must be a finite number > 0 Hz")
    return rate


# ---------------------------------------------------------------------------------------------- roles
def _quantity_from_unit(unit: str) -> str | None:
    if not unit:
        return None
    text = unit.strip().replace("^", "**")
    if text.lower() in {"g", "g0", "gn"}:
        return "acceleration"
    try:
        dims = registry().Quantity(1.0, text).dimensionality
    except Exception:
        return None
    mapping = {
        "[length] / [time] ** 2": "acceleration",
        "[length] / [time]": "velocity",
        "[length]": "displacement",
        "[length] * [mass] / [time] ** 2": "force",
        "[time]": "time",
    }
    return mapping.get(str(dims))


def _quantity_from_name(name: str) -> str | None:
    word = re.split(r"[\s_\-\[\(]+", name.strip().lower())[0] if name.strip() else ""
    for quantity, words in _QUANTITY_WORDS.items():
        if word in words:
            return quantity
    return None


def _is_force_name(name: str) -> bool:
    low = name.strip().lower()
    return any(low.startswith(w) for w in _FORCE_NAMES) or low in {"f", "f_n"}


def _looks_like_impulse(x: np.ndarray) -> bool:
    if not np.all(np.isfinite(x)):
        return False  # check_record refuses the samples; no role to guess
    energy = np.sort((x - np.median(x)) ** 2)[::-1]
    total = energy.sum()
    if total == 0:
        return False
    count = max(1, int(0.02 * x.size))
    return bool(energy[:count].sum() > 0.99 * total)


def _is_time_column(x: np.ndarray) -> bool:
    if x.size <= 2 or not np.all(np.isfinite(x)):
        return False
    step = np.diff(x)
    return bool(np.all(step > 0) and abs(x[0]) < 10 * np.mean(step) + 1e3)


@dataclass(frozen=True)
class _Columns:
    """The channels of one file: where they come from, their names, units and samples."""

    source: str
    names: list[str]
    units: list[str]
    columns: list[np.ndarray]

    @property
    def count(self) -> int:
        return len(self.columns)


def _assemble(
    source: str,
    names: list[str],
    units: list[str],
    columns: list[np.ndarray],
    dt: float | None,
    channel: str | int | None,
    quantity: str | None,
    roles: dict[int, str] | None = None,
    time_known: np.ndarray | None = None,
    force_unit_hint: str = "",
) -> Record:
    """Pick time, force and response among the columns and build a checked Record."""
    cols = _Columns(source, names, units, columns)
    roles = _named_roles(cols, dict(roles or {}))
    assumptions = []
    dt, t0 = _time_axis(cols, dt, roles, time_known, assumptions)
    if channel is not None:
        response = _chosen_channel(cols, channel, roles)
    else:
        response = _last_response(cols, roles, assumptions)
    force_index = [i for i in range(cols.count) if roles.get(i) == "force" and i != response]
    force = np.asarray(columns[force_index[0]], dtype=float) if force_index else None
    force_unit = (units[force_index[0]] if force_index else "") or force_unit_hint
    if quantity is None:
        quantity = _response_quantity(cols, response, assumptions)
    record = Record(
        signal=np.asarray(columns[response], dtype=float),
        dt=float(dt),
        quantity=quantity,
        unit=units[response],
        source=source,
        channel=names[response] or str(response),
        force=force,
        force_unit=force_unit,
        t0=t0,
        assumptions=tuple(assumptions),
    )
    return check_record(record)


def _named_roles(cols: _Columns, roles: dict[int, str]) -> dict[int, str]:
    """``roles`` with time and force columns told by their unit or name added (given roles stay)."""
    for i in range(cols.count):
        if i in roles:
            continue
        role = _quantity_from_unit(cols.units[i])
        if cols.names[i].strip().lower() in _TIME_NAMES or role == "time":
            roles[i] = "time"
        elif role == "force" or _is_force_name(cols.names[i]):
            roles[i] = "force"
    return roles


def _time_axis(cols: _Columns, dt, roles, time_known, assumptions) -> tuple[float, float]:
    """(dt, t0) in s: from the time column (given, by role, or a strictly increasing first column, which ``roles``
    then marks), checked against ``dt`` when both are known; or ``dt`` and 0."""
    source, names, units, columns = cols.source, cols.names, cols.units, cols.columns
    time_index = [i for i, r in roles.items() if r == "time"]
    time, unitless = time_known, None  # unitless: the name of a time column read without a unit
    if time is None and time_index:
        k = time_index[0]
        scale = 1.0
        if units[k]:
            try:
                scale = to_si(f"1 {units[k]}", "s")
            except InputError:
                raise InputError(f"{source}: time column '{names[k]}' has unit '{units[k]}', which is not a time "
                                 f"(use s, ms, ...)") from None
        time = columns[k] * scale
        unitless = None if units[k] else names[k]
    if time is None and dt is None and cols.count > 1 and _is_time_column(columns[0]):
        roles[0] = "time"
        time = columns[0]
        unitless = names[0]
        assumptions.append(f"column '{names[0]}' taken as time (strictly increasing)")
    if time is not None:
        file_dt = _check_time(np.asarray(time, dtype=float), source)
        if time_known is None and unitless is not None:  # a column in ms read as s is a sampling rate 1000 x low
            assumptions.append(f"time column '{unitless}' has no unit: read as seconds, a sampling rate of "
                               f"{1 / file_dt:.6g} Hz (for milliseconds write '{unitless} [ms]' in its header)")
        if dt is not None and abs(file_dt - dt) > 1e-6 * dt:
            raise InputError(
                f"{source}: fs={1 / dt:g} Hz disagrees with the file's time column ({1 / file_dt:.6g} Hz) "
                f"(on the command line: --fs {1 / dt:g})", parameter="fs"
            )
        return file_dt, float(time[0])
    if dt is None:
        raise InputError(f"{source}: no time column and no sampling rate: give fs=25600 (Hz, or '25.6 kHz'), or in a "
                         "text file a comment line '# fs = 25.6 kHz' (on the command line: give --fs 25600)",
                         parameter="fs")
    return dt, 0.0


def _chosen_channel(cols: _Columns, channel, roles) -> int:
    """The index of the response channel asked for by name or index (not the time column)."""
    key, count = str(channel), cols.count
    matches = [i for i in range(count) if cols.names[i] == key]
    if not matches and key.lstrip("-").isdigit() and -count <= int(key) < count:
        matches = [int(key) % count]
    if not matches:
        listing = ", ".join(f"{i}:'{n}'" for i, n in enumerate(cols.names))
        raise InputError(f"{cols.source}: no channel {key!r}; channels are {listing}", parameter="channel")
    response = matches[0]
    if roles.get(response) == "time":
        raise InputError(f"{cols.source}: channel {key!r} is the time column", parameter="channel")
    return response


def _last_response(cols: _Columns, roles, assumptions) -> int:
    """The index of the last column that is neither time nor force; among unnamed columns (NPY) an impulse-like
    one before it is the hammer force, which ``roles`` then marks."""
    names = cols.names
    candidates = [i for i in range(cols.count) if roles.get(i) not in ("time", "force")]
    unnamed = [i for i in candidates if not names[i] or names[i].isdigit()]
    # Unnamed arrays (NPY): an impulse-like column among several is the hammer force.
    if len(candidates) > 1 and len(unnamed) == len(candidates):
        for i in candidates[:-1]:
            if _looks_like_impulse(cols.columns[i]):
                roles[i] = "force"
                assumptions.append(f"channel {names[i]} taken as force (an impulse: 99 % energy in 2 %)")
        candidates = [i for i in candidates if roles.get(i) != "force"]
    if not candidates:
        raise InputError(f"{cols.source}: no response channel (only time/force columns)")
    response = candidates[-1]
    if len(candidates) > 1:
        others = ", ".join(f"'{names[i]}'" for i in candidates[:-1])
        assumptions.append(f"response channel '{names[response]}' (last column); others: {others}")
    return response


def _response_quantity(cols: _Columns, response, assumptions) -> str:
    """What the response measures, by its unit or name; acceleration (stated) when neither says."""
    names = cols.names
    quantity = _quantity_from_unit(cols.units[response]) or _quantity_from_name(names[response])
    if quantity in (None, "time", "force"):
        if quantity in ("time", "force"):
            raise InputError(f"{cols.source}: channel '{names[response]}' is a {quantity}, not a response")
        quantity = "acceleration"
        assumptions.append("quantity not stated in the file: taken as acceleration (override with quantity=, "
                           "on the command line --quantity)")
    return quantity


# ---------------------------------------------------------------------------------------------- formats
_HEADER_UNIT = re.compile(r"^\s*(.*?)\s*[\[\(]\s*(.*?)\s*[\]\)]\s*$")
_FS_COMMENT = re.compile(r"(?:fs|sampling[ _]?rate|sample[ _]?rate)\s*[:=]\s*([^\s,;]+(?:\s*[a-zA-Z]+)?)", re.I)


def _split_cells(line: str, delimiter: str) -> list[str]:
    parts = line.split() if delimiter == " " else next(csv.reader([line], delimiter=delimiter), [])
    return [p.strip() for p in parts]


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _bad_row(lines: list[str], numbers: list[int], delimiter: str) -> str:
    """Where the data rows stop being a table of numbers: the file's line number, the cell and why."""
    width = None
    for line, number in zip(lines, numbers, strict=True):
        cells = _split_cells(line, delimiter)
        for k, cell in enumerate(cells):
            if not _is_number(cell):
                return f"line {number}, cell {k + 1}: {cell[:40]!r} is not a number"
        if width is not None and len(cells) != width:
            return f"line {number} has {len(cells)} cells, the rows above {width}"
        width = len(cells)
    return "the rows are not a table of numbers"


def _parse_numbers(lines: list[str], numbers: list[int], delimiter: str, source: str) -> np.ndarray:
    """The data rows as a 2-D table of floats; quoted cells (``"0.25"``, spreadsheet exports) are unquoted."""
    try:
        return np.loadtxt(io.StringIO("\n".join(lines)), delimiter=None if delimiter == " " else delimiter, ndmin=2)
    except ValueError:
        pass
    rows = [_split_cells(line, delimiter) for line in lines]
    if len({len(row) for row in rows}) == 1 and all(_is_number(cell) for row in rows for cell in row):
        return np.array([[float(cell) for cell in row] for row in rows], dtype=float)
    hint = ""
    if delimiter != "," and any(re.search(r"\d,\d", line) for line in lines[:20]):
        hint = "; numbers must use a decimal point, not a decimal comma"
    raise InputError(f"{source}: cannot read the numbers: {_bad_row(lines, numbers, delimiter)}{hint}")


def _csv_lines(path: Path, source: str) -> tuple[list[str], list[str], list[int]]:
    """(comment lines, other non-empty lines, their line numbers in the file) of a text record."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(f"{source}: not a text file (CSV must be UTF-8 or ASCII)") from None
    if "\x00" in text:
        raise InputError(f"{source}: not a text file (it holds NUL bytes; CSV must be UTF-8 or ASCII text)")
    lines = text.splitlines()
    comments = [ln for ln in lines if ln.lstrip().startswith("#")]
    numbers = [i + 1 for i, ln in enumerate(lines) if ln.strip() and not ln.lstrip().startswith("#")]
    return comments, [lines[i - 1] for i in numbers], numbers


def _csv_header(first: list[str]) -> tuple[list[str], list[str]]:
    """Channel names and units of a header row (``acc [m/s^2]``, ``time (s)``)."""
    if len(first) > 1 and not first[-1]:
        first = first[:-1]  # a trailing delimiter on the header line names no column
    names, units = [], []
    for token in first:
        match = _HEADER_UNIT.match(token)
        name, unit = (match.group(1), match.group(2)) if match else (token, "")
        names.append(name)
        units.append(unit)
    return names, units


def _read_csv(path: Path, fs, channel, quantity) -> Record:
    source = path.name
    comments, body, numbers = _csv_lines(path, source)
    if not body:
        raise InputError(f"{source}: no data rows")
    if fs is None:
        for comment in comments:
            match = _FS_COMMENT.search(comment)
            if match:
                fs = sampling_rate(match.group(1), f"{source}: sampling rate in the header")
                break
    try:
        delimiter = csv.Sniffer().sniff("\n".join(body[:20]), delimiters=",;\t ").delimiter
    except csv.Error:
        delimiter = ","
    header_line = body[0].strip()
    first = _split_cells(body[0], delimiter)
    header = not all(_is_number(tok) for tok in first if tok)
    if header:
        names, units = _csv_header(first)
        body, numbers = body[1:], numbers[1:]
        if not body:
            raise InputError(f"{source}: no data rows (only the header {header_line!r})")
    if delimiter != " " and all(line.rstrip().endswith(delimiter) for line in body):
        # spreadsheet and DAQ exports end every row with the delimiter: an empty last column, not data
        body = [line.rstrip()[:-1] for line in body]
    table = _parse_numbers(body, numbers, delimiter, source)
    if not header:
        names = [str(i) for i in range(table.shape[1])]
        units = [""] * table.shape[1]
    if len(names) != table.shape[1]:
        raise InputError(f"{source}: header has {len(names)} columns, the data {table.shape[1]}")
    dt = None if fs is None else 1.0 / fs
    return _assemble(source, names, units, [table[:, i] for i in range(table.shape[1])], dt, channel, quantity)


def _library_reason(error: Exception, with_type: bool = False) -> str:
    """A reading library's complaint as one short line: its first line (the rest of some messages is advice to
    programmers), at most 160 characters; the exception's name when it says nothing."""
    lines = str(error).strip().splitlines()
    text = " ".join(lines[0].split()) if lines else ""
    text = text if len(text) <= 160 else text[:157] + "..."
    if not text:
        return type(error).__name__
    return f"{type(error).__name__}: {text}" if with_type else text


def _kind_problem(dtype: np.dtype) -> str | None:
    """Why samples of ``dtype`` are not numbers, or ``None`` when they are (integer or float; complex later)."""
    if dtype.kind in "iufc":
        return None
    words = {
        "U": "text", "S": "byte strings", "O": "Python objects", "b": "booleans", "M": "dates", "m": "durations",
        "V": "raw bytes",
    }
    return f"{words.get(dtype.kind, 'non-numbers')} (dtype {dtype.str.lstrip('<>|=')})"


def numeric_samples(values, source: str) -> np.ndarray:
    """``values`` as a float array, or :class:`InputError` naming ``source`` when they are not real numbers.

    Integer and float samples are converted; complex ones only when every imaginary part is exactly zero (a
    free decay is real: a complex array is an FRF or an analytic signal, and dropping its imaginary part would
    be a silent wrong answer). Text (even numeric text), booleans, dates and objects are refused.

    Parameters
    ----------
    values : array_like
        The samples.
    source : str
        Names them in messages.

    Returns
    -------
    ndarray
        The samples as floats.
    """
    array = np.asarray(values)
    problem = _kind_problem(array.dtype)
    if problem is not None:
        raise InputError(f"{source}: the samples are {problem}, not numbers; a record must hold integer or "
                         f"floating-point samples")
    if array.dtype.kind == "c":
        imaginary = np.abs(array.imag)
        if np.any(imaginary != 0):
            k = int(np.argmax(imaginary))
            raise InputError(
                f"{source}: complex samples with a non-zero imaginary part (largest {float(imaginary.flat[k]):.6g} "
                f"at sample {k}); a free decay is real: save its real time series (a spectrum or FRF is not a decay)"
            )
        array = array.real
    with np.errstate(invalid="ignore"):  # a signalling NaN warns when cast; check_record reports every NaN
        return np.asarray(array, dtype=float)


def _npy_columns(array: np.ndarray, source: str) -> tuple[list[str], list[np.ndarray]]:
    """Channel names and sample columns of an NPY array: structured (one field per channel) or plain."""
    if array.dtype.names:
        names = list(array.dtype.names)
        columns = []
        for name in names:
            field = array.dtype.fields[name][0]
            if field.shape:
                raise InputError(f"{source}: field '{name}' holds an array of shape {field.shape} per sample; each "
                                 f"field of a structured array must be one number per sample")
            columns.append(numeric_samples(array[name], f"{source}: field '{name}'").ravel())
        return names, columns
    if array.ndim == 0:
        raise InputError(f"{source}: a 0-d array (a single number), not a record; save the samples as a 1-D or "
                         f"2-D array")
    if array.size == 0:
        raise InputError(f"{source}: the array is empty (shape {tuple(array.shape)}); no samples to analyse")
    if array.ndim > 2:
        raise InputError(f"{source}: array of shape {tuple(array.shape)}, expected 1-D or 2-D (channels x samples)")
    array = numeric_samples(array, source)
    if array.ndim == 1:
        array = array[None, :]
    if array.shape[0] > array.shape[1]:
        array = array.T  # channels along the short axis
    return [str(i) for i in range(array.shape[0])], list(array)


def _read_npy(path: Path, fs, channel, quantity) -> Record:
    source = path.name
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a garbled header makes numpy's parser warn before it fails
            array = np.load(path, allow_pickle=False)
    except MemoryError:
        raise InputError(f"{source}: the array its header declares does not fit in memory") from None
    except Exception as error:  # a garbled header makes numpy raise ValueError, EOFError, TokenError, SyntaxError...
        reason = "the file is empty" if isinstance(error, EOFError) and not str(error) else _library_reason(error)
        raise InputError(f"{source}: not a NumPy array file ({reason})") from None
    if not isinstance(array, np.ndarray):  # np.load opens a zip (.npz) archive whatever the suffix
        array.close()
        raise InputError(f"{source}: not a NumPy array file (it is a .npz archive of several arrays); save one "
                         f"array with numpy.save")
    names, columns = _npy_columns(array, source)
    dt = None if fs is None else 1.0 / fs
    return _assemble(source, names, [""] * len(names), columns, dt, channel, quantity)


def record_from_array(values, dt=None, force=None, quantity: str | None = None, channel=None,
                      source: str = "<array>") -> Record:
    """A checked :class:`Record` from samples in memory, with the channel roles a file of them would get.

    A 1-D array is the response (``force``, optional, the force channel on the same time base). A 2-D array (or
    a structured one) is read exactly as the same array saved as NPY is by :func:`read_record`: channels along
    the short axis, a strictly increasing first channel is time (then ``dt`` may be omitted), an impulse-like
    channel is the force, the response is ``channel`` or the last other one. So ``identify(np.load(path), dt)``
    and ``identify(read_record(path))`` run the same preprocessing and give the same answer.

    Parameters
    ----------
    values : array_like
        1-D response samples, or 2-D (or structured) channels.
    dt : float, optional
        Sample interval, s (required without a time channel).
    force : array_like, optional
        Force samples beside a 1-D response, N.
    quantity : str, optional
        What the response measures: ``acceleration``, ``velocity`` or ``displacement``.
    channel : str or int, optional
        The response channel of a 2-D array.
    source : str
        Names the samples in messages and in the record.

    Returns
    -------
    Record
        The checked record.

    Examples
    --------
    >>> import numpy as np
    >>> record = record_from_array(np.exp(-np.arange(200) / 50) * np.cos(np.arange(200)), dt=1e-3)
    >>> record.fs, record.quantity, record.name
    (1000.0, 'acceleration', '<array>[0]')
    """
    array = np.asarray(values)
    if quantity is not None and quantity not in QUANTITIES:
        raise InputError(f"{source}: quantity={quantity!r}: must be one of {', '.join(QUANTITIES)}",
                         parameter="quantity")
    if array.ndim == 2 or array.dtype.names:
        if force is not None:
            raise InputError(f"{source}: give force= with a 1-D response only; a 2-D array holds its own channels",
                             parameter="force")
        names, columns = _npy_columns(array, source)
        return _assemble(source, names, [""] * len(names), columns, dt, channel, quantity)
    signal = numeric_samples(array, f"{source}: the samples")
    if dt is None:
        raise InputError(f"{source}: raw samples need dt (the sample interval in s)", parameter="dt")
    if force is not None:
        force = numeric_samples(force, f"{source}: the force samples")
        if force.shape != signal.shape:
            raise InputError(f"{source}: force has shape {force.shape}, the response {signal.shape}; the force "
                             f"channel must be sampled on the same time base")
    return check_record(Record(signal=signal, dt=float(dt), quantity=quantity or "acceleration", source=source,
                               force=force, channel="0" if force is None else "response"))


def _uff_sets(path: Path, source: str) -> list[dict]:
    """The type-58 data sets of a UFF file; any failure of pyuff (bare Exceptions, key errors) as InputError."""
    import pyuff

    try:
        uff = pyuff.UFF(str(path))
        types = [int(t) for t in uff.get_set_types()]
    except Exception as error:  # pyuff raises bare Exceptions (and worse) for malformed files
        raise InputError(f"{source}: not a readable UFF file ({_library_reason(error)})") from None
    if not types:
        raise InputError(f"{source}: not a readable UFF file: no data set found (a universal file holds blocks "
                         f"between lines '    -1'; is the file cut short or of another format?)")
    indices = [i for i, t in enumerate(types) if t == 58]
    if not indices:
        found = ", ".join(str(t) for t in sorted(set(types)))
        raise InputError(f"{source}: no UFF type 58 (function at nodal DOF) data set; found types {found}")
    try:
        sets = uff.read_sets(indices)
        sets = [sets] if isinstance(sets, dict) else list(sets)
        for dataset in sets:
            dataset["data"], dataset["x"] = np.asarray(dataset["data"]), np.asarray(dataset["x"])
    except Exception as error:  # a set that pyuff cannot parse: truncated, garbled numbers, missing fields
        reason = _library_reason(error, with_type=True)
        raise InputError(f"{source}: not a readable UFF file: a type 58 set cannot be read ({reason})") from None
    return sets


def _uff_channel(dataset: dict, k: int, source: str) -> tuple[str, str, np.ndarray, np.ndarray, int]:
    """(name, unit, samples, times, ordinate data type) of UFF type 58 set ``k``, checked: a real time response."""
    try:
        func_type = int(dataset.get("func_type", 0))
        spec = int(dataset.get("ordinate_spec_data_type", 0))
    except (TypeError, ValueError):
        raise InputError(f"{source}: UFF set {k}: function or data type is not an integer") from None
    label = str(dataset.get("id1", "")).strip()
    if func_type not in (0, 1):
        raise InputError(
            f"{source}: UFF set {k} ('{label}') has function type {func_type}; need a time response (1)"
        )
    name = label if label and label != "NONE" else f"{dataset.get('rsp_node', k)}{dataset.get('rsp_dir', '')}"
    unit = str(dataset.get("ordinate_axis_units_lab", "")).strip()
    samples = numeric_samples(dataset["data"], f"{source}: UFF set {k} ('{name}')").ravel()
    times = numeric_samples(dataset["x"], f"{source}: UFF set {k} ('{name}') abscissa").ravel()
    if samples.size == 0:
        raise InputError(f"{source}: UFF set {k} ('{name}') holds no samples")
    if times.size != samples.size:
        raise InputError(f"{source}: UFF set {k} ('{name}'): {samples.size} samples but {times.size} times")
    return name, "" if unit == "NONE" else unit, samples, times, spec


def _read_uff(path: Path, fs, channel, quantity) -> Record:
    source = path.name
    sets = _uff_sets(path, source)
    names, units, columns, roles, times, specs = [], [], [], {}, [], []
    for k, dataset in enumerate(sets):
        name, unit, samples, time, spec = _uff_channel(dataset, k, source)
        names.append(name)
        units.append(unit)
        columns.append(samples)
        times.append(time)
        specs.append(spec)
        if spec in _UFF_FORCE:
            roles[k] = "force"
    lengths = {c.size for c in columns}
    if len(lengths) != 1:
        raise InputError(f"{source}: the UFF time series have different lengths {sorted(lengths)}")
    for k, time in enumerate(times[1:], start=1):
        if not np.allclose(time, times[0], rtol=0, atol=1e-6 * abs(float(times[0][-1] - times[0][0])) + 1e-300):
            raise InputError(f"{source}: UFF sets 0 ('{names[0]}') and {k} ('{names[k]}') have different time "
                             f"axes; the channels of one record must share their samples' times")
    dt = None if fs is None else 1.0 / fs
    record = _assemble(source, names, units, columns, dt, channel, quantity, roles=roles, time_known=times[0])
    if quantity is None and not record.unit:
        spec = specs[names.index(record.channel)] if record.channel in names else 0
        if spec in _UFF_QUANTITY:
            record = Record(**{**record.__dict__, "quantity": _UFF_QUANTITY[spec],
                               "assumptions": tuple(a for a in record.assumptions if "quantity" not in a)})
    return record


def _wav_layout(path: Path, source: str) -> dict:
    """What a WAV header declares (channels, rate, frames) and how many frames the file really holds.

    Walks the RIFF chunks itself (``RIFF``/``RIFX``; ``RF64`` is left to scipy), so that a file cut short is
    measured against its header rather than read in part.
    """
    unreadable = f"{source}: not a readable WAV file"
    with open(path, "rb") as handle:
        head = handle.read(12)
        if len(head) < 12 or head[8:12] != b"WAVE" or head[:4] not in (b"RIFF", b"RIFX", b"RF64"):
            raise InputError(f"{unreadable} (no RIFF/WAVE header: {len(head)} bytes, starting {head[:4]!r})")
        if head[:4] == b"RF64":
            return {}
        order = "<" if head[:4] == b"RIFF" else ">"
        layout = {}
        while "frames" not in layout:
            chunk = handle.read(8)
            if len(chunk) < 8:
                raise InputError(f"{unreadable} (the header ends before the data chunk: cut short?)")
            name, size = chunk[:4], struct.unpack(order + "I", chunk[4:])[0]
            if name == b"fmt ":
                fmt = handle.read(size)
                if len(fmt) < 16:
                    raise InputError(f"{unreadable} (its format chunk is cut short)")
                _, channels, rate, _, block_align, _ = struct.unpack(order + "HHIIHH", fmt[:16])
                layout.update(channels=channels, rate=rate, block_align=block_align)
                handle.seek(size % 2, os.SEEK_CUR)
            elif name == b"data":
                if "channels" not in layout:
                    raise InputError(f"{unreadable} (the data chunk comes before the format chunk)")
                start = handle.tell()
                available = handle.seek(0, os.SEEK_END) - start
                width = max(layout["block_align"], 1)
                layout.update(frames=size // width, available=min(size, available) // width)
            else:
                handle.seek(size + size % 2, os.SEEK_CUR)  # chunks are padded to an even size
    return layout


def _check_wav_layout(layout: dict, source: str) -> None:
    if not layout:
        return
    if layout["channels"] == 0:
        raise InputError(f"{source}: the WAV header declares 0 channels; no samples to read")
    sampling_rate(layout["rate"], f"{source}: sampling rate in the WAV header")
    if layout["frames"] == 0:
        raise InputError(f"{source}: the WAV file holds no samples (its data chunk is empty)")
    if layout["available"] < layout["frames"]:
        # refused, not read in part: a cut file is an interrupted recording or copy, and half of it analysed
        # without a word would be a different record from the one the user means
        raise InputError(
            f"{source}: truncated WAV file: {layout['available']} samples per channel present of the "
            f"{layout['frames']} its header declares (an interrupted recording or copy); copy or export it again"
        )


def _read_wav(path: Path, fs, channel, quantity) -> Record:
    from scipy.io import wavfile

    source = path.name
    _check_wav_layout(_wav_layout(path, source), source)
    try:
        with warnings.catch_warnings():
            # scipy's WavFileWarnings (unknown chunks skipped, EOF): the layout check above has judged the file
            warnings.simplefilter("ignore", wavfile.WavFileWarning)
            rate, data = wavfile.read(str(path))
    except Exception as error:  # scipy raises ValueError, struct.error, ZeroDivisionError... for broken headers
        raise InputError(f"{source}: not a readable WAV file ({_library_reason(error)})") from None
    if data.size == 0:
        raise InputError(f"{source}: the WAV file holds no samples")
    rate = sampling_rate(rate, f"{source}: sampling rate in the WAV header")
    full_scale = None
    if np.issubdtype(data.dtype, np.integer):
        info = np.iinfo(data.dtype)
        if data.dtype == np.uint8:
            data = data.astype(float) - 128.0
            full_scale = 127.0
        else:
            full_scale = float(info.max)
        data = data.astype(float)
    data = np.asarray(data, dtype=float)
    if data.ndim == 1:
        data = data[:, None]
    for i in range(data.shape[1]):
        if full_scale is not None:
            clipped = detect_clipping(data[:, i], full_scale=full_scale)
            if clipped:
                raise InputError(f"{source}: channel {i} is clipped (overload): {clipped}")
    if full_scale is not None:
        data = data / full_scale
    if fs is not None and abs(fs - rate) > 1e-9 * rate:
        raise InputError(f"{source}: fs={fs:g} Hz disagrees with the WAV header ({rate:g} Hz) (on the command line: "
                         f"--fs {fs:g})", parameter="fs")
    names = [str(i) for i in range(data.shape[1])]
    record = _assemble(source, names, [""] * len(names), list(data.T), 1.0 / rate, channel, quantity)
    if full_scale is None:
        return record
    note = "WAV: integer samples scaled to fractions of full scale"
    return Record(**{**record.__dict__, "assumptions": (*record.assumptions, note)})


def _given_rate(fs) -> float:
    """The ``fs`` given to :func:`read_record`, in Hz; a refusal names it (and its flag on the command line)."""
    try:
        return sampling_rate(fs, "fs")
    except InputError as error:
        raise InputError(f"{error} (on the command line: --fs {fs})", parameter="fs") from None


_READERS = {".csv": _read_csv, ".txt": _read_csv, ".tsv": _read_csv, ".npy": _read_npy,
            ".uff": _read_uff, ".unv": _read_uff, ".wav": _read_wav}


def read_record(
    path: str | os.PathLike,
    channel: str | int | None = None,
    fs: float | str | None = None,
    quantity: str | None = None,
) -> Record:
    """Read one response channel (and the force channel, if any) from a measurement file.

    Parameters
    ----------
    path : path
        ``.csv``/``.txt``/``.tsv``, ``.npy``, ``.uff``/``.unv`` (type 58, ASCII or binary) or ``.wav``.
    channel : str or int, optional
        Response channel by name or column index; default the last non-time, non-force column.
    fs : float or str, optional
        Sampling rate (``25600`` or ``"25.6 kHz"``) when the file has no time column.
    quantity : str, optional
        ``acceleration``, ``velocity`` or ``displacement`` when the file does not say.

    Returns
    -------
    Record
        The response channel, the force channel when there is one, the time base and what was assumed.

    Examples
    --------
    >>> import flexdyn as fd
    >>> from flexdyn.data import record_path
    >>> record = fd.identify.read_record(record_path("measurements_1"))
    >>> record.fs, record.force is not None
    (25600.0, True)
    """
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{path}: is a directory, not a record file; give the record files in it")
    if not path.exists():
        raise InputError(f"{path}: no such file")
    if not path.is_file():
        raise InputError(f"{path}: not a regular file (a pipe, socket or device); give a record file")
    if quantity is not None and quantity not in QUANTITIES:
        raise InputError(f"quantity={quantity!r}: must be one of {', '.join(QUANTITIES)} (on the command line: "
                         f"--quantity {quantity})", parameter="quantity")
    if fs is not None:
        fs = _given_rate(fs)
    reader = _READERS.get(path.suffix.lower())
    if reader is None:
        raise InputError(f"{path.name}: unknown file type {path.suffix!r}; use {', '.join(sorted(_READERS))}")
    return reader(path, fs, channel, quantity)
