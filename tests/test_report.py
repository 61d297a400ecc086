"""report.md: verdict first, every table row has as many cells as its header (pipes in norms escaped)."""

from __future__ import annotations

import re

from certify.certificate import certificate
from certify.report import render_markdown
from tests.conftest import fast_outcome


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
    assert "<script" not in html and "http://" not in html.replace('xmlns="http://www.w3.org/2000/svg"', "")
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
    assert s.startswith("**certify planar3-coulomb: ESTIMATED") and "requirement tracking_error" in s
    assert len(s.splitlines()) < 15
