"""The points' cache: FOLDER/HASH/ holds a computed point's spec.yaml, point.json and certificate.json.

A point is looked up by its hash (certify/sweep/plan.py), which covers its resolved spec, the sweep's options
and certify's version, so a cached certificate is the one computing the point again would give (the same
spec gives the same certificate byte for byte, tests/test_determinism.py). Only points that ran are stored: a
failed one is tried again by the next sweep. The files are written whole (`certify.output.replace_files`),
certificate.json last, and a point counts as cached only when its certificate.json reads back as a
certificate of this version: a folder half written by a killed run is computed again.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import __version__
from ..output import replace_files

__all__ = ["Cache", "Cached"]

_HASH = re.compile(r"[0-9a-f]{64}")


@dataclass(frozen=True)
class Cached:
    """A stored point: its certificate (certificate.json's dict) and the seconds its run took."""

    certificate: dict[str, Any]
    seconds: float


class Cache:
    """Points stored under ``folder`` (created on the first store)."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)

    def path(self, digest: str) -> Path:
        if not _HASH.fullmatch(digest):
            raise ValueError(f"not a point's hash: {digest!r}")
        return self.folder / digest

    def load(self, digest: str) -> Cached | None:
        """The stored point of ``digest``, or None (absent, unreadable, or written by another version)."""
        where = self.path(digest)
        try:
            cert = json.loads((where / "certificate.json").read_text(encoding="utf-8"))
            meta = json.loads((where / "point.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(cert, dict) or not isinstance(meta, dict) or meta.get("hash") != digest:
            return None
        if cert.get("tool_version") != __version__ or meta.get("certify") != __version__:
            return None
        seconds = meta.get("seconds")
        return Cached(cert, float(seconds) if isinstance(seconds, (int, float)) else 0.0)

    def store(self, digest: str, spec_text: str, certificate_text: str, seconds: float) -> Path:
        """Write one computed point; returns its folder."""
        where = self.path(digest)
        meta = {"hash": digest, "certify": __version__, "seconds": round(seconds, 3)}
        files = {
            "spec.yaml": spec_text.encode("utf-8"),
            "point.json": (json.dumps(meta, indent=2) + "\n").encode("utf-8"),
            "certificate.json": certificate_text.encode("utf-8"),  # last: it makes the point count
        }
        replace_files(where, files)
        return where
