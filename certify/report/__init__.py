"""Certificate -> reports: report.md (GitHub-flavoured) and report.html (self-contained)."""

from .html import html_data as html_data
from .html import render_html as render_html
from .markdown import render_markdown as render_markdown

__all__ = ["html_data", "render_html", "render_markdown"]
