"""Rigorous constants: enclosures valid in exact arithmetic over the whole operating set (MATH.md section 2).

`rigorous_constants` replaces every sampled constant's ``bound`` by a proven one, in this order:

* m1, m2, m3 (inertia): branch and bound over boxes of the joints M depends on (`certify.bounds.evaluators`).
* c_u, c'_u (Coriolis): the same joints times cube-face direction patches (`certify.bounds.directions`);
  with Taylor forms (spatial arms), c_u's stacked bound over the joints alone and c'_u from c_u's bound.
  Since ``||Vm_u(q, v) v|| <= ||Vm_u(q, v)||``, c_u's bound bounds c'_u too; c'_u is searched only when that
  one misses its tolerance.
* g_u, L_g (gravity) over the joints G depends on; the goal's gravity at one point.
* The feedforward rows of torque limits (`certify.bounds.feedforward`), the trajectory's v_d and lambda3
  (`certify.bounds.trajectory_constants`), the friction terms (`certify.bounds.friction`) and the radii of
  the operating set (`certify.bounds.operating_set.rigorous_radius`).

Every enclosure comes from the manipulator's interval face (`certify.model.enclosures`): parameter
vertices, unknown parts and tight forms are the model's, so this module is the same for every kind of robot.
Every step is outward-rounded (`ival`); matrices are bounded by `certify.bounds.verified`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..model.enclosures import Enclosures
from ..model.manipulator import Manipulator
from ..model.trajectory import DesiredTrajectory
from ..progress import Progress
from ..spec.types import Spec
from .branch_and_bound import BBResult
from .constants import Bound, Constants
from .directions import face_boxes
from .evaluators import (
    L_g_upper,
    c_k_upper,
    c_u_prime_upper,
    c_u_stacked_upper,
    c_u_upper,
    flat_max,
    g_u_upper,
    goal_box,
    m1_lower,
    m2_upper,
    m3_upper,
)
from .feedforward import feedforward_constants
from .friction import friction_constants
from .jobs import BBSettings, Searches, at_a_point
from .operating_set import OperatingSet, rigorous_radius
from .rounding import up
from .trajectory_constants import trajectory_constants
from .verified import vector_norm_upper

__all__ = ["BBSettings", "rigorous_constants", "up"]

_DEFAULT_SETTINGS = BBSettings()  # frozen: one shared default is safe

Boxes = dict[str, tuple[np.ndarray, ...]]


def _joint_names(joints) -> list[str]:
    return [f"q{j + 1}" for j in joints]


def _starting_boxes(enc: Enclosures, joint_box: np.ndarray) -> Boxes:
    """The searches' starting boxes, built once: the inertial joints' box, the gravity joints' box, and the
    inertial joints times each whole cube face (lo, hi, faces); and the same two over half the inertial box
    when the arm is its own mirror image (`_half`), for the searches of M_u's and Vm_u's extremes."""
    inertial, gravity = list(enc.inertial_joints), list(enc.gravity_joints)
    mlo, mhi = joint_box[inertial, 0][None, :], joint_box[inertial, 1][None, :]
    hlo, hhi = _half(enc, mlo, mhi)
    return {
        "inertial": (mlo, mhi),
        "gravity": (joint_box[gravity, 0][None, :], joint_box[gravity, 1][None, :]),
        "faces": face_boxes(mlo, mhi, enc.n),
        "inertial_half": (hlo, hhi),
        "faces_half": face_boxes(hlo, hhi, enc.n),
    }


def _half(enc: Enclosures, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Half the inertial box Q, when that is enough: if the arm is its own mirror image
    (`Enclosures.mirror_symmetric`: M_u(-q) = M_u(q), Vm_u(-q, v) = -Vm_u(q, v), the parameter box mapped onto
    itself) and Q = -Q, then every value of lambda(M), ||M_u||, ||Vm_u(q, v)|| and ||Vm_u(q, v) v|| on Q is
    taken on ``Q+ = {q in Q: q_j >= 0}`` (q or -q is in it), j the widest joint; otherwise Q itself."""
    if not (enc.mirror_symmetric and lo.shape[1] and np.array_equal(lo, -hi)):
        return lo, hi
    j = int(np.argmax(hi[0] - lo[0]))
    if not hi[0, j] > 0:
        return lo, hi
    lo = lo.copy()
    lo[0, j] = 0.0
    return lo, hi


MIRROR_NOTE = "; over half the joint box (the arm is its own mirror image: q -> -q)"


def _note(boxes: Boxes) -> str:
    """What the method of a search over ``inertial_half`` says of its box."""
    return "" if np.array_equal(boxes["inertial_half"][0], boxes["inertial"][0]) else MIRROR_NOTE


def _inertia(
    enc: Enclosures, boxes: Boxes, sampled: Constants, searches: Searches
) -> tuple[Bound, Bound, Bound]:
    """m1 (a lower bound: the search runs on -lambda_min), m2, m3."""
    lo, hi = boxes["inertial_half"]
    note = _note(boxes)
    tight = enc.tight_forms()
    q = _joint_names(enc.inertial_joints)
    m1 = searches.run("m1", m1_lower(enc, tight, (lo, hi)), lo, hi, [0], sampled.m1, sign=-1.0, names=q,
                      note=note + getattr(tight, "note", ""))
    m2 = searches.run("m2", m2_upper(enc, (lo, hi)), lo, hi, [0], sampled.m2, names=q, note=note)
    m3 = searches.run("m3", m3_upper(enc, (lo, hi)), lo, hi, [0], sampled.m3, names=q, note=note)
    return m1, m2, m3


def _coriolis(enc: Enclosures, boxes: Boxes, sampled: Constants, searches: Searches) -> tuple[Bound, Bound]:
    """c_u, then c'_u capped by c_u's bound (c'_u <= c_u): the two most expensive searches. With Taylor
    forms, c_u's search runs over the inertial joints alone (the stacked bound holds for every direction)
    and c'_u takes c_u's bound (a search over direction patches too would double the dimension)."""
    if enc.affine_forms:
        lo, hi = boxes["inertial"]
        c_u = searches.run("c_u", c_u_stacked_upper(enc, (lo, hi)), lo, hi, [0], sampled.c_u,
                           names=_joint_names(enc.inertial_joints))
        s = sampled.c_u_prime
        value = max(c_u.bound, s.sampled)
        gap = (value / s.sampled - 1) * 100 if s.sampled else 0.0
        c_up = Bound(s.sampled, value, True, f"c_u's bound (c'_u <= c_u), gap {gap:.3g} %", s.argmax,
                     s.evaluations)
        return c_u, c_up
    lo, hi, faces = boxes["faces_half"]
    note = _note(boxes)
    names = _joint_names(enc.inertial_joints) + [f"the direction patch's coordinate {k + 1}"
                                                 for k in range(lo.shape[1] - len(enc.inertial_joints))]
    c_u = searches.run("c_u", c_u_upper(enc, enc.tight_forms(), known=sampled.c_u.sampled), lo, hi, faces,
                       sampled.c_u, names=names, note=note)
    c_up = searches.run("c_u_prime", c_u_prime_upper(enc), lo, hi, faces, sampled.c_u_prime, cap=c_u.bound,
                        capped_by="c_u's bound (c'_u <= c_u)", names=names, note=note)
    return c_u, c_up


def _gravity(enc: Enclosures, boxes: Boxes, goal: np.ndarray | None, measured: bool, sampled: Constants,
             searches: Searches) -> tuple[Bound, Bound, Bound | None]:
    """g_u (less G_u(goal) when the goal's gravity is measured), L_g, and ||G_u(goal)|| at the goal."""
    lo, hi = boxes["gravity"]
    q = _joint_names(enc.gravity_joints)
    g_u = searches.run("g_u", g_u_upper(enc, goal if measured else None, (lo, hi)), lo, hi, [0], sampled.g_u,
                       names=q)
    L_g = searches.run("L_g", L_g_upper(enc, (lo, hi)), lo, hi, [0], sampled.L_g, names=q)
    goal_gravity = sampled.goal_gravity
    if goal is not None:
        at = goal_box(enc, goal, 1)
        Gg = enc.G_u(at, at)
        val = float(flat_max(vector_norm_upper([Gg[..., k] for k in range(enc.n)]))[0])
        how = "interval arithmetic at the goal, every parameter vertex"
        goal_gravity = at_a_point("goal_gravity", val, sampled.goal_gravity, how, searches.settings.floor)
    return g_u, L_g, goal_gravity


def rigorous_constants(
    spec: Spec,
    arm: Manipulator,
    trajectory: DesiredTrajectory,
    opset: OperatingSet,
    sampled: Constants,
    *,
    settings: BBSettings = _DEFAULT_SETTINGS,
    progress: Progress | None = None,
) -> tuple[Constants, dict[str, BBResult]]:
    """Replace every constant's ``bound`` by a rigorous enclosure (keeping ``sampled``); returns the
    branch-and-bound statistics per constant too."""
    say = progress or (lambda _m: None)
    enc = arm.enclosures()
    searches = Searches(settings, say, enc.method_note)
    boxes = _starting_boxes(enc, opset.joint_box)
    goal = trajectory.goal
    measured = spec.controller.gravity_at_goal == "measured" and goal is not None

    m1, m2, m3 = _inertia(enc, boxes, sampled, searches)
    c_u, c_up = _coriolis(enc, boxes, sampled, searches)
    g_u, L_g, goal_gravity = _gravity(enc, boxes, goal, measured, sampled, searches)
    feedforward = (
        feedforward_constants(enc, trajectory, boxes, sampled, searches) if sampled.feedforward else {}
    )
    c_k = None
    if sampled.c_k is not None:  # Theorem 1's shifted function (`Constants.c_k`)
        lo, hi = boxes["inertial"]
        c_k = searches.run("c_k", c_k_upper(enc), lo, hi, [0], sampled.c_k,
                           names=_joint_names(enc.inertial_joints))
    v_d, lam3 = trajectory_constants(trajectory, sampled, settings)
    f_d, f_s, t_d = friction_constants(arm.box, spec.robot.friction, sampled)
    out = replace(
        sampled,
        m1=m1, m2=m2, m3=m3, c_u=c_u, c_u_prime=c_up, g_u=g_u, L_g=L_g,
        v_d=v_d, lambda3=lam3, f_d=f_d, f_s=f_s, t_d=t_d,
        goal_gravity=goal_gravity,
        feedforward=feedforward,
        c_k=c_k,
        radius=rigorous_radius(spec.robot, trajectory, sampled.radius, goal=False),
        rest_radius=rigorous_radius(spec.robot, trajectory, sampled.rest_radius, goal=True),
    )
    return out, searches.stats
