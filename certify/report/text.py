"""User text made safe for the reports: control characters neutralised, Markdown escaped or fenced.

A certificate carries text the user wrote (the spec's ``name`` and ``description``, the spec's file name,
the command line) beside the tool's own words. None of it may change a report's structure: no fake verdict,
no hidden section, no heading, table, list, link or raw HTML of the user's making.

Rules, with the CommonMark/GFM facts they rest on:

- `clean` (every report, also HTML and the terminal): CR, CR LF, NEL, U+2028 and U+2029 become one line break
  (CommonMark ends lines at CR too); a tab becomes a space (a tab is four columns of indentation); other C0
  controls and DEL become their visible Control Pictures (ESC -> U+241B, so an ANSI sequence reaches no
  terminal but stays visible); C1 controls and lone surrogates become U+FFFD; the bidi controls (U+061C,
  U+200E, U+200F, U+202A..U+202E, U+2066..U+2069) are removed, so text shows in its logical order.
- `md_inline` (text inside a line: headings, the verdict's reason, list items, the summary): a line break
  becomes U+2424 (block structure is parsed before inline structure, so a newline could start a block even
  inside a code span); backslash escapes (valid before every ASCII punctuation character) are added only where
  a character can start inline markup: ``\\ ` * ~ [ ] $ #`` always (``$`` is GitHub's math, ``#`` a heading's
  closing sequence); ``_`` unless it sits between two letters or digits (intraword ``_`` never opens or closes
  emphasis, so ``tracking_error`` stays as written); ``<`` before a letter, ``/``, ``!`` or ``?`` (the only
  starts of raw HTML, comments and autolinks, so ``<=`` stays); ``&`` before what reads as an entity. ``|`` is
  escaped only in table cells (`row`): outside a table it matters only at the start of a line. A bare URL or
  e-mail address stays a GFM autolink (a backslash cannot stop the e-mail one): it shows its own target and
  changes no structure.
- `md_paragraphs` (the description): paragraphs (split at blank lines) are kept and each line keeps its place
  with a hard line break; every line is stripped of its leading spaces (no indented code) and, when it starts
  with ASCII punctuation (``# > - + * = | : < ~ ` [``...) or with ``1.``/``1)``, that character is escaped, so
  no heading, setext underline, thematic break, block quote, list, fence, HTML block, table delimiter row,
  link reference definition or footnote can begin.
- `md_code` (file names, the command line, key paths): a code span whose backtick fence is one longer than the
  longest run inside, padded with a space when the text starts or ends with a backtick or with spaces on both
  sides (CommonMark strips one space from each side), on one line.

Benign text (letters, digits, spaces and ``. , ; : - + = ( ) ' " / % < >`` in the middle of a line) comes
out unchanged, so the shipped reports read as before.
"""

from __future__ import annotations

import re

__all__ = ["clean", "md_code", "md_inline", "md_paragraphs", "one_line", "row"]

_BREAKS = re.compile("\r\n|[\r\x85\u2028\u2029]")
_C0 = re.compile("[\x00-\x08\x0b-\x1f\x7f]")  # tab and line feed are handled apart
_C1 = re.compile("[\x80-\x9f\ud800-\udfff]")
_BIDI = re.compile("[\u061c\u200e\u200f\u202a-\u202e\u2066-\u2069]")
_INLINE = re.compile(
    r"[\\`*~\[\]$#]"  # always
    r"|_"  # emphasis unless intraword (decided below)
    r"|<(?=[A-Za-z/!?])"  # raw HTML, comments, declarations, autolinks
    r"|&(?=#[0-9]{1,7};|#[xX][0-9A-Fa-f]{1,6};|[A-Za-z][A-Za-z0-9]{0,31};)"  # entity references
)
_ASCII_PUNCT = frozenset("!\"#$%&'()*+,-./:;<=>?@[\\]^_`{|}~")
_ORDERED = re.compile(r"[0-9]+(?=[.)])")
NEWLINE = "\u2424"  # SYMBOL FOR NEWLINE, where a line break may not stand


def clean(s: str) -> str:
    """``s`` with line breaks as ``\\n`` and no control or bidi character (see the module's rules)."""
    s = _BREAKS.sub("\n", str(s)).replace("\t", " ")
    s = _C0.sub(lambda m: "\u2421" if m.group() == "\x7f" else chr(0x2400 + ord(m.group())), s)
    return _BIDI.sub("", _C1.sub("\ufffd", s))


def one_line(s: str) -> str:
    """`clean` with every line break shown as U+2424."""
    return clean(s).replace("\n", NEWLINE)


def md_inline(s: str) -> str:
    """Markdown source that shows ``s`` as literal text inside a line (no markup of its own)."""
    t = one_line(s)

    def esc(m: re.Match) -> str:
        ch, i = m.group(), m.start()
        if ch == "_" and 0 < i < len(t) - 1 and t[i - 1].isalnum() and t[i + 1].isalnum():
            return ch
        return "\\" + ch

    return _INLINE.sub(esc, t)


def md_paragraphs(s: str) -> str:
    """Markdown source for a multi-line text: its paragraphs and lines kept, no block markup honoured."""
    paragraphs: list[list[str]] = [[]]
    for line in clean(s).split("\n"):
        line = line.strip()
        if not line:
            if paragraphs[-1]:
                paragraphs.append([])
            continue
        e = md_inline(line)
        if e[0] in _ASCII_PUNCT and e[0] != "\\":
            e = "\\" + e  # a block marker at the start of a line: heading, quote, list, fence, table, HTML...
        elif m := _ORDERED.match(e):
            e = e[: m.end()] + "\\" + e[m.end() :]  # an ordered list marker: 1. or 1)
        paragraphs[-1].append(e)
    return "\n\n".join("\\\n".join(p) for p in paragraphs if p)


def md_code(s: str) -> str:
    """A Markdown code span that shows ``s`` exactly (on one line)."""
    t = one_line(s)
    runs = re.findall("`+", t)
    fence = "`" * (max(map(len, runs), default=0) + 1)
    pad = " " if t[:1] == "`" or t[-1:] == "`" or (t[:1] == " " and t[-1:] == " " and t.strip(" ")) else ""
    return f"{fence}{pad}{t}{pad}{fence}"


def row(*cells) -> str:
    """One GFM table row; every cell on one line, control characters neutralised and pipes escaped (GFM
    splits a row at unescaped pipes before any inline parsing, also inside code spans)."""
    return "| " + " | ".join(one_line(str(c)).replace("|", "\\|") for c in cells) + " |"
