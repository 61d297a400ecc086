"""Certificate -> reports: report.md now; report.html later."""

from .markdown import render_markdown as render_markdown

__all__ = ["render_markdown"]
