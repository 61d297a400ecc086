"""report.md: verdict first, every table row has as many cells as its header (pipes in norms escaped)."""

from __future__ import annotations

import json
import re

import pytest

from certify.certificate import certificate
from certify.report import html_data, render_html, render_markdown
from tests.conftest import ROOT, fast_outcome


def _cells(row: str) -> int:
    return len(re.split(r"(?<!\\)\|", row.strip())) - 2


def test_tables_are_well_formed(problem):
    md = render_markdown(certificate(fast_outcome(problem)))
    lines = md.splitlines()
    assert lines[0] == f"# certify: {problem}"
    assert any(line.startswith("**Verdict: ESTIMATED") for line in lines[:6])
    header = None
    for line in lines:
        if line.startswith("|"):
            if header is None:
                header = _cells(line)
            assert _cells(line) == header, line
        else:
            header = None
    assert "\\|\\|E\\|\\|" in md  # the norm in the baseline table is escaped


def test_user_text_cannot_break_the_report():
    """Pipes in the description stay prose, as written: GitHub's parser sees the same tables as with a
    benign description, and the description's own paragraph (tests/report/test_hostile.py: the full
    corpus)."""
    import cmarkgfm
    from cmarkgfm.cmark import Options

    out = fast_outcome("planar2-payload")

    def rendered(description: str) -> str:
        cert = certificate(out)
        cert["description"] = description
        return cmarkgfm.markdown_to_html_with_extensions(
            render_markdown(cert), options=Options.CMARK_OPT_UNSAFE, extensions=["table", "autolink"])

    plain, piped = rendered("plain words"), rendered("a | b || c\n|---|---|")
    assert "<p>a | b || c<br />\n|---|---|</p>" in piped.replace("\\", "")
    assert piped.count("<table") == plain.count("<table") and piped.count("<tr") == plain.count("<tr")


def _html(problem, **change):
    from certify.report import html_data, render_html

    cert = certificate(fast_outcome(problem))
    cert.update(change)
    return render_html(html_data(cert))  # from the certificate alone: the arm from its "plots"


def test_html_is_self_contained_and_says_the_verdict_first(problem):
    html = _html(problem)
    assert html.startswith("<!DOCTYPE html>")
    namespaces = ('xmlns="http://www.w3.org/2000/svg"', 'xmlns:xlink="http://www.w3.org/1999/xlink"')
    for ns in namespaces:  # names of the SVG vocabularies, never fetched
        html = html.replace(ns, "")
    assert "<script" not in html and "http://" not in html
    assert "https://" not in html and "src=" not in html
    head, body = html.split("<body>", 1)
    assert body.index('id="verdict"') < body.index("<h2>")  # the verdict comes before any section
    searched = fast_outcome(problem).search  # given gains at a given alpha: no alpha search to plot
    assert html.count("<svg") >= (3 if searched else 2)  # the arm, the Lemma's quadratic, the alpha search


def test_html_escapes_every_user_string():
    html = _html("planar2-payload", description='<script>alert("x")</script> & <b>', name="a<b>")
    assert "<script>alert" not in html and "&lt;script&gt;alert" in html
    assert "certify: a&lt;b&gt;" in html


def test_summary_and_theorem2_conditions():
    from certify.report import render_summary

    cert = certificate(fast_outcome("planar3-coulomb"))
    conds = {c["condition"]: c for c in cert["theorem2"]["conditions"]}
    assert conds["coulomb"]["met"] is False and conds["rest"]["met"] is False
    assert conds["gravity"]["met"] is None
    assert conds["viscous"]["met"] is True
    s = render_summary(cert)
    assert s.startswith("**certify planar3-coulomb: FAILED** — only estimated")
    assert "requirement tracking_error" in s
    assert len(s.splitlines()) < 15


def _spec_robot(name: str) -> dict:
    from certify.certificate import robot
    from certify.spec import load_spec

    return robot(load_spec(ROOT / "problems" / f"{name}.yaml").robot)


def test_the_robot_section_is_the_dh_table_as_written():
    """Each row of the shipped PUMA 560's table, read from the YAML itself (the oracle), is a row of the
    report's chain table: a, d, alpha, limits and rotor inertia as written, the mass with its +-5 % range."""
    import yaml

    written = yaml.safe_load((ROOT / "problems" / "puma560-payload.yaml").read_text())["robot"]
    r = _spec_robot("puma560-payload")
    assert (r["kind"], r["convention"], r["joints"], r["gravity"]) == ("dh", "standard", 6, [0, 0, -9.81])
    rows = zip(r["chain"], written["joints"], written["links"], strict=True)
    for i, (row_, joint, link) in enumerate(rows):
        assert row_["joint"] == i + 1
        assert [row_[k] for k in ("a", "d", "alpha", "offset", "limits", "rotor_inertia")] == [
            joint["a"], joint["d"], joint["alpha"], joint.get("offset", 0.0), joint["limits"],
            joint["armature"]]
        m, w = row_["mass"], link["mass"]
        if isinstance(w, dict):  # {nominal, rel: 0.05}
            assert (m["nominal"], m["lo"], m["hi"]) == pytest.approx((w["nominal"], 0.95 * w["nominal"],
                                                                      1.05 * w["nominal"]), rel=1e-15)
        else:
            assert m == w
    cert = certificate(fast_outcome("planar2-payload"))
    cert["robot"] = r
    md = render_markdown(cert)
    table = md.split("## Robot", 1)[1].split("\n## ", 1)[0]
    assert "from a DH table (standard convention)" in table and "a payload of 1 in [0, 2] kg" in table
    assert "| 2 | 0.4318 | 0 | 0 | 0 | [-0.785398, 3.92699] | 17.4 in [16.53, 18.27] | 2.32482 |" in table
    assert len([line for line in table.splitlines() if line.startswith("| ")]) == 2 + 6
    html = _html("planar2-payload", robot=r)
    start = html.index('class="chain"')
    assert html.count("<tr>", start, html.index("</table>", start)) == 1 + 6


def test_the_robot_section_of_a_urdf_names_its_joints_and_the_links_they_carry():
    """The Panda from its file: each joint carries the links the file fixes to it, and their masses add up
    (the oracle: the file's <inertial> masses, read with ElementTree)."""
    import xml.etree.ElementTree as ET

    tree = ET.parse(ROOT / "problems" / "robots" / "panda.urdf").getroot()
    mass = {link.get("name"): float(m.get("value")) for link in tree.iter("link")
            if (m := link.find("inertial/mass")) is not None}
    r = _spec_robot("panda-payload")
    assert (r["kind"], r["joints"], r["flange"]) == ("urdf", 7, "panda_link8")
    assert r["file"].endswith("robots/panda.urdf") and len(r["sha256"]) == 64
    assert [j["joint"] for j in r["chain"]] == [f"panda_joint{i}" for i in range(1, 8)]
    last = r["chain"][-1]
    assert {"panda_link7", "panda_link8", "panda_hand", "panda_leftfinger", "panda_rightfinger"} <= set(
        last["links"])
    for j in r["chain"]:
        m = j["mass"]
        total = sum(mass.get(name, 0.0) for name in j["links"])
        assert abs((m["nominal"] if isinstance(m, dict) else m) - total) < 1e-12 * (1 + total)
        assert j["rotor_inertia"] == 0.1
    assert r["chain"][0]["limits"] == [-0.7, 0.7]  # the spec's working range, not the file's
    cert = certificate(fast_outcome("planar2-payload"))
    cert["robot"] = r
    md = render_markdown(cert)
    assert "the URDF file `problems/robots/panda.urdf`" in md.replace(str(ROOT) + "/", "")
    assert "| `panda_joint7` | `panda_link7`, `panda_link8`, `panda_hand`," in md


def test_the_planar_robot_section_and_a_certificate_from_before_it():
    """planar2-payload's links as its YAML writes them (read with yaml: the oracle); the centre of mass to the
    link's left, not written, is 0."""
    import yaml

    written = yaml.safe_load((ROOT / "problems" / "planar2-payload.yaml").read_text())["robot"]
    cert = certificate(fast_outcome("planar2-payload"))
    r = cert["robot"]
    payload = {"mass": {"nominal": 0.5, "lo": 0.0, "hi": 1.0}}
    assert (r["kind"], r["joints"], r["gravity"], r["payload"]) == ("planar", 2, written["gravity"], payload)
    for row_, link in zip(r["chain"], written["links"], strict=True):
        assert [row_[k] for k in ("length", "mass", "com", "inertia")] == [
            link["length"], link["mass"], link["com"], link["inertia"]]
        assert row_["com_left"] == 0.0 and row_["limits"] is None
    md = render_markdown(cert)
    assert "## Robot" in md and "| 1 | 0.5 | 2 | 0.25 | 0 | 0.0417 | — |" in md
    del cert["robot"]  # a certificate written before the section existed: the reports leave it out
    assert "## Robot" not in render_markdown(cert)
    assert 'class="chain"' not in _html("planar2-payload", robot=None)


def test_an_optimum_on_a_limit_of_the_search_is_said():
    """issue 13: synthesis pushes the gains to their caps (and alpha, at times, to an end of alpha_range);
    the reports say when the optimum sits on a bound of the search, and only then."""
    import copy

    from certify.report.wording import on_limits

    cert = json.loads((ROOT / "reports" / "planar2-payload" / "certificate.json").read_text())
    said = on_limits(cert)
    # its gains are the softest that reach s3 (Kp = kv_max / alpha, far below kp_max): Kv alone on its cap
    assert "lambda_max(Kv) = kv_max" in said and "lambda_max(Kp)" not in said and "alpha" not in said
    assert said in render_markdown(cert) and said in render_html(html_data(cert))
    inside = copy.deepcopy(cert)
    inside["synthesis"]["recheck"].update(kp_limit_margin=10.0, kv_limit_margin=1e-3)
    inside["theorem1"]["level"] = 0.5 * inside["theorem1"]["level_max"]
    assert on_limits(inside) is None
    low = copy.deepcopy(inside)
    low["controller"]["alpha"] = min(p["alpha"] for p in low["synthesis"]["alpha_search"])
    assert on_limits(low) == ("The optimum sits on a limit of the search (alpha at the lower end of "
                              "alpha_range): the synthesis cannot look past it, so a wider limit may give a "
                              "smaller ultimate bound")
    # the room kept around initial_error, the region itself, and a torque limit, when they bind
    room = copy.deepcopy(inside)
    room["theorem1"]["level"] = 0.9 * room["theorem1"]["level_max"]
    assert "the room kept around initial_error" in on_limits(room)
    edge = copy.deepcopy(inside)
    edge["theorem1"]["level"] = edge["theorem1"]["level_max"]
    assert "initial_error only just inside the region of attraction" in on_limits(edge)
    torque = copy.deepcopy(inside)
    torque["theorem1"]["torque"] = {"limits": [10.0, 5.0], "bound": [3.0, 4.9999]}
    assert "(the torque limit of joint 2)" in on_limits(torque)
    given = copy.deepcopy(cert)
    given["controller"]["source"] = "given"
    assert on_limits(given) is None
