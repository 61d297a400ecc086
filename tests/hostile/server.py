"""A long-lived `certify` process that runs corpus cases one after another (started by `runner.py`).

Starting Python and importing certify for each of ~250 cases cost more than the cases themselves; this process
imports certify once and then, per request, does what ``python -m certify ARGS`` does in a fresh process: the
case folder as working directory, the case's umask, file descriptors 1 and 2 redirected to the case's own
files (so forked workers write there too), ``certify.cli.main(ARGS)`` with ``SystemExit`` turned into the exit
code and any escaping exception printed as Python would print it (a traceback, which the corpus forbids).

Protocol: one JSON request per line on fd ``argv[1]`` (``{"cwd", "args", "umask", "stdout", "stderr"}``), one
JSON answer per line on fd ``argv[2]`` (``{"rc"}``). Run as a script: it needs nothing but certify.
"""

from __future__ import annotations

import io
import json
import os
import sys
import traceback


def _streams() -> tuple[io.TextIOWrapper, io.TextIOWrapper]:
    """Text streams on fds 1 and 2 with what a fresh interpreter would have for a pipe: UTF-8, strict on
    stdout, backslashreplace on stderr."""
    out = io.TextIOWrapper(io.FileIO(1, "w", closefd=False), encoding="utf-8", errors="strict",
                           write_through=True)
    err = io.TextIOWrapper(io.FileIO(2, "w", closefd=False), encoding="utf-8", errors="backslashreplace",
                           write_through=True)
    return out, err


def _run(req: dict) -> int:
    from certify import cli

    flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC
    fo, fe = os.open(req["stdout"], flags, 0o600), os.open(req["stderr"], flags, 0o600)
    saved = os.dup(1), os.dup(2)
    os.dup2(fo, 1)
    os.dup2(fe, 2)
    os.close(fo)
    os.close(fe)
    sys.stdout, sys.stderr = _streams()
    here = os.getcwd()
    mask = os.umask(req["umask"])
    try:
        os.chdir(req["cwd"])
        try:
            rc = cli.main(req["args"])
        except SystemExit as exc:
            if exc.code is None or isinstance(exc.code, int):
                rc = exc.code or 0
            else:  # SystemExit("message"): Python prints it and exits 1
                print(exc.code, file=sys.stderr)
                rc = 1
        except BaseException:  # what an uncaught exception does to a fresh process
            traceback.print_exc()
            rc = 1
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])
        sys.stdout, sys.stderr = sys.__stdout__, sys.__stderr__
        os.umask(mask)
        os.chdir(here)
    return int(rc)


def main() -> None:
    requests = os.fdopen(int(sys.argv[1]), "r", encoding="utf-8")
    answers = os.fdopen(int(sys.argv[2]), "w", encoding="utf-8")
    import certify.cli  # noqa: F401  (imported once, before the first case)

    for line in requests:
        rc = _run(json.loads(line))
        answers.write(json.dumps({"rc": rc}) + "\n")
        answers.flush()


if __name__ == "__main__":
    main()
