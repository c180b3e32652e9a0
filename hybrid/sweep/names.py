"""Deterministic, file-safe point names made from the values of a sweep's axes."""

import hashlib
import re

__all__ = ["check_name", "format_value", "point_name", "NAME_MAX"]

_SAFE = re.compile(r"^[A-Za-z0-9._+-]+$")
#: longest name kept as it is; a longer one keeps its first characters and a hash of all
NAME_MAX = 96


def check_name(name):
    """Refuse a point name that is not a plain file name (letters, digits, ``. _ - +``)."""
    if not isinstance(name, str) or not _SAFE.match(name) or name in (".", ".."):
        raise ValueError(f"point name {name!r}: use letters, digits and . _ - + only")
    return name


def format_value(v):
    """A value as a short file-safe token, the same on every machine and Python >= 3.11.

    Floats take their shortest round-trip form (``repr``: 0.001 -> ``0.001``, 1e-4 ->
    ``0.0001``, 1e-05 -> ``1e-05``), with a trailing ``.0`` dropped (800.0 -> ``800``);
    booleans ``true``/``false``; strings keep their safe characters; lists join their items
    with ``+``.
    """
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        text = repr(v)
        return text[:-2] if text.endswith(".0") else text
    if isinstance(v, (list, tuple)):
        return "+".join(format_value(x) for x in v) or "empty"
    if isinstance(v, dict):
        return "+".join(f"{k}{format_value(x)}" for k, x in sorted(v.items())) or "empty"
    text = re.sub(r"[^A-Za-z0-9._+-]+", "-", str(v)).strip("-")
    return text or "x"


def point_name(labels, values):
    """``label1value1__label2value2``: one token per axis, in the axes' order.

    Parameters
    ----------
    labels : list of str, the axes' labels
    values : list, the point's value on each axis

    Returns
    -------
    str: a file-safe name (longer than `NAME_MAX`: cut, with the first 10 hex digits of
    the SHA-256 of the full name appended).
    """
    full = "__".join(f"{format_value(lab)}-{format_value(v)}"
                     for lab, v in zip(labels, values)) or "base"
    if len(full) > NAME_MAX:
        digest = hashlib.sha256(full.encode()).hexdigest()[:10]
        full = f"{full[:NAME_MAX - 11]}-{digest}"
    return check_name(full)
