"""Benchmark: samples per second of the tool's spatial dynamics (`certify.model.spatial.chain`: M, Vm(q, v)
and G, as `SpatialArm.known_terms` computes them, vectorized over a batch of configurations) against
Pinocchio's Python calls (crba, Coriolis matrix and generalized gravity, one configuration per call), on
random DH arms of 6 and 7 joints, in the same run. Both compute the same numbers (tests/model/spatial checks
them to 1e-10).

Usage: python benchmarks/spatial_dynamics.py [--samples N] [--batch B]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pinocchio as pin

from certify.model.spatial import chain
from certify.model.spatial.pinocchio import pinocchio_chain


def bench(n: int, samples: int, batch: int) -> None:
    rng = np.random.default_rng(n)
    table = chain.DHTable("standard", rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n),
                          rng.uniform(-np.pi, np.pi, n), np.zeros(n))
    masses, coms = rng.uniform(0.5, 10, n), rng.uniform(-0.2, 0.2, (n, 3))
    inertias = np.array([np.diag(rng.uniform(0.05, 0.1, 3)) for _ in range(n)])
    armature, gravity = rng.uniform(0, 0.5, n), np.array([0.0, 0.0, -9.81])
    pi = chain.origin_inertia(masses, coms, inertias)
    q = rng.uniform(-3, 3, (samples, n))
    v = rng.normal(size=(samples, n))
    t = time.perf_counter()
    for s in range(0, samples, batch):
        kin = chain.kinematics(table, q[s:s + batch])
        _, dM = chain.inertia_terms(kin, pi, armature)
        np.einsum("...ijk,...i->...kj", chain.christoffel(dM), v[s:s + batch])
        chain.gravity_torque(kin, pi, gravity)
    t_own = time.perf_counter() - t
    model = pinocchio_chain(table, masses, coms, inertias, armature, gravity)
    data = model.createData()
    m = max(samples // 10, 100)  # Pinocchio's loop on a subset, scaled
    t = time.perf_counter()
    for s in range(m):
        pin.crba(model, data, q[s])
        pin.computeCoriolisMatrix(model, data, q[s], v[s])
        pin.computeGeneralizedGravity(model, data, q[s])
    t_pin = (time.perf_counter() - t) / m * samples
    print(f"{n} joints, {samples} samples (batches of {batch}):")
    us_own, us_pin = 1e6 * t_own / samples, 1e6 * t_pin / samples
    print(f"  certify (vectorized):     {samples / t_own:10.0f} samples/s, {us_own:7.1f} us each")
    print(f"  Pinocchio (Python calls): {samples / t_pin:10.0f} samples/s, {us_pin:7.1f} us each "
          f"(timed on {m})")
    print(f"  ratio certify / Pinocchio: {t_pin / t_own:8.2f} x")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=20_000)
    ap.add_argument("--batch", type=int, default=2_000)
    args = ap.parse_args()
    for n in (6, 7):
        bench(n, args.samples, args.batch)


if __name__ == "__main__":
    main()
