"""A small TOML writer for case dicts (no dependency beyond the standard library).

Writes what :func:`tomllib.loads` reads back to an equal dict: top-level tables as
``[table]`` sections (nested tables as ``[table.sub]``), top-level lists of tables as
``[[table]]`` arrays of tables, everything deeper as inline values. Tuples become arrays,
numpy scalars plain numbers. A value TOML cannot hold (``None``, an object) raises
:class:`hybrid.errors.CaseError` naming where it is.
"""

import datetime
import math
import numbers
import re

import numpy as np

from hybrid.errors import CaseError

__all__ = ["dumps"]

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f",
            "\r": "\\r"}


def _string(s):
    out = []
    for ch in s:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _key(k, file, where):
    if not isinstance(k, str):
        raise CaseError("keys must be strings", file, where, repr(k))
    return k if _BARE.match(k) else _string(k)


def _float(x):
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    r = repr(x)
    return r if any(c in r for c in ".en") else r + ".0"


def _value(v, file, where, key):
    """Inline TOML text of ``v``."""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        return _float(float(v))
    if isinstance(v, (datetime.datetime, datetime.date, datetime.time)):
        return v.isoformat()
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value(x, file, where, key) for x in list(v)) + "]"
    if isinstance(v, dict):
        items = (f"{_key(k, file, where)} = {_value(x, file, where, k)}" for k, x in v.items())
        return "{" + ", ".join(items) + "}"
    raise CaseError(f"cannot be written to TOML (got {type(v).__name__})", file, where, key, v)


def _is_table_list(v):
    return isinstance(v, (list, tuple)) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def _section(lines, name, table, file, where):
    lines.append("")
    lines.append(f"[{name}]")
    subs = []
    for k, v in table.items():
        if isinstance(v, dict):
            subs.append((k, v))
        else:
            lines.append(f"{_key(k, file, where)} = {_value(v, file, where, k)}")
    for k, v in subs:
        _section(lines, f"{name}.{_key(k, file, where)}", v, file, f"{where}.{k}")


def dumps(case, file="<dict>"):
    """TOML text of the dict ``case``.

    Parameters
    ----------
    case : dict
        Top-level tables of a case (as :func:`hybrid.load_case` accepts them).
    file : str
        Named in errors.

    Returns
    -------
    str
    """
    if not isinstance(case, dict):
        raise CaseError("a case must be a table", file)
    lines = []
    for k, v in case.items():
        if not isinstance(v, dict) and not _is_table_list(v):
            lines.append(f"{_key(k, file, None)} = {_value(v, file, None, k)}")
    for k, v in case.items():
        if isinstance(v, dict):
            _section(lines, _key(k, file, None), v, file, k)
        elif _is_table_list(v):
            for i, item in enumerate(v):
                where = f"{k}[{i}]"
                lines.append("")
                lines.append(f"[[{_key(k, file, None)}]]")
                for kk, vv in item.items():
                    lines.append(f"{_key(kk, file, where)} = {_value(vv, file, where, kk)}")
    return "\n".join(lines).lstrip("\n") + "\n"
