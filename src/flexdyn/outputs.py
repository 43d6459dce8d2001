"""Files at the edges: text read with clear errors, a results folder published completely or not at all, JSON.

A results folder DIR (``--out DIR`` on the command line) is published by :func:`output_folder` in one step:
whatever happens to the run (an error, Ctrl-C, ``kill -9``, a second run into the same folder), DIR is at every
instant either absent, or as it was, or complete.

* Claim. A lock file ``.DIR.flexdyn-lock`` beside DIR is taken with ``fcntl.flock``; while a run holds it, another
  run into the same DIR is refused with an :class:`~flexdyn.errors.InputError`. The kernel drops the lock when its
  process ends, even by SIGKILL, so a lock file left behind is free: the next run into DIR reuses it and removes
  it. :func:`check_target` takes the claim before the computation (every command that writes a folder calls it
  first); :func:`output_folder` lets it go when it is done, and so does the end of the process.
* Stage. The caller writes into ``.DIR.flexdyn-XXXXXXXX/new``, a work folder beside DIR (one file system, so a
  rename moves it); ``owner.json`` there names the process (pid, start time, host and pid namespace).
* Publish. A marker ``.flexdyn-output`` listing every file is added, then two renames: DIR (when it exists) to
  the work folder's ``old``, and ``new`` to DIR; the old folder is then deleted. Ctrl-C, SIGTERM and SIGHUP wait
  while flexdyn makes, moves and deletes these folders: they interrupt only the caller's writing. Between the two
  renames (two system calls) DIR is absent, which the rule above allows. Linux's ``renameat2(RENAME_EXCHANGE)``
  would close that gap, but it is reachable only through ctypes, Linux only, and refused by some file systems
  (NFS among them), so it would need this path as a fallback anyway; it is not used. A run killed in the gap
  leaves the old folder in its work folder, and the next run into DIR puts it back before anything else.
* Clean up. Each run removes the work folders that runs now over left in the parent: those of DIR itself (this
  run holds DIR's lock, so their run is over) and those whose process on this host (and pid namespace) is gone.
  Work folders of other hosts are left alone.

flexdyn never deletes a file it did not write: an existing DIR is replaced only if it is empty or its marker lists
every file in it (operating-system metadata such as ``.DS_Store`` aside). Any other DIR is refused, naming a few
of its files: choose another folder or move them away. The checks are made before the computation
(:func:`check_target`) and again just before DIR is replaced. Durability after a power cut is not promised (no
fsync).

Examples
--------
>>> import tempfile, pathlib
>>> parent = pathlib.Path(tempfile.mkdtemp())
>>> with output_folder(parent / "out") as staging:
...     _ = (staging / "a.txt").write_text("first")
>>> with output_folder(parent / "out") as staging:
...     _ = (staging / "b.txt").write_text("second")
>>> sorted(p.name for p in (parent / "out").iterdir())  # replaced as a whole; the marker lists b.txt
['.flexdyn-output', 'b.txt']
>>> sorted(p.name for p in parent.iterdir())  # no work folder, no lock left behind
['out']
>>> (parent / "mine").mkdir()
>>> _ = (parent / "mine" / "notes.txt").write_text("the user's")
>>> check_target(parent / "mine")
Traceback (most recent call last):
    ...
flexdyn.errors.InputError: target='.../mine': holds 1 file flexdyn did not write (notes.txt); ...
"""

from __future__ import annotations

import atexit
import contextlib
import json
import math
import os
import re
import shutil
import signal
import socket
import tempfile
import threading
import time
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, fields, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._version import __version__
from .errors import InputError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: no lock, the rest still holds
    fcntl = None

__all__ = ["FILE_MARK", "MARKER", "check_file", "check_target", "is_flexdyn_file", "jsonable", "output_file",
           "output_folder", "read_text", "write_json"]

MARKER = ".flexdyn-output"
"""Name of the file, in every folder flexdyn publishes, that lists the files flexdyn wrote there (JSON)."""

FILE_MARK = "written by flexdyn"
"""The words each file :func:`output_file` writes carries near its start, in a comment of its format."""

_MARK_SPAN = 4096  # bytes from the start of a file where the mark is looked for
_OWNER = "owner.json"
_OS_METADATA = frozenset({".DS_Store", "Thumbs.db", "desktop.ini"})
_PSEUDO_FILE_SYSTEMS = (Path("/proc"), Path("/sys"))
_WORK_NAME = re.compile(r"\.(?P<target>.+)\.flexdyn-[a-z0-9_]{8}")
_LOCK_PATIENCE = 0.5  # s; a run that is ending holds its lock a moment after removing the file
_CLAIMS: dict[Path, tuple[Path, int, bool]] = {}  # target -> (lock file, its descriptor, locked by the kernel)


@dataclass(frozen=True)
class _Named:
    """A results folder as its messages name it: by a command-line flag (``--out DIR``), or by the Python
    parameter it came in by (``target='DIR'``), which every error carries."""

    shown: str
    option: str | None
    parameter: str

    def __str__(self) -> str:
        if self.option is None:
            return f"{self.parameter}={self.shown!r}"
        return f"{self.option} {self.shown}" if self.shown else self.option

    @property
    def setting(self) -> str:
        return self.option or self.parameter

    @property
    def example(self) -> str:
        return f"{self.option} results" if self.option else f"{self.parameter}='results'"

    def error(self, rule: str) -> InputError:
        return InputError(f"{self}: {rule}", parameter=self.parameter)


def check_target(target: str | os.PathLike | None, option: str | None = None, *,
                 parameter: str = "target") -> Path | None:
    """Refuse a results folder that cannot be published, before any computation; then claim it for this run.

    Each refusal is an :class:`InputError` naming the folder and the rule: an empty path, the current folder or
    one containing it, a path under /proc or /sys, an existing file, a parent that is a file or cannot be
    written, a folder with files flexdyn did not write (see the module docstring), and a folder another run is
    writing. Missing parent folders are created. The claim (a lock) lasts until :func:`output_folder` on the
    same path is done, or the process ends.

    Parameters
    ----------
    target : str or os.PathLike or None
        The results folder; ``None`` (no folder asked for) checks nothing.
    option : str, optional
        The command-line flag that gave ``target`` (``"--out"``), for messages: ``--out DIR: ...``. By default
        messages name the Python parameter: ``target='DIR': ...``.
    parameter : str
        The Python parameter ``target`` came in by: named by messages (unless ``option`` is given) and carried
        by every error as ``InputError.parameter``.

    Returns
    -------
    pathlib.Path or None
        The absolute path of the folder, symbolic links resolved.

    Raises
    ------
    InputError
        The folder cannot be published (the rules above).
    """
    if target is None:
        return None
    return _check(target, option, parameter)[0]


@contextlib.contextmanager
def output_folder(target: str | os.PathLike, option: str | None = None, *,
                  parameter: str = "target") -> Iterator[Path]:
    """Yield an empty staging folder; when the block ends without an error, publish it as ``target`` in one step.

    ``target`` is checked and claimed as by :func:`check_target`; an existing ``target`` is replaced as a whole
    (see the module docstring). On an error in the block, ``target`` stays as it was and the staging folder is
    deleted.

    Parameters
    ----------
    target : str or os.PathLike
        The results folder to publish.
    option : str, optional
        The command-line flag that gave ``target``, for messages (see :func:`check_target`).
    parameter : str
        The Python parameter ``target`` came in by (see :func:`check_target`).

    Yields
    ------
    pathlib.Path
        The staging folder to write into (empty, beside ``target`` on the same file system).

    Raises
    ------
    InputError
        ``target`` cannot be published (see :func:`check_target`), or its files changed during the block.
    """
    resolved, named = _check(target, option, parameter)
    work = None
    try:
        with _signals_deferred():  # Ctrl-C interrupts the caller's writing, not the moves of folders around it
            _remove_stale(resolved)
            work = _new_work_folder(resolved, named)
        yield work / "new"
        _publish(work, resolved, named)
    finally:
        with _signals_deferred():
            if work is not None:
                _put_back(work, resolved)
                _remove_work(work)
            _release(resolved)


def is_flexdyn_file(path: str | os.PathLike) -> bool:
    """True when ``path`` is a file whose first 4 KiB carry :data:`FILE_MARK`: flexdyn wrote it.

    Parameters
    ----------
    path : str or os.PathLike
        The file to look at.

    Returns
    -------
    bool
        False for a missing, unreadable or unmarked file, and for a folder.
    """
    try:
        with open(path, "rb") as file:
            return FILE_MARK.encode() in file.read(_MARK_SPAN)
    except OSError:
        return False


def check_file(target: str | os.PathLike | None, option: str | None = None, *,
               parameter: str = "target") -> Path | None:
    """Refuse a results file that cannot be written, before any computation; then claim it for this run.

    The rules of :func:`check_target` for one file: an existing ``target`` is replaced only if flexdyn wrote it
    (:func:`is_flexdyn_file`); a folder, a path under /proc or /sys, a parent that is a file or cannot be written,
    and a file another run is writing are refused. Missing parent folders are created.

    Parameters
    ----------
    target : str or os.PathLike or None
        The file; ``None`` checks nothing.
    option : str, optional
        The command-line flag that gave ``target`` (``"--out"``), for messages.
    parameter : str
        The Python parameter ``target`` came in by, carried by every error.

    Returns
    -------
    pathlib.Path or None
        The absolute path of the file, symbolic links resolved.

    Raises
    ------
    InputError
        The file cannot be written (the rules above).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> mine = pathlib.Path(tempfile.mkdtemp()) / "notes.txt"
    >>> _ = mine.write_text("the user's")
    >>> check_file(mine, "--out")
    Traceback (most recent call last):
        ...
    flexdyn.errors.InputError: --out .../notes.txt: exists and flexdyn did not write it; ...
    """
    if target is None:
        return None
    return _check_file(target, option, parameter)[0]


@contextlib.contextmanager
def output_file(target: str | os.PathLike, kind: str, option: str | None = None, *,
                parameter: str = "target") -> Iterator[Path]:
    """Yield a temporary path beside ``target``; when the block ends without an error, mark the file written there
    as flexdyn's and move it to ``target`` in one step (``os.replace``).

    ``target`` is checked and claimed as by :func:`check_file`. Whatever happens to the run, ``target`` is at every
    instant as it was or complete; a temporary file a killed run left is removed by the next run into ``target``.

    Parameters
    ----------
    target : str or os.PathLike
        The file to write.
    kind : str
        Its format, for the comment that carries :data:`FILE_MARK`: ``toml``, ``dxf``, ``svg``, ``step``, ``inp``
        or ``png``.
    option : str, optional
        The command-line flag that gave ``target``, for messages.
    parameter : str
        The Python parameter ``target`` came in by.

    Yields
    ------
    pathlib.Path
        The temporary file to write (it exists, empty; same folder and suffix as ``target``).

    Raises
    ------
    InputError
        ``target`` cannot be written (see :func:`check_file`), or became a file flexdyn did not write meanwhile.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "a.toml"
    >>> with output_file(out, "toml") as part:
    ...     _ = part.write_text('name = "a"\\n')
    >>> out.read_text().splitlines()[1], is_flexdyn_file(out)
    ('name = "a"', True)
    """
    if kind not in _STAMPS:
        raise ValueError(f"kind={kind!r}: one of {sorted(_STAMPS)}")
    resolved, named = _check_file(target, option, parameter)
    part = None
    try:
        with _signals_deferred():
            _remove_stale_parts(resolved)
            part = _new_part(resolved, named)
        yield part
        _stamp(part, kind)
        _refuse_foreign_file(resolved, named)  # again: the file may have appeared during the computation
        with _signals_deferred():
            os.replace(part, resolved)
            part = None
    finally:
        with _signals_deferred():
            if part is not None:
                with contextlib.suppress(OSError):
                    os.unlink(part)
            _release(resolved)


def _check_file(path: str | os.PathLike, option: str | None, parameter: str) -> tuple[Path, _Named]:
    named = _Named(os.fspath(path), option, parameter)
    if named.shown == "":
        raise named.error(f"is empty; give the file to write, e.g. {named.setting} mech.toml")
    try:
        target, link = Path(named.shown).resolve(), os.path.islink(named.shown)
        is_dir = target.is_dir()
    except OSError as error:
        raise named.error(f"cannot be looked at ({error.strerror})") from None
    if link and not is_dir:  # replacing it would write through the link, into a file of someone else's
        raise named.error(f"is a symbolic link (to {target}); give the file itself, or another {named.setting}")
    _refuse_kernel_file_system(target, named)
    if is_dir:
        raise named.error("is a folder; give the file to write")
    _refuse_foreign_file(target, named)
    _make_parent(target, named)
    _claim(target, named)
    return target, named


def _refuse_kernel_file_system(target: Path, named: _Named) -> None:
    for pseudo in _PSEUDO_FILE_SYSTEMS:
        if target == pseudo or pseudo in target.parents:
            raise named.error(f"is under {pseudo}, a kernel file system where no results can be stored")


def _refuse_foreign_file(target: Path, named: _Named) -> None:
    if os.path.lexists(target) and (target.is_symlink() or not is_flexdyn_file(target)):
        raise named.error(f"exists and flexdyn did not write it; flexdyn replaces only a file it wrote "
                          f"('{FILE_MARK}' near its start): choose another {named.setting}, or move the file away")


_PART_NAME = re.compile(r"\.(?P<target>.+)\.flexdyn-[a-z0-9_]{8}\.part(\..*)?")


def _new_part(target: Path, named: _Named) -> Path:
    try:
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.flexdyn-", suffix=f".part{target.suffix}",
                                    dir=target.parent)
    except OSError as error:
        raise named.error(f"cannot write in {target.parent} ({error.strerror})") from None
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(name, 0o666 & ~umask)  # as a file made by open(): mkstemp's are private
    return Path(name)


def _remove_stale_parts(target: Path) -> None:
    """Remove the temporary files of ``target`` that killed runs left (this run holds its lock: they are over)."""
    if not _CLAIMS.get(target, (None, None, False))[2]:
        return
    with contextlib.suppress(OSError):
        for entry in os.scandir(target.parent):
            match = _PART_NAME.fullmatch(entry.name)
            if match and match["target"] == target.name and entry.is_file(follow_symlinks=False):
                with contextlib.suppress(OSError):
                    os.unlink(entry.path)


def _png_text(data: bytes) -> bytes:
    """A PNG with a ``tEXt`` chunk (Comment: the mark) after its header chunk (IHDR: bytes 8 to 33)."""
    body = b"tEXt" + b"Comment\0" + FILE_MARK.encode()
    chunk = len(body[4:]).to_bytes(4, "big") + body + zlib.crc32(body).to_bytes(4, "big")
    return data[:33] + chunk + data[33:]


def _after_first_line(comment: bytes) -> Any:
    return lambda data: data.partition(b"\n")[0] + b"\n" + comment + b"\n" + data.partition(b"\n")[2]


def _svg(data: bytes) -> bytes:
    comment = f"<!-- {FILE_MARK} {__version__} -->".encode()
    if data.lstrip().startswith(b"<?xml"):  # the declaration must stay first
        return _after_first_line(comment)(data)
    return comment + b"\n" + data


def _toml(data: bytes) -> bytes:
    comment = f"# {FILE_MARK} {__version__}".encode()
    if data.startswith(b"#"):  # a title comment stays the first line
        return _after_first_line(comment)(data)
    return comment + b"\n" + data


_STAMPS = {
    "toml": _toml,
    "inp": lambda data: f"** {FILE_MARK} {__version__}\n".encode() + data,
    "dxf": lambda data: f"999\n{FILE_MARK} {__version__}\n".encode() + data,  # group code 999: a DXF comment
    "step": _after_first_line(f"/* {FILE_MARK} {__version__} */".encode()),  # after ISO-10303-21;
    "svg": _svg,
    "png": _png_text,
}


def _stamp(part: Path, kind: str) -> None:
    data = part.read_bytes()
    if FILE_MARK.encode() not in data[:_MARK_SPAN]:
        part.write_bytes(_STAMPS[kind](data))


def _check(path: str | os.PathLike, option: str | None, parameter: str) -> tuple[Path, _Named]:
    named = _Named(os.fspath(path), option, parameter)
    if named.shown == "":
        raise named.error(f"is empty; give the folder to write, e.g. {named.example}")
    try:
        target, cwd = Path(named.shown).resolve(), Path.cwd().resolve()
        is_file = target.exists() and not target.is_dir()
    except OSError as error:
        raise named.error(f"cannot be looked at ({error.strerror})") from None
    if target == cwd or target in cwd.parents:
        raise named.error(f"is the current folder or contains it (an empty {named.setting} means the current "
                          f"folder too); give a folder of its own, e.g. {named.example}")
    _refuse_kernel_file_system(target, named)
    if is_file:
        raise named.error("exists and is not a folder")
    _refuse_foreign(target, named)
    _make_parent(target, named)
    _claim(target, named)
    return target, named


def _refuse_foreign(target: Path, named: _Named) -> None:
    """Refuse an existing folder that holds a file flexdyn did not write (its marker does not list it)."""
    if not target.is_dir():
        return
    foreign = _foreign_files(target)
    if foreign:
        some = ", ".join(foreign[:3]) + (", ..." if len(foreign) > 3 else "")
        files = "file" if len(foreign) == 1 else "files"
        raise named.error(f"holds {len(foreign)} {files} flexdyn did not write ({some}); flexdyn replaces only a "
                          f"folder it wrote, or an empty one: choose another {named.setting}, or move those files "
                          "away")


def _files(folder: Path) -> list[str]:
    """Every entry of ``folder`` but its folders, as sorted relative POSIX paths; an unreadable folder counts."""
    found: list[str] = []

    def unreadable(error: OSError) -> None:
        found.append(Path(error.filename).relative_to(folder).as_posix() + "/")

    for root, folders, names in os.walk(folder, onerror=unreadable):
        links = [name for name in folders if os.path.islink(os.path.join(root, name))]
        found.extend(Path(root, name).relative_to(folder).as_posix() for name in [*names, *links])
    return sorted(found)


def _foreign_files(folder: Path) -> list[str]:
    try:
        listed = set(json.loads((folder / MARKER).read_text(encoding="utf-8"))["files"])
    except (OSError, ValueError, KeyError, TypeError):
        listed = set()
    return [name for name in _files(folder)
            if name != MARKER and name not in listed and Path(name).name not in _OS_METADATA]


def _make_parent(target: Path, named: _Named) -> None:
    for folder in target.parents:
        if folder.exists():
            if not folder.is_dir():
                raise named.error(f"{folder} is a file, so no folder can be made under it")
            break
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise named.error(f"cannot create the folder {target.parent} ({error.strerror})") from None


def _claim(target: Path, named: _Named) -> None:
    """Take ``.NAME.flexdyn-lock`` beside ``target`` for this process, or refuse: another run is writing there."""
    if target in _CLAIMS:
        return
    lock = target.parent / f".{target.name}.flexdyn-lock"
    deadline = time.monotonic() + _LOCK_PATIENCE
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o644)
        except OSError as error:
            raise named.error(f"cannot write in {target.parent} ({error.strerror}); the folder that holds the "
                              "results folder must be writable") from None
        state = _try_lock(fd, lock)
        if state in ("locked", "unlockable"):
            break
        holder = os.read(fd, 4096).decode("utf-8", "replace") if state == "busy" else ""
        os.close(fd)
        if state == "busy" and time.monotonic() > deadline:
            raise named.error(f"another flexdyn run is writing this folder ({_describe(holder)}); wait for it to "
                              f"end, or choose another {named.setting}")
        time.sleep(0.05 if state == "busy" else 0.0)
    os.ftruncate(fd, 0)
    os.write(fd, json.dumps(_owner(target.name)).encode())
    _CLAIMS[target] = (lock, fd, state == "locked")


def _try_lock(fd: int, lock: Path) -> str:
    """``locked``, ``busy`` (held by another), ``moved`` (its last holder removed it: open it again) or
    ``unlockable`` (no locks on this system or file system: go on without)."""
    if fcntl is None:  # pragma: no cover
        return "unlockable"
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return "busy"
    except OSError:
        return "unlockable"
    try:
        return "locked" if os.path.samestat(os.fstat(fd), os.stat(lock)) else "moved"
    except FileNotFoundError:
        return "moved"


def _describe(holder: str) -> str:
    try:
        owner = json.loads(holder)
        return f"pid {owner['pid']} on {owner['machine'].split()[0]}"
    except (ValueError, KeyError, TypeError, AttributeError, IndexError):
        return "its lock is held"


def _release(target: Path) -> None:
    """Let the claim on ``target`` go: remove its lock file (if still ours), then close it (which unlocks)."""
    claim = _CLAIMS.pop(target, None)
    if claim is None:
        return
    lock, fd, _ = claim
    with contextlib.suppress(OSError):
        if os.path.samestat(os.fstat(fd), os.stat(lock)):
            os.unlink(lock)
    os.close(fd)


@atexit.register
def _release_all() -> None:
    for target in list(_CLAIMS):
        _release(target)


def _machine() -> str:
    """This host and pid namespace: where a pid means this process and no other."""
    try:
        namespace = os.readlink("/proc/self/ns/pid")
    except OSError:
        namespace = ""
    return f"{socket.gethostname()} {namespace}".strip()


def _process_stat(pid: int) -> list[str] | None:
    """Fields 3 on of /proc/PID/stat (state first, start time at index 19), or None where there is no /proc."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
    except OSError:
        return None


def _owner(target_name: str) -> dict:
    stat = _process_stat(os.getpid())
    return {"pid": os.getpid(), "started": stat[19] if stat else None, "machine": _machine(),
            "target": target_name}


def _ended(owner: dict) -> bool:
    """True only when the run ``owner`` describes is over for sure: on this machine, its process gone or reused."""
    pid = owner.get("pid")
    if owner.get("machine") != _machine() or not isinstance(pid, int) or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:
        pass
    stat = _process_stat(pid)
    return stat is not None and (stat[0] == "Z" or (owner.get("started") is not None and stat[19] != owner["started"]))


def _read_owner(work: Path) -> dict | None:
    try:
        owner = json.loads((work / _OWNER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return owner if isinstance(owner, dict) else None


def _remove_stale(target: Path) -> None:
    """Remove the work folders of runs that are over from ``target``'s parent; put back a DIR a kill left out."""
    locked = _CLAIMS.get(target, (None, None, False))[2]
    try:
        entries = [e for e in os.scandir(target.parent) if e.is_dir(follow_symlinks=False)]
    except OSError:
        return
    for entry in entries:
        match = _WORK_NAME.fullmatch(entry.name)
        if match is None:
            continue
        work, owner = Path(entry.path), _read_owner(Path(entry.path))
        if owner is None:  # killed while naming its owner: only DIR's lock tells its run is over
            if match["target"] == target.name and locked:
                _put_back(work, target)
                _remove_work(work)  # what flexdyn makes there; anything else (a user's folder) stays
            continue
        if owner.get("target") != match["target"]:
            continue
        if match["target"] == target.name and (locked or _ended(owner)):
            _put_back(work, target)
            _remove_work(work)
        elif _ended(owner) and not (work / "old").exists():
            _remove_work(work)  # another folder's; one with a DIR left out waits for its run


def _remove_work(work: Path) -> None:
    """Remove a work folder: its ``new`` and ``old``, then its owner file, then itself (when nothing else is in it).

    The owner file goes last, so a run killed half-way through leaves a work folder that still names its owner
    and that the next run removes.
    """
    for name in ("new", "old"):
        shutil.rmtree(work / name, ignore_errors=True)
    with contextlib.suppress(OSError):
        os.unlink(work / _OWNER)
    with contextlib.suppress(OSError):
        os.rmdir(work)


def _put_back(work: Path, target: Path) -> None:
    """Move a previous DIR left in ``work`` by an interrupted swap back to ``target`` when nothing took its place."""
    if (work / "old").is_dir() and not os.path.lexists(target):
        with contextlib.suppress(OSError):
            os.rename(work / "old", target)


def _new_work_folder(target: Path, named: _Named) -> Path:
    work = None
    try:
        work = Path(tempfile.mkdtemp(prefix=f".{target.name}.flexdyn-", dir=target.parent))
        (work / _OWNER).write_text(json.dumps(_owner(target.name)), encoding="utf-8")
        (work / "new").mkdir()
    except OSError as error:
        if work is not None:
            shutil.rmtree(work, ignore_errors=True)
        raise named.error(f"cannot write in {target.parent} ({error.strerror})") from None
    return work


def _publish(work: Path, target: Path, named: _Named) -> None:
    """Write the marker, then swap ``work/new`` in as ``target`` with two renames (the old one to ``work/old``)."""
    new, old = work / "new", work / "old"
    files = [name for name in _files(new) if name != MARKER]
    (new / MARKER).write_text(json.dumps({"written_by": f"flexdyn {__version__}", "files": files}, indent=1),
                              encoding="utf-8")
    _refuse_foreign(target, named)  # again: files may have been added during the computation
    with _signals_deferred():
        try:
            if os.path.lexists(target):
                os.rename(target, old)
            os.rename(new, target)
        except OSError as error:
            _put_back(work, target)
            raise named.error(f"cannot be replaced ({error.strerror})") from None


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold SIGINT, SIGTERM and SIGHUP until the block is done, then deliver the first (main thread only)."""
    caught: list[int] = []
    previous = {}
    if threading.current_thread() is threading.main_thread():
        for name in ("SIGINT", "SIGTERM", "SIGHUP"):
            number = getattr(signal, name, None)
            if number is not None and signal.getsignal(number) not in (signal.SIG_IGN, None):
                previous[number] = signal.signal(number, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
        if caught:
            signal.raise_signal(caught[0])


def jsonable(value: Any) -> Any:
    """Numpy arrays and scalars, dataclasses, tuples and paths to plain JSON types; NaN and inf to None.

    A dataclass field whose metadata says ``json=False`` (a model kept for plotting) is left out; a complex
    number becomes ``{"real": ..., "imag": ...}``.

    Parameters
    ----------
    value : object
        What to convert (nested dicts, lists and tuples are walked).

    Returns
    -------
    object
        The same data as dicts, lists, str, int, float, bool and None.

    Examples
    --------
    >>> import numpy as np
    >>> jsonable({"f": np.array([1.0, np.nan]), "k": (1, 2)})
    {'f': [1.0, None], 'k': [1, 2]}
    """
    if is_dataclass(value) and not isinstance(value, type):  # a field with metadata json=False (a model) is left out
        return {f.name: jsonable(getattr(value, f.name)) for f in fields(value) if f.metadata.get("json", True)}
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple | set):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, np.generic):
        return jsonable(value.item())
    if isinstance(value, complex):
        return {"real": jsonable(value.real), "imag": jsonable(value.imag)}
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Path):
        return str(value)
    return value


def write_json(path: str | os.PathLike, data: Any) -> None:
    """Write ``data`` as indented JSON, through :func:`jsonable` (SI numbers, NaN and inf as null).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (replaced when it exists).
    data : object
        What to write (see :func:`jsonable`).
    """
    Path(path).write_text(json.dumps(jsonable(data), indent=2))


def read_text(path: str | os.PathLike, label: str | None = None) -> str:
    """The UTF-8 text of ``path``; a missing, unreadable or binary file is an :class:`InputError` that names it.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read.
    label : str, optional
        How the message names the file (default: its path), e.g. ``"signal file x.csv"``.

    Returns
    -------
    str
        The file's text.

    Raises
    ------
    InputError
        The file is missing, cannot be read, or is not UTF-8 text.
    """
    path = Path(path)
    label = str(path) if label is None else label
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise InputError(f"{label}: is not a UTF-8 text file ({error.reason} at byte {error.start})") from None
    except OSError as error:
        raise InputError(f"{label}: cannot be read ({error.strerror})") from None
