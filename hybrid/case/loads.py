"""Validation of the ``[[loads]]`` tables of a case (used by :mod:`hybrid.case.load`).

Each load names a body, an edge (deformable bodies only) and exactly one condition among
``fix``, ``velocity``, ``velocity_table``, ``pressure``, ``force``, ``force_table``,
``damper``, ``damper_table``. It is
normalised to ``{"index", "body", "edge", "kind", "value"}`` with ``"free"`` components as
``None``. See ``docs/case-format.md``.
"""

from hybrid.case.check import as_real, as_real_or_free, check_keys, get_one_of, get_vec2
from hybrid.geometry import EDGES

__all__ = ["validate_loads", "LOAD_KINDS"]

LOAD_KINDS = ("fix", "velocity", "velocity_table", "pressure", "force", "force_table",
              "damper", "damper_table")
RIGID_ONLY = ("force", "force_table", "damper", "damper_table")
DEFORMABLE_ONLY = ("pressure",)
#: loads that impose the motion of a component (two of them may not act on the same one)
KINEMATIC = ("fix", "velocity", "velocity_table")


def _table(w, key, value, free=True):
    """A table ``[[t, a, b], ...]``: t strictly increasing, a and b numbers or "free"
    (``free=False``: numbers >= 0, a damper's coefficients)."""
    if not isinstance(value, (list, tuple)) or len(value) == 0:
        w.fail("must be a list of rows [t, a, b] (at least one)", key, value)
    rows = []
    for i, row in enumerate(value):
        if not isinstance(row, (list, tuple)) or len(row) != 3:
            w.fail(f"row {i} must be [t, a, b] (got {row!r})", key, value)
        t = as_real(w, key, row[0], ge=0, what="a time (a number)")
        if rows and not t > rows[-1][0]:
            w.fail(f"times must be strictly increasing (row {i}: t = {t:g} after "
                   f"{rows[-1][0]:g})", key, value)
        if free:
            rows.append([t, as_real_or_free(w, key, row[1]), as_real_or_free(w, key, row[2])])
        else:
            rows.append([t] + [as_real(w, key, c, ge=0, what="a damping coefficient (a number >= 0)")
                               for c in row[1:]])
    for c, axis in ((1, "x"), (2, "y")):
        free = {r[c] is None for r in rows}
        if len(free) == 2:
            w.fail(f'the {axis} component must be "free" in every row or in none', key, value)
    return rows


def _load(w, t, index, bodies):
    check_keys(w, t, ("body", "edge", *LOAD_KINDS, "dead_band"), required=("body",))
    name = t["body"]
    if not isinstance(name, str) or name not in bodies:
        known = ", ".join(bodies) or "none"
        w.fail(f"unknown body (bodies declared in [[bodies]]: {known})", "body", name)
    body = bodies[name]
    rigid = body["model"] == "rigid"
    kind = get_one_of(w, t, LOAD_KINDS, "a load needs exactly one of")
    value = t[kind]
    if rigid:
        if "edge" in t:
            w.fail("a rigid body takes its loads on the whole body: no edge", "edge", t["edge"])
        if kind in DEFORMABLE_ONLY:
            w.fail("a pressure acts on an edge of a deformable body, not on a rigid body",
                   kind, value)
        if body["fixed"] and kind != "fix":
            w.fail(f"body {name!r} is fixed (never moves): a {kind} load cannot act on it",
                   kind, value)
        edge = None
    else:
        if "edge" not in t:
            w.fail("required key is missing for a deformable body (one of "
                   + ", ".join(EDGES) + ")", "edge")
        edge = t["edge"]
        if not isinstance(edge, str) or edge not in EDGES:
            w.fail("must be one of " + ", ".join(repr(e) for e in EDGES), "edge", edge)
        if kind in RIGID_ONLY:
            w.fail(f"a {kind} load is for rigid bodies (on a deformable body use pressure)",
                   kind, value)
    if kind == "fix":
        if (not isinstance(value, (list, tuple)) or len(value) == 0
                or not all(isinstance(c, str) and c in ("x", "y") for c in value)
                or len(set(value)) != len(value)):
            w.fail('must be a non-empty list of distinct components among "x", "y"', kind,
                   value)
        norm = [c for c in ("x", "y") if c in value]
    elif kind in ("velocity", "force"):
        norm = list(get_vec2(w, t, kind, free=True))
        if norm == [None, None]:
            w.fail('both components are "free": the load does nothing', kind, value)
    elif kind == "pressure":
        norm = as_real(w, kind, value)
    elif kind == "damper":
        norm = list(get_vec2(w, t, kind))
        if min(norm) < 0:
            w.fail("damping coefficients must be >= 0", kind, value)
        if norm == [0.0, 0.0]:
            w.fail("both coefficients are 0: the load does nothing", kind, value)
    elif kind == "damper_table":
        norm = _table(w, kind, value, free=False)
    else:
        norm = _table(w, kind, value)
    out = {"index": index, "body": name, "edge": edge, "kind": kind, "value": norm}
    if kind in ("damper", "damper_table"):
        band = get_vec2(w, t, "dead_band", (0.0, 0.0))
        if min(band) < 0:
            w.fail("dead-band speeds must be >= 0 (m/s)", "dead_band", t["dead_band"])
        out["dead_band"] = list(band)
    elif "dead_band" in t:
        w.fail("dead_band goes with a damper or damper_table load", "dead_band", t["dead_band"])
    return out


def _imposed(load):
    """Components ("x", "y") whose motion a load imposes."""
    kind, v = load["kind"], load["value"]
    if kind == "fix":
        return set(v)
    if kind == "velocity":
        return {a for a, c in zip("xy", v) if c is not None}
    if kind == "velocity_table":
        return {a for a, c in zip("xy", v[0][1:]) if c is not None}
    return set()


def validate_loads(top, tables, bodies):
    """Validate every ``[[loads]]`` table.

    Parameters
    ----------
    top : hybrid.case.check.Where
        The case-level place (its file).
    tables : list of dict
        The raw ``[[loads]]`` tables.
    bodies : list of dict
        The normalised bodies.

    Returns
    -------
    list of dict
        ``{"index", "body", "edge", "kind", "value"}`` per load, in order.
    """
    by_name = {b["name"]: b for b in bodies}
    loads, seen = [], {}
    for k, t in enumerate(tables):
        w = top.sub(f"loads[{k}]")
        load = _load(w, t, k, by_name)
        for axis in sorted(_imposed(load)):
            place = (load["body"], load["edge"], axis)
            if place in seen:
                w.fail(f"the {axis} motion of this {'edge' if load['edge'] else 'body'} is "
                       f"already imposed by loads[{seen[place]}]", load["kind"], t[load["kind"]])
            seen[place] = k
        loads.append(load)
    return loads
