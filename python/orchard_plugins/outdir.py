"""The output folder of a command, checked and created before any work is done.

``bench``, ``demo``, ``sweep`` and ``analyze`` call :func:`prepare_output_dir` first, so a bad
``--out`` (an existing file, a path under a file, a folder that cannot be written) is a one-line
error before the first episode or the bag is read, never a lost run.
"""
from __future__ import annotations

import os
import pathlib
import tempfile

__all__ = ["OutputDirError", "prepare_output_dir"]


class OutputDirError(ValueError):
    """The output folder cannot be used; the message is one line naming it."""


def prepare_output_dir(path, option: str = "--out") -> pathlib.Path:
    """Create ``path`` (and its parents) if needed and check that a file can be written in it.

    Raises :class:`OutputDirError` with a one-line message naming ``option`` and the path.
    """
    out = pathlib.Path(path)
    if out.exists() and not out.is_dir():
        raise OutputDirError(f"{option} {out}: is a file, not a folder")
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise OutputDirError(f"{option} {out}: {parent} is a file, not a folder")
            break
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputDirError(f"{option} {out}: cannot create the folder "
                             f"({exc.strerror or exc})") from None
    try:
        # A real write (os.access says yes to root even on a read-only mount or in /proc).
        fd, probe = tempfile.mkstemp(prefix=".orchard_write_test_", dir=out)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputDirError(f"{option} {out}: cannot write in the folder "
                             f"({exc.strerror or exc})") from None
    return out
