"""A Sphinx directive that writes the tables of the kernels' array layouts from their one
declaration (:mod:`rotordrop.kernels.layout`: each slot's constant, name, unit, meaning and
owner), so that the developer docs cannot drift from what the kernels index: ``rotordrop-layouts``
gives one table a layout, as docutils nodes (the same in a reStructuredText and a MyST page)."""

from __future__ import annotations

from docutils import nodes
from sphinx.util.docutils import SphinxDirective

# (declaration, constants' prefix, what the array is)
LAYOUTS = (
    ("STATION_ROW", "Q_", "a station's prepared parameters (qs: one row of NQP a station)"),
    ("AUXILIARY", "A_", "what one right-hand-side evaluation knows of a station (aux: NAUX a "
                        "station; recorded after the state)"),
    ("METRICS", "M_", "what every step folds in (one row of NM a station, carried across "
                      "chunks)"),
    ("RUN_WORKS", "SQ_", "the run's works among the state's quadratures"),
    ("STATION_QUADRATURES", "ST_", "each touch-down bearing's quadratures"),
    ("FACE_QUADRATURES", "FQ_", "each face station's quadratures"),
    ("AXIAL_QUADRATURES", "AQ_", "the run's axial quadratures"),
    ("ENERGY_TERMS", "SE_", "the mechanical energy by term"),
)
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
    """Every declared layout of :mod:`rotordrop.kernels.layout`, a titled table each."""

    has_content = False

    def run(self):
        from rotordrop.kernels import layout
        out = []
        for name, prefix, what in LAYOUTS:
            slots = getattr(layout, name)
            out.append(nodes.paragraph(text=f"{name} ({prefix}*, {len(slots)} slots): {what}."))
            out.append(_table(slots, prefix))
        return out


def setup(app):
    app.add_directive("rotordrop-layouts", RotordropLayouts)
    return {"parallel_read_safe": True, "version": "1"}
