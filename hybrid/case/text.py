"""The TOML text of a case given as a dict (the ``case`` attribute of its result files).

Written by tomli-w: top-level tables as ``[table]`` sections, nested tables as
``[table.sub]`` sections, lists of tables as ``[[table]]``, arrays one item per line.
:func:`tomllib.loads` reads the text back to a dict equal to the input, so that
``load_case(text)`` gives an equal :class:`hybrid.case.Case`. Numpy scalars are written as
plain numbers; a value TOML cannot hold (``None``, an object) raises
:class:`hybrid.errors.CaseError`.
"""

import copy
import datetime
import os

import numpy as np
import tomli_w

from hybrid.errors import CaseError

__all__ = ["dumps", "plain"]


def plain(value):
    """A deep copy of a dict case with tuples and numpy arrays as lists, numpy scalars as
    Python numbers and paths as strings."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return copy.copy(value)


def dumps(case, file="<dict>"):
    """TOML text of the dict ``case``.

    Parameters
    ----------
    case : dict
        Top-level tables of a case (as :func:`hybrid.case.load_case` accepts them).
    file : str
        Named in errors.

    Returns
    -------
    str
    """
    if not isinstance(case, dict):
        raise CaseError("a case must be a table", file)
    case = plain(case)
    for name, value in case.items():
        items = enumerate(value) if _is_table_list(value) else [(None, value)]
        for i, item in items:
            table = name if i is None else f"{name}[{i}]"
            bad = _unwritable(item, "")
            if bad is not None:
                key, v = bad
                raise CaseError(f"cannot be written to TOML (got {type(v).__name__})", file,
                                table if key else None, key or name, v)
    return tomli_w.dumps(case)


_TOML_LEAVES = (str, bool, int, float, datetime.datetime, datetime.date, datetime.time)


def _is_table_list(v):
    return isinstance(v, list) and len(v) > 0 and all(isinstance(x, dict) for x in v)


def _unwritable(value, key):
    """``(dotted key, value)`` of the first value TOML cannot hold inside ``value``, or None."""
    if isinstance(value, dict):
        for k, v in value.items():
            if not isinstance(k, str):
                return (f"{key}.{k!r}" if key else repr(k)), k
            bad = _unwritable(v, f"{key}.{k}" if key else k)
            if bad is not None:
                return bad
        return None
    if isinstance(value, list):
        for v in value:
            bad = _unwritable(v, key)
            if bad is not None:
                return bad
        return None
    return None if isinstance(value, _TOML_LEAVES) else (key, value)
