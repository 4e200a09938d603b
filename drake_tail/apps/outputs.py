"""The files a job writes on request: the Meshcat replay it records and each output file, an
error on either named by the output's field (``"plot"``, ``"html"``, ``"csv"``) so that the
command line blames the flag that asked for it."""

from pathlib import Path

from drake_tail.model.errors import DrakeTailError
from drake_tail.viz.replay import MeshcatUnavailable, start_meshcat

__all__ = ["start_replay", "write_output"]


def start_replay(html):
    """The Meshcat to record a replay on when ``html`` (a path) is asked for, else None.

    Raises:
        DrakeTailError: Meshcat cannot start (no free port, sockets forbidden, ...);
            ``field="html"``.
    """
    if html is None:
        return None
    try:
        return start_meshcat()
    except MeshcatUnavailable as err:
        raise DrakeTailError(str(err), field="html") from None


def write_output(outputs: dict, field: str, path, write, *, errors=(OSError,)) -> None:
    """Write one requested file by calling ``write()`` and record it as ``outputs[field]``
    (``str(Path(path))``).

    Args:
        outputs: the job's ``outputs`` block, updated in place.
        field: the output's name, also the ``field`` of the error.
        path: the file's path.
        write: a callable of no arguments that writes the file (atomically).
        errors: the exception types that mean the file cannot be written.

    Raises:
        DrakeTailError: ``write`` raised one of ``errors``; ``field=field``.
    """
    try:
        write()
    except errors as err:
        raise DrakeTailError(str(err), field=field) from None
    outputs[field] = str(Path(path))
