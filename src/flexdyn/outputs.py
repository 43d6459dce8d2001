"""Files at the edges: text read with clear errors, a results folder written completely or not at all, JSON.

Results go first into a hidden staging folder beside the target; only when everything has been written are the
files moved into place (``os.replace`` is atomic per file on one file system). A failure half-way leaves the
target as it was.

Examples
--------
>>> import tempfile, pathlib
>>> target = pathlib.Path(tempfile.mkdtemp()) / "out"
>>> with output_folder(target) as staging:
...     _ = (staging / "a.txt").write_text("hello")
>>> (target / "a.txt").read_text()
'hello'
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterator
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError

__all__ = ["jsonable", "output_folder", "read_text", "write_json"]


@contextlib.contextmanager
def output_folder(target: str | os.PathLike) -> Iterator[Path]:
    """Yield a staging folder; on success move its contents into ``target`` (created if needed)."""
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise InputError(f"--out {target}: exists and is not a folder")
    parent = target.resolve().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}-", dir=parent))
    except OSError as error:
        raise InputError(f"--out {target}: cannot write there ({error.strerror})") from None
    try:
        yield staging
        target.mkdir(exist_ok=True)
        for path in sorted(staging.rglob("*")):
            destination = target / path.relative_to(staging)
            if path.is_dir():
                destination.mkdir(exist_ok=True)
            else:
                os.replace(path, destination)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def jsonable(value: Any) -> Any:
    """Numpy arrays and scalars, dataclasses, tuples and paths to plain JSON types; NaN and inf to None.

    Examples
    --------
    >>> import numpy as np
    >>> jsonable({"f": np.array([1.0, np.nan]), "k": (1, 2)})
    {'f': [1.0, None], 'k': [1, 2]}
    """
    if is_dataclass(value) and not isinstance(value, type):
        return jsonable(asdict(value))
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
    """Write ``data`` as indented JSON, through :func:`jsonable` (SI numbers, NaN and inf as null)."""
    Path(path).write_text(json.dumps(jsonable(data), indent=2))


def read_text(path: str | os.PathLike, label: str | None = None) -> str:
    """The UTF-8 text of ``path``; a missing, unreadable or binary file is an :class:`InputError` that names it.

    ``label`` is how the message names the file (default: its path), e.g. ``"signal file x.csv"``.
    """
    path = Path(path)
    label = str(path) if label is None else label
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise InputError(f"{label}: is not a UTF-8 text file ({error.reason} at byte {error.start})") from None
    except OSError as error:
        raise InputError(f"{label}: cannot be read ({error.strerror})") from None
