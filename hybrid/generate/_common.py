"""What every generator table shares: its common keys, its box along x, and the limits on
how many grains and nodes it makes.

Checked in the case's vocabulary (:mod:`hybrid.case.check`): every error is a one-line
:class:`hybrid.errors.CaseError` naming the user's table (``generators[i]``) and key.
"""

import math

import numpy as np

from hybrid.case.check import (
    LENGTH_MAX,
    Where,
    about,
    check_keys,
    get_choice,
    get_name,
    get_real,
)

__all__ = ["COMMON_KEYS", "common", "check_box", "check_grain_nodes", "box_x", "generated",
           "MAX_GRAINS", "MAX_NODES_PER_GRAIN", "MAX_ITERATIONS"]

MODELS = ("rigid", "meshfree", "fem")
#: the keys of every generator table (the kinds add their own)
COMMON_KEYS = ("kind", "group", "model", "material", "node_spacing", "options")
#: most grains a generator makes, and most nodes a grain gets: beyond them a table is refused
#: (they stand far above what a run can hold, and keep the arithmetic of sizes finite)
MAX_GRAINS = 100_000
MAX_NODES_PER_GRAIN = 10_000_000
#: most seed moves of the size relaxation (``max_iterations``; 300 by default)
MAX_ITERATIONS = 100_000


def common(w, t, keys, default_model):
    """Check the keys of a generator table and read the keys every generator has.

    Parameters
    ----------
    w : hybrid.case.check.Where
        The table's place (``generators[i]``).
    t : dict
        The table as given.
    keys : tuple of str
        The keys of its kind, besides :data:`COMMON_KEYS`.
    default_model : str
        The model of the bodies when ``model`` is not given.

    Returns
    -------
    dict
        ``kind``, ``group``, ``model``, ``material``, ``node_spacing`` (µm), ``options`` (a
        copy of the table as given: :func:`hybrid.case.load_case` normalises it).
    """
    check_keys(w, t, COMMON_KEYS + tuple(keys), required=("kind", "group", "material"))
    material = t["material"]
    if not isinstance(material, str):
        w.fail("must be the name of a material (a string)", "material", material)
    options = t.get("options", {})
    if not isinstance(options, dict):
        w.fail("must be a table", "options", options)
    return {
        "kind": t["kind"],
        "group": get_name(w, t, "group", "group name"),
        "model": get_choice(w, t, "model", MODELS, default_model),
        "material": material,
        "node_spacing": get_real(w, t, "node_spacing", 0.1, gt=0.0, le=LENGTH_MAX),
        "options": dict(options),
    }


def check_grain_nodes(w, t, out, d_max):
    """Refuse a node spacing giving a grain of size ``d_max`` (µm) too many nodes.

    ``t`` is the table as given, ``out`` its normalised form (``model``, ``node_spacing``).
    """
    h = out["node_spacing"]
    with np.errstate(all="ignore"):
        r = np.float64(d_max) / h
        n = math.pi * r if out["model"] == "rigid" else 0.25 * math.pi * r * r + math.pi * r
    if not n <= MAX_NODES_PER_GRAIN:
        w.fail(f"gives {about(n)} nodes to a grain of {d_max:.3g} µm (at most "
               f"{MAX_NODES_PER_GRAIN}): raise node_spacing", "node_spacing",
               t.get("node_spacing", h))


def _what(table):
    return "matrix" if table["kind"] == "voronoi-matrix" else "layer"


def check_box(w, table, length, mean_d, area):
    """Refuse a box narrower than one grain, or holding too many grains.

    Parameters
    ----------
    w : hybrid.case.check.Where
    table : dict
        A normalised generator table (``kind``, ``x``).
    length : float
        µm, the box's x-length (``x``, or the period when ``x`` is not given).
    mean_d : float
        µm, the mean grain size.
    area : float
        µm^2, the area the grains fill (the box, times the solid fraction for debris).
    """
    what = _what(table)
    x = table.get("x")
    if not length >= mean_d:
        span = "" if x is not None else " (x spans the period, run.periodic_x)"
        w.fail(f"the {what} must be at least one mean grain size ({mean_d:.3g} µm) wide; "
               f"it is {length:.3g} µm{span}", "x", *([] if x is None else [x]))
    with np.errstate(all="ignore"):
        n = np.float64(area) / (0.25 * math.pi * np.float64(mean_d) ** 2)
    if not n <= MAX_GRAINS:
        w.fail(f"the {what} ({length:.3g} µm wide) would hold {about(n)} grains of mean "
               f"size {mean_d:.3g} µm (at most {MAX_GRAINS}): make the grains larger or the "
               "box smaller", "size")


def generated(table):
    """The place of errors raised while generating a sample: the table named by its group
    (its index is not known there)."""
    return Where(None, f"generators ({table['group']})")


def box_x(table, run):
    """The box of a normalised generator table along x: ``(x0, length, periodic)`` (µm).

    A periodic run (``run["periodic_x"]``) takes the period (an ``x`` given must span it);
    otherwise ``x`` is required.
    """
    L = run["periodic_x"]
    x = table.get("x")
    if L is not None:
        if x is not None and abs((x[1] - x[0]) - L) > 1e-9 * L:
            generated(table).fail(f"a periodic {_what(table)} must span the period ({L} µm)",
                                  "x", x)
        return 0.0 if x is None else x[0], float(L), True
    if x is None:
        generated(table).fail("x = [x0, x1] is required when run.periodic_x is not set", "x")
    return x[0], x[1] - x[0], False


def body_table(table, i, p):
    """Body ``i`` of a generator's sample, polygon ``p``: the normalised ``[[bodies]]``
    table it stands for (named ``<group>_<i:05d>``, the names load_case reserves)."""
    return {
        "name": f"{table['group']}_{i:05d}",
        "group": table["group"],
        "model": table["model"],
        "material": table["material"],
        "shape": {"kind": "polygon", "vertices": [[float(a), float(b)] for a, b in p]},
        "node_spacing": table["node_spacing"],
        "velocity": (0.0, 0.0),
        "angular_velocity": 0.0,
        "fixed": False,
        "options": dict(table["options"]),
    }
