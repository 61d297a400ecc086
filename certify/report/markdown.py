"""report.md from certificate.json's data (the report never looks inside the pipeline's objects).

GitHub-flavoured Markdown, fit for a pull-request comment: verdict first, then the constants, the Lemma and
the theorems with numbers, the synthesis and the baseline of [6]. Every string from the certificate goes
through certify.report.text (user text is escaped or fenced, control characters neutralised), so it cannot
change the document's structure; only the tool's own markup is left as written.

One function per section (`SECTIONS`, in the document's order); each returns its chunks of text, and the
document is every chunk joined by line breaks.
"""

from __future__ import annotations

from .text import md_code, md_inline, md_paragraphs, row
from .wording import (
    BETAS,
    CONSTANT_ROWS,
    REFERENCES,
    SYMBOLS,
    VERDICT_WORDS,
    chain_rows,
    gain_sentence,
    gap,
    gate,
    matrix,
    num,
    on_limits,
    robot_sentence,
)

__all__ = ["SECTIONS", "render_markdown", "render_summary"]


def _verdict(cert: dict) -> str:
    return md_inline(VERDICT_WORDS.get(cert["verdict"], cert["verdict"]))


def render_summary(cert: dict) -> str:
    """The short form for a CI log or a pull-request comment: verdict, requirements, the key numbers."""
    t1, t2, b = cert.get("theorem1") or {}, cert.get("theorem2") or {}, cert["baseline"]
    word, why = gate(cert)
    L = [f"**certify {md_inline(cert['name'])}: {word}** — {md_inline(why)}. {md_inline(cert['reason'])}", ""]
    L.append(row("quantity", "value"))
    L.append("|---|---|")
    L.append(row("ultimate bound on ||E|| (rad)", num(t1.get("ultimate_bound_E"))))
    L.append(row("margin xi1", num(t1.get("xi1"))))
    theorem2 = "holds" if t2.get("holds") else ("not applicable" if not t2.get("applicable") else "fails")
    L.append(row("Theorem 2", theorem2))
    L.append(row("baseline [6] xi1", num(b.get("xi1"))))
    sim = cert["simulation"]
    runs = f"{sim['runs']} runs, confirmed: {num(sim['confirmed'])}" if sim["runs"] else "not run"
    L.append(row("simulation", runs))
    for r in cert["requirements"]:
        L.append(row(f"requirement {r['name']}", f"{num(r['achieved'])} (required {num(r['required'])}): "
                     + ("met" if r["met"] else "NOT met")))
    return "\n".join(L) + "\n"


def _verdict_section(cert: dict) -> list[str]:
    """The title, the description, the verdict and the requirements table."""
    L = [f"# certify: {md_inline(cert['name'])}"]
    description = md_paragraphs(cert.get("description") or "")
    if description:
        L.append(f"\n{description}")
    L.append(f"\n**Verdict: {_verdict(cert)}** — {md_inline(cert['reason'])}")
    word, why = gate(cert)
    code = 0 if word == "PASSED" else 1
    L.append(f"\n**CI gate: {word}** (exit code {code}): {md_inline(why)}.")
    if cert["verdict"] == "estimated":
        L.append(
            "\n> The constants below are the best values seen by sampling, not rigorous enclosures. The "
            "theorem numbers are exact consequences of those values, so they are an estimate of what a proof "
            "would give."
        )
    if cert["requirements"]:
        L.append("\n| requirement | required | achieved | met |\n|---|---|---|---|")
        for r in cert["requirements"]:
            L.append(row(r["name"], num(r["required"]), num(r["achieved"]), num(r["met"])))
    return L


def _controller(cert: dict) -> list[str]:
    ctrl = cert.get("controller")
    L = ["\n## Controller (paper eq. 14)"]
    if ctrl is None:
        L.append("\nNo gains: synthesis found no design within the limits.")
    else:
        L.append(f"\n- source: {md_inline(ctrl['source'])}\n- alpha = {num(ctrl['alpha'], 6)}")
        L.append(f"- Kp = {matrix(ctrl['Kp'])}\n- Kv = {matrix(ctrl['Kv'])}")
    return L


def _robot(cert: dict) -> list[str]:
    """The arm, joint by joint (a certificate from before the "robot" section has none)."""
    robot = cert.get("robot")
    if robot is None:
        return []
    headings, rows = chain_rows(robot)
    L = ["\n## Robot", f"\n{robot_sentence(robot, md_code)}", "", row(*headings),
         row(*["---"] * len(headings))]
    for cells in rows:
        L.append(row(*(", ".join(map(md_code, c)) if isinstance(c, tuple) else c for c in cells)))
    return L


def _operating_set(cert: dict) -> list[str]:
    """The uncertain parameters and the joint angles the certificate covers."""
    ops = cert["operating_set"]
    L = ["\n## Uncertain parameters\n\n"
         "| parameter | nominal (controller) | range (true robot) |\n|---|---|---|"]
    for name, p in ops["parameters"].items():
        L.append(row(md_code(name), num(p["nominal"], 6), f"[{num(p['lo'], 6)}, {num(p['hi'], 6)}]"))
    r = ops["joint_limit_radius_E"]
    angles = ", ".join(f"q{i + 1} in [{num(lo, 6)}, {num(hi, 6)}]"
                       for i, (lo, hi) in enumerate(ops["joint_box"]))
    L.append(
        "\nJoint angles range over " + angles + " rad"
        + (f"; the trajectory keeps ||E|| < {num(r)} rad inside the joint limits." if r is not None else ".")
    )
    return L


def _constants(cert: dict) -> list[str]:
    consts = cert["constants"]
    L = [
        "\n## Constants of the Lemma",
        "\n| constant | meaning | sampled | bound used | gap | rigorous | how |"
        "\n|---|---|---|---|---|---|---|",
    ]
    for key, meaning in CONSTANT_ROWS:
        if key not in consts:  # an optional constant this arm does without
            continue
        c = consts[key]
        L.append(row(key, meaning, num(c["sampled"], 6), num(c["bound"], 6), gap(c, key == "m1"),
                     num(c["rigorous"]), c["method"]))
    if "beta0" in consts:
        L.append("\nThe bounds (13) at this alpha: ||N_u|| <= beta0 + beta1 ||y|| + beta2 ||y||^2, "
                 "||Vm_u|| <= beta3 + beta4 ||y||.\n\n| | sampled | bound used |\n|---|---|---|")
        for k in BETAS:
            L.append(row(k, num(consts[k]["sampled"], 6), num(consts[k]["bound"], 6)))
    return L


def _ultimate_how(t1: dict) -> str:
    """Where the ultimate bound comes from, beside what (16b)'s ball alone gives (absent in old
    certificates)."""
    if t1.get("ultimate_level") is None or t1.get("ultimate_bound_E_16b") is None:
        return ""
    if t1.get("shift_b") is not None and t1.get("ultimate_bound_E_V") is not None:
        return (f" (from the shifted function V_b, b = {num(t1['shift_b'])}, at its level "
                f"{num(t1['shift_level'])}; V* alone gives ||E|| <= {num(t1['ultimate_bound_E_V'])} rad from "
                f"its level {num(t1['ultimate_level'])} in the (||E||, ||S||) plane, (16b)'s ball alone "
                f"{num(t1['ultimate_bound_E_16b'])} rad)")
    return (f" (from the level V* <= {num(t1['ultimate_level'])} of the (||E||, ||S||) plane; (16b)'s ball "
            f"alone gives ||E|| <= {num(t1['ultimate_bound_E_16b'])} rad)")


def _theorem1(cert: dict) -> list[str]:
    t1 = cert.get("theorem1")
    if t1 is None:
        return []
    L = ["\n## Lemma (16) and Theorem 1 (uniform ultimate boundedness)"]
    L.append(f"\n- s3 = min(alpha lambda_min(Kp), lambda_min(Kv)) = {num(t1['s3'], 6)}; "
             f"lambda2 = {num(t1['lambda2'], 6)}")
    L.append(f"- xi0 = beta0 + lambda3 m3 = {num(t1['xi0'], 6)}; xi1 = s3 - beta3 - lambda2 m3 - beta1 = "
             f"{num(t1['xi1'], 6)}; xi2 = beta4 + beta2 = {num(t1['xi2'], 6)}")
    L.append(f"- V*dot <= ||y|| ({num(t1['xi0'])} - {num(t1['xi1'])} ||y|| + {num(t1['xi2'])} ||y||^2) "
             f"(16b); roots r1 = {num(t1['r1'], 6)}, r2 = {num(t1['r2'], 6)}")
    L.append(f"- lambda_L = {num(t1['lambda_L'], 6)}, lambda_U = {num(t1['lambda_U'], 6)} (16a)")
    L.append(f"- **holds: {num(t1['holds'])}**")
    L.append(f"- ultimate bound: ||E|| <= **{num(t1['ultimate_bound_E'])} rad**, "
             f"||y|| <= {num(t1['ultimate_bound_y'])}{_ultimate_how(t1)}")
    L.append(f"- region of attraction: ||y(0)|| < {num(t1['region_of_attraction_y'])}; initial_error "
             f"{num(cert.get('initial_error'))} covered: {num(t1['initial_error_covered'])}")
    L.append(f"- envelope for all t: ||y(t)|| <= {num(t1['envelope_y'])}")
    if t1.get("torque"):
        tq = t1["torque"]
        per_joint = ", ".join(f"|T{i + 1}| <= {num(b)} (limit {num(lim)})"
                              for i, (b, lim) in enumerate(zip(tq["bound"], tq["limits"], strict=True)))
        where = f"||E|| <= {num(tq['E_max'])}, ||S|| <= {num(tq['S_max'])}"
        L.append(f"- torque over the certified set ({where}): " + per_joint)
    for reason in t1["reasons"]:
        L.append(f"- note: {md_inline(reason)}")
    return L


def _theorem2(cert: dict) -> list[str]:
    t2 = cert.get("theorem2")
    if t2 is None:
        return []
    L = ["\n## Theorem 2 (asymptotic stability)", "\n| condition | met | why not |\n|---|---|---|"]
    for c in t2.get("conditions", []):
        L.append(row(c["text"], num(c["met"]), c["why"] or ""))
    if not t2["applicable"]:
        L.append("\nNot applicable.")
        return L
    L.append(
        "\nApplicable (the trajectory comes to rest, the gravity at the goal is known, no Coulomb friction "
        "and no disturbance: f_s = t_d = 0).\n\n"
        f"- xi1* = s3 - lambda2 m3 - L_g = {num(t2['xi1'], 6)} (L_g = {num(t2['L_g'], 6)}); "
        f"xi2* = {num(t2['xi2'], 6)}\n- basin at rest: ||y|| < {num(t2['region_of_attraction_y'])}; "
        f"caught when the motion stops: {num(t2['caught'])}\n- **holds: {num(t2['holds'])}**"
    )
    for reason in t2["reasons"]:
        L.append(f"- note: {md_inline(reason)}")
    return L


def _synthesis(cert: dict) -> list[str]:
    syn = cert.get("synthesis")
    if syn is None:
        return []
    tried = f" {len(syn['alpha_search'])} values of alpha tried." if syn["alpha_search"] else ""
    L = ["\n## Synthesis", f"\nObjective: {md_inline(syn['objective'])}.{tried}"]
    limit = on_limits(cert)
    if limit:
        L.append(f"\n{md_inline(limit)}.")
    rc = syn.get("recheck")
    if rc:
        limits = "".join(f", {name} >= {num(rc[key], 3)}" for name, key in (
            ("kp_max - lambda_max(Kp)", "kp_limit_margin"), ("kv_max - lambda_max(Kv)", "kv_limit_margin"))
            if rc[key] is not None)  # null: no such gain limit in the spec
        solver = f" (solver: {num(rc['s3_solver'], 8)})" if rc["s3_solver"] is not None else ""
        L.append(
            f"\nIndependent re-check ({md_inline(rc['method'])}): "
            f"lambda_min(Kp) >= {num(rc['Kp_lambda_min'], 8)}, "
            f"lambda_min(Kv) >= {num(rc['Kv_lambda_min'], 8)}{limits}; "
            f"s3 verified {num(rc['s3_verified'], 8)}{solver}; passed: {num(rc['passed'])}"
        )
    return L


def _baseline(cert: dict) -> list[str]:
    """The design against the restrictions of [6]."""
    t1, base, ctrl = cert.get("theorem1"), cert["baseline"], cert.get("controller")
    L = ["\n## Against the original paper [6]", f"\n[6]'s restrictions: {md_inline(base['restrictions'])}.\n"]
    L.append("| | addendum (this design) | [6] |\n|---|---|---|")
    L.append(row("alpha", num(ctrl["alpha"] if ctrl else None, 6), num(base.get("alpha"), 6)))  # 0.999999 < 1
    L.append(row("xi1", num(t1["xi1"] if t1 else None), num(base.get("xi1"))))
    L.append(row("ultimate bound on ||E||", num(t1["ultimate_bound_E"] if t1 else None),
                 num(base.get("ultimate_bound_E"))))
    L.append(row("region of attraction ||y(0)||", num(t1["region_of_attraction_y"] if t1 else None),
                 num(base.get("region_of_attraction_y"))))
    L.append("\n" + gain_sentence(t1, base, md_inline))
    return L


def _simulation(cert: dict) -> list[str]:
    sim, t1 = cert["simulation"], cert.get("theorem1")
    L = ["\n## Simulation"]
    if not sim["runs"]:
        L.append(f"\nNo campaign: {md_inline(sim.get('note') or '')}.")
        return L
    w = sim["worst_case"]
    on = ("max ||y(t)|| / envelope, on max ||E(t)|| from y(0) = 0 and on max |T_i(t)| over its certified "
          "bound" if sim.get("torque_bound") else "max ||y(t)|| / envelope and on max ||E(t)|| from y(0) = 0")
    L.append(
        f"\n{sim['runs']} closed-loop runs on an independent plant ({md_inline(sim['plant'])}), parameters "
        "at the vertices and inside the box, initial errors at 0 and on the sphere ||y(0)|| = "
        "initial_error, Coulomb friction and disturbance pushing along S, then a seeded adversarial search "
        f"(an evolution strategy on {on}, from the worst runs)."
    )
    if sim["violations"]:
        verdict = " — SOUNDNESS FAILURE"
    elif not sim["confirmed"]:
        verdict = " — a run stopped short, so the campaign could not confirm the certificate"
    else:
        verdict = ""
    L.append(f"\n- **confirmed: {num(sim['confirmed'])}**{verdict}")
    for v in sim["violations"][:5]:
        L.append(f"- violation in {md_inline(v['run'])}: {md_inline(v['what'])}")
    for u in sim.get("unfinished", [])[:5]:
        L.append(f"- unfinished: {md_inline(u['why'])}")
    L.append(f"- closest approach to the envelope: max ||y(t)|| / envelope = {num(w['max_y_over_envelope'])} "
             f"({md_inline(w['run'])})")
    L.append(
        f"- worst ||E|| from y(0) = 0: {num(sim['worst_E_from_rest'])} rad against the certified "
        f"{num(t1['ultimate_bound_E'] if t1 else None)} rad: "
        f"conservatism ratio {num(sim['conservatism_ratio'])}"
    )
    L.append(f"- worst ||E|| over the last fifth of a run: {num(sim['worst_E_tail'])} rad")
    tq = ", ".join(f"|T{i + 1}| {num(x)}" for i, x in enumerate(sim.get("max_abs_torque") or []))
    if sim.get("torque_bound"):
        tq += " N m, against the certified " + ", ".join(num(x) for x in sim["torque_bound"]) + " N m"
    elif tq:
        tq += " N m (no torque limits given)"
    if tq:
        L.append(f"- largest torque seen: {tq}")
    L.append(
        f"- recording: {md_code(sim['recording'])} (rerun {md_inline(sim['rerun_version'])}); open it with "
        f"{md_code('rerun ' + sim['recording'])}"
    )
    return L


def _symbols(_cert: dict) -> list[str]:
    L = ["\n## Symbols and references\n", "| symbol | meaning |", "|---|---|"]
    L += [row(sym, meaning) for sym, meaning in SYMBOLS]
    L.append("\nEvery other symbol, and how each constant and theorem is computed: certify's docs/math.md.\n")
    L += [f"- {md_inline(ref)}" for ref in REFERENCES]
    return L


def _reproducibility(cert: dict) -> list[str]:
    return [
        f"\n## Reproducibility\n\n- spec: {md_code(cert['spec_file'])} "
        f"(sha256 {md_code(cert['spec_sha256'][:16] + '…')})\n"
        f"- command: {md_code(cert.get('command') or '—')}\n"
        f"- certify {md_inline(cert['tool_version'])}; mode: {md_inline(cert['mode'])}\n- "
        + ", ".join(md_inline(f"{k} {v}") for k, v in cert["versions"].items())
    ]


SECTIONS = (
    _verdict_section,
    _controller,
    _robot,
    _operating_set,
    _constants,
    _theorem1,
    _theorem2,
    _synthesis,
    _baseline,
    _simulation,
    _symbols,
    _reproducibility,
)


def render_markdown(cert: dict) -> str:
    """The whole report.md text for one certificate: its sections in order."""
    return "\n".join(chunk for section in SECTIONS for chunk in section(cert)) + "\n"
