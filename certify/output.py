"""The output folder, changed as a set: everything is written into a fresh private folder beside the target
and swapped into place in one step, so a reader sees the previous run's files or this run's, never a mix.

`Staging.open(target)` checks the target before any computation (it is called right after the spec is read):
not empty, not a file, not the root, not a folder holding files certify did not write, its parent creatable
and writable (proven by creating the private folder there with `tempfile.mkdtemp`: an unpredictable name,
mode 0700, so nobody can plant a symlink in it). `commit()` gives the files and the folder the permissions the
umask asks for and exchanges the private folder with the target (Linux ``renameat2(RENAME_EXCHANGE)``;
elsewhere two renames, during which the target is briefly absent but never mixed), then removes the previous
set. Nothing of a previous run survives that this run did not write. A private folder left behind by a run
that was killed outright (SIGKILL) carries its process id, and the next run beside it removes it.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import os
import shutil
import signal
import tempfile
from pathlib import Path

from .errors import UsageError

__all__ = ["OUTPUT_FILES", "Staging", "replace_files"]

OUTPUT_FILES = ("certificate.json", "report.md", "report.html", "simulation.rrd", "counterexample.json")
_MARK = ".certify-"  # private folders are named .<target>.certify-<pid>-<random>


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _exchange(a: str, b: str) -> bool:
    """Atomically swap two paths (Linux renameat2 with RENAME_EXCHANGE); False where unsupported."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    AT_FDCWD, RENAME_EXCHANGE = -100, 2
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if renameat2(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), b)


def _foreign(folder: Path) -> list[str]:
    """Names in ``folder`` that certify does not write."""
    return sorted(p.name for p in folder.iterdir() if p.name not in OUTPUT_FILES)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class Staging:
    """A private folder where one run's output set is written before it replaces ``target``."""

    def __init__(self, target: Path, private: Path):
        self.target, self.private = target, private
        self.written: list[str] = []

    @classmethod
    def open(cls, out: str, option: str = "--out") -> Staging:
        """Check ``out`` and create the private folder beside it; a `UsageError` (exit 2) if it is
        unusable."""

        def refuse(why: str) -> UsageError:
            return UsageError(f"{option} {out!r}: {why}")

        if out == "":
            raise refuse("an empty path; give the folder to write the certificate and reports into")
        target = Path(os.path.abspath(out))
        if target.parent == target:
            raise refuse("the root folder cannot be replaced; give a folder of its own, e.g. reports/NAME")
        if target.is_symlink():
            raise refuse("is a symbolic link; give the folder it points to")
        if target.exists():
            if not target.is_dir():
                raise refuse("exists and is not a folder")
            try:
                foreign = _foreign(target)
            except OSError as exc:
                raise refuse(f"cannot be read ({exc.strerror})") from None
            if foreign:
                shown = ", ".join(foreign[:3]) + (", ..." if len(foreign) > 3 else "")
                raise refuse(
                    f"holds files certify did not write ({shown}); certify replaces its output folder as a "
                    "whole, so give a new or empty folder"
                )
            if not os.access(target, os.W_OK | os.X_OK):
                raise refuse("is not writable")
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise refuse(f"its parent folder cannot be created ({exc.strerror or exc})") from None
        if not target.parent.is_dir():
            raise refuse("its parent is not a folder")
        cls._sweep(target)
        try:
            private = tempfile.mkdtemp(prefix=f".{target.name}{_MARK}{os.getpid()}-", dir=target.parent)
        except OSError as exc:
            raise refuse(f"cannot write beside it ({exc.strerror or exc})") from None
        return cls(target, Path(private))

    @staticmethod
    def _sweep(target: Path) -> None:
        """Remove private folders that runs killed outright left beside ``target``."""
        prefix = f".{target.name}{_MARK}"
        with contextlib.suppress(OSError):
            for p in target.parent.iterdir():
                if not p.name.startswith(prefix) or not p.is_dir() or p.is_symlink():
                    continue
                pid = p.name[len(prefix):].split("-", 1)[0]
                if pid.isdigit() and int(pid) != os.getpid() and not _alive(int(pid)):
                    shutil.rmtree(p, ignore_errors=True)

    def path(self, name: str) -> Path:
        """Where ``name`` (one of `OUTPUT_FILES`) is written in the private folder."""
        if name not in OUTPUT_FILES:
            raise ValueError(f"not an output file: {name}")
        if name not in self.written:
            self.written.append(name)
        return self.private / name

    def write_text(self, name: str, text: str) -> None:
        with open(self.path(name), "x", encoding="utf-8") as f:
            f.write(text)

    def commit(self) -> list[Path]:
        """Put the set in place of the target (signals held off meanwhile); returns the files written."""
        mask = _umask()
        for name in self.written:
            os.chmod(self.private / name, 0o666 & ~mask)
        os.chmod(self.private, 0o777 & ~mask)
        held = {signal.SIGINT, signal.SIGTERM}
        old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
        try:
            if self.target.is_dir() and not self.target.is_symlink():
                foreign = _foreign(self.target)
                if foreign:  # appeared while certify ran: keep them, and say so
                    raise UsageError(
                        f"--out {str(self.target)!r}: files certify did not write appeared in it during the "
                        f"run ({', '.join(foreign[:3])}); nothing was replaced"
                    )
                if not _exchange(str(self.private), str(self.target)):
                    aside = tempfile.mkdtemp(
                        prefix=f".{self.target.name}{_MARK}{os.getpid()}-", dir=self.target.parent
                    )
                    os.rename(self.target, Path(aside) / "previous")
                    os.rename(self.private, self.target)
                    self.private = Path(aside)
            else:
                os.rename(self.private, self.target)
                self.private = None
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
        self.discard()  # the previous set, now in the private folder's place
        return [self.target / name for name in self.written]

    def discard(self) -> None:
        """Remove the private folder and whatever is in it (a failed or interrupted run)."""
        if self.private is not None:
            shutil.rmtree(self.private, ignore_errors=True)
            self.private = None


def replace_files(folder: Path, files: dict[str, bytes]) -> list[Path]:
    """Write each file to a private one in ``folder`` (created if missing), then rename them all over their
    names, signals held off: a reader sees whole files, and a failure before the renames replaces none.

    For files beside others certify wrote (`certify report` re-renders the reports next to certificate.json
    and simulation.rrd, which stay), where `Staging` would replace the whole folder."""
    folder.mkdir(parents=True, exist_ok=True)
    mask = _umask()
    pending: list[tuple[str, Path]] = []  # (private file, its name)
    try:
        for name, data in files.items():
            fd, tmp = tempfile.mkstemp(prefix=f".{name}.certify-{os.getpid()}-", dir=folder)
            pending.append((tmp, folder / name))
            with open(fd, "wb") as f:
                f.write(data)
            os.chmod(tmp, 0o666 & ~mask)
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        try:
            while pending:
                os.replace(*pending[0])
                pending.pop(0)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
    finally:
        for tmp, _ in pending:  # not renamed: a failure
            with contextlib.suppress(OSError):
                os.unlink(tmp)
    return [folder / name for name in files]
