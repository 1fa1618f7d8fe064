"""Checkpoints: a nested dict of arrays and JSON-able values <-> one .npz file, bitwise round trip,
written atomically."""
from __future__ import annotations

import io
import json

import numpy as np

from slugflow.runio import atomic_write_bytes

_CKPT_FORMAT = "slugflow-checkpoint-1"
_META = "__meta__"
_MARKERS = ("__ndarray__", "__npscalar__", "__tuple__")


def save_checkpoint(path, state: dict):
    """Write ``state`` (nested dicts/lists/tuples of numpy arrays, numpy scalars and JSON-able values,
    str dict keys) to one .npz file atomically (temporary file + os.replace): a failed write leaves the
    previous file untouched.  ``load_checkpoint`` returns an equal structure, arrays bitwise identical with
    their dtypes and shapes, numpy scalars as numpy scalars, floats exact (JSON writes repr()).
    """
    if not isinstance(state, dict):
        raise TypeError(f"save_checkpoint: state must be a dict, got {type(state).__name__}")
    arrays = {}

    def encode(obj, where):
        if isinstance(obj, np.ndarray):
            if obj.dtype.hasobject:
                raise TypeError(f"save_checkpoint: '{where}' is an object array")
            key = f"a{len(arrays)}"
            arrays[key] = obj
            return {"__ndarray__": key}
        if isinstance(obj, np.generic):
            key = f"a{len(arrays)}"
            arrays[key] = np.asarray(obj)
            return {"__npscalar__": key}
        if isinstance(obj, dict):
            out = {}
            for k, v in obj.items():
                if not isinstance(k, str) or k in _MARKERS:
                    raise TypeError(f"save_checkpoint: key {k!r} in '{where}' must be a str and not a marker")
                out[k] = encode(v, f"{where}.{k}")
            return out
        if isinstance(obj, tuple):
            return {"__tuple__": [encode(v, f"{where}[{i}]") for i, v in enumerate(obj)]}
        if isinstance(obj, list):
            return [encode(v, f"{where}[{i}]") for i, v in enumerate(obj)]
        if obj is None or isinstance(obj, (bool, int, float, str)):
            return obj
        raise TypeError(f"save_checkpoint: '{where}' has unsupported type {type(obj).__name__}")

    meta = {"format": _CKPT_FORMAT, "state": encode(state, "state")}
    arrays[_META] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    atomic_write_bytes(path, buf.getvalue())


def load_checkpoint(path) -> dict:
    """Read a file written by ``save_checkpoint``."""
    with np.load(path, allow_pickle=False) as z:
        if _META not in z.files:
            raise ValueError(f"checkpoint '{path}': not a slugflow checkpoint (no {_META})")
        meta = json.loads(z[_META].tobytes().decode())
        if meta.get("format") != _CKPT_FORMAT:
            raise ValueError(f"checkpoint '{path}': format {meta.get('format')!r}, expected {_CKPT_FORMAT!r}")
        arrays = {k: z[k] for k in z.files if k != _META}

    def decode(obj):
        if isinstance(obj, dict):
            if "__ndarray__" in obj and len(obj) == 1:
                return arrays[obj["__ndarray__"]]
            if "__npscalar__" in obj and len(obj) == 1:
                return arrays[obj["__npscalar__"]][()]
            if "__tuple__" in obj and len(obj) == 1:
                return tuple(decode(v) for v in obj["__tuple__"])
            return {k: decode(v) for k, v in obj.items()}
        if isinstance(obj, list):
            return [decode(v) for v in obj]
        return obj

    return decode(meta["state"])
