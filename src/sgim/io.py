"""Atomic files and pickle-free state snapshots.

A *state* is a nested ``dict`` whose leaves are numpy arrays or JSON values (numbers, strings,
lists, dicts, ``None``). ``save_state`` writes the arrays to an ``.npz`` and the JSON part into the
same file; ``load_state`` reads it back with ``allow_pickle=False``. Every write goes to a temporary
file in the target directory and is moved into place with ``os.replace``, so a reader never sees
a half-written file.
"""

from __future__ import annotations

import io
import json
import os
import tempfile
import zipfile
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


def atomic_savez(path: str | os.PathLike[str], arrays: dict[str, np.ndarray]) -> None:
    """Write arrays as a compressed ``.npz``, atomically and byte-reproducibly.

    ``np.savez`` stamps each zip entry with the current time, so equal arrays would give unequal
    files; here every entry has a fixed timestamp and arrays are written in key order. Object
    arrays are refused (they would need pickle).
    """
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for key in sorted(arrays):
            value = np.asarray(arrays[key])
            if value.dtype == object:
                raise TypeError(f"array {key!r} has dtype object; refusing to pickle it")
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with zf.open(info, "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, value, allow_pickle=False)
    atomic_write_bytes(path, buf.getvalue())


def save_state(path: str | os.PathLike[str], state: State) -> None:
    """Save a nested state (arrays + JSON) as one ``.npz`` file, atomically."""
    arrays: dict[str, np.ndarray] = {}
    tree = _split(state, (), arrays)
    arrays[_JSON_KEY] = np.array(json.dumps(tree, default=_json_default))
    atomic_savez(path, arrays)


def load_state(path: str | os.PathLike[str]) -> State:
    """Inverse of ``save_state``."""
    with np.load(path, allow_pickle=False) as npz:
        tree = json.loads(str(npz[_JSON_KEY]))
        arrays = {k: npz[k] for k in npz.files if k != _JSON_KEY}
    result = _join(tree, arrays)
    assert isinstance(result, dict)
    return result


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
