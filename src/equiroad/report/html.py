"""A self-contained HTML report: one ``index.html`` with its figures embedded.

Images are PNG data URIs and the style sheet is inline, so the page needs no network
and no other file: it can be mailed, archived or opened offline. The PNG files are
written beside it too, for slides and documents.
"""

from __future__ import annotations

import base64
import html
import math
from dataclasses import dataclass, field
from pathlib import Path

from equiroad.io.atomic import atomic_write

__all__ = [
    "Link",
    "Report",
    "Section",
    "format_value",
]

_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, Arial, sans-serif;
       margin: 2em auto; max-width: 1140px; padding: 0 1em; color: #1b1b1b;
       line-height: 1.45; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; padding-bottom: 0.2em;
     margin-top: 1.8em; }
p.sub { color: #555; margin-top: 0; }
table { border-collapse: collapse; margin: 0.6em 0 1em; font-size: 0.95em; }
th, td { border: 1px solid #d0d0d0; padding: 0.25em 0.6em; text-align: left;
         vertical-align: top; }
th { background: #f1f3f5; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 1em 0 1.6em; }
figure img { max-width: 100%; height: auto; border: 1px solid #e2e2e2; }
figcaption { color: #444; font-size: 0.92em; margin-top: 0.3em; }
nav ul { columns: 2; }
.warn { color: #8a4b00; }
"""


def format_value(value) -> str:
    """A number to 4 significant digits (integers as they are); anything else as text.

    Parameters
    ----------
    value : object
        A number or anything printable.
    """
    if isinstance(value, bool) or value is None:
        return "—" if value is None else str(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "n/a"
        if value == int(value) and abs(value) < 1e9:
            return str(int(value))
        return f"{value:.4g}"
    return str(value)


@dataclass
class Section:
    """A titled part of the report; its blocks are rendered in the order added.

    Attributes
    ----------
    title : str
        The section's heading.
    anchor : str
        Its HTML id.
    blocks : list[str]
        Rendered HTML blocks, in order.
    """

    title: str
    anchor: str
    blocks: list[str] = field(default_factory=list)

    def text(self, paragraph: str, css_class: str = "") -> Section:
        """A paragraph of plain text (escaped).

        Parameters
        ----------
        paragraph : str
            Plain text.
        css_class : str
            CSS class of the paragraph.
        """
        cls = f' class="{css_class}"' if css_class else ""
        self.blocks.append(f"<p{cls}>{html.escape(paragraph)}</p>")
        return self

    def table(
        self, rows: list[list], header: list[str] | None = None, align_numbers: bool = True
    ) -> Section:
        """A table of rows; numbers are formatted to 4 digits and right-aligned (unless
        ``align_numbers`` is false: a name/value list reads better all left-aligned).

        Parameters
        ----------
        rows : list[list]
            Table rows.
        header : list[str], optional
            Column headings.
        align_numbers : bool
            Right-align numbers.
        """
        out = ["<table>"]
        if header:
            out.append("<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>")
        for row in rows:
            cells = []
            for cell in row:
                if isinstance(cell, Link):
                    cells.append(f"<td>{cell.render()}</td>")
                elif align_numbers and isinstance(cell, int | float) and not isinstance(cell, bool):
                    cells.append(f'<td class="num">{format_value(cell)}</td>')
                else:
                    cells.append(f"<td>{html.escape(format_value(cell))}</td>")
            out.append("<tr>" + "".join(cells) + "</tr>")
        out.append("</table>")
        self.blocks.append("\n".join(out))
        return self

    def key_values(self, items: dict, header: tuple[str, str] = ("item", "value")) -> Section:
        """A two-column table: name, value (left-aligned).

        Parameters
        ----------
        items : dict
            Name -> value.
        header : tuple[str, str]
            Column headings.
        """
        rows = [[k, v] for k, v in items.items()]
        return self.table(rows, header=list(header), align_numbers=False)

    def figure(self, png: str | Path, caption: str) -> Section:
        """Embed a PNG file as a data URI, with a caption.

        Parameters
        ----------
        png : str or Path
            A PNG file.
        caption : str
            Text under the figure.
        """
        data = base64.b64encode(Path(png).read_bytes()).decode("ascii")
        alt = html.escape(caption, quote=True)
        self.blocks.append(
            f'<figure><img src="data:image/png;base64,{data}" alt="{alt}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )
        return self


@dataclass(frozen=True)
class Link:
    """A relative link to another local report page.

    Attributes
    ----------
    label : str
        The link's text.
    href : str
        Relative address of the page.
    """

    label: str
    href: str

    def render(self) -> str:
        """The link as an HTML ``<a>`` element (label and address escaped)."""
        return f'<a href="{html.escape(self.href, quote=True)}">{html.escape(self.label)}</a>'


class Report:
    """An HTML report built section by section, written once with :meth:`write`.

    Parameters
    ----------
    title : str
        The page's title.
    subtitle : str
        A line under the title.
    generator : str
        The generator meta tag (marks an equiroad report).
    """

    def __init__(self, title: str, subtitle: str = "", generator: str = "") -> None:
        self.title = title
        self.subtitle = subtitle
        self.generator = generator
        self.sections: list[Section] = []

    def section(self, title: str) -> Section:
        """Add and return a new section.

        Parameters
        ----------
        title : str
            The section's heading.
        """
        section = Section(title, f"s{len(self.sections) + 1}")
        self.sections.append(section)
        return section

    def render(self) -> str:
        """The whole page as a string."""
        toc = "".join(
            f'<li><a href="#{s.anchor}">{html.escape(s.title)}</a></li>' for s in self.sections
        )
        body = "\n".join(
            f'<section id="{s.anchor}"><h2>{html.escape(s.title)}</h2>\n' + "\n".join(s.blocks)
            + "</section>"
            for s in self.sections
        )  # fmt: skip
        sub = f'<p class="sub">{html.escape(self.subtitle)}</p>' if self.subtitle else ""
        gen = html.escape(self.generator, quote=True)
        generator = f'<meta name="generator" content="{gen}">' if gen else ""
        return (
            '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f"{generator}"
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            # an empty icon: the browser asks for no favicon file
            '<link rel="icon" href="data:,">'
            f"<title>{html.escape(self.title)}</title><style>{_STYLE}</style></head>\n"
            f"<body><h1>{html.escape(self.title)}</h1>{sub}"
            f"<nav><ul>{toc}</ul></nav>\n{body}\n</body></html>\n"
        )

    def write(self, directory: str | Path) -> Path:
        """Write ``index.html`` into ``directory`` (atomically) and return its path.

        Parameters
        ----------
        directory : str or Path
            Output folder (existing).
        """
        path = Path(directory) / "index.html"
        with atomic_write(path, "w") as handle:
            handle.write(self.render())
        return path
