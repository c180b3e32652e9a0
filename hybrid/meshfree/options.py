"""The ``options`` of a meshfree body: defaults and validation."""

from hybrid.errors import CaseError

__all__ = ["DEFAULTS", "meshfree_options"]

#: default options of a meshfree body (docs/physics.md, section 7.2, gives the reasons)
DEFAULTS = {
    "support_nodes": 8,  # N_s: support radius = distance to the N_s-th nearest node
    "gauss_points": 1,  # per triangle of the background triangulation: 1, 3 or 6
    "coarsening": 1.0,  # largest interior spacing / node_spacing (1: uniform)
    "integration_correction": True,  # variationally consistent gradient correction
    "table_dtype": "float64",  # storage of grad phi at Gauss points: "float64" | "float32"
}


def meshfree_options(options, table):
    """Options of one body with defaults filled in.

    Parameters
    ----------
    options : dict
        The body's ``options`` table (may be empty).
    table : str
        Where it came from, e.g. ``"bodies[3].options"``, for error messages.

    Returns
    -------
    dict
    """
    out = dict(DEFAULTS)
    for key, value in (options or {}).items():
        if key not in DEFAULTS:
            raise CaseError(f"unknown meshfree option (known: {', '.join(DEFAULTS)})", table=table, key=key, value=value)
        out[key] = value
    ns = out["support_nodes"]
    if isinstance(ns, bool) or not isinstance(ns, int) or not 3 <= ns <= 60:
        raise CaseError("support_nodes must be an integer from 3 to 60", table=table, key="support_nodes", value=ns)
    if out["gauss_points"] not in (1, 3, 6) or isinstance(out["gauss_points"], bool):
        raise CaseError("gauss_points must be 1, 3 or 6 (per triangle)", table=table, key="gauss_points", value=out["gauss_points"])
    c = out["coarsening"]
    if isinstance(c, bool) or not isinstance(c, (int, float)) or not 1.0 <= c <= 10.0:
        raise CaseError("coarsening must be a number from 1 to 10", table=table, key="coarsening", value=c)
    out["coarsening"] = float(c)
    if not isinstance(out["integration_correction"], bool):
        raise CaseError("integration_correction must be true or false", table=table, key="integration_correction", value=out["integration_correction"])
    if out["table_dtype"] not in ("float64", "float32"):
        raise CaseError('table_dtype must be "float64" or "float32"', table=table, key="table_dtype", value=out["table_dtype"])
    return out
