"""The ``options`` table of a body (or of a generator, for every body it makes), per model.

Checked by :func:`hybrid.case.load_case` with every default filled, so that a component reads
``body["options"][key]`` and checks nothing again. Errors name the user's table
(``bodies[i].options`` or ``generators[i].options``) and the option. A rigid body has no
options of its own: its table is passed on unchanged. Reasons for the defaults:
``docs/physics.md`` (section 7.2 for the meshfree ones).
"""

import copy

from hybrid.case.check import check_keys, get_bool, get_choice, get_int, get_real
from hybrid.geometry import EDGES

__all__ = ["MESHFREE_DEFAULTS", "FEM_DEFAULTS", "body_options"]

#: options of a meshfree body and their defaults
MESHFREE_DEFAULTS = {
    "support_nodes": 8,  # N_s: support radius = distance to the N_s-th nearest node
    "gauss_points": 1,  # per triangle of the background triangulation: 1, 3 or 6
    "boundary_gauss_points": 3,  # per triangle with a contour node: 1, 3 or 6
    "coarsening": 1.0,  # largest interior spacing / node_spacing (1: uniform)
    "integration_correction": True,  # variationally consistent gradient correction
    "table_dtype": "float64",  # storage of grad phi at Gauss points: "float64" | "float32"
    "min_node_mass": 0.0,  # lightest node mass / the grain's median node mass (0: lumped as is)
}

#: options of an FEM body and their defaults (``grade_ratio``: 1.2 with a ``grade_edge``, else 1)
FEM_DEFAULTS = {"grade_edge": None, "grade_ratio": None, "max_spacing": None, "parallel": False}


def _meshfree(w, t):
    check_keys(w, t, MESHFREE_DEFAULTS, what="table of meshfree options")
    d = MESHFREE_DEFAULTS
    gauss = get_int(w, t, "gauss_points", d["gauss_points"])
    if gauss not in (1, 3, 6):
        w.fail("must be 1, 3 or 6 (Gauss points per triangle)", "gauss_points", t["gauss_points"])
    bgauss = get_int(w, t, "boundary_gauss_points", max(gauss, d["boundary_gauss_points"]))
    if bgauss not in (1, 3, 6):
        w.fail("must be 1, 3 or 6 (Gauss points per triangle with a contour node)", "boundary_gauss_points",
               t["boundary_gauss_points"])
    return {
        "support_nodes": get_int(w, t, "support_nodes", d["support_nodes"], lo=3, hi=60),
        "gauss_points": gauss,
        "boundary_gauss_points": bgauss,
        "coarsening": get_real(w, t, "coarsening", d["coarsening"], ge=1.0, le=10.0),
        "integration_correction": get_bool(w, t, "integration_correction",
                                           d["integration_correction"]),
        "table_dtype": get_choice(w, t, "table_dtype", ("float64", "float32"), d["table_dtype"]),
        "min_node_mass": get_real(w, t, "min_node_mass", d["min_node_mass"], ge=0.0, le=0.9),
    }


def _fem(w, t, node_spacing):
    check_keys(w, t, FEM_DEFAULTS, what="table of FEM options")
    edge = get_choice(w, t, "grade_edge", EDGES, None)
    hmax = get_real(w, t, "max_spacing", None, gt=0)
    if hmax is not None and not hmax >= node_spacing:
        w.fail(f"must be at least node_spacing ({node_spacing:g} µm)", "max_spacing",
               t["max_spacing"])
    return {
        "grade_edge": edge,
        "grade_ratio": get_real(w, t, "grade_ratio", 1.2 if edge else 1.0, ge=1.0, le=2.0),
        "max_spacing": hmax,
        "parallel": get_bool(w, t, "parallel", False),
    }


def body_options(w, model, options, node_spacing):
    """The normalised ``options`` of a body of ``model``.

    Parameters
    ----------
    w : hybrid.case.check.Where
        The options table's place (``bodies[i].options``, ``generators[i].options``).
    model : {"rigid", "meshfree", "fem"}
    options : object
        The table as given (``{}`` when absent).
    node_spacing : float, µm
        The body's node spacing (an FEM ``max_spacing`` is at least this).

    Returns
    -------
    dict
        Meshfree and FEM: every option of :data:`MESHFREE_DEFAULTS` / :data:`FEM_DEFAULTS`
        present (an FEM ``grade_edge`` and ``max_spacing`` None when not given); rigid: a
        copy of the table.
    """
    if not isinstance(options, dict):
        w.fail("must be a table", value=options)
    if model == "meshfree":
        return _meshfree(w, options)
    if model == "fem":
        return _fem(w, options, node_spacing)
    return copy.deepcopy(options)
