"""Sweeps (docs/sweep.md): a base spec certified at every point of a grid or a list of values of its keys,
each point a task on Dask, cached by its resolved spec's hash.

The stages, each returning frozen dataclasses and printing nothing (the CLI prints):
``spec`` (SWEEP.yaml -> `Sweep`), ``plan`` (-> `Plan`: every point's resolved spec and hash), ``execute``
(`connect` to a Dask cluster, `run_points` -> `Run`: each point from the cache or computed), ``table``
(-> a pandas DataFrame: sweep.csv, sweep.parquet) and ``page`` (-> sweep.html with plots, sweep.md).
"""

from .cache import Cache as Cache
from .execute import PointResult as PointResult
from .execute import Run as Run
from .execute import compute_point as compute_point
from .execute import connect as connect
from .execute import run_points as run_points
from .plan import Plan as Plan
from .plan import Point as Point
from .plan import plan as plan
from .spec import Options as Options
from .spec import Sweep as Sweep
from .spec import load_sweep as load_sweep

__all__ = ["Cache", "Options", "Plan", "Point", "PointResult", "Run", "Sweep", "compute_point", "connect",
           "load_sweep", "plan", "run_points"]
