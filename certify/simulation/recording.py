"""simulation.rrd: the campaign as a rerun recording (file only: no viewer, no network).

Per run, time series of E, S (per joint), ||E||, ||S||, ||y|| and V* with the certified bounds as lines, and
the torques (with their certified bounds when torque limits were given); the worst run's arm drawn moving
(the model's forward kinematics, `Manipulator.joint_positions`); the certificate summary as a Markdown
document. Written with
``send_columns`` (one call per series). Open it with ``rerun simulation.rrd`` (the rerun-sdk CLI), using
the rerun version recorded in certificate.json.
"""

from __future__ import annotations

import hashlib

import numpy as np
import rerun as rr

from ..model.manipulator import Manipulator
from .campaign import Campaign

__all__ = ["write_recording", "RERUN_VERSION"]

RERUN_VERSION = rr.__version__


STRIDE = 3  # every third integrator output sample: 500 points per 10 s run keep the file small


def _series(rec: rr.RecordingStream, path: str, t: np.ndarray, values: np.ndarray) -> None:
    rec.send_columns(
        path,
        indexes=[rr.TimeColumn("sim_time", duration=t[::STRIDE])],
        columns=rr.Scalars.columns(scalars=values[::STRIDE]),
    )


def write_recording(path: str, campaign: Campaign, arm: Manipulator, summary_md: str) -> None:
    """Write the recording to ``path`` (overwriting)."""
    rid = hashlib.sha256(summary_md.encode()).hexdigest()[:16]
    rec = rr.RecordingStream("certify", recording_id=f"certify-{rid}")
    rec.save(path)
    rec.log("summary", rr.TextDocument(summary_md, media_type=rr.MediaType.MARKDOWN), static=True)
    for k, r in enumerate(campaign.runs):
        base = f"runs/{k:03d}"
        _series(rec, f"{base}/norm_E", r.t, r.E_norm)
        _series(rec, f"{base}/norm_S", r.t, np.sqrt((r.S**2).sum(1)))
        _series(rec, f"{base}/norm_y", r.t, r.y_norm)
        _series(rec, f"{base}/V", r.t, r.V)
        _series(rec, f"{base}/bound_envelope_y", r.t, np.full(len(r.t), r.envelope_y))
        _series(rec, f"{base}/bound_level_V", r.t, np.full(len(r.t), r.level))
        _series(rec, f"{base}/bound_ultimate_E", r.t, np.full(len(r.t), campaign.bounds.ultimate_E))
        for j in range(r.torque.shape[1]):
            _series(rec, f"{base}/E/joint{j + 1}", r.t, r.E[:, j])
            _series(rec, f"{base}/S/joint{j + 1}", r.t, r.S[:, j])
            _series(rec, f"{base}/torque/joint{j + 1}", r.t, r.torque[:, j])
            if campaign.bounds.torque is not None:
                bound = np.full(len(r.t), campaign.bounds.torque[j])
                _series(rec, f"{base}/torque/bound_joint{j + 1}", r.t, bound)
        rec.log(f"{base}/label", rr.TextDocument(r.spec.label), static=True)
    w = campaign.worst
    pts = arm.joint_positions(w.q, w.spec.theta)  # (T, n + 1, 3) m: the forward kinematics of the model
    stride = max(len(w.t) // 300, 1)
    for k in range(0, len(w.t), stride):
        rec.set_time("sim_time", duration=float(w.t[k]))
        rec.log("worst_run/arm", rr.LineStrips3D([pts[k]]))
    rec.flush(timeout_sec=10.0)
