"""Checks of single case values: types, ranges, vectors, tables, polygons.

Every check takes a :class:`Where` (the file and the table being read) and raises
:class:`hybrid.errors.CaseError` naming the file, the table, the key and the value. Booleans are
never numbers; integers are accepted where a float is asked; NaN and infinities are refused.
Used by :mod:`hybrid.case.load`, :mod:`hybrid.case.loads` and the generators.
"""

import dataclasses
import difflib
import math
import numbers

import numpy as np

from hybrid.errors import CaseError
from hybrid.geometry import polygon_area, polygon_defect

__all__ = [
    "MISSING",
    "Where",
    "check_keys",
    "get_real",
    "get_int",
    "get_bool",
    "get_choice",
    "get_name",
    "get_vec2",
    "get_interval",
    "as_real",
    "as_real_or_free",
    "check_polygon",
    "node_estimate",
    "x_extent",
    "check_extent",
    "about",
    "LARGE",
    "LENGTH_MAX",
]

#: marks a value not given (a required key is missing)
MISSING = CaseError._missing
#: a bound no physical input comes near (moduli, stiffnesses, 1 / density): beyond it the
#: products the scene builder forms overflow a float
LARGE = 1e30
#: µm: the largest coordinate, size or node spacing of a body (a float keeps 1e-7 µm of
#: resolution at 1e9 µm; beyond it the geometry of contacts loses its digits)
LENGTH_MAX = 1e9
#: µm: the shortest edge of a shape (the contact detection divides by squared lengths)
EDGE_MIN = 1e-6


@dataclasses.dataclass(frozen=True)
class Where:
    """The place a value is read from: the case file and the table inside it.

    Parameters
    ----------
    file : str or None
        Path of the case file, or ``"<dict>"``; None when not known (an error raised while
        generating a sample: :func:`hybrid.case.load_case` adds the file).
    table : str
        Table name, e.g. ``"bodies[2]"``, ``"contacts[0].after_break"``,
        ``"generators[1].size"``.
    """

    file: str | None
    table: str | None = None

    def sub(self, name):
        """The place of a sub-table ``name`` of this table."""
        table = name if not self.table else f"{self.table}.{name}"
        return Where(self.file, table)

    def fail(self, message, key=None, value=MISSING):
        """Raise a :class:`CaseError` at this place."""
        raise CaseError(message, self.file, self.table, key, value)


def _type_name(value):
    if isinstance(value, (bool, np.bool_)):
        return "a boolean"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, numbers.Integral):
        return "an integer"
    if isinstance(value, numbers.Real):
        return "a number"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, (list, tuple)):
        return "a list"
    return f"a {type(value).__name__}"


def check_keys(where, table, allowed, required=(), what="table"):
    """Check that ``table`` is a table whose keys are all in ``allowed`` and include ``required``.

    Parameters
    ----------
    where : Where
        The place of ``table``.
    table : object
        The value to check.
    allowed, required : iterable of str
        Keys accepted, keys that must be present.
    what : str
        How the table is called in the message when it is not a table.
    """
    if not isinstance(table, dict):
        where.fail(f"must be a {what} (got {_type_name(table)})", value=table)
    allowed = list(allowed)
    for key in table:
        if not isinstance(key, str):
            where.fail("keys must be strings", key=repr(key))
        if key not in allowed:
            hint = difflib.get_close_matches(key, allowed, n=1)
            hint = f" (did you mean {hint[0]!r}?)" if hint else ""
            where.fail(f"unknown key{hint}; allowed keys: {', '.join(allowed)}", key, table[key])
    for key in required:
        if key not in table:
            where.fail("required key is missing", key)


def as_real(where, key, value, *, gt=None, ge=None, lt=None, le=None, what=None):
    """``value`` as a finite float within the given bounds (ints accepted, booleans refused)."""
    label = what or "a number"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        where.fail(f"must be {label} (got {_type_name(value)})", key, value)
    try:
        x = float(value)
    except (OverflowError, ValueError, TypeError):
        where.fail(f"must be {label} that fits a float", key, value)
    if not math.isfinite(x):
        where.fail("must be a finite number", key, value)
    if gt is not None and not x > gt:
        where.fail(f"must be > {gt:g}", key, value)
    if ge is not None and not x >= ge:
        where.fail(f"must be >= {ge:g}", key, value)
    if lt is not None and not x < lt:
        where.fail(f"must be < {lt:g}", key, value)
    if le is not None and not x <= le:
        where.fail(f"must be <= {le:g}", key, value)
    return x


def as_real_or_free(where, key, value):
    """A float, or ``None`` for the string ``"free"``."""
    if isinstance(value, str):
        if value == "free":
            return None
        where.fail('must be a number or "free"', key, value)
    return as_real(where, key, value, what='a number or "free"')


def get_real(where, table, key, default=MISSING, **bounds):
    """Read ``table[key]`` as a bounded float; ``default`` when absent (required if MISSING)."""
    if key not in table:
        if default is MISSING:
            where.fail("required key is missing", key)
        return default
    return as_real(where, key, table[key], **bounds)


def get_int(where, table, key, default=MISSING, lo=None, hi=None):
    """Read ``table[key]`` as an integer in ``[lo, hi]`` (floats and booleans refused)."""
    if key not in table:
        if default is MISSING:
            where.fail("required key is missing", key)
        return default
    value = table[key]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        where.fail(f"must be an integer (got {_type_name(value)})", key, value)
    n = int(value)
    if lo is not None and n < lo:
        where.fail(f"must be >= {lo}", key, value)
    if hi is not None and n > hi:
        where.fail(f"must be <= {hi}", key, value)
    return n


def get_bool(where, table, key, default=MISSING):
    """Read ``table[key]`` as a boolean (``true`` / ``false`` only)."""
    if key not in table:
        if default is MISSING:
            where.fail("required key is missing", key)
        return default
    value = table[key]
    if not isinstance(value, (bool, np.bool_)):
        where.fail(f"must be true or false (got {_type_name(value)})", key, value)
    return bool(value)


def get_choice(where, table, key, choices, default=MISSING):
    """Read ``table[key]`` as one of the strings ``choices``."""
    if key not in table:
        if default is MISSING:
            where.fail("required key is missing", key)
        return default
    value = table[key]
    if not isinstance(value, str) or value not in choices:
        where.fail("must be one of " + ", ".join(repr(c) for c in choices), key, value)
    return value


def get_one_of(where, table, keys, what):
    """The one key of ``keys`` the table sets (its kind), refusing none or several.

    ``what`` names the choice in the message: "a body needs exactly one shape among ...".
    """
    given = [k for k in keys if k in table]
    if len(given) != 1:
        where.fail(f"{what} " + ", ".join(keys) + (f" (got {', '.join(given)})" if given else ""),
                   ", ".join(given) if given else None, [table[k] for k in given] if given else MISSING)
    return given[0]


def get_name(where, table, key, what="name"):
    """Read a required name: a non-empty string without ``/`` (names become HDF5 paths)."""
    if key not in table:
        where.fail("required key is missing", key)
    value = table[key]
    if not isinstance(value, str):
        where.fail(f"must be a string (got {_type_name(value)})", key, value)
    if not value.strip() or "/" in value or value != value.strip():
        where.fail(f"a {what} must be non-empty, without '/' and without leading or trailing "
                   "spaces", key, value)
    return value


def get_vec2(where, table, key, default=MISSING, free=False, **bounds):
    """Read a pair ``[a, b]`` of floats (or ``None`` for ``"free"`` when ``free``), each
    within ``bounds`` (``gt``, ``ge``, ``lt``, ``le`` as for :func:`as_real`)."""
    if key not in table:
        if default is MISSING:
            where.fail("required key is missing", key)
        return default
    value = table[key]
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        where.fail("must be a list of 2 numbers" + (' (or "free")' if free else ""), key, value)
    if free:
        return tuple(as_real_or_free(where, key, v) for v in value)
    return tuple(as_real(where, key, v, **bounds) for v in value)


def get_interval(where, table, key, default=MISSING):
    """Read an interval ``[low, high]`` (µm), ``low < high``, within ±LENGTH_MAX.

    Returns a list ``[low, high]`` of floats, or ``default`` when absent (a dict case may
    give ``None`` for an optional interval: the same as absent).
    """
    if key not in table or (table[key] is None and default is None):
        if default is MISSING:
            where.fail("required key is missing", key)
        return default
    value = table[key]
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        where.fail("must be two numbers [low, high] (µm)", key, value)
    lo, hi = (as_real(where, key, v) for v in value)
    if not hi > lo:
        where.fail("must have low < high", key, value)
    if not max(abs(lo), abs(hi)) <= LENGTH_MAX:
        where.fail(f"coordinates too large: must lie within ±{LENGTH_MAX:g} µm", key, value)
    return [lo, hi]


def about(n):
    """``"about 1.2e+06"`` of a count estimate, or ``"an unbounded number of"`` when ``n``
    overflowed."""
    return f"about {n:.3g}" if math.isfinite(n) else "an unbounded number of"


def node_estimate(shape, model, element, spacing):
    """About how many nodes a body gets: boundary points (perimeter / spacing) for a rigid
    body, field nodes too (area / spacing^2, four times more for P2) for a deformable one.
    ``inf`` when the sizes overflow; None for a mesh file (its nodes are its own)."""
    kind = shape["kind"]
    if kind == "mesh":
        return None
    with np.errstate(all="ignore"):
        if kind == "disc":
            r = np.float64(shape["radius"])
            perimeter, area = 2.0 * math.pi * r, math.pi * r * r
        elif kind == "rectangle":
            x0, y0, x1, y1 = (np.float64(c) for c in shape["bounds"])
            perimeter, area = 2.0 * ((x1 - x0) + (y1 - y0)), (x1 - x0) * (y1 - y0)
        else:
            v = np.array(shape["vertices"], float)
            w = np.roll(v, -1, axis=0)
            perimeter = np.sum(np.hypot(w[:, 0] - v[:, 0], w[:, 1] - v[:, 1]))
            area = 0.5 * abs(np.sum(v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]))
        n = perimeter / spacing
        if model != "rigid":
            n = n + (4.0 if element == "P2" else 1.0) * area / spacing / spacing
    return float(n)


def x_extent(shape):
    """Width (µm) of a normalised shape along x, as the body models see it (a disc is its
    polygon); None for a mesh file."""
    kind = shape["kind"]
    if kind == "mesh":
        return None
    if kind == "rectangle":
        return shape["bounds"][2] - shape["bounds"][0]
    if kind == "disc":
        x = shape["radius"] * np.cos(2.0 * np.pi * np.arange(shape["sides"]) / shape["sides"])
    else:
        x = np.array([v[0] for v in shape["vertices"]])
    return float(np.max(x) - np.min(x))


def check_polygon(where, key, value):
    """Validate a polygon and return its vertices counter-clockwise.

    Parameters
    ----------
    where : Where
    key : str
    value : list of [x, y]
        Vertices in µm, at least 3, each listed once (the first is not repeated at the end).

    Returns
    -------
    list of [float, float]
        The vertices, reversed when the polygon was given clockwise.
    """
    if not isinstance(value, (list, tuple)) or len(value) < 3:
        where.fail("must be a list of at least 3 vertices [x, y]", key, value)
    pts = []
    for v in value:
        if not isinstance(v, (list, tuple)) or len(v) != 2:
            where.fail(f"every vertex must be a pair [x, y] (got {v!r})", key, value)
        pts.append([as_real(where, key, c) for c in v])
    p = np.array(pts)
    q = np.roll(p, -1, axis=0)
    n = len(p)
    same = np.all(p == q, axis=1)
    if same.any():
        i = int(np.argmax(same))
        if i == n - 1:
            where.fail("the last vertex repeats the first: list each vertex once", key, value)
        where.fail(f"vertices {i} and {i + 1} coincide", key, value)
    with np.errstate(all="ignore"):
        check_extent(where, key, value, p, np.hypot(q[:, 0] - p[:, 0], q[:, 1] - p[:, 1]))
        return _simple_ccw(where, key, value, pts, p, q)


def check_extent(where, key, value, points, edges):
    """Refuse a shape whose coordinates pass ±LENGTH_MAX or with an edge below EDGE_MIN (µm).

    Parameters
    ----------
    points : (n, 2) float, µm, the shape's extreme points (vertices, corners)
    edges : (m,) float, µm, the lengths of its edges
    """
    with np.errstate(all="ignore"):
        far = float(np.max(np.abs(points)))
    if not far <= LENGTH_MAX:
        where.fail(f"coordinates too large: a shape must lie within ±{LENGTH_MAX:g} µm", key,
                   value)
    short = int(np.argmin(edges))
    if not edges[short] >= EDGE_MIN:
        where.fail(f"an edge of {edges[short]:.3g} µm (edge {short}): edges must be at least "
                   f"{EDGE_MIN:g} µm long", key, value)


def _simple_ccw(where, key, value, pts, p, q):
    extent = float(np.max(p.max(axis=0) - p.min(axis=0)))
    defect = polygon_defect(p)
    if defect is not None and defect[0] == "fold":
        where.fail(f"edges {defect[1]} and {defect[2]} fold back onto each other: the polygon "
                   "is not simple", key, value)
    if defect is not None:
        where.fail(f"edges {defect[1]} and {defect[2]} intersect: the polygon must be simple "
                   "(no self intersection)", key, value)
    area = polygon_area(p)
    if not math.isfinite(area):
        where.fail("coordinates too large to compute the area", key, value)
    if not abs(area) > 1e-12 * extent * extent:
        where.fail("the polygon has zero area", key, value)
    if area < 0:
        pts.reverse()
    return pts
