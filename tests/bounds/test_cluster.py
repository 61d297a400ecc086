"""Branch and bound on a Dask cluster (`certify.cluster`, BBSettings.scheduler): the same bounds as on this
machine's forked workers, the batches really evaluated by the cluster's workers, and a scheduler that cannot
be reached said in one line (exit 2 at the command line), not a hang or a traceback."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from certify import cluster
from certify.bounds import Budget, estimate_constants, operating_set
from certify.bounds.rigorous import BBSettings, rigorous_constants
from certify.errors import UsageError
from certify.model import desired_trajectory, manipulator_for
from certify.spec import load_spec
from tests.conftest import ROOT

distributed = pytest.importorskip("distributed")


def _tasks_run(client) -> int:
    """How many chunks (tasks named `certify.cluster.TASK_PREFIX`) the cluster's scheduler has seen."""
    def count(dask_scheduler, prefix=cluster.TASK_PREFIX):
        tp = dask_scheduler.task_prefixes.get(prefix)
        return 0 if tp is None else int(sum(tp.state_counts.values()))

    return client.run_on_scheduler(count)


@pytest.fixture(scope="module")
def local_cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as c:
        yield c


def _problem(name: str):
    spec = load_spec(ROOT / "problems" / f"{name}.yaml")
    arm = manipulator_for(spec.robot)
    traj = desired_trajectory(spec.trajectory, spec.robot.n)
    opset = operating_set(spec.robot, traj)
    return spec, arm, traj, opset, estimate_constants(spec, arm, traj, opset, budget=Budget.fast(), seed=0)


def test_the_cluster_gives_the_same_bounds_as_this_machine(local_cluster):
    spec, arm, traj, opset, sampled = _problem("planar2-payload")
    here, _ = rigorous_constants(spec, arm, traj, opset, sampled, settings=BBSettings(workers=1))
    client = cluster.connect(local_cluster.scheduler_address)
    before = _tasks_run(client)
    there, _ = rigorous_constants(spec, arm, traj, opset, sampled,
                                  settings=BBSettings(scheduler=local_cluster.scheduler_address))
    assert _tasks_run(client) > before, "no batch went to the cluster"
    compared = 0
    for f in dataclasses.fields(here):
        a, b = getattr(here, f.name), getattr(there, f.name)
        if hasattr(a, "bound"):
            assert (a.bound, a.method) == (b.bound, b.method), f.name
            compared += 1
    assert compared >= 10


def test_chunks_keep_the_order_and_can_fail(local_cluster):
    rows = np.arange(1000.0)
    chunks = cluster.Chunks(lambda a, b: a * 2 + b[:, 0], local_cluster.scheduler_address)
    with chunks:
        got = chunks(rows, np.ones((1000, 2)))
    assert np.array_equal(got, rows * 2 + 1)
    assert not np.array_equal(got, (rows * 2 + 1)[::-1])  # the comparison sees an order change
    with pytest.raises(KeyError):  # a chunk's error reaches the caller as itself
        cluster.Chunks(lambda a: a if a[0] < 500 else {}[1], local_cluster.scheduler_address)(rows)


def test_a_scheduler_that_cannot_be_reached_is_a_usage_error(monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 1)
    with pytest.raises(UsageError, match=r"--scheduler tcp://127\.0\.0\.1:9: cannot reach"):
        cluster.connect("tcp://127.0.0.1:9")


def _point(address: str, k: float) -> float:
    """A task that sends chunks to its own cluster, as a sweep's point does with its branch and bound."""
    return float(cluster.Chunks(lambda a: a * k, address)(np.arange(1000.0)).sum())


def test_tasks_that_send_chunks_to_their_own_cluster_do_not_deadlock(local_cluster):
    # two one-thread workers, both busy with a point that waits for chunks: without worker_client handing the
    # threads back, no chunk could run and this would hang (the timeout makes that a failure)
    client = cluster.connect(local_cluster.scheduler_address)
    futures = [client.submit(_point, local_cluster.scheduler_address, k, pure=False) for k in (1.0, 2.0)]
    assert [f.result(timeout=60) for f in futures] == [499500.0, 999000.0]


def test_the_command_line_refuses_a_scheduler_that_does_not_answer(tmp_path, monkeypatch, capsys):
    from certify import cli
    from tests._small import ONE_LINK, write

    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 1)
    code = cli.main([write(tmp_path, ONE_LINK).as_posix(), "--out", str(tmp_path / "out"), "--quiet",
                     "--scheduler", "tcp://127.0.0.1:9"])
    err = capsys.readouterr().err
    assert code == 2 and "--scheduler tcp://127.0.0.1:9: cannot reach" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()  # refused before anything was written


def test_the_command_line_hands_the_scheduler_to_the_branch_and_bound(tmp_path, monkeypatch, local_cluster):
    from certify import cli, pipeline
    from tests._small import ONE_LINK, write

    seen = []
    real = pipeline.run

    def run(spec, **kw):
        seen.append(kw["settings"].scheduler)
        return real(spec, **kw)

    monkeypatch.setattr(pipeline, "run", run)
    address = local_cluster.scheduler_address
    code = cli.main([write(tmp_path, ONE_LINK).as_posix(), "--out", str(tmp_path / "out"), "--quiet",
                     "--no-simulate", "--scheduler", address])
    assert code == 0 and seen == [address]
