"""Reading back what the viewer sends: meshcat commands decoded with umsgpack, a recording view.

Shared by the tests/test_viewer_*.py files.
"""

from __future__ import annotations

import numpy as np
import umsgpack


def decode(commands) -> list[dict]:
    """Packed meshcat commands -> their dicts."""
    return [umsgpack.unpackb(c) for c in commands]


def floats(ext) -> np.ndarray:
    """A packed Float32Array (msgpack extension) as numpy."""
    return np.frombuffer(ext.data, "<f4")


def matrix(command: dict) -> np.ndarray:
    """The 4x4 matrix of a set_transform command (meshcat sends it column-major)."""
    return np.array(command["matrix"]).reshape(4, 4).T


def by_path(commands: list[dict], kind: str) -> dict[str, dict]:
    """The last command of ``kind`` per path."""
    return {c["path"]: c for c in commands if c["type"] == kind}


class RecordingView:
    """Stands in for a widget attached to a ``Scene``: keeps every message it is sent."""

    def __init__(self):
        self.messages: list[tuple[str, list[bytes]]] = []
        self.movie = None
        self._created = -1

    def _send_commands(self, kind: str, commands, **extra) -> None:
        self.messages.append((kind, list(commands)))

    def _set_movie(self, frames: int, fps: float) -> None:
        self.movie = (frames, fps)
