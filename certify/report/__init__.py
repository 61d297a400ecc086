"""Certificate -> reports: report.md (GitHub-flavoured) and report.html (self-contained)."""

from .html import html_data as html_data
from .html import render_html as render_html
from .markdown import render_markdown as render_markdown
from .markdown import render_summary as render_summary

__all__ = ["html_data", "render_html", "render_markdown", "render_summary"]
