"""A tiny document model rendered to Markdown and to HTML (one source for both report formats).

Text may hold ``**bold**``, ```code``` and ``[text](url)``; nothing else is interpreted.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass, field
from typing import Union


@dataclass(frozen=True)
class Heading:
    level: int
    text: str


@dataclass(frozen=True)
class Para:
    text: str


@dataclass(frozen=True)
class Bullets:
    items: tuple[str, ...]


@dataclass(frozen=True)
class Table:
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    align: tuple[str, ...] = ()
    """Per column ``l`` | ``r`` | ``c`` (default ``l``)."""


@dataclass(frozen=True)
class Image:
    path: str
    alt: str


@dataclass(frozen=True)
class Details:
    summary: str
    text: str
    lang: str = ""


Block = Union[Heading, Para, Bullets, Table, Image, Details]


@dataclass
class Document:
    title: str
    blocks: list[Block] = field(default_factory=list)

    def add(self, *blocks: Block) -> "Document":
        self.blocks.extend(blocks)
        return self


# ----------------------------------------------------------------------------- Markdown


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", "<br>")


def to_markdown(doc: Document) -> str:
    out = [f"# {doc.title}", ""]
    for b in doc.blocks:
        if isinstance(b, Heading):
            out += ["#" * b.level + " " + b.text, ""]
        elif isinstance(b, Para):
            out += [b.text, ""]
        elif isinstance(b, Bullets):
            out += [f"- {i}" for i in b.items] + [""]
        elif isinstance(b, Table):
            align = list(b.align) + ["l"] * (len(b.header) - len(b.align))
            sep = {"l": "---", "r": "---:", "c": ":---:"}
            out.append("| " + " | ".join(_md_cell(h) for h in b.header) + " |")
            out.append("|" + "|".join(sep[a] for a in align) + "|")
            out += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in b.rows]
            out.append("")
        elif isinstance(b, Image):
            out += [f"![{b.alt}]({b.path})", ""]
        elif isinstance(b, Details):
            fence = "```"
            while fence in b.text:
                fence += "`"
            out += ["<details>", f"<summary>{html.escape(b.summary)}</summary>", "", fence + b.lang, b.text.rstrip(),
                    fence, "", "</details>", ""]
    return "\n".join(out).rstrip() + "\n"


# ----------------------------------------------------------------------------- HTML

_INLINE = re.compile(r"\*\*(.+?)\*\*|`([^`]+)`|\[([^\]]+)\]\(([^)\s]+)\)")


def inline_html(text: str) -> str:
    out, pos = [], 0
    for m in _INLINE.finditer(text):
        out.append(html.escape(text[pos:m.start()]))
        if m.group(1) is not None:
            out.append(f"<strong>{inline_html(m.group(1))}</strong>")
        elif m.group(2) is not None:
            out.append(f"<code>{html.escape(m.group(2))}</code>")
        else:
            out.append(f'<a href="{html.escape(m.group(4), quote=True)}">{html.escape(m.group(3))}</a>')
        pos = m.end()
    out.append(html.escape(text[pos:]))
    return "".join(out).replace("\n", "<br>")


CSS = """body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;line-height:1.45}
table{border-collapse:collapse;margin:1em 0;font-size:90%}th,td{border:1px solid #ccc;padding:.3em .55em;vertical-align:top}
th{background:#f3f3f3}td.r{text-align:right}td.c{text-align:center}code{background:#f5f5f5;padding:0 .2em}
pre{background:#f7f7f7;padding:.8em;overflow:auto;font-size:85%}img{max-width:100%}"""


def to_html(doc: Document) -> str:
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">', f"<title>{html.escape(doc.title.replace('`', ''))}</title>",
           f"<style>{CSS}</style></head><body>", f"<h1>{inline_html(doc.title)}</h1>"]
    for b in doc.blocks:
        if isinstance(b, Heading):
            out.append(f"<h{b.level}>{inline_html(b.text)}</h{b.level}>")
        elif isinstance(b, Para):
            out.append(f"<p>{inline_html(b.text)}</p>")
        elif isinstance(b, Bullets):
            out.append("<ul>" + "".join(f"<li>{inline_html(i)}</li>" for i in b.items) + "</ul>")
        elif isinstance(b, Table):
            align = list(b.align) + ["l"] * (len(b.header) - len(b.align))
            rows = ["<tr>" + "".join(f"<th>{inline_html(h)}</th>" for h in b.header) + "</tr>"]
            for row in b.rows:
                rows.append("<tr>" + "".join(
                    f'<td class="{a}">{inline_html(c)}</td>' if a != "l" else f"<td>{inline_html(c)}</td>"
                    for c, a in zip(row, align)) + "</tr>")
            out.append("<table>" + "".join(rows) + "</table>")
        elif isinstance(b, Image):
            out.append(f'<p><img src="{html.escape(b.path, quote=True)}" alt="{html.escape(b.alt, quote=True)}"></p>')
        elif isinstance(b, Details):
            out.append(f"<details><summary>{html.escape(b.summary)}</summary><pre>{html.escape(b.text)}</pre></details>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


__all__ = ["Block", "Bullets", "Details", "Document", "Heading", "Image", "Para", "Table", "inline_html", "to_html",
           "to_markdown"]
