"""A griffe extension for the API reference: ``#:`` comments become attribute docstrings.

sgim documents dataclass fields and constants with Sphinx's ``#:`` convention, a comment on the
lines just above the attribute or at the end of its line; griffe (mkdocstrings' parser) reads
only string literals. Registered in ``mkdocs.yml``.
"""

from __future__ import annotations

from typing import Any

import griffe


class SphinxComments(griffe.Extension):
    """Give each attribute without a docstring the text of its ``#:`` comments."""

    def on_attribute_instance(
        self, *, node: Any, attr: griffe.Attribute, agent: Any, **kwargs: Any
    ) -> None:
        if attr.docstring is not None or not attr.lineno:
            return
        try:
            lines = attr.lines_collection[attr.filepath]
        except (KeyError, TypeError):
            return
        own = lines[attr.lineno - 1]
        inline = own.split("#:", 1)[1].strip() if "#:" in own else ""
        above: list[str] = []
        i = attr.lineno - 2
        while i >= 0 and lines[i].lstrip().startswith("#:"):
            above.insert(0, lines[i].lstrip()[2:].strip())
            i -= 1
        text = "\n".join(above) if above else inline
        if text:
            attr.docstring = griffe.Docstring(text, lineno=i + 2, parent=attr)
