"""Atomic file output: a file appears complete at its path or not at all.

Every writer of the package (figures, HTML replays, JSON, CSV tables) goes through
:func:`atomic_output`: it writes a temporary file in the target's folder and moves it into place
with ``os.replace``, so an interrupted run never leaves a half-written file.
"""

import contextlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["atomic_output", "atomic_write_text", "json_default", "write_json", "save_figure"]


@contextlib.contextmanager
def atomic_output(path):
    """``with atomic_output(path) as temporary: <write the file temporary>``: the file appears at
    ``path`` (parents created, permissions as for a plain ``open``) only once the block succeeds,
    by ``os.replace`` of a temporary file in the same folder."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temporary = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(temporary)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)  # mkstemp creates 0600
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns the path."""
    with atomic_output(path) as temporary:
        temporary.write_text(text, encoding="utf-8")
    return Path(path)


def save_figure(fig, path, *, dpi=100) -> Path:
    """Save a matplotlib figure to ``path`` atomically; the format comes from the suffix.

    Raises:
        ValueError: the suffix is not a format matplotlib can write (names the accepted ones).
    """
    path = Path(path)
    fmt = path.suffix[1:].lower()
    supported = fig.canvas.get_supported_filetypes()
    if fmt not in supported:
        raise ValueError(f"{path}: unknown figure format {path.suffix!r}; accepted: "
                         + ", ".join(f".{k}" for k in sorted(supported)))
    with atomic_output(path) as temporary:
        fig.savefig(temporary, format=fmt, dpi=dpi)
    return path


def json_default(value):
    """``json.dump(..., default=json_default)``: numpy scalars and arrays as plain numbers."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serializable: {type(value).__name__}")


def write_json(path, data) -> Path:
    """Write ``data`` as indented JSON to ``path`` atomically."""
    return atomic_write_text(path, json.dumps(data, indent=2, default=json_default) + "\n")
