"""A self-contained HTML report: tables of numbers, embedded figures, an embedded 3D view.

One file, no network: figures are PNG ``data:`` URIs, the 3D view is the meshcat static page
(:func:`tawex_pin.viewer.view_html`, which inlines its scripts) in an ``<iframe srcdoc>``. Every
number is written from the same JSON document that is saved beside the page, as a cell
``<td data-key="a.b.c" data-value="...">`` whose ``data-value`` is the JSON value, so a test (or a
reader) can check that the page and ``report.json`` say the same thing. A first script records
uncaught errors and ``console.error`` calls of the page and of the 3D view, and the state of
every image, in attributes of ``<body>`` (``data-console-errors``, ``data-images``).
"""

from __future__ import annotations

import base64
import html
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..fileio import atomic_path, jsonable

__all__ = ["HtmlReport", "format_value", "lookup"]

_HOOK = """<script>
(function () {
  var errs = [];
  function hook(w) {
    w.addEventListener('error', function (e) { errs.push(String(e.message || e)); });
    var ce = w.console.error;
    w.console.error = function () {
      errs.push(Array.prototype.join.call(arguments, ' '));
      return ce.apply(w.console, arguments);
    };
  }
  hook(window);
  window.__tawexHook = hook;
  function report() {
    if (!document.body) { return; }
    document.body.setAttribute('data-console-errors', JSON.stringify(errs));
    var imgs = Array.prototype.map.call(document.images, function (i) {
      var r = i.getBoundingClientRect();
      return {alt: i.alt, complete: i.complete, natural: [i.naturalWidth, i.naturalHeight],
              shown: [Math.round(r.width), Math.round(r.height)]};
    });
    document.body.setAttribute('data-images', JSON.stringify(imgs));
  }
  setInterval(report, 200);
  window.addEventListener('load', report);
})();
</script>"""

_STYLE = """<style>
body { font-family: sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: 0.2em; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
td, th { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
iframe { width: 100%; height: 520px; border: 1px solid #ddd; }
p.note { color: #555; }
</style>"""


def lookup(doc: Mapping[str, Any], key: str) -> Any:
    """The value at the dotted ``key`` of a nested mapping (list indices as numbers)."""
    cur: Any = doc
    for part in key.split("."):
        cur = cur[int(part)] if isinstance(cur, list) else cur[part]
    return cur


def format_value(v: Any, spec: str = ".4g") -> str:
    """How a number appears in the page (``n/a`` for a missing one)."""
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, float)):
        if isinstance(v, float) and not math.isfinite(v):
            return "n/a"
        return format(v, spec)
    return html.escape(str(v))


@dataclass
class HtmlReport:
    """Builder of one report page; :meth:`write` produces the file."""

    title: str
    """Page title and heading."""
    doc: Mapping[str, Any]
    """The JSON document every number of the page is read from (saved as ``report.json``)."""
    parts: list[str] = field(default_factory=list)

    def _cell(self, key: str, spec: str) -> str:
        """One number cell: the JSON value at ``key`` in ``data-value``, formatted as text.

        Raises:
            KeyError: a key that is not in the document.
        """
        v = lookup(self.doc, key)
        value = html.escape(json.dumps(jsonable(v)), quote=True)
        return (f"<td class=\"num\" data-key=\"{key}\" data-value=\"{value}\">"
                f"{format_value(v, spec)}</td>")

    def section(self, title: str, text: str | None = None) -> None:
        """A new section with an optional paragraph."""
        self.parts.append(f"<h2>{html.escape(title)}</h2>")
        if text:
            self.parts.append(f'<p class="note">{html.escape(text)}</p>')

    def table(self, rows: Sequence[tuple[str, str, str]], header: Sequence[str] = ("quantity",
              "value", "unit"), spec: str = ".4g") -> None:
        """A table of numbers: rows of ``(label, dotted key into doc, unit)``.

        Raises:
            KeyError: a key that is not in the document (the page never shows a number the JSON
                does not have).
        """
        out = ["<table>", "<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header)
               + "</tr>"]
        for label, key, unit in rows:
            out.append(f"<tr><td>{html.escape(label)}</td>{self._cell(key, spec)}"
                       f"<td>{html.escape(unit)}</td></tr>")
        out.append("</table>")
        self.parts.append("\n".join(out))

    def matrix_table(self, title_cols: Sequence[str], rows: Sequence[tuple[str, Sequence[str]]],
                     spec: str = ".4g") -> None:
        """A table with one label column and one number column per ``title_cols`` entry;
        each row is ``(label, [dotted keys])``."""
        out = ["<table>", "<tr><th></th>" + "".join(f"<th>{html.escape(h)}</th>"
                                                     for h in title_cols) + "</tr>"]
        for label, keys in rows:
            cells = "".join(self._cell(key, spec) for key in keys)
            out.append(f"<tr><td>{html.escape(label)}</td>{cells}</tr>")
        out.append("</table>")
        self.parts.append("\n".join(out))

    def figure(self, png: str | Path, caption: str) -> None:
        """Embed a PNG file as a ``data:`` URI with its caption."""
        data = base64.b64encode(Path(png).read_bytes()).decode()
        alt = html.escape(caption, quote=True)
        self.parts.append(f'<figure><img alt="{alt}" src="data:image/png;base64,{data}">'
                          f"<figcaption>{html.escape(caption)}</figcaption></figure>")

    def view3d(self, page_html: str, caption: str) -> None:
        """Embed a self-contained HTML page (the meshcat 3D view) in an ``<iframe srcdoc>``;
        the error hook of the report is installed in it before its own scripts run."""
        hooked = page_html.replace(
            "<head>", "<head><script>if (window.parent && window.parent.__tawexHook) "
            "{ window.parent.__tawexHook(window); }</script>", 1)
        self.parts.append(f'<figure><iframe title="{html.escape(caption, quote=True)}" '
                          f'srcdoc="{html.escape(hooked, quote=True)}"></iframe>'
                          f"<figcaption>{html.escape(caption)}</figcaption></figure>")

    def code(self, text: str) -> None:
        """A preformatted block (parameters, versions)."""
        self.parts.append(f"<pre>{html.escape(text)}</pre>")

    def render(self) -> str:
        """The page as text."""
        return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
                f"<title>{html.escape(self.title)}</title>{_HOOK}{_STYLE}</head><body>"
                f"<h1>{html.escape(self.title)}</h1>\n" + "\n".join(self.parts)
                + "\n</body></html>\n")

    def write(self, path: str | Path) -> Path:
        """Write the page atomically.

        Raises:
            OutputError: if the file cannot be written.
        """
        p = Path(path)
        with atomic_path(p) as tmp:
            tmp.write_text(self.render())
        return p
