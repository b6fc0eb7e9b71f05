"""A Sphinx directive that writes the tables of the kernels' array layouts from their one
declaration (:mod:`rotordrop.kernels.layout`: each slot's constant, name, unit, meaning and
owner), so that the developer docs cannot drift from what the kernels index: ``rotordrop-layouts``
gives one table a layout, as docutils nodes (the same in a reStructuredText and a MyST page)."""

from __future__ import annotations

from docutils import nodes
from sphinx.util.docutils import SphinxDirective

COLUMNS = ("index", "constant", "name", "unit", "owner", "meaning")


def _table(slots, prefix: str) -> nodes.table:
    table = nodes.table()
    group = nodes.tgroup(cols=len(COLUMNS))
    table += group
    for width in (6, 18, 18, 10, 10, 38):
        group += nodes.colspec(colwidth=width)
    head = nodes.thead()
    group += head
    head += _row(COLUMNS)
    body = nodes.tbody()
    group += body
    for i, slot in enumerate(slots):
        body += _row((str(i), prefix + slot.const, slot.name, slot.unit, slot.owner,
                      slot.meaning + (f" ({slot.role})" if slot.role else "")))
    return table


def _row(cells) -> nodes.row:
    row = nodes.row()
    for text in cells:
        entry = nodes.entry()
        entry += nodes.paragraph(text=text)
        row += entry
    return row


class RotordropLayouts(SphinxDirective):
    """Every declared layout of :mod:`rotordrop.kernels.layout` (its ``LAYOUTS``), a titled
    table each."""

    has_content = False

    def run(self):
        from rotordrop.kernels.layout import LAYOUTS
        out = []
        for layout in LAYOUTS.values():
            out.append(nodes.paragraph(text=f"{layout.prefix}* ({layout.count} = "
                                            f"{len(layout.slots)} slots): {layout.what}."))
            out.append(_table(layout.slots, layout.prefix))
        return out


def setup(app):
    app.add_directive("rotordrop-layouts", RotordropLayouts)
    return {"parallel_read_safe": True, "version": "1"}
