"""The VRS user interface in a notebook: one ipywidgets panel per subsystem beside the 3D view.

``VRS.open("workcells/blocks")`` as the last line of a cell shows the app;
the panels (path, movie, task, workcell, camera, display, file I/O) mirror
the thesis's subsystems (§4.2) and every button is one session call.
"""

from .app import VRS

__all__ = ["VRS"]
