"""Hostile measurement files: every odd record gives a correct result or ONE exit-2 message naming the file and
the rule, through ``flexdyn damping`` and through the API (``read_record`` then ``identify``).

:func:`hostile_records` writes the collection (CSV, NPY, UFF, WAV, and paths that are not files); each case says
what the message must contain, or that the record is valid and what must come out of it. The truth of the valid
ones is a synthetic decay of known frequency and damping.
"""

from __future__ import annotations

import json
import os
import struct
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from flexdyn.cli import main
from flexdyn.errors import InputError
from flexdyn.identify import identify, read_record, synthetic

FS = 2000.0
F, ZETA = 40.0, 0.01


@dataclass(frozen=True)
class Hostile:
    """One odd record: the file, extra CLI options, and the words its message must hold (``None``: valid)."""

    name: str
    path: Path
    options: tuple[str, ...] = ()
    message: tuple[str, ...] | None = ()

    @property
    def valid(self) -> bool:
        return self.message is None

    def api(self):
        """The same through the API: ``identify(read_record(path, ...), ...)``, or ``None`` for a case of the
        command line's own option parsing (``--band LO:HI``, ``--modes two``)."""
        reading, fitting = {}, {}
        for key, value in zip(self.options[::2], self.options[1::2], strict=True):
            if key in ("--fs", "--channel", "--quantity"):
                reading[key[2:]] = value
            elif key == "--method":
                fitting["method"] = value
            elif key == "--modes" and value.lstrip("-").isdigit():
                fitting["modes"] = int(value)
            else:
                return None
        return lambda: identify(read_record(self.path, **reading), **fitting)


def _decay(n=4000, noise=0.01, seed=0):
    t = np.arange(n) / FS
    wn = 2 * np.pi * F
    x = np.exp(-ZETA * wn * t) * np.cos(wn * np.sqrt(1 - ZETA**2) * t)
    return t, x + noise * np.random.default_rng(seed).standard_normal(n)


def _rows(*columns, fmt="{:.9g}"):
    return "\n".join(",".join(fmt.format(v) for v in row) for row in zip(*columns, strict=True)) + "\n"


def _wav(path, samples, rate=int(FS), channels=1, bits=16, fmt_tag=1, block_align=None, declared=None, extra=b""):
    """A WAV file written byte by byte, so that its header can lie (rate 0, 0 channels, a data size too big)."""
    data = np.asarray(samples).tobytes()
    block_align = channels * bits // 8 if block_align is None else block_align
    fmt = struct.pack("<HHIIHH", fmt_tag, channels, rate, rate * max(block_align, 1), block_align, bits)
    size = len(data) if declared is None else declared
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + extra + b"data" + struct.pack("<I", size) + data
    path.write_bytes(b"RIFF" + struct.pack("<I", 4 + len(body) - 4 + (size - len(data))) + body)
    return path


def _add_uff_set(path, data, x, name="acc", spec=12, binary=0, func_type=1, node=1):
    """Append one type 58 set to ``path`` (pyuff's writer, every key it requires given)."""
    import pyuff

    pyuff.UFF(str(path)).write_sets(pyuff.prepare_58(
        binary=binary, func_type=func_type, rsp_node=node, rsp_dir=1, ref_node=1, ref_dir=1, data=data, x=x,
        id1=name, ordinate_spec_data_type=spec, ordinate_axis_units_lab="m/s^2" if spec == 12 else "NONE",
        abscissa_spec_data_type=17, abscissa_axis_units_lab="s", orddenom_spec_data_type=0, z_axis_spec_data_type=0,
    ), "add")
    return path


def _uff(path, func_type=1, data=None):
    t, decay = _decay()
    data = decay if data is None else data
    if path.exists():
        path.unlink()
    return _add_uff_set(path, data, t[: len(data)], func_type=func_type)


def _csv_cases(folder: Path) -> list[Hostile]:
    t, x = _decay()
    header = "time [s],acc [m/s^2]\n"
    cases = []

    def csv(name, text, options=(), message=()):
        path = folder / f"{name}.csv"
        path.write_text(text) if isinstance(text, str) else path.write_bytes(text)
        cases.append(Hostile(name, path, tuple(options), message))

    for label, value in [("zero", "0"), ("negative", "-2000"), ("nan", "nan"), ("inf", "inf"), ("kHz0", "0 kHz")]:
        csv(f"fs_{label}", f"# fs = {value}\nacc\n" + _rows(x), message=("sampling rate", "header", "> 0"))
    csv("fs_text", "# sampling rate: fast\nacc\n" + _rows(x), message=("sampling rate", "header"))
    csv("fs_metres", "# fs = 3 m\nacc\n" + _rows(x), message=("sampling rate", "header"))
    csv("fs_header_khz", "# sampling rate: 2 kHz\nacc [m/s^2]\n" + _rows(x), message=None)
    for value in ("0", "-5", "nan", "inf", "fast", "1e400"):
        csv(f"option_fs_{value}", _rows(x), options=("--fs", value), message=("--fs",))
    csv("one_column_no_fs", _rows(x), message=("--fs",))
    csv("one_column_fs", _rows(x), options=("--fs", "2000"), message=None)
    text = _rows(t, x).splitlines()
    text[1000] = "0.5,abc"
    csv("text_cell", header + "\n".join(text) + "\n", message=("cannot read the numbers",))
    inf = x.copy()
    inf[700] = np.inf
    csv("inf_cell", header + _rows(t, inf), message=("infinite",))
    csv("huge_cell", header + _rows(t, x).replace(f"{x[5]:.9g}", "1e400", 1), message=("infinite",))
    csv("two_samples", header + _rows(t[:2], x[:2]), message=("too short",))
    csv("one_sample", header + _rows(t[:1], x[:1]), message=("too short",))
    csv("time_backwards", header + _rows(t[::-1], x), message=("not increasing",))
    csv("time_constant", header + _rows(np.zeros_like(t), x), message=("not increasing",))
    csv("huge_fs", _rows(x), options=("--fs", "1e300"), message=("1e+300 Hz", "outside", "--fs"))
    csv("tiny_fs", _rows(x), options=("--fs", "1e-250"), message=("1e-250 Hz", "outside", "--fs"))
    csv("time_in_months", "time [s],acc\n" + _rows(1e10 * t, x), message=("outside", "time unit"))
    csv("empty", "", message=("no data rows",))
    csv("only_comments", "# fs = 2000\n# nothing else\n", message=("no data rows",))
    csv("binary", bytes(range(256)) * 8, message=("not a text file",))
    csv("nul_bytes", "\x00\x00\x00\n" * 100, message=("not a text file",))
    csv("ragged", header + _rows(t, x) + "1.0,2.0,3.0\n", message=("cannot read the numbers",))
    csv("quoted", header + _rows(t, x, fmt='"{:.9g}"'), message=None)
    csv("time_only", "time [s]\n" + _rows(t), message=("no response channel",))
    csv("time_and_force", "time [s],force [N]\n" + _rows(t, x), message=("no response channel",))
    csv("more_names", "time [s],acc,vel\n" + _rows(t, x), message=("header has 3 columns",))
    csv("channel_missing", header + _rows(t, x), options=("--channel", "vel"), message=("no channel 'vel'",))
    csv("channel_is_time", header + _rows(t, x), options=("--channel", "time"), message=("time column",))
    csv("channel_huge_index", header + _rows(t, x), options=("--channel", "99999999999999999999"),
        message=("no channel",))
    csv("zeros", header + _rows(t, 0 * x), message=("constant",))
    csv("scaled_1e300", header + _rows(t, 1e300 * x), message=None)
    csv("scaled_1e-300", header + _rows(t, 1e-300 * x), message=None)
    csv("max_float", header + _rows(t, 1.7e308 * x / np.abs(x).max()), message=None)
    csv("subnormal", header + _rows(t, 1e-310 * x), message=None)  # 44 bits of resolution left: a record
    csv("offset_1e300", header + _rows(t, 1e300 + x), message=("constant",))
    csv("crlf", (header + _rows(t, x)).replace("\n", "\r\n"), message=None)
    csv("bom", "\ufeff" + header + _rows(t, x), message=None)
    csv("time_unit_ms", "time [ms],acc\n" + _rows(1e3 * t, x), message=None)
    csv("time_unit_bogus", "time [parsecs],acc\n" + _rows(t, x), message=("time column",))
    csv("quantity_bogus", header + _rows(t, x), options=("--quantity", "jerk"), message=("--quantity",))
    csv("time_nan", header + _rows(np.where(np.arange(t.size) == 9, np.nan, t), x), message=("time column",))
    csv("time_huge", header + _rows(t + 1e300, x), message=("not increasing",))
    return cases


def _npy_cases(folder: Path) -> list[Hostile]:
    t, x = _decay()
    cases = []

    def npy(name, array, options=("--fs", "2000"), message=(), allow_pickle=False):
        path = folder / f"{name}.npy"
        np.save(path, array, allow_pickle=allow_pickle)
        cases.append(Hostile(name, path, tuple(options), message))

    npy("strings", np.array(["a", "b"] * 100), message=("text",))
    npy("numeric_strings", np.array([f"{v:.9g}" for v in x]), message=("text",))
    npy("bytes", np.array([b"1.0"] * 200), message=("byte strings",))
    npy("object", np.array([1.0, "a", None] * 100, dtype=object), message=("object",), allow_pickle=True)
    structured = np.zeros(x.size, dtype=[("time", float), ("name", "U4")])
    structured["time"] = t
    npy("structured_text_field", structured, options=(), message=("'name'",))
    numeric = np.zeros(x.size, dtype=[("time", float), ("acc", "f4")])
    numeric["time"], numeric["acc"] = t, x
    npy("structured_numeric", numeric, options=(), message=None)
    nested = np.zeros(x.size, dtype=[("time", float), ("acc", float, (3,))])
    npy("structured_subarray", nested, options=(), message=("'acc'",))
    npy("complex", x + 1j * x, message=("complex", "imaginary"))
    npy("complex_real", x + 0j, message=None)
    npy("bool", x > 0, message=("bool",))
    npy("datetime", np.arange(100).astype("datetime64[s]"), message=("dates",))
    npy("scalar", np.array(3.0), message=("0-d", "a single number"))
    npy("empty", np.zeros(0), message=("empty",))
    npy("empty_2d", np.zeros((0, 5)), message=("empty",))
    npy("three_d", np.zeros((2, 3, 4)), message=("shape (2, 3, 4)",))
    npy("square_3x3", np.ones((3, 3)), message=("too short",))
    npy("nan", np.where(np.arange(x.size) == 10, np.nan, x), message=("NaN",))
    npy("int16", (x / np.abs(x).max() * 20000).astype(np.int16), message=None)
    npy("float16", x.astype(np.float16), message=None)
    npy("big_endian", x.astype(">f8"), message=None)
    npy("column", x[:, None], message=None)
    npy("rows_time_response", np.vstack([t, x]), options=(), message=None)
    npz = folder / "archive.npy"
    with open(npz, "wb") as handle:
        np.savez(handle, x=x)
    cases.append(Hostile("npz_named_npy", npz, ("--fs", "2000"), ("not a NumPy array file",)))
    truncated = folder / "truncated.npy"
    np.save(truncated, x)
    truncated.write_bytes(truncated.read_bytes()[:-800])
    cases.append(Hostile("npy_truncated", truncated, ("--fs", "2000"), ("not a NumPy array file",)))
    garbage = folder / "garbage.npy"
    garbage.write_bytes(b"\x93NUMPY\x01\x00garbage" + bytes(range(256)))
    cases.append(Hostile("npy_garbage", garbage, ("--fs", "2000"), ("not a NumPy array file",)))
    return cases


def _uff_cases(folder: Path) -> list[Hostile]:
    cases = []

    def raw(name, content, message=("not a readable UFF file",)):
        path = folder / f"{name}.uff"
        path.write_text(content) if isinstance(content, str) else path.write_bytes(content)
        cases.append(Hostile(name, path, (), message))

    raw("garbage_text", "hello world\nthis is no universal file\n" * 20)
    raw("binary_garbage", bytes(np.random.default_rng(0).integers(0, 256, 5000, dtype=np.uint8)))
    raw("empty", "")
    raw("minus_one_lines", "    -1\n    58\n garbage\n    -1\n")
    raw("minus_one_only", "    -1\n    -1\n", message=("no UFF type 58",))
    good = _uff(folder / "good.uff")
    cases.append(Hostile("good", good, (), None))
    lines = good.read_text().splitlines()
    raw("truncated", "\n".join(lines[: len(lines) // 2]) + "\n")
    raw("cut_header", "\n".join(lines[:6]) + "\n")
    _, x = _decay()
    cases.append(Hostile("frf_func_type_4", _uff(folder / "frf.uff", func_type=4, data=x + 1j * x), (),
                         ("function type 4", "time response")))
    cases.append(Hostile("complex_time", _uff(folder / "ctime.uff", data=x + 1j * x), (),
                         ("complex", "imaginary")))
    nodes = folder / "nodes.uff"
    import pyuff

    pyuff.UFF(str(nodes)).write_sets(pyuff.prepare_15(node_nums=[1, 2], def_cs=[0, 0], disp_cs=[0, 0], color=[1, 1],
                                                       x=[0.0, 1.0], y=[0.0, 0.0], z=[0.0, 0.0]), "add")
    cases.append(Hostile("nodes_only", nodes, (), ("no UFF type 58", "15")))
    return cases


def _wav_cases(folder: Path) -> list[Hostile]:
    _, x = _decay()
    pcm = (0.5 * x / np.abs(x).max() * 32767).astype("<i2")
    cases = []

    def wav(name, options=(), message=(), **header):
        cases.append(Hostile(name, _wav(folder / f"{name}.wav", header.pop("samples", pcm), **header), options,
                             message))

    wav("good", message=None)
    wav("rate_zero", rate=0, message=("sampling rate", "0", "header"))
    wav("rate_zero_with_fs", options=("--fs", "2000"), rate=0, message=("sampling rate", "0", "header"))
    wav("zero_channels", channels=0, message=("0 channels",))
    wav("block_align_zero", block_align=0, message=("not a readable WAV",))
    wav("no_samples", samples=pcm[:0], message=("no samples",))
    wav("data_shorter_than_header", declared=2 * pcm.nbytes, message=("truncated", f"{pcm.size}", f"{2 * pcm.size}"))
    wav("float_nan", samples=np.where(np.arange(x.size) == 3, np.nan, x).astype("<f4"), bits=32, fmt_tag=3,
        message=("NaN",))
    wav("float64", samples=x.astype("<f8"), bits=64, fmt_tag=3, message=None)
    wav("unknown_chunk", extra=b"LIST" + struct.pack("<I", 4) + b"INFO", message=None)
    wav("format_mulaw", fmt_tag=7, bits=8, samples=pcm.astype("u1"), message=("not a readable WAV",))
    wav("fs_disagrees", options=("--fs", "1000"), message=("--fs", "disagrees"))
    for name, content in [("zero_bytes", b""), ("riff_only", b"RIFF"), ("text", b"hello, this is not audio\n" * 40)]:
        path = folder / f"{name}.wav"
        path.write_bytes(content)
        cases.append(Hostile(f"wav_{name}", path, (), ("not a readable WAV",)))
    cut = folder / "cut_header.wav"
    cut.write_bytes((folder / "good.wav").read_bytes()[:30])
    cases.append(Hostile("wav_cut_in_header", cut, (), ("not a readable WAV",)))
    return cases


def _signal_cases(folder: Path) -> list[Hostile]:
    """Readable files whose samples are odd: not a decay, barely a record, odd channels, odd options."""
    t, x = _decay()
    rng = np.random.default_rng(7)
    header = "time [s],acc [m/s^2]\n"
    spike = np.zeros_like(t)
    spike[100] = 1.0
    cases = []

    def csv(name, columns, head=header, options=(), message=()):
        path = folder / f"{name}.csv"
        path.write_text(head + _rows(*columns))
        cases.append(Hostile(name, path, tuple(options), message))

    csv("single_spike", (t, spike), message=("no",))
    csv("ramp", (t, t), message=("no",))
    csv("square_wave", (t, np.sign(np.sin(2 * np.pi * 40 * t))), message=("clipped",))
    csv("overdamped", (t, np.exp(-50 * t) + 1e-3 * rng.standard_normal(t.size)), message=("no",))
    csv("random_walk", (t, np.cumsum(rng.standard_normal(t.size))), message=("no",))
    csv("exactly_64", (t[:64], x[:64]), message=("no",))
    csv("offset_1e6", (t, 1e6 + x), message=None)
    csv("force_zero", (t, 0 * t, x), head="time [s],force [N],acc\n", message=("force channel is zero everywhere",))
    csv("force_nan", (t, np.where(np.arange(t.size) == 5, np.nan, 0 * t), x), head="time [s],force [N],acc\n",
        message=("force", "NaN"))
    csv("force_constant", (t, 3 + 0 * t, x), head="time [s],force [N],acc\n", message=("constant (3) everywhere",))
    for band in ("0:0", "2000:3000", "nan:nan", "-5:10", "a:b", "50:40", "1e300:1e301"):
        csv(f"band_{band}", (t, x), options=("--band", band), message=("--band",))
    csv("modes_huge", (t, x), options=("--modes", "1000"), message=("--modes 1000", "between 1 and 40"))
    csv("modes_negative", (t, x), options=("--modes", "-1"), message=("--modes",))
    csv("modes_text", (t, x), options=("--modes", "two"), message=("--modes",))
    csv("method_bogus", (t, x), options=("--method", "magic"), message=("--method",))
    csv("quantity_velocity", (t, x), options=("--quantity", "velocity"), message=None)
    stereo = np.column_stack([(0.5 * x / np.abs(x).max() * 32767), np.zeros_like(x)]).astype("<i2")
    for channel, message in (("0", None), ("1", ("constant",)), ("5", ("no channel",))):
        path = _wav(folder / f"stereo_{channel}.wav", stereo, channels=2)
        cases.append(Hostile(f"wav_stereo_channel_{channel}", path, ("--channel", channel), message))
    path = _wav(folder / "u8.wav", (128 + 60 * x / np.abs(x).max()).astype("u1"), bits=8)
    cases.append(Hostile("wav_8bit", path, (), None))
    npy = folder / "uint8.npy"
    np.save(npy, (128 + 100 * x / np.abs(x).max()).astype("u1"))
    cases.append(Hostile("npy_uint8", npy, ("--fs", "2000"), None))
    npy = folder / "int64_huge.npy"
    np.save(npy, (x / np.abs(x).max() * 2.0**62).astype(np.int64))
    cases.append(Hostile("npy_int64_huge", npy, ("--fs", "2000"), None))
    npy = folder / "time_backwards.npy"
    np.save(npy, np.vstack([t[::-1], x]))
    cases.append(Hostile("npy_time_row_backwards", npy, (), ("--fs",)))
    return cases


def _more_uff_cases(folder: Path) -> list[Hostile]:
    t, x = _decay()
    hammer = np.where(np.arange(t.size) < 5, 1.0, 0.0)
    binary = _add_uff_set(folder / "binary.uff", hammer, t, name="force", spec=13, binary=1)
    _add_uff_set(binary, x, t, binary=1, node=2)
    lengths = _add_uff_set(folder / "lengths.uff", x, t, name="ch0")
    _add_uff_set(lengths, x[:1000], t[:1000], name="ch1", node=2)
    axes = _add_uff_set(folder / "axes.uff", x, t, name="ch0")
    _add_uff_set(axes, x, 2 * t, name="ch1", node=2)
    return [
        Hostile("uff_binary_force_and_response", binary, (), None),
        Hostile("uff_different_lengths", lengths, (), ("different lengths",)),
        Hostile("uff_different_time_axes", axes, (), ("different time axes",)),
    ]


def _path_cases(folder: Path) -> list[Hostile]:
    directory = folder / "adir.csv"
    directory.mkdir()
    fifo = folder / "pipe.csv"
    os.mkfifo(fifo)
    broken = folder / "broken.csv"
    broken.symlink_to(folder / "nowhere.csv")
    unknown = folder / "record.xlsx"
    unknown.write_text("x")
    bare = folder / "record"
    bare.write_text("x")
    return [
        Hostile("directory", directory, (), ("is a directory",)),
        Hostile("fifo", fifo, (), ("not a regular file",)),
        Hostile("missing", folder / "missing.csv", (), ("no such file",)),
        Hostile("broken_link", broken, (), ("no such file",)),
        Hostile("unknown_suffix", unknown, (), ("unknown file type", ".xlsx")),
        Hostile("no_suffix", bare, (), ("unknown file type",)),
    ]


def hostile_records(folder: Path) -> list[Hostile]:
    """Write every hostile record of this module into ``folder``; return them with what each must give."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return [*_csv_cases(folder), *_npy_cases(folder), *_uff_cases(folder), *_more_uff_cases(folder),
            *_wav_cases(folder), *_signal_cases(folder), *_path_cases(folder)]


# ---------------------------------------------------------------------------------------------- the tests
def _cli(args: list[str], capsys) -> tuple[int, str, str]:
    """Exit status, stdout and stderr of ``flexdyn damping ARGS``, with any Python warning turned into a failure
    of the caller (a RuntimeWarning or WavFileWarning printed before the message is noise the user must not see)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        status = main(["damping", *args])
    captured = capsys.readouterr()
    shown = [f"{w.category.__name__}: {w.message}" for w in caught]
    assert not shown, f"{args}: warnings escaped: {shown}"
    return status, captured.out, captured.err


def _check_message(case: Hostile, text: str) -> list[str]:
    """What is wrong with an error message: not one line, too long, the file or a rule word missing, numpy reprs."""
    problems = []
    lines = text.strip().splitlines()
    if len(lines) != 1 or not lines[0].startswith("flexdyn: error: "):
        problems.append(f"not one 'flexdyn: error:' line: {text!r}")
    if len(text) > 400:
        problems.append(f"{len(text)} characters")
    if case.path.name not in text and not any(option in text for option in case.options[::2]):
        problems.append("names neither the file nor the option")
    problems += [f"lacks {word!r}" for word in case.message if word.lower() not in text.lower()]
    problems += [f"shows {bad!r}" for bad in ("np.float64", "np.int64", "np.str_", "Traceback") if bad in text]
    return problems


def _check_result(case: Hostile, mode: dict) -> list[str]:
    """A valid record is the synthetic decay: f_d and zeta within 5 CRLB std of the truth (1 % noise, 2 s)."""
    f_d = F * np.sqrt(1 - ZETA**2)
    if abs(mode["frequency"] - f_d) > 5 * mode["frequency_std"]:
        return [f"f = {mode['frequency']} +- {mode['frequency_std']}, truth {f_d}"]
    if abs(mode["damping_ratio"] - ZETA) > 5 * mode["damping_ratio_std"]:
        return [f"zeta = {mode['damping_ratio']} +- {mode['damping_ratio_std']}, truth {ZETA}"]
    return []


def test_every_hostile_record_gives_a_result_or_one_message_on_the_command_line(tmp_path, capsys):
    failures = {}
    for case in hostile_records(tmp_path):
        status, out, err = _cli([str(case.path), *case.options, "--json"], capsys)
        if case.valid:
            problems = [f"exit {status}: {err.strip()}"] if status != 0 else _check_result(
                case, json.loads(out)["records"][0]["modes"][0])
        else:
            problems = [f"exit {status}"] if status != 2 else _check_message(case, err)
            problems += ["printed to stdout"] if out.strip() else []
        if problems:
            failures[case.name] = problems
    assert not failures, "\n".join(f"{name}: {'; '.join(p)}" for name, p in failures.items())


def test_every_hostile_record_gives_a_result_or_one_input_error_at_the_api(tmp_path):
    failures = {}
    for case in hostile_records(tmp_path):
        run = case.api()
        if run is None:
            continue
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                result = run()
            except InputError as error:
                text = f"flexdyn: error: {error}"
                problems = ["refused"] if case.valid else _check_message(case, text)
            except Exception as error:  # the point: anything but InputError is the bug
                problems = [f"{type(error).__name__}: {error}"]
            else:
                problems = ["not refused"] if not case.valid else _check_result(case, result.modes[0].to_dict())
        problems += [f"warning {w.category.__name__}: {w.message}" for w in caught]
        if problems:
            failures[case.name] = problems
    assert not failures, "\n".join(f"{name}: {'; '.join(p)}" for name, p in failures.items())


@pytest.mark.parametrize(
    ("method", "factor"),
    [(m, c) for m in ("nls", "pencil", "logdec") for c in (1e300, 1e-300, 1e-30)] + [("nls", -1e300)],
)
def test_a_scaled_decay_is_the_same_decay(method, factor):
    """The unit of a record is arbitrary: x scaled by 1e300 (or 1e-300) has the same modes. The signal is divided
    by a power of two (exact) before fitting, so f and zeta agree to round-off; 1e-9 relative leaves room for a
    different path of the iterations, far below any std (about 1e-4 relative here). A sign flip is a scale for
    the model fit (not for the peak-picking log decrement, which reads positive peaks)."""
    record = synthetic.free_decay([39.4, 180.0], [0.0088, 0.02], [1.0, 0.2], fs=2000.0, duration=2.0, noise=0.01,
                                  seed=3)
    reference = identify(record, method=method, bootstrap=5)
    scaled = identify(type(record)(**{**record.__dict__, "signal": record.signal * factor}), method=method,
                      bootstrap=5)
    assert len(scaled.modes) == len(reference.modes)
    for mine, theirs in zip(scaled.modes, reference.modes, strict=True):
        assert mine.frequency == pytest.approx(theirs.frequency, rel=1e-9)
        assert mine.damping_ratio == pytest.approx(theirs.damping_ratio, rel=1e-9)
        assert mine.amplitude == pytest.approx(theirs.amplitude * abs(factor), rel=1e-9)
    assert scaled.residual_std == pytest.approx(reference.residual_std * abs(factor), rel=1e-9)
    assert scaled.offset == pytest.approx(reference.offset * factor, rel=1e-6, abs=1e-9 * abs(factor))


def test_a_scaled_csv_decay_is_identified_through_the_command_line(tmp_path, capsys):
    t, x = _decay()
    values = {}
    for factor in (1.0, 1e300, 1e-300):
        path = tmp_path / f"scaled_{factor:g}.csv"
        path.write_text("time [s],acc [m/s^2]\n" + _rows(t, factor * x, fmt="{:.17g}"))
        status, out, err = _cli([str(path), "--json"], capsys)
        assert status == 0, err
        values[factor] = json.loads(out)["records"][0]["modes"][0]
    for factor in (1e300, 1e-300):
        assert values[factor]["frequency"] == pytest.approx(values[1.0]["frequency"], rel=1e-9)
        assert values[factor]["damping_ratio"] == pytest.approx(values[1.0]["damping_ratio"], rel=1e-9)
        assert values[factor]["amplitude"] == pytest.approx(values[1.0]["amplitude"] * factor, rel=1e-9)


@pytest.mark.parametrize("end", [0, 1])
def test_the_ends_of_the_accepted_sampling_rates_give_the_same_answer(end):
    """At the ends of FS_RANGE the record is the same in samples: f dt and zeta as at 2 kHz, to 1e-9 relative
    (measured: 1e-15); just outside the range the rate is refused with a message naming it."""
    from flexdyn.identify.readers import FS_RANGE

    _, x = _decay()
    reference = identify(x, dt=1 / FS).modes[0]
    fs = FS_RANGE[end]
    mode = identify(x, dt=1 / fs).modes[0]
    assert mode.frequency / fs == pytest.approx(reference.frequency / FS, rel=1e-9)
    assert mode.damping_ratio == pytest.approx(reference.damping_ratio, rel=1e-9)
    outside = fs * (0.5 if end == 0 else 2.0)
    with pytest.raises(InputError, match="outside"):
        identify(x, dt=1 / outside)


def test_a_truncated_wav_is_refused_with_both_counts(tmp_path, capsys):
    """Chosen: refuse. A WAV cut short is an interrupted recording or copy; analysing the part that is there would
    silently be another record than the one the user means (scipy reads it with only a WavFileWarning)."""
    _, x = _decay()
    pcm = (0.5 * x / np.abs(x).max() * 32767).astype("<i2")
    path = _wav(tmp_path / "cut.wav", pcm[:1500], declared=pcm.nbytes)
    status, _, err = _cli([str(path)], capsys)
    assert status == 2
    assert "cut.wav" in err and "truncated" in err and "1500" in err and f"{pcm.size}" in err
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match="1500 samples per channel present of the 4000"):
            read_record(path)


@pytest.mark.parametrize(
    ("samples", "dt", "message"),
    [
        (np.array(["1.0", "2.0"] * 100), 1e-3, "text"),
        (np.exp(-np.arange(400) / 100.0) * np.exp(0.5j * np.arange(400)), 1e-3, "imaginary"),
        (np.array([True, False] * 100), 1e-3, "booleans"),
        # a 2-D array is read like the same array saved as NPY (channels along the short axis): a 3-D one is not
        (np.zeros((2, 3, 200)), 1e-3, "one-dimensional"),
        (np.zeros((3, 200)), 1e-3, "constant"),
        (np.cos(np.arange(400.0)), 0.0, "dt = 0"),
        (np.cos(np.arange(400.0)), float("nan"), "dt = nan"),
        (np.cos(np.arange(400.0)), "fast", "dt = 'fast'"),
        (np.cos(np.arange(400.0)), None, "need dt"),
    ],
)
def test_raw_samples_at_the_api_are_checked(samples, dt, message):
    with pytest.raises(InputError, match=message):
        identify(samples, dt=dt)


def test_complex_samples_with_zero_imaginary_part_are_the_real_record():
    _, x = _decay()
    assert identify(x + 0j, dt=1 / FS).modes[0].frequency == identify(x, dt=1 / FS).modes[0].frequency


def test_a_ten_million_by_one_npy_is_one_channel(tmp_path):
    """(10^7, 1): samples along the long axis whatever the orientation; one channel of 10^7 samples."""
    _, x = _decay()
    big = np.zeros((10**7, 1))
    big[: x.size, 0] = x
    big[x.size :, 0] = 1e-3 * np.random.default_rng(1).standard_normal(big.shape[0] - x.size)
    path = tmp_path / "long.npy"
    np.save(path, big)
    record = read_record(path, fs=FS)
    assert record.signal.shape == (10**7,) and record.channel == "0"
    assert record.signal[: x.size] == pytest.approx(x)


def _mutate(data: bytes, rng) -> bytes:
    """Damage a file as disks, transfers and editors do: flipped bytes (anywhere or in the header), a cut, a hole."""
    data = bytearray(data)
    kind = rng.integers(4)
    if kind == 0:
        for _ in range(rng.integers(1, 20)):
            data[rng.integers(len(data))] = rng.integers(256)
    elif kind == 1:
        data = data[: rng.integers(len(data))]
    elif kind == 2:
        for _ in range(rng.integers(1, 6)):
            data[rng.integers(min(len(data), 200))] = rng.integers(256)
    else:
        start = rng.integers(len(data))
        data = data[:start] + data[start + rng.integers(1, 500) :]
    return bytes(data)


def test_damaged_files_give_a_result_or_an_input_error(tmp_path):
    """Valid records of every format, damaged at random (seeded): the reader and the fit may accept what is left
    or refuse it, but never with another exception, a warning or a message of several lines. (A wider run of
    the same, 4000 damaged files, found numpy's TokenError on a garbled NPY header and a NaN Jacobian in the
    fit from a singular trial step.)"""
    originals = [c for c in hostile_records(tmp_path / "originals") if c.valid and c.api() is not None]
    rng = np.random.default_rng(2024)
    failures = []
    for trial in range(80):
        case = originals[trial % len(originals)]
        path = tmp_path / f"damaged_{trial}{case.path.suffix}"
        path.write_bytes(_mutate(case.path.read_bytes(), rng))
        damaged = Hostile(case.name, path, case.options, None)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                damaged.api()()
            except InputError as error:
                if "\n" in str(error) or path.name not in str(error):
                    failures.append(f"{case.name} #{trial}: message {error!r}")
            except Exception as error:  # the point: anything but InputError is the bug
                failures.append(f"{case.name} #{trial}: {type(error).__name__}: {error}")
        failures += [f"{case.name} #{trial}: {w.category.__name__}: {w.message}" for w in caught]
    assert not failures, "\n".join(failures)
