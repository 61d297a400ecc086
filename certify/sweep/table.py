"""Run -> the sweep's table (a pandas DataFrame, written as sweep.csv and sweep.parquet): one row per point.

Columns, in order: ``point`` (its index, from 1), one column per swept key (named by its key path: a number
as a float, a path or a list of numbers as text), ``status`` ("ok": the point ran, whatever its verdict;
"failed": it did not, ``reason`` says why), ``verdict``, ``passed`` (certified and every requirement met:
what `certify` would exit 0 on), ``holds`` (Theorem 1 holds), ``xi1``, ``ultimate_bound_E`` (rad),
``region_of_attraction_y``, ``theorem2_holds``, ``alpha``, ``Kp_eig_min``, ``Kp_eig_max``, ``Kv_eig_min``,
``Kv_eig_max`` (the gains' eigenvalues), ``torque_bound[i]`` per joint (N m) and ``torque_within_limits`` when
a point has torque limits, ``reason`` (the verdict's reason, or why the point failed), ``cached``,
``seconds`` (the point's run; a cached point's stored run) and ``hash`` (its cache key). A value a point does
not have (a failed point's numbers, a bound Theorem 1 does not give) is empty (NaN, or null in Parquet).
"""

from __future__ import annotations

import io
import json
from decimal import Decimal
from typing import Any

import numpy as np
import pandas as pd

from .execute import PointResult, Run

__all__ = ["LOST", "category", "csv_bytes", "parquet_bytes", "table"]

LOST = "not_certified"


def category(r: PointResult) -> str:
    """How a point is drawn and counted: "failed" (it did not run), "lost" (not certified: Theorem 1 does not
    hold, or the campaign refuted or could not confirm it), "certified", "estimated" (it holds on sampled
    constants: --fast)."""
    if r.status != "ok" or r.certificate is None:
        return "failed"
    verdict = r.certificate.get("verdict")
    return "lost" if verdict == LOST else str(verdict)


def _swept(value: Any) -> Any:
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, Decimal)):
        return float(value)
    if isinstance(value, tuple):
        return json.dumps([_swept(v) for v in value])
    return str(value)


def _eig(matrix: Any) -> tuple[float, float]:
    if matrix is None:
        return (np.nan, np.nan)
    e = np.linalg.eigvalsh(np.array(matrix, float))
    return float(e.min()), float(e.max())


def _number(x: Any) -> float:
    return float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) else np.nan


def _row(r: PointResult, keys: tuple[str, ...], joints: int) -> dict[str, Any]:
    values = dict(r.point.values)
    row: dict[str, Any] = {"point": r.point.index}
    for k in keys:
        row[k] = _swept(values[k]) if k in values else None
    c = r.certificate or {}
    t1, t2, ctrl = c.get("theorem1") or {}, c.get("theorem2") or {}, c.get("controller") or {}
    kp, kv = _eig(ctrl.get("Kp")), _eig(ctrl.get("Kv"))
    row.update({
        "status": r.status,
        "verdict": c.get("verdict"),
        "passed": c.get("passed") if c else None,
        "holds": t1.get("holds") if t1 else None,
        "xi1": _number(t1.get("xi1")),
        "ultimate_bound_E": _number(t1.get("ultimate_bound_E")),
        "region_of_attraction_y": _number(t1.get("region_of_attraction_y")),
        "theorem2_holds": t2.get("holds") if t2 else None,
        "alpha": _number(ctrl.get("alpha")),
        "Kp_eig_min": kp[0], "Kp_eig_max": kp[1], "Kv_eig_min": kv[0], "Kv_eig_max": kv[1],
    })
    if joints:
        torque = t1.get("torque") or {}
        bound = torque.get("bound") or []
        for i in range(joints):
            row[f"torque_bound[{i}]"] = _number(bound[i]) if i < len(bound) else np.nan
        row["torque_within_limits"] = torque.get("within_limits") if torque else None
    row.update({"reason": r.reason if r.status != "ok" else c.get("reason", ""), "cached": r.cached,
                "seconds": round(r.seconds, 3), "hash": r.point.hash})
    return row


def table(run: Run, keys: tuple[str, ...]) -> pd.DataFrame:
    """The sweep's table: one row per point of ``run`` in order, the columns of the module's docstring."""
    joints = max((len(((r.certificate or {}).get("theorem1") or {}).get("torque", {}).get("bound") or [])
                  for r in run.results if ((r.certificate or {}).get("theorem1") or {}).get("torque")),
                 default=0)
    df = pd.DataFrame([_row(r, keys, joints) for r in run.results])
    for col in ("passed", "holds", "theorem2_holds") + (("torque_within_limits",) if joints else ()):
        df[col] = df[col].astype("boolean")
    df["cached"] = df["cached"].astype(bool)
    for col in ("status", "verdict", "reason", "hash"):
        df[col] = df[col].astype("string")
    for k in keys:
        if df[k].map(lambda v: v is None or isinstance(v, float)).all():
            df[k] = df[k].astype(float)
        else:
            df[k] = df[k].astype("string")
    return df


def csv_bytes(df: pd.DataFrame) -> bytes:
    """sweep.csv: a header line, then one line per point; floats as Python prints them (the shortest text that
    reads back to the same double), empty where there is no value."""
    return df.to_csv(index=False, lineterminator="\n").encode("utf-8")


def parquet_bytes(df: pd.DataFrame) -> bytes:
    """sweep.parquet (pyarrow): the same table, its types kept (booleans, nullable values)."""
    buf = io.BytesIO()
    df.to_parquet(buf, engine="pyarrow", index=False)
    return buf.getvalue()
