"""report.md from certificate.json's data (the report never looks inside the pipeline's objects).

GitHub-flavoured Markdown, fit for a pull-request comment: verdict first, then the constants, the Lemma and
the theorems with numbers, the synthesis and the baseline of [6]. Every string from the certificate goes
through certify.report.text (user text is escaped or fenced, control characters neutralised), so it cannot
change the document's structure; only the tool's own markup is left as written.
"""

from __future__ import annotations

from .text import md_code, md_inline, md_paragraphs
from .text import row as _row

__all__ = ["render_markdown", "render_summary"]


def _f(x, digits: int = 4) -> str:
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float)):
        return f"{x:.{digits}g}"
    return str(x)


def _matrix(K) -> str:
    if K is None:
        return "—"
    return "[" + "; ".join(", ".join(_f(v, 6) for v in row) for row in K) + "]"


VERDICT_WORDS = {
    "certified": "CERTIFIED",
    "not_certified": "NOT CERTIFIED",
    "estimated": "ESTIMATED (not a proof)",
}

CONSTANT_ROWS = [
    ("m1", "inf lambda_min(M) (a lower bound)"),
    ("m2", "sup lambda_max(M)"),
    ("m3", "sup ||M - M_k||"),
    ("lambda3", "sup ||qdd_d||"),
    ("v_d", "sup ||qd_d||"),
    ("c_u", "sup ||Vm_u(q, v)||, ||v|| = 1"),
    ("c_u_prime", "sup ||Vm_u(q, v) v||, ||v|| = 1"),
    ("g_u", "sup ||G_u||"),
    ("L_g", "sup ||dG_u/dq||"),
    ("f_d", "max |Fd - Fd_k|"),
    ("f_s", "||Coulomb bounds||"),
    ("t_d", "disturbance bound"),
]


def _gap(c: dict, lower: bool = False) -> str:
    """bound/sampled - 1 for sups, 1 - bound/sampled for the inf m1: how much the proof gives away."""
    b, s = c.get("bound"), c.get("sampled")
    if b is None or s is None or s == 0:
        return "—"
    return f"{(1 - b / s if lower else b / s - 1) * 100:.2g} %"


def _verdict(cert: dict) -> str:
    return md_inline(VERDICT_WORDS.get(cert["verdict"], cert["verdict"]))


def render_summary(cert: dict) -> str:
    """The short form for a CI log or a pull-request comment: verdict, requirements, the key numbers."""
    t1, t2, b = cert.get("theorem1") or {}, cert.get("theorem2") or {}, cert["baseline"]
    L = [f"**certify {md_inline(cert['name'])}: {_verdict(cert)}** — {md_inline(cert['reason'])}", ""]
    L.append(_row("quantity", "value"))
    L.append("|---|---|")
    L.append(_row("ultimate bound on ||E|| (rad)", _f(t1.get("ultimate_bound_E"))))
    L.append(_row("margin xi1", _f(t1.get("xi1"))))
    L.append(_row("Theorem 2", "holds" if t2.get("holds") else ("not applicable" if not t2.get("applicable") else "fails")))
    L.append(_row("baseline [6] xi1", _f(b.get("xi1"))))
    sim = cert["simulation"]
    L.append(_row("simulation", f"{sim['runs']} runs, confirmed: {_f(sim['confirmed'])}" if sim["runs"] else "not run"))
    for r in cert["requirements"]:
        L.append(_row(f"requirement {r['name']}", f"{_f(r['achieved'])} (required {_f(r['required'])}): "
                      + ("met" if r["met"] else "NOT met")))
    return "\n".join(L) + "\n"


def render_markdown(cert: dict) -> str:
    """The whole report.md text for one certificate."""
    L: list[str] = []
    t1, t2, base = cert.get("theorem1"), cert.get("theorem2"), cert["baseline"]
    ctrl = cert.get("controller")
    L.append(f"# certify: {md_inline(cert['name'])}")
    description = md_paragraphs(cert.get("description") or "")
    if description:
        L.append(f"\n{description}")
    L.append(f"\n**Verdict: {_verdict(cert)}** — {md_inline(cert['reason'])}")
    if cert["verdict"] == "estimated":
        L.append(
            "\n> The constants below are the best values seen by sampling, not rigorous enclosures. The theorem "
            "numbers are exact consequences of those values, so they are an estimate of what a proof would give."
        )
    if cert["requirements"]:
        L.append("\n| requirement | required | achieved | met |\n|---|---|---|---|")
        for r in cert["requirements"]:
            L.append(_row(r["name"], _f(r["required"]), _f(r["achieved"]), _f(r["met"])))

    L.append("\n## Controller (paper eq. 14)")
    if ctrl is None:
        L.append("\nNo gains: synthesis found no design within the limits.")
    else:
        L.append(f"\n- source: {md_inline(ctrl['source'])}\n- alpha = {_f(ctrl['alpha'], 6)}")
        L.append(f"- Kp = {_matrix(ctrl['Kp'])}\n- Kv = {_matrix(ctrl['Kv'])}")

    L.append("\n## Uncertain parameters\n\n| parameter | nominal (controller) | range (true robot) |\n|---|---|---|")
    for name, p in cert["operating_set"]["parameters"].items():
        L.append(_row(md_code(name), _f(p["nominal"], 6), f"[{_f(p['lo'], 6)}, {_f(p['hi'], 6)}]"))
    r = cert["operating_set"]["joint_limit_radius_E"]
    L.append(
        "\nJoint angles range over "
        + ", ".join(f"q{i + 1} in [{_f(lo, 6)}, {_f(hi, 6)}]" for i, (lo, hi) in enumerate(cert["operating_set"]["joint_box"]))
        + " rad"
        + (f"; the trajectory keeps ||E|| < {_f(r)} rad inside the joint limits." if r is not None else ".")
    )

    L.append("\n## Constants of the Lemma (MATH.md section 2)")
    L.append("\n| constant | meaning | sampled | bound used | gap | rigorous | how |\n|---|---|---|---|---|---|---|")
    consts = cert["constants"]
    for key, meaning in CONSTANT_ROWS:
        c = consts[key]
        L.append(_row(key, meaning, _f(c["sampled"], 6), _f(c["bound"], 6), _gap(c, key == "m1"), _f(c["rigorous"]), c["method"]))
    if "beta0" in consts:
        L.append("\nThe bounds (13) at this alpha: ||N_u|| <= beta0 + beta1 ||y|| + beta2 ||y||^2, "
                 "||Vm_u|| <= beta3 + beta4 ||y||.\n\n| | sampled | bound used |\n|---|---|---|")
        for k in ("beta0", "beta1", "beta2", "beta3", "beta4"):
            L.append(_row(k, _f(consts[k]["sampled"], 6), _f(consts[k]["bound"], 6)))

    if t1 is not None:
        L.append("\n## Lemma (16) and Theorem 1 (uniform ultimate boundedness)")
        L.append(
            f"\n- s3 = min(alpha lambda_min(Kp), lambda_min(Kv)) = {_f(t1['s3'], 6)}; "
            f"lambda2 = {_f(t1['lambda2'], 6)}"
        )
        L.append(
            f"- xi0 = beta0 + lambda3 m3 = {_f(t1['xi0'], 6)}; xi1 = s3 - beta3 - lambda2 m3 - beta1 = "
            f"{_f(t1['xi1'], 6)}; xi2 = beta4 + beta2 = {_f(t1['xi2'], 6)}"
        )
        L.append(
            f"- V*dot <= ||y|| ({_f(t1['xi0'])} - {_f(t1['xi1'])} ||y|| + {_f(t1['xi2'])} ||y||^2) (16b); "
            f"roots r1 = {_f(t1['r1'], 6)}, r2 = {_f(t1['r2'], 6)}"
        )
        L.append(f"- lambda_L = {_f(t1['lambda_L'], 6)}, lambda_U = {_f(t1['lambda_U'], 6)} (16a)")
        L.append(f"- **holds: {_f(t1['holds'])}**")
        L.append(
            f"- ultimate bound: ||E|| <= **{_f(t1['ultimate_bound_E'])} rad**, ||y|| <= {_f(t1['ultimate_bound_y'])}"
        )
        L.append(
            f"- region of attraction: ||y(0)|| < {_f(t1['region_of_attraction_y'])}; initial_error "
            f"{_f(cert.get('initial_error'))} covered: {_f(t1['initial_error_covered'])}"
        )
        L.append(f"- envelope for all t: ||y(t)|| <= {_f(t1['envelope_y'])}")
        if t1.get("torque"):
            tq = t1["torque"]
            L.append(
                f"- torque over the certified set (||E|| <= {_f(tq['E_max'])}, ||S|| <= {_f(tq['S_max'])}): "
                + ", ".join(f"|T{i + 1}| <= {_f(b)} (limit {_f(lim)})" for i, (b, lim) in enumerate(zip(tq["bound"], tq["limits"])))
            )
        for reason in t1["reasons"]:
            L.append(f"- note: {md_inline(reason)}")

    if t2 is not None:
        L.append("\n## Theorem 2 (asymptotic stability)")
        L.append("\n| condition | met | why not |\n|---|---|---|")
        for c in t2.get("conditions", []):
            L.append(_row(c["text"], _f(c["met"]), c["why"] or ""))
        if not t2["applicable"]:
            L.append("\nNot applicable.")
        else:
            L.append(
                f"\nApplicable (the trajectory comes to rest, the gravity at the goal is known, F = 0).\n\n"
                f"- xi1* = s3 - lambda2 m3 - L_g = {_f(t2['xi1'], 6)} (L_g = {_f(t2['L_g'], 6)}); "
                f"xi2* = {_f(t2['xi2'], 6)}\n- basin at rest: ||y|| < {_f(t2['region_of_attraction_y'])}; "
                f"caught when the motion stops: {_f(t2['caught'])}\n- **holds: {_f(t2['holds'])}**"
            )
            for reason in t2["reasons"]:
                L.append(f"- note: {md_inline(reason)}")

    syn = cert.get("synthesis")
    if syn is not None:
        L.append("\n## Synthesis")
        L.append(f"\nObjective: {md_inline(syn['objective'])}. {len(syn['alpha_search'])} values of alpha tried.")
        rc = syn.get("recheck")
        if rc:
            L.append(
                f"\nIndependent re-check ({md_inline(rc['method'])}): lambda_min(Kp) >= {_f(rc['Kp_lambda_min'], 8)}, "
                f"lambda_min(Kv) >= {_f(rc['Kv_lambda_min'], 8)}, kp_max - lambda_max(Kp) >= "
                f"{_f(rc['kp_limit_margin'], 3)}, kv_max - lambda_max(Kv) >= {_f(rc['kv_limit_margin'], 3)}; "
                f"s3 verified {_f(rc['s3_verified'], 8)} (solver: {_f(rc['s3_solver'], 8)}); passed: {_f(rc['passed'])}"
            )

    L.append("\n## Against the original paper [6]")
    L.append(f"\n[6]'s restrictions: {md_inline(base['restrictions'])}.\n")
    L.append("| | addendum (this design) | [6] |\n|---|---|---|")
    L.append(_row("alpha", _f(ctrl["alpha"] if ctrl else None), _f(base.get("alpha"))))
    L.append(_row("xi1", _f(t1["xi1"] if t1 else None), _f(base.get("xi1"))))
    L.append(_row("ultimate bound on ||E||", _f(t1["ultimate_bound_E"] if t1 else None), _f(base.get("ultimate_bound_E"))))
    L.append(_row("region of attraction ||y(0)||", _f(t1["region_of_attraction_y"] if t1 else None),
                  _f(base.get("region_of_attraction_y"))))
    L.append("\n" + _gain_sentence(t1, base, md_inline))

    sim = cert["simulation"]
    L.append("\n## Simulation")
    if not sim["runs"]:
        L.append(f"\nNo campaign: {md_inline(sim.get('note') or '')}.")
    else:
        w = sim["worst_case"]
        L.append(
            f"\n{sim['runs']} closed-loop runs on an independent plant ({md_inline(sim['plant'])}), parameters at the vertices "
            "and inside the box, initial errors at 0 and on the sphere ||y(0)|| = initial_error, Coulomb friction "
            "and disturbance pushing along S, then a seeded adversarial search (an evolution strategy on "
            "max ||y(t)|| / envelope and on max ||E(t)|| from y(0) = 0, from the worst runs)."
        )
        if sim["violations"]:
            verdict = " — SOUNDNESS FAILURE"
        elif not sim["confirmed"]:
            verdict = " — a run stopped short, so the campaign could not confirm the certificate"
        else:
            verdict = ""
        L.append(f"\n- **confirmed: {_f(sim['confirmed'])}**{verdict}")
        for v in sim["violations"][:5]:
            L.append(f"- violation in {md_inline(v['run'])}: {md_inline(v['what'])}")
        for u in sim.get("unfinished", [])[:5]:
            L.append(f"- unfinished: {md_inline(u['why'])}")
        L.append(f"- closest approach to the envelope: max ||y(t)|| / envelope = {_f(w['max_y_over_envelope'])} ({md_inline(w['run'])})")
        L.append(
            f"- worst ||E|| from y(0) = 0: {_f(sim['worst_E_from_rest'])} rad against the certified "
            f"{_f(t1['ultimate_bound_E'] if t1 else None)} rad: conservatism ratio {_f(sim['conservatism_ratio'])}"
        )
        L.append(f"- worst ||E|| over the last fifth of a run: {_f(sim['worst_E_tail'])} rad")
        tq = ", ".join(f"|T{i + 1}| {_f(x)}" for i, x in enumerate(sim.get("max_abs_torque") or []))
        if sim.get("torque_bound"):
            tq += " N m, against the certified " + ", ".join(_f(x) for x in sim["torque_bound"]) + " N m"
        elif tq:
            tq += " N m (no torque limits given)"
        if tq:
            L.append(f"- largest torque seen: {tq}")
        L.append(
            f"- recording: {md_code(sim['recording'])} (rerun {md_inline(sim['rerun_version'])}); open it with "
            f"{md_code('rerun ' + sim['recording'])}"
        )
    L.append(
        f"\n## Reproducibility\n\n- spec: {md_code(cert['spec_file'])} "
        f"(sha256 {md_code(cert['spec_sha256'][:16] + '…')})\n"
        f"- command: {md_code(cert.get('command') or '—')}\n"
        f"- certify {md_inline(cert['tool_version'])}; mode: {md_inline(cert['mode'])}\n- "
        + ", ".join(md_inline(f"{k} {v}") for k, v in cert["versions"].items())
    )
    return "\n".join(L) + "\n"


def _gain_sentence(t1: dict | None, base: dict, esc=str) -> str:
    """The comparison with [6] in one sentence; ``esc`` escapes the embedded reason for the report's format."""
    if t1 is None or t1["xi1"] is None:
        return "No design here, so no comparison."
    if base.get("xi1") is None:
        return f"[6]'s restrictions admit no design here ({esc(base.get('reason') or '')}); the addendum's freedom gives one."
    ratio = t1["xi1"] / base["xi1"] if base["xi1"] > 0 else float("inf")
    if ratio <= 1.0 + 1e-6:
        return (
            "Here the addendum gains nothing measurable: the best alpha is below 1 and, with spectral gain limits, "
            "scalar gains already maximise xi1."
        )
    return f"The addendum's freedom (alpha >= 1, matrix gains) raises the margin xi1 by a factor {ratio:.3g}."
