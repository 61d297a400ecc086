"""One base error with a stable slug, one subclass per stage (STYLE.md, "Errors people can act on").

Only `certify.cli` catches these and maps them to exit codes (SPEC.md section 3):
`SpecError` and `UsageError` -> 2, `SolverFailure` / `InternalError` -> 3.
"""

from __future__ import annotations

__all__ = ["CertifyError", "SpecError", "UsageError", "SolverFailure", "InternalError"]


class CertifyError(Exception):
    """Base of every error `certify` raises on purpose; `slug` is stable for scripts."""

    slug = "certify-error"


class SpecError(CertifyError):
    """The spec is invalid or unreadable.

    Parameters
    ----------
    file : the spec's path as the user gave it
    path : the key path inside the spec, e.g. ``robot.links[1].mass`` ("" for the whole file)
    message : what is wrong and what was expected
    value : the offending value, shown when given
    """

    slug = "invalid-spec"

    def __init__(self, file: str, path: str, message: str, value: object = ..., hint: str | None = None):
        self.file = file
        self.path = path
        self.message = message
        self.value = value
        self.hint = hint
        super().__init__(str(self))

    def __str__(self) -> str:
        where = f"{self.file}: {self.path}" if self.path else f"{self.file}"
        text = f"{where}: {self.message}"
        if self.value is not ...:
            shown = repr(self.value)
            if len(shown) > 80:
                shown = shown[:77] + "..."
            text += f" (got {shown})"
        if self.hint:
            text += f"; {self.hint}"
        return text


class UsageError(CertifyError):
    """The command line asks for something that cannot be done (an unusable --out, check without gains)."""

    slug = "usage-error"


class SolverFailure(CertifyError):
    """A numerical solver failed in a way that leaves the question undecided."""

    slug = "solver-failure"


class InternalError(CertifyError):
    """A bug or an impossible state: the question is undecided."""

    slug = "internal-error"
