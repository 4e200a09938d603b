"""Atomic file output: a file appears complete at its path or not at all, and a result set (a
folder of files) is replaced all at once.

Every writer of the package (figures, HTML replays, JSON, CSV tables) goes through
:func:`atomic_output`: it writes a temporary file in the target's folder and moves it into place
with ``os.replace``, so an interrupted run never leaves a half-written file.

A command that writes a folder of results (``reproduce``, ``sweep``, ``montecarlo``) checks the
place first (:func:`check_output_place`: before any work) and writes the set with
:func:`atomic_result_set`: every file goes into a staging folder beside the output folder, then
``MANIFEST.json`` (written last: the run's id, time and every file's size and SHA-256), then the
staging folder replaces the output folder in one step (Linux ``renameat2(RENAME_EXCHANGE)``; two
renames elsewhere). Whatever interrupts the run (an error, SIGINT, SIGTERM, SIGKILL, a full disk),
the output folder holds either the previous complete set or the new complete set, never a mix;
the staging folders an interrupted run leaves beside it are removed by the next run. A folder
with a ``MANIFEST.json`` whose files match it is a complete set.
"""

import contextlib
import ctypes
import errno
import hashlib
import json
import math
import os
import re
import shutil
import sys
import tempfile
import time
import uuid
from pathlib import Path

import numpy as np

from drake_tail.model.errors import DrakeTailError

__all__ = ["MANIFEST", "StagedSet", "atomic_output", "atomic_result_set", "atomic_write_text",
           "check_output_place", "finite_json", "json_default", "read_manifest", "save_figure",
           "write_json"]

MANIFEST = "MANIFEST.json"
_MIN_FREE_BYTES = 1 << 20  # a place with less free space than this is refused up front


@contextlib.contextmanager
def atomic_output(path):
    """``with atomic_output(path) as temporary: <write the file temporary>``: the file appears at
    ``path`` (parents created, permissions as for a plain ``open``) only once the block succeeds,
    by ``os.replace`` of a temporary file in the same folder (``.<stem>.<pid>-<random><suffix>``;
    one a SIGKILLed run left is removed by the next write of ``path``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale_temporaries(path)
    fd, temporary = tempfile.mkstemp(prefix=f".{path.stem}.{os.getpid()}-", suffix=path.suffix,
                                     dir=path.parent)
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


def _remove_stale_temporaries(path: Path) -> None:
    """Remove the temporary files of :func:`atomic_output` for ``path`` that a killed process
    (SIGKILL: no clean-up ran) left beside it: ``.<stem>.<pid>-<random><suffix>`` of a dead
    pid."""
    pattern = re.compile(rf"^\.{re.escape(path.stem)}\.(?P<pid>[0-9]+)-[^/]+"
                         rf"{re.escape(path.suffix)}$")
    with contextlib.suppress(OSError):
        for entry in path.parent.iterdir():
            match = pattern.match(entry.name)
            if match is not None and not _pid_alive(int(match["pid"])):
                with contextlib.suppress(OSError):
                    entry.unlink()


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


def finite_json(value):
    """``value`` with every non-finite float (not valid JSON) replaced by ``None``, recursively
    in dicts, lists and tuples (numpy values converted first)."""
    if isinstance(value, (np.generic, np.ndarray)):
        value = json_default(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(v) for v in value]
    return value


def write_json(path, data) -> Path:
    """Write ``data`` as indented JSON to ``path`` atomically (non-finite numbers as null:
    :func:`finite_json`)."""
    return atomic_write_text(path, json.dumps(finite_json(data), indent=2, allow_nan=False,
                                              default=json_default) + "\n")


# ----------------------------------------------------------------------------- result sets
def _nearest_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists."""
    for candidate in (path, *path.parents):
        if os.path.lexists(candidate):
            return candidate
    return Path(path.anchor or ".")


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _side_name(out: Path, kind: str) -> str:
    return f".{out.name}.{kind}-{os.getpid()}-{uuid.uuid4().hex[:8]}"


_SIDE = re.compile(r"^\.(?P<name>.+)\.(?P<kind>staging|old)-(?P<pid>[0-9]+)-[0-9a-f]{8}$")


def _clean_stale(out: Path) -> None:
    """Remove what interrupted runs left beside ``out``: staging folders of dead processes, and
    a previous set moved aside by a run killed between the two renames of the fallback swap
    (put back if ``out`` is missing)."""
    parent = out.parent
    with contextlib.suppress(OSError):
        entries = list(parent.iterdir())
        for entry in entries:
            match = _SIDE.match(entry.name)
            if match is None or match["name"] != out.name or _pid_alive(int(match["pid"])):
                continue
            if match["kind"] == "old" and not os.path.lexists(out):
                os.rename(entry, out)
            else:
                shutil.rmtree(entry, ignore_errors=True)
    if out.is_dir():  # staging folders of older versions, inside the output folder
        for entry in out.glob(".staging-*"):
            shutil.rmtree(entry, ignore_errors=True)


def read_manifest(folder) -> "dict | None":
    """The ``MANIFEST.json`` of a result-set folder, or None if there is none (not a complete
    set) or it cannot be read."""
    try:
        return json.loads((Path(folder) / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _foreign_entries(out: Path, known) -> list:
    """Entries of ``out`` that are not part of a result set of this kind."""
    names = set(known) | {MANIFEST}
    manifest = read_manifest(out)
    if manifest is not None:
        names |= set(manifest.get("files", {}))
    stems = tuple(f".{Path(name).stem}." for name in names)
    return sorted(entry.name for entry in out.iterdir()
                  if entry.name not in names
                  and not entry.name.startswith((".staging-", ".drake-tail-probe-"))
                  and not entry.name.startswith(stems))


def check_output_place(path, field: str = "out", *, known=None) -> Path:
    """Check, before any work, that a result set can be written to the folder ``path``.

    The folder may exist (then it must be a folder, and with ``known`` hold nothing but a result
    set of the same kind: the names in ``known``, or those its ``MANIFEST.json`` lists, because
    the new set replaces the folder as a whole) or not (then its nearest existing ancestor must
    be a folder). The folder's parent (where the set is staged and swapped in) must accept a new
    entry (a probe folder is created and removed: this catches read-only file systems and missing
    permissions, also for root) and have at least 1 MB free. Stale staging folders of interrupted
    runs are removed.

    Args:
        path: the output folder.
        field: the input that named it, for the error (``"out"``).
        known: the file names a result set of this kind may hold, or None to skip that check.

    Returns:
        ``path`` as a :class:`~pathlib.Path`.

    Raises:
        DrakeTailError: naming ``field``, the place and what is wrong with it.
    """
    out = Path(path)
    if out.is_symlink():  # replace the folder it points to, not the link
        out = out.resolve()
    if os.path.lexists(out) and not out.is_dir():
        raise DrakeTailError(f"{field} {out}: exists and is not a folder", field=field)
    if out.is_dir() and Path.cwd().resolve().is_relative_to(out.resolve()):
        raise DrakeTailError(f"{field} {out}: is the current folder (or contains it); the new "
                             "set replaces the folder as a whole, so give a subfolder",
                             field=field)
    existing = _nearest_existing(out.parent)  # the set is staged and swapped in there
    if not existing.is_dir():
        raise DrakeTailError(f"{field} {out}: {existing} is a file, not a folder", field=field)
    if known is not None and out.is_dir():
        foreign = _foreign_entries(out, known)
        if foreign:
            shown = ", ".join(foreign[:5]) + (", ..." if len(foreign) > 5 else "")
            raise DrakeTailError(
                f"{field} {out}: the folder holds files that are not part of a result set "
                f"({shown}); the new set replaces the folder as a whole, so give a new or empty "
                "folder (or one written by this command)", field=field)
    try:
        probe = tempfile.mkdtemp(prefix=".drake-tail-probe-", dir=existing)
        os.rmdir(probe)
    except OSError as err:
        raise DrakeTailError(f"{field} {out}: cannot write in {existing}: "
                             f"{err.strerror or err}", field=field) from None
    try:
        free = shutil.disk_usage(existing).free
    except OSError:
        free = None
    if free is not None and free < _MIN_FREE_BYTES:
        raise DrakeTailError(f"{field} {out}: only {free} bytes free in {existing} (no space "
                             "left on the device)", field=field)
    _clean_stale(out)
    return out


class StagedSet:
    """The staging folder of :func:`atomic_result_set`: write the set's files into ``path``;
    :meth:`final` gives the path a staged file will have once the set is published."""

    def __init__(self, path: Path, out: Path):
        self.path, self.out = path, out

    def final(self, staged) -> Path:
        """The published path of ``staged`` (a path inside :attr:`path`)."""
        return self.out / Path(staged).relative_to(self.path)


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _write_manifest(stage: Path, run: "dict | None") -> None:
    files = {}
    for entry in sorted(stage.rglob("*")):
        if entry.is_file():
            files[str(entry.relative_to(stage))] = {"bytes": entry.stat().st_size,
                                                    "sha256": _sha256(entry)}
    manifest = {"run_id": uuid.uuid4().hex, "created_utc": time.strftime(
        "%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "pid": os.getpid(), **(run or {}), "files": files}
    write_json(stage / MANIFEST, manifest)


_RENAME_EXCHANGE = 2


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths in one step (Linux ``renameat2(RENAME_EXCHANGE)``); False if this system
    or file system cannot."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd = -100
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(code, os.strerror(code), str(b))


def _publish(stage: Path, out: Path) -> None:
    """Make the complete staged set the output folder."""
    try:
        os.rename(stage, out)  # out missing (or an empty folder): one step
        return
    except OSError as err:
        if err.errno not in (errno.EEXIST, errno.ENOTEMPTY, errno.EISDIR):
            raise
    if _exchange(stage, out):  # stage now holds the previous set
        shutil.rmtree(stage, ignore_errors=True)
        return
    old = out.parent / _side_name(out, "old")
    os.rename(out, old)  # a run killed here is repaired by the next one (_clean_stale)
    try:
        os.rename(stage, out)
    except BaseException:
        os.rename(old, out)
        raise
    shutil.rmtree(old, ignore_errors=True)


@contextlib.contextmanager
def atomic_result_set(out, *, field: str = "out", known=None, run: "dict | None" = None):
    """``with atomic_result_set(out, known=NAMES) as staged: <write files into staged.path>``:
    the folder ``out`` is replaced by the new set, all at once, only when the block succeeds
    (see the module docstring for the guarantee).

    Args:
        out: the output folder (created if missing; a previous result set in it is replaced).
        field: the input that named ``out``, for errors.
        known: the names a set of this kind may hold (:func:`check_output_place`).
        run: JSON-able facts about the run for ``MANIFEST.json`` (e.g. the command).

    Yields:
        :class:`StagedSet`.

    Raises:
        DrakeTailError: the place is unusable, or writing the set failed (full disk, permission
            denied, ...); ``field`` names the output. Nothing of the new set is then left.
    """
    out = check_output_place(out, field, known=known)
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = out.parent / _side_name(out, "staging")
    try:
        stage.mkdir()
    except OSError as err:
        raise DrakeTailError(f"{field} {out}: cannot create a staging folder in {out.parent}: "
                             f"{err.strerror or err}", field=field) from None
    try:
        yield StagedSet(stage, out)
        _write_manifest(stage, run)
        _publish(stage, out)
    except OSError as err:
        shutil.rmtree(stage, ignore_errors=True)
        raise DrakeTailError(f"{field} {out}: writing the result set failed, the previous one is "
                             f"left as it was: {err.strerror or err}", field=field) from None
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
