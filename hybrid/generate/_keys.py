"""Small checkers shared by the generator validators (each raises a one-line CaseError)."""

import math

import numpy as np

from hybrid.errors import CaseError

__all__ = ["Checker", "finite", "check_extent", "about", "MAX_GRAINS", "MAX_NODES_PER_GRAIN",
           "LENGTH_MAX", "MAX_ITERATIONS"]

MODELS = ("rigid", "meshfree", "fem")
#: most grains a generator makes, and most nodes a grain gets: beyond them a table is refused
#: (they stand far above what a run can hold, and keep the arithmetic of sizes finite)
MAX_GRAINS = 100_000
MAX_NODES_PER_GRAIN = 10_000_000
#: µm: the largest coordinate or node spacing (as for bodies: hybrid.case.check.LENGTH_MAX)
LENGTH_MAX = 1e9
#: most seed moves of the size relaxation (``max_iterations``; 300 by default)
MAX_ITERATIONS = 100_000


def finite(v):
    """True for a finite real number (booleans, and integers too large for a float, refused)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:
        return False


def check_extent(table, length, mean_d, area, error):
    """Refuse a box narrower than one grain, or holding too many grains.

    Parameters
    ----------
    table : dict
        A normalized generator table (``kind``, ``x``, ``size``).
    length : float
        µm, the box's x-length (``x``, or the period when ``x`` is not given).
    mean_d : float
        µm, the mean grain size.
    area : float
        µm^2, the area the grains fill (the box, times the solid fraction for debris).
    error : callable(message, key, value) -> CaseError
    """
    what = "matrix" if table["kind"] == "voronoi-matrix" else "layer"
    x = table.get("x")
    if not length >= mean_d:
        span = "" if x is not None else " (x spans the period, run.periodic_x)"
        raise error(f"the {what} must be at least one mean grain size ({mean_d:.3g} µm) wide; "
                    f"it is {length:.3g} µm{span}", "x", CaseError._missing if x is None else x)
    with np.errstate(all="ignore"):
        n = np.float64(area) / (0.25 * math.pi * np.float64(mean_d) ** 2)
    if not n <= MAX_GRAINS:
        raise error(f"the {what} ({length:.3g} µm wide) would hold {about(n)} grains of mean "
                    f"size {mean_d:.3g} µm (at most {MAX_GRAINS}): make the grains larger or the "
                    "box smaller", "size", CaseError._missing)


def about(n):
    """``"about 1.2e+06"``, or ``"an unbounded number of"`` when ``n`` overflowed."""
    return f"about {n:.3g}" if math.isfinite(n) else "an unbounded number of"


class Checker:
    """Reads keys of one ``[[generators]]`` table, records them, raises on bad values."""

    def __init__(self, table, where):
        self.table = table
        self.where = where
        self.seen = {"kind", "group"}

    def error(self, message, key=None, value=CaseError._missing):
        return CaseError(message, file=self.where.get("file"), table=self.where.get("table"),
                         key=key, value=value)

    def has(self, key):
        return key in self.table

    def get(self, key, default=CaseError._missing):
        self.seen.add(key)
        if key in self.table:
            return self.table[key]
        if default is CaseError._missing:
            raise self.error("is required", key=key)
        return default

    def number(self, key, default=CaseError._missing, lo=None, hi=None, lo_open=False, hi_open=False,
               integer=False):
        v = self.get(key, default)
        if not finite(v):
            raise self.error("must be a number", key, v)
        if integer and int(v) != v:
            raise self.error("must be an integer", key, v)
        if lo is not None and (v < lo or (lo_open and v == lo)):
            raise self.error(f"must be {'>' if lo_open else '>='} {lo}", key, v)
        if hi is not None and (v > hi or (hi_open and v == hi)):
            raise self.error(f"must be {'<' if hi_open else '<='} {hi}", key, v)
        return int(v) if integer else float(v)

    def string(self, key, default=CaseError._missing, choices=None):
        v = self.get(key, default)
        if not isinstance(v, str) or not v:
            raise self.error("must be a non-empty string", key, v)
        if choices is not None and v not in choices:
            raise self.error(f"must be one of {', '.join(choices)}", key, v)
        return v

    def interval(self, key, default=CaseError._missing):
        v = self.get(key, default)
        if v is None and default is None:  # optional, and not given (or given as None)
            return None
        ok = isinstance(v, (list, tuple)) and len(v) == 2 and all(finite(t) for t in v)
        if not ok:
            raise self.error("must be two numbers [low, high] (µm)", key, v)
        if not v[1] > v[0]:
            raise self.error("must have low < high", key, v)
        if not max(abs(v[0]), abs(v[1])) <= LENGTH_MAX:
            raise self.error(f"coordinates too large: must lie within ±{LENGTH_MAX:g} µm", key,
                             v)
        return [float(v[0]), float(v[1])]

    def common(self, default_model):
        """The keys every generator has: model, material, node_spacing, options."""
        out = {
            "kind": self.table.get("kind"),
            "group": self.table.get("group"),
            "model": self.string("model", default_model, MODELS),
            "material": self.string("material"),
            "node_spacing": self.number("node_spacing", 0.1, lo=0.0, lo_open=True, hi=LENGTH_MAX),
        }
        opts = self.get("options", {})
        if not isinstance(opts, dict):
            raise self.error("must be a table", "options", opts)
        out["options"] = dict(opts)
        g = out["group"]
        if not isinstance(g, str) or not g:
            raise self.error("must be a non-empty string", "group", g)
        return out

    def grain_nodes(self, out, d_max):
        """Refuse a node spacing giving a grain of size ``d_max`` (µm) too many nodes."""
        h = out["node_spacing"]
        with np.errstate(all="ignore"):
            r = np.float64(d_max) / h
            n = math.pi * r if out["model"] == "rigid" else 0.25 * math.pi * r * r + math.pi * r
        if not n <= MAX_NODES_PER_GRAIN:
            raise self.error(f"gives {about(n)} nodes to a grain of {d_max:.3g} µm (at most "
                             f"{MAX_NODES_PER_GRAIN}): raise node_spacing", "node_spacing",
                             self.table.get("node_spacing", h))

    def finish(self):
        for k in self.table:
            if k not in self.seen:
                raise self.error("unknown key", k, self.table[k])
