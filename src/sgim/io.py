"""Atomic files and pickle-free state snapshots.

A *state* is a nested ``dict`` whose leaves are numpy arrays or JSON values (numbers, strings,
lists, dicts, ``None``). ``save_state`` writes the arrays to an ``.npz`` and the JSON part into the
same file; ``load_state`` reads it back with ``allow_pickle=False``. Every write goes to a temporary
file in the target directory and is moved into place with ``os.replace``, so a reader never sees
a half-written file.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import io
import json
import os
import socket
import tempfile
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

State = dict[str, Any]
_JSON_KEY = "__json__"
_UMASK = os.umask(0)
os.umask(_UMASK)
_SEP = "/"


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file + ``os.replace``)."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600 files; give the usual permissions
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | os.PathLike[str], obj: Any) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=True, default=_json_default) + "\n")


def atomic_savez(
    path: str | os.PathLike[str], arrays: dict[str, np.ndarray], *, compress: bool = True
) -> None:
    """Write arrays as an ``.npz`` (deflated unless ``compress=False``), atomically and
    byte-reproducibly.

    ``np.savez`` stamps each zip entry with the current time, so equal arrays would give unequal
    files; here every entry has a fixed timestamp and arrays are written in key order. Object
    arrays are refused (they would need pickle).
    """
    method = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=method) as zf:
        for key in sorted(arrays):
            value = np.asarray(arrays[key])
            if value.dtype == object:
                raise TypeError(f"array {key!r} has dtype object; refusing to pickle it")
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = method
            with zf.open(info, "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, value, allow_pickle=False)
    atomic_write_bytes(path, buf.getvalue())


def save_state(path: str | os.PathLike[str], state: State, *, compress: bool = True) -> None:
    """Save a nested state (arrays + JSON) as one ``.npz`` file, atomically (deflated unless
    ``compress=False``)."""
    arrays: dict[str, np.ndarray] = {}
    tree = _split(state, (), arrays)
    arrays[_JSON_KEY] = np.array(json.dumps(tree, default=_json_default))
    atomic_savez(path, arrays, compress=compress)


def load_state(path: str | os.PathLike[str]) -> State:
    """Inverse of ``save_state``; a damaged file raises ``ValueError`` naming it."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            tree = json.loads(str(npz[_JSON_KEY]))
            arrays = {k: npz[k] for k in npz.files if k != _JSON_KEY}
        result = _join(tree, arrays)
    except (OSError, EOFError, ValueError, KeyError, TypeError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{path} is damaged ({type(exc).__name__}: {exc})") from None
    if not isinstance(result, dict):
        raise ValueError(f"{path} is damaged (no state tree)")
    return result


def load_arrays(path: str | os.PathLike[str]) -> dict[str, np.ndarray]:
    """Every array of an ``.npz`` (no pickle); a damaged file raises ``ValueError`` naming it."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            return {k: npz[k] for k in npz.files}
    except (OSError, EOFError, ValueError, KeyError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{path} is damaged ({type(exc).__name__}: {exc})") from None


def npz_shapes(path: str | os.PathLike[str]) -> dict[str, tuple[int, ...]]:
    """The shape of every array of an ``.npz``, from the headers only (no data read).

    A missing, truncated or non-npz file raises ``ValueError`` naming it.
    """
    shapes: dict[str, tuple[int, ...]] = {}
    try:
        with zipfile.ZipFile(path) as zf:
            for info in zf.infolist():
                with zf.open(info) as fh:
                    shape = _npy_shape(fh)
                shapes[info.filename.removesuffix(".npy")] = shape
    except (OSError, EOFError, ValueError, zipfile.BadZipFile) as exc:
        raise ValueError(f"{path} is damaged ({type(exc).__name__}: {exc})") from None
    return shapes


class LockHeld(Exception):
    """A lock file is held by another process; the message names the file and its holder."""


@contextlib.contextmanager
def hold_lock(path: str | os.PathLike[str], what: str) -> Iterator[None]:
    """Hold an exclusive ``flock`` on ``path`` (created if absent) for the ``with`` block.

    The kernel releases the lock when its holder dies (``kill -9`` included), so a lock is never
    stale; the file holds the holder's host and pid for the message of :class:`LockHeld`, and is
    removed on release. A file replaced while we waited for it (another holder removed it) is
    locked again, so two processes can never both hold ``path``.
    """
    target = Path(path)
    while True:
        fd = os.open(target, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            holder = _read_holder(target)
            raise LockHeld(f"{target} is held by {what} ({holder})") from None
        except BaseException:
            os.close(fd)
            raise
        try:
            same = os.fstat(fd).st_ino == os.stat(target).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)  # the file we locked was removed by its last holder: lock the new one
    try:
        me = {"host": socket.gethostname(), "pid": os.getpid()}
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps(me).encode())
        yield
    finally:
        with contextlib.suppress(OSError):
            target.unlink()  # still ours: the lock is held until the close below
        os.close(fd)


def _read_holder(path: Path) -> str:
    try:
        d = json.loads(path.read_text())
        return f"pid {int(d['pid'])} on {d['host']}"
    except (OSError, ValueError, KeyError, TypeError):
        return "holder unknown"


def remove_temporaries(directory: str | os.PathLike[str]) -> list[Path]:
    """Delete the temporary files a killed :func:`atomic_write_bytes` left in ``directory``.

    Only safe while holding the directory's lock (no writer can be mid-write).
    """
    removed = []
    for tmp in Path(directory).glob(".*.tmp"):
        if tmp.is_file():
            tmp.unlink(missing_ok=True)
            removed.append(tmp)
    return removed


def file_sha256(path: str | os.PathLike[str]) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with Path(path).open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def writable_dir_problem(path: str | os.PathLike[str]) -> str | None:
    """Why directory ``path`` cannot be created or written, or None if it can.

    Walks up to the nearest existing ancestor: every existing component must be a directory and
    that ancestor writable.
    """
    p = Path(os.path.abspath(path))
    for parent in (p, *p.parents):
        if parent.exists():
            if not parent.is_dir():
                what = "is" if parent == p else f"has {parent}, which is"
                return f"{path} {what} a file, not a directory"
            if not os.access(parent, os.W_OK | os.X_OK):
                return f"{parent} is not writable"
            return None
        if parent.is_symlink():
            return f"{parent} is a broken symbolic link"
    return None


def _npy_shape(fh: Any) -> tuple[int, ...]:
    fmt = np.lib.format
    version = fmt.read_magic(fh)
    if version == (1, 0):
        return tuple(fmt.read_array_header_1_0(fh)[0])
    if version == (2, 0):
        return tuple(fmt.read_array_header_2_0(fh)[0])
    return tuple(fmt.read_array(fh, allow_pickle=False).shape)  # (3, 0): rare, read it whole


def _split(node: Any, prefix: tuple[str, ...], arrays: dict[str, np.ndarray]) -> Any:
    if isinstance(node, np.ndarray):
        key = _SEP.join(prefix)
        arrays[key] = node
        return {"__array__": key}
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            if not isinstance(k, str) or _SEP in k:
                raise ValueError(f"state key {k!r} must be a string without {_SEP!r}")
            out[k] = _split(v, (*prefix, k), arrays)
        return out
    if isinstance(node, list | tuple):
        return [_split(v, (*prefix, str(i)), arrays) for i, v in enumerate(node)]
    return node


def _join(node: Any, arrays: dict[str, np.ndarray]) -> Any:
    if isinstance(node, dict):
        if set(node) == {"__array__"}:
            return arrays[node["__array__"]]
        return {k: _join(v, arrays) for k, v in node.items()}
    if isinstance(node, list):
        return [_join(v, arrays) for v in node]
    return node


def json_value(obj: Any) -> Any:
    """``obj`` as plain JSON values (numpy scalars/arrays and paths converted; ``TypeError`` for
    anything else), e.g. to compare it with what a JSON file holds."""
    return json.loads(json.dumps(obj, sort_keys=True, default=_json_default))


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"cannot write {type(obj).__name__} as JSON")
