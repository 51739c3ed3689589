"""Plain data for transport: numpy arrays as ``{"dtype", "shape", "data"}`` with raw bytes.

Everything that crosses a process boundary (task payloads, results, checkpoints) is made of
dicts, lists, numbers, strings and such packed arrays, so that msgpack carries it exactly —
floats round-trip bit for bit.
"""

from __future__ import annotations

import numpy as np


def pack_array(a: np.ndarray) -> dict:
    a = np.ascontiguousarray(a)
    return {"dtype": a.dtype.str, "shape": list(a.shape), "data": a.tobytes()}


def unpack_array(p: dict) -> np.ndarray:
    return np.frombuffer(p["data"], dtype=np.dtype(p["dtype"])).reshape(p["shape"]).copy()
