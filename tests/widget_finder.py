"""Finding and clicking widgets by their caption, as a user reads the panels."""

from __future__ import annotations

import ipywidgets as widgets


def walk(widget):
    yield widget
    for child in getattr(widget, "children", ()):
        yield from walk(child)


def find(root, label: str, kind=widgets.Button):
    """The one widget of ``kind`` under ``root`` whose caption or tooltip is ``label``."""
    found = [w for w in walk(root) if isinstance(w, kind)
             and label in (getattr(w, "description", None), getattr(w, "tooltip", None))]
    assert len(found) == 1, f"{len(found)} widgets labelled {label!r}"
    return found[0]


def click(root, label: str, times: int = 1) -> None:
    for _ in range(times):
        find(root, label).click()
