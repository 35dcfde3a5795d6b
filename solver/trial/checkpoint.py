"""Bit-exact serialisation of a trial state to bytes and back (no file I/O: the caller writes them).

A state is a tree of ``dict`` (str keys, order kept), ``list``, ``tuple``, numpy arrays (any
non-object dtype, shape and memory order), numpy scalars, Python ``int`` (any size), ``float``
(incl. NaN/±inf, stored as ``float.hex``), ``bool``, ``str``, ``None`` and
``numpy.random.Generator`` objects (stored as their bit generator's name and ``state`` dict and
rebuilt as a Generator of the same class continuing the same stream). Nothing is pickled.

Format: an uncompressed ``.npz`` (``numpy.savez``) in memory: ``a0, a1, …`` hold the arrays and
numpy scalars, ``__tree__`` the JSON description of the tree, ``__sha256__`` a digest of both, so
a truncated or altered blob is refused with :class:`CheckpointError` instead of resuming from
garbage. A caller writing the bytes to a file should write a temporary file and rename it
(atomic), so a kill during the write leaves the previous checkpoint intact.
"""
from __future__ import annotations

import hashlib
import io
import json
import zipfile

import numpy as np

FORMAT = "clogcampaign-trial-checkpoint/1"
_BITGENS = {"PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64"}


class CheckpointError(ValueError):
    """The bytes are not a valid checkpoint of this format (truncated, altered, other format)."""


def _encode(obj, arrays: list):
    if isinstance(obj, np.random.Generator):
        bg = obj.bit_generator
        name = type(bg).__name__
        if name not in _BITGENS:
            raise TypeError(f"unsupported bit generator {name}")
        return {"t": "gen", "bitgen": name, "state": _encode(bg.state, arrays)}
    if isinstance(obj, np.ndarray):
        if obj.dtype.hasobject:
            raise TypeError("object arrays cannot be checkpointed")
        arrays.append(obj)
        return {"t": "nd", "k": f"a{len(arrays) - 1}"}
    if isinstance(obj, np.generic):
        arrays.append(np.asarray(obj))
        return {"t": "np", "k": f"a{len(arrays) - 1}"}
    if isinstance(obj, bool):
        return {"t": "bool", "v": obj}
    if isinstance(obj, int):
        return {"t": "int", "v": str(obj)}
    if isinstance(obj, float):
        return {"t": "float", "v": obj.hex()}
    if isinstance(obj, str):
        return {"t": "str", "v": obj}
    if obj is None:
        return {"t": "none"}
    if isinstance(obj, dict):
        for k in obj:
            if not isinstance(k, str):
                raise TypeError(f"dict keys must be str, got {k!r}")
        return {"t": "dict", "items": [[k, _encode(v, arrays)] for k, v in obj.items()]}
    if isinstance(obj, (list, tuple)):
        return {"t": "list" if isinstance(obj, list) else "tuple",
                "items": [_encode(v, arrays) for v in obj]}
    raise TypeError(f"cannot checkpoint object of type {type(obj).__name__}")


def _decode(node, arrays):
    t = node["t"]
    if t == "nd":
        return arrays[node["k"]]
    if t == "np":
        return arrays[node["k"]][()]
    if t == "bool":
        return bool(node["v"])
    if t == "int":
        return int(node["v"])
    if t == "float":
        return float.fromhex(node["v"])
    if t == "str":
        return node["v"]
    if t == "none":
        return None
    if t == "dict":
        return {k: _decode(v, arrays) for k, v in node["items"]}
    if t == "list":
        return [_decode(v, arrays) for v in node["items"]]
    if t == "tuple":
        return tuple(_decode(v, arrays) for v in node["items"])
    if t == "gen":
        if node["bitgen"] not in _BITGENS:
            raise CheckpointError(f"unknown bit generator {node['bitgen']!r}")
        bg = getattr(np.random, node["bitgen"])()
        bg.state = _decode(node["state"], arrays)
        return np.random.Generator(bg)
    raise CheckpointError(f"unknown node type {t!r}")


def _digest(tree: bytes, arrays: dict) -> bytes:
    h = hashlib.sha256(tree)
    for k in sorted(arrays):
        a = arrays[k]
        h.update(k.encode())
        h.update(str((a.dtype.str, a.shape, bool(a.flags.f_contiguous and not a.flags.c_contiguous))).encode())
        h.update(np.ascontiguousarray(a).tobytes() if a.size else b"")
    return h.digest()


def dumps(state) -> bytes:
    """Serialise ``state`` (see module docstring) to bytes. Raises TypeError on unsupported types."""
    arrays: list = []
    tree = _encode(state, arrays)
    tree_b = json.dumps({"format": FORMAT, "tree": tree}, separators=(",", ":")).encode()
    named = {f"a{i}": a for i, a in enumerate(arrays)}
    buf = io.BytesIO()
    np.savez(buf, __tree__=np.frombuffer(tree_b, dtype=np.uint8),
             __sha256__=np.frombuffer(_digest(tree_b, named), dtype=np.uint8), **named)
    return buf.getvalue()


def loads(blob: bytes):
    """Inverse of :func:`dumps`: arrays come back with the same dtype, shape, order and bits."""
    try:
        with np.load(io.BytesIO(blob), allow_pickle=False) as z:
            files = dict((k, z[k]) for k in z.files)
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as e:
        raise CheckpointError(f"not a readable checkpoint: {e}") from None
    try:
        tree_b = files.pop("__tree__").tobytes()
        digest = files.pop("__sha256__").tobytes()
    except KeyError:
        raise CheckpointError("not a trial checkpoint (no __tree__/__sha256__)") from None
    if _digest(tree_b, files) != digest:
        raise CheckpointError("checkpoint digest mismatch (altered or truncated)")
    meta = json.loads(tree_b)
    if meta.get("format") != FORMAT:
        raise CheckpointError(f"checkpoint format {meta.get('format')!r}, expected {FORMAT!r}")
    return _decode(meta["tree"], files)
