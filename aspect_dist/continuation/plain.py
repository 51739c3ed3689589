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


def read_json(path, what: str):
    """The JSON document in ``path``.

    Raises:
        InvalidInputError: the file cannot be read or is not JSON (the message starts with ``what``).
    """
    import json
    from pathlib import Path

    from ..errors import InvalidInputError

    try:
        return json.loads(Path(path).read_text())
    except OSError as exc:
        raise InvalidInputError(f"{what}: cannot read {str(path)!r}: {exc.strerror}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InvalidInputError(f"{what}: {str(path)!r} is not valid JSON ({exc})") from None
