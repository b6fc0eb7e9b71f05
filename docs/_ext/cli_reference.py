"""A Sphinx directive that writes the command-line reference from rotordrop's own parser, so
the reference cannot drift from the command: ``.. rotordrop-cli::`` in a reStructuredText page
(its output is parsed as reStructuredText) gives one section a subcommand, nested subcommands
included, with its usage line, its help and a table of its arguments."""

from __future__ import annotations

import argparse

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace("*", "\\*").replace("`", "\\`").replace("|", "\\|")


def _subcommands(parser: argparse.ArgumentParser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
            for name, sub in action.choices.items():
                yield name, helps.get(name, ""), sub


def _rows(parser: argparse.ArgumentParser) -> list[tuple[str, str]]:
    rows = []
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        if action.option_strings:
            name = ", ".join(action.option_strings)
            if action.nargs != 0:
                name += " " + (action.metavar or action.dest.upper())
        else:
            name = action.metavar or action.dest
        text = action.help or ""
        if "%" in text:  # argparse's own substitution: %(default)s and the like
            text = text % {**vars(action), "prog": "rotordrop"}
        if action.choices and not isinstance(action.choices, dict):
            text += f" (one of: {', '.join(map(str, action.choices))})"
        rows.append((name, text))
    return rows


def _lines(parser: argparse.ArgumentParser, title: str, about: str, level: int) -> list[str]:
    underline = "-~^\""[level]   # below the page title's "="
    lines = [title, underline * len(title), ""]
    if about:
        lines += [_escape(about), ""]
    usage = parser.format_usage().strip().replace("usage: ", "", 1)
    lines += [".. code-block:: text", ""] + ["   " + line for line in usage.splitlines()] + [""]
    rows = _rows(parser)
    if rows:
        lines += [".. list-table::", "   :header-rows: 1", "   :widths: 30 70", "",
                  "   * - argument", "     - meaning"]
        for name, text in rows:
            lines += [f"   * - ``{name}``", f"     - {_escape(text) or ' '}"]
        lines.append("")
    for name, help_text, sub in _subcommands(parser):
        lines += _lines(sub, f"{title} {name}", help_text, min(level + 1, 3))
    return lines


class RotordropCli(SphinxDirective):
    """The reference of every ``rotordrop`` subcommand, from :func:`rotordrop.cli.build_parser`."""

    has_content = False

    def run(self):
        import os
        from rotordrop.cli import build_parser
        # argparse wraps the usage lines at the terminal's width: a page's, here
        os.environ["COLUMNS"] = "80"
        parser = build_parser()
        lines = []
        for name, help_text, sub in _subcommands(parser):
            lines += _lines(sub, f"rotordrop {name}", help_text, 0)
        node = nodes.container()
        nested_parse_with_titles(self.state, StringList(lines, source="rotordrop.cli"), node)
        return node.children


def setup(app):
    app.add_directive("rotordrop-cli", RotordropCli)
    return {"parallel_read_safe": True, "version": "1"}
