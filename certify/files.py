"""Reading a file a user names (a spec, a certificate, a counterexample) without being stalled or flooded by
it, and JSON objects whose keys appear once.

`read_regular` opens without blocking and checks the open file itself (not the name, which could be swapped
between a check and the open), so a FIFO or a device named as the file is refused instead of waited on; it
raises one of the `Unreadable` kinds below, and each caller words the refusal for its file.
"""

from __future__ import annotations

import os
import stat
from typing import Any

__all__ = ["DuplicateKey", "IsFolder", "NotRegular", "TooLarge", "Unreadable", "read_regular", "unique_keys"]


class Unreadable(ValueError):
    """The named file is not one to read."""


class IsFolder(Unreadable):
    pass


class NotRegular(Unreadable):
    """A pipe, socket or device: reading it could block forever."""


class TooLarge(Unreadable):
    def __init__(self, limit: int):
        super().__init__(f"it is larger than {limit} bytes")
        self.limit = limit


def read_regular(path: str | os.PathLike[str], limit: int) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    Raises
    ------
    OSError : it cannot be opened or read
    IsFolder, NotRegular, TooLarge : it is not a file to read (checked on the open file descriptor)
    """
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise IsFolder("it is a folder, not a file")
        if not stat.S_ISREG(st.st_mode):
            raise NotRegular("it is not a regular file")
        if st.st_size > limit:
            raise TooLarge(limit)
        f = os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise
    with f:
        data = f.read(limit + 1)  # it may still be growing
    if len(data) > limit:
        raise TooLarge(limit)
    return data


class DuplicateKey(ValueError):
    """A JSON object named ``key`` twice (json keeps the last silently)."""

    def __init__(self, key: str):
        super().__init__(key)
        self.key = key


def unique_keys(pairs: list[tuple[str, Any]]) -> dict:
    """``json.loads(..., object_pairs_hook=unique_keys)``: the object, or `DuplicateKey`."""
    out: dict = {}
    for k, v in pairs:
        if k in out:
            raise DuplicateKey(k)
        out[k] = v
    return out
