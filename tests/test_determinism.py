"""The verdict and every number of a certificate do not depend on how busy the machine is (issue 8, item 10).

The same spec is certified twice, once on an idle machine and once beside a process that keeps a core busy
(with the suite's other worker, both cores); certificate.json, less ``timings_s``, must be identical byte
for byte. The spec makes the branch and bound's box budget bind (an uncertain centre of mass, a tight
tolerance, a small --budget): when the budget was wall-clock seconds, the loaded run stopped with fewer
boxes and a looser bound.

Kept cheap, since it runs certify twice: one link (its gravity constants' searches are the ones the budget
stops; the sampled estimate of a one-link arm costs a fifth of a two-link one's) and the shortest campaign
(2 planned runs of 0.1 s, plus the adversarial search), which is in the certificate and so is compared too.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

from tests._small import ENV

SPEC = """\
name: determinism
description: one-link arm whose branch and bound stops at its box budget
robot:
  kind: planar
  gravity: 9.81
  links:
    - {length: 0.5, mass: [1.5, 2.5], com: {x: [0.2, 0.3], y: [-0.02, 0.02]}, inertia: [0.03, 0.05]}
  payload: {mass: [0.0, 0.5]}
trajectory: {kind: sinusoid, amplitude: [0.4], omega: [1.0]}
controller:
  alpha: 2.0
  Kp: [[300]]
  Kv: [[60]]
initial_error: 0.02
simulation: {duration: 0.1, runs: 2, seed: 1}
"""

HOG = "import time\nend = time.time() + 600\nwhile time.time() < end: pass\n"


def _certify(spec: Path, out: Path) -> dict:
    r = subprocess.run([sys.executable, "-m", "certify", str(spec), "--quiet", "--out", str(out),
                        "--tol", "0.0001", "--budget", "300"], capture_output=True, text=True, timeout=600,
                       env=ENV)
    assert r.returncode in (0, 1), r.stderr
    cert = json.loads((out / "certificate.json").read_text())
    cert.pop("timings_s")
    return cert


def test_the_certificate_does_not_depend_on_machine_load(tmp_path):
    spec = tmp_path / "determinism.yaml"
    spec.write_text(SPEC)
    idle = _certify(spec, tmp_path / "idle")
    hogs = [subprocess.Popen([sys.executable, "-c", HOG])]
    try:
        time.sleep(0.5)
        busy = _certify(spec, tmp_path / "busy")
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    # the budget bound at least one search, so a time budget would have shown here
    assert any(
        "budget" in c["method"] for c in idle["constants"].values() if isinstance(c, dict) and "method" in c
    )
    for cert in (idle, busy):
        cert["command"] = cert["command"].replace("busy", "idle")
    assert json.dumps(idle, indent=2) == json.dumps(busy, indent=2)
