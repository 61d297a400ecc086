"""A DH arm as plain data (the PUMA 560's first two rows and links, a payload): valid, consistent."""

from __future__ import annotations

from typing import Any

DH_ROBOT: dict[str, Any] = {
    "kind": "dh",
    "convention": "standard",
    "gravity": [0, 0, -9.81],
    "joints": [
        {"a": 0.0, "d": 0.6718, "alpha": 1.5708, "offset": 0.0, "limits": [-2.79, 2.79], "armature": 0.78},
        {"a": 0.4318, "d": 0.0, "alpha": 0.0, "armature": [2.0, 2.5]},
    ],
    "links": [
        {"mass": 0.0, "com": [0, 0, 0], "inertia": {"xx": 0.175, "yy": 0.35, "zz": 0.175}},
        {"mass": {"nominal": 17.4, "rel": 0.05}, "com": [-0.3638, 0.006, 0.2275],
         "inertia": {"xx": 0.13, "yy": 0.524, "zz": 0.539, "xy": 0, "xz": 0, "yz": 0}},
    ],
    "payload": {"mass": [0.0, 3.0], "com": [0, 0, 0.05],
                "inertia_per_kg": {"xx": 0.00167, "yy": 0.00167, "zz": 0.00167}},
    "friction": {"viscous": [0.1, 0.1], "coulomb": [0.5, 0.5], "disturbance": 0.1},
}
