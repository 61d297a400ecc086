"""The hostile corpus (issue 8, item 12): one test per case of `cases.py`.

The cases run as subprocesses (`python -m certify ...`, each in its own folder and session) in a small pool
(CERTIFY_CORPUS_JOBS, default min(2, cores)) started when the first case is reached, longest first; each
test then waits for its own case and judges it. Only the selected cases run (`-k` works as usual); the
cases marked ``slow`` (heavier twins of cases the default suite runs: more signals at the same stages, more
full runs at range ends) run under ``pytest -m slow``. Under
pytest-xdist (the default suite) every case runs in one worker (``--dist loadfile``, pyproject.toml).
"""

from __future__ import annotations

import shutil
from collections import Counter
from concurrent.futures import Future, ThreadPoolExecutor

import pytest

from tests.hostile import runner
from tests.hostile.cases import CASES, by_id

CASE_BY_ID = by_id()


@pytest.fixture(scope="session")
def corpus(request, tmp_path_factory):
    selected = [item.callspec.params["case"] for item in request.session.items
                if item.module is not None and item.module.__name__ == __name__
                and hasattr(item, "callspec") and "case" in item.callspec.params]
    base = tmp_path_factory.mktemp("hostile")
    pool = ThreadPoolExecutor(max_workers=runner.jobs(), thread_name_prefix="hostile")
    futures: dict[str, Future] = {c.id: pool.submit(runner.run_case, c, base) for c in runner.order(selected)}
    try:
        yield futures
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
        if all(f.done() for f in futures.values()):  # a normal end: the servers exit as Python does
            runner.close_servers()
        runner.kill_all()
        pool.shutdown(wait=True)
        shutil.rmtree(base, ignore_errors=True)


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id, marks=[pytest.mark.slow] if c.slow else [])
                                  for c in CASES])
def test_case(case, corpus):
    result = corpus[case.id].result()
    try:
        bad = runner.failures(result)
        assert not bad, runner.explain(result, bad)
    finally:
        runner.cleanup(result)


def test_the_corpus_is_big_enough_and_every_case_is_bounded():
    counts = Counter(c.category for c in CASES)
    assert len(CASES) >= 150, counts
    assert set(counts) == {"spec", "args", "out", "replay", "signal"}
    for c in CASES:
        assert c.expect and 0 < c.bound <= 300 and c.attacks, c.id
    assert len(CASE_BY_ID) == len(CASES)
