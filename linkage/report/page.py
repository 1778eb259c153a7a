"""The report page: sections of figures, each next to what the paper states and what we measured (Markdown, HTML)."""

from __future__ import annotations

import dataclasses
import html
import os
import re
from pathlib import Path
from typing import Any

STATUSES = ("ok", "partial", "missing", "failed", "skipped")


@dataclasses.dataclass
class Row:
    """One line of a comparison table: a quantity, what the paper says, what we measured, a note."""

    quantity: str
    paper: str
    measured: str
    note: str = ""


@dataclasses.dataclass
class Item:
    """One paper figure (or group of stated numbers) as we reproduced it.

    key : short id used in results.json (e.g. ``"fig07"``). title : heading. paper : what the
    paper's caption and text state. figures : image paths relative to the page (PNG; an SVG of
    the same stem sits beside each). rows : the comparison table. text : remarks on what we
    measured. status : one of :data:`STATUSES`. numbers : every number behind the item
    (JSON-ready; written to results.json, not to the page). videos : MP4 paths relative to the
    page, played by the HTML page (``<video controls>``) and linked from the Markdown.
    """

    key: str
    title: str
    paper: str = ""
    figures: list[str] = dataclasses.field(default_factory=list)
    rows: list[Row] = dataclasses.field(default_factory=list)
    text: str = ""
    status: str = "ok"
    numbers: dict[str, Any] = dataclasses.field(default_factory=dict)
    videos: list[str] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Section:
    """A group of paper figures computed together (one function of :mod:`linkage.report.sections`)."""

    key: str
    title: str
    intro: str = ""
    items: list[Item] = dataclasses.field(default_factory=list)
    status: str = "ok"
    error: str = ""
    wall_s: float = 0.0

    def figures(self) -> list[str]:
        """Every figure path of the section, in order."""
        return [f for it in self.items for f in it.figures]

    def videos(self) -> list[str]:
        """Every video path of the section, in order."""
        return [v for it in self.items for v in it.videos]


def _check(sections: list[Section]) -> None:
    for s in sections:
        for st in [s.status, *(it.status for it in s.items)]:
            if st not in STATUSES:
                raise ValueError(f"status must be one of {', '.join(STATUSES)}, got {st!r}")


def _md_cell(text: str) -> str:
    return str(text).replace("\\", "\\\\").replace("|", "\\|").replace("\n", " ")


def _anchor(key: str) -> str:
    return "".join(c if c.isalnum() or c == "-" else "-" for c in key.lower())


def _badge(status: str) -> str:
    return {"ok": "", "partial": " *(partial)*", "missing": " *(not available)*",
            "failed": " *(failed)*", "skipped": " *(skipped)*"}[status]


def svg_of(png: str) -> str:
    """The SVG file written beside the PNG ``png`` (same stem)."""
    return str(Path(png).with_suffix(".svg"))


def render_markdown(sections: list[Section], meta: dict[str, Any]) -> str:
    """The whole page as Markdown: a header from ``meta``, contents, then each section top to bottom.

    ``meta`` keys used: ``title``, ``subtitle`` (paragraphs), ``facts`` (list of (label, value)),
    ``notes`` (list of paragraphs after the contents).
    """
    _check(sections)
    out = [f"# {meta.get('title', 'Report')}", ""]
    for para in meta.get("subtitle", []):
        out += [para, ""]
    facts = meta.get("facts", [])
    if facts:
        out += ["| | |", "|---|---|"]
        out += [f"| {_md_cell(k)} | {_md_cell(v)} |" for k, v in facts]
        out.append("")
    out += ["## Contents", ""]
    for s in sections:
        out.append(f"- [{s.title}](#{_anchor(s.key)}){_badge(s.status)}")
        for it in s.items:
            out.append(f"  - [{it.title}](#{_anchor(it.key)}){_badge(it.status)}")
    out.append("")
    for para in meta.get("notes", []):
        out += [para, ""]
    for s in sections:
        out += [f'<a id="{_anchor(s.key)}"></a>', "", f"## {s.title}{_badge(s.status)}", ""]
        if s.intro:
            out += [s.intro, ""]
        if s.error:
            out += ["```text", s.error.rstrip(), "```", ""]
        for it in s.items:
            out += [f'<a id="{_anchor(it.key)}"></a>', "", f"### {it.title}{_badge(it.status)}", ""]
            if it.paper:
                out += [f"**Paper.** {it.paper}", ""]
            for v in it.videos:
                out += [f"▶ Video: [{Path(v).name}]({v}) (H.264 MP4; index.html plays it; the still below is "
                        "its middle frame)", ""]
            for f in it.figures:
                alt = Path(f).stem
                out += [f"![{alt}]({f})", "", f"<sub>[{Path(f).name}]({f}) · [SVG]({svg_of(f)})</sub>", ""]
            if it.text:
                out += [f"**Measured.** {it.text}", ""]
            if it.rows:
                out += ["| quantity | paper | measured | note |", "|---|---|---|---|"]
                out += [f"| {_md_cell(r.quantity)} | {_md_cell(r.paper)} | {_md_cell(r.measured)} | "
                        f"{_md_cell(r.note)} |" for r in it.rows]
                out.append("")
        if s.wall_s:
            out += [f"<sub>computed in {s.wall_s:.1f} s</sub>", ""]
    return "\n".join(out).rstrip() + "\n"


_CSS = """body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;
line-height:1.45;color:#222}img,video{max-width:100%;border:1px solid #ddd}table{border-collapse:collapse;
margin:.6em 0}td,th{border:1px solid #ccc;padding:.25em .6em;vertical-align:top;font-size:.92em}
th{background:#f3f3f3}.paper{background:#f7f7fb;border-left:4px solid #88a;padding:.4em .8em}
.measured{background:#f5fbf5;border-left:4px solid #8a8;padding:.4em .8em}.status{color:#a33}
pre{background:#f6f6f6;padding:.6em;overflow:auto}.small{font-size:.8em;color:#666}"""


_LINK = re.compile(r"\[([^\]]+)\]\(([^)\s]+)\)")
_BOLD = re.compile(r"\*\*([^*]+)\*\*")
_ITAL = re.compile(r"(?<![*\w])\*([^*\s][^*]*)\*(?![*\w])")
_CODE = re.compile(r"`([^`]+)`")


def inline_html(text: str) -> str:
    """``text`` escaped for HTML, with the inline Markdown the page uses: links, **bold**, *italic*, `code`."""
    out = html.escape(str(text), quote=False)
    out = _CODE.sub(r"<code>\1</code>", out)
    out = _LINK.sub(lambda m: f'<a href="{html.escape(m.group(2))}">{m.group(1)}</a>', out)
    out = _BOLD.sub(r"<b>\1</b>", out)
    return _ITAL.sub(r"<i>\1</i>", out)


def render_html(sections: list[Section], meta: dict[str, Any]) -> str:
    """The same page as a self-contained HTML document (images linked, not embedded)."""
    _check(sections)
    e = inline_html
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           f"<title>{html.escape(meta.get('title', 'Report'))}</title><style>{_CSS}</style></head><body>",
           f"<h1>{e(meta.get('title', 'Report'))}</h1>"]
    out += [f"<p>{e(p)}</p>" for p in meta.get("subtitle", [])]
    facts = meta.get("facts", [])
    if facts:
        out.append("<table>" + "".join(f"<tr><th>{e(str(k))}</th><td>{e(str(v))}</td></tr>"
                                       for k, v in facts) + "</table>")
    out.append("<h2>Contents</h2><ul>")
    for s in sections:
        sub = "".join(f'<li><a href="#{_anchor(it.key)}">{e(it.title)}</a>'
                      f'<span class="status">{e(_badge(it.status).strip(" *"))}</span></li>' for it in s.items)
        out.append(f'<li><a href="#{_anchor(s.key)}">{e(s.title)}</a>'
                   f'<span class="status">{e(_badge(s.status).strip(" *"))}</span><ul>{sub}</ul></li>')
    out.append("</ul>")
    out += [f"<p>{e(p)}</p>" for p in meta.get("notes", [])]
    for s in sections:
        out.append(f'<h2 id="{_anchor(s.key)}">{e(s.title)}'
                   f'<span class="status">{e(_badge(s.status).strip(" *"))}</span></h2>')
        if s.intro:
            out.append(f"<p>{e(s.intro)}</p>")
        if s.error:
            out.append(f"<pre>{html.escape(s.error)}</pre>")
        for it in s.items:
            out.append(f'<h3 id="{_anchor(it.key)}">{e(it.title)}'
                       f'<span class="status">{e(_badge(it.status).strip(" *"))}</span></h3>')
            if it.paper:
                out.append(f'<p class="paper"><b>Paper.</b> {e(it.paper)}</p>')
            for v in it.videos:
                a = html.escape
                poster = next((f for f in it.figures if "frame" in Path(f).stem), None)
                out.append(f'<p><video controls preload="metadata" src="{a(v)}"'
                           + (f' poster="{a(poster)}"' if poster else "")
                           + f'>Your browser cannot play <a href="{a(v)}">{a(Path(v).name)}</a>.</video>'
                           f'<br><span class="small"><a href="{a(v)}">{a(Path(v).name)}</a></span></p>')
            for f in it.figures:
                a = html.escape
                out.append(f'<p><img src="{a(f)}" alt="{a(Path(f).stem)}"><br><span class="small">'
                           f'<a href="{a(f)}">{a(Path(f).name)}</a> · <a href="{a(svg_of(f))}">SVG</a>'
                           f"</span></p>")
            if it.text:
                out.append(f'<p class="measured"><b>Measured.</b> {e(it.text)}</p>')
            if it.rows:
                out.append("<table><tr><th>quantity</th><th>paper</th><th>measured</th><th>note</th></tr>")
                out += [f"<tr><td>{e(r.quantity)}</td><td>{e(r.paper)}</td><td>{e(r.measured)}</td>"
                        f"<td>{e(r.note)}</td></tr>" for r in it.rows]
                out.append("</table>")
        if s.wall_s:
            out.append(f'<p class="small">computed in {s.wall_s:.1f} s</p>')
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def missing_figures(sections: list[Section], root: str | os.PathLike) -> list[str]:
    """Figure and video paths of ``sections`` (relative to ``root``) whose files do not exist.

    A figure is listed when its PNG or SVG file does not exist, a video when its file does not.
    """
    root = Path(root)
    return [f for s in sections for f in s.figures()
            if not (root / f).exists() or not (root / svg_of(f)).exists()] + \
        [v for s in sections for v in s.videos() if not (root / v).exists()]


def write_page(sections: list[Section], meta: dict[str, Any], out_dir: str | os.PathLike, *,
               html_too: bool = True) -> list[Path]:
    """Write ``index.md`` (and ``index.html``) into ``out_dir``; returns the files written."""
    out_dir = Path(out_dir)
    paths = [out_dir / "index.md"]
    _atomic(paths[0], render_markdown(sections, meta))
    if html_too:
        paths.append(out_dir / "index.html")
        _atomic(paths[1], render_html(sections, meta))
    return paths


def _atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
