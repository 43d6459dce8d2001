"""Write a folder of results completely or not at all.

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
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import InputError

__all__ = ["output_folder"]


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
