"""Scalar measures of a plane-strain Cauchy stress and the stress fields of node output.

A stress is stored as four components ``(..., 4)`` = ``sxx, syy, sxy, szz`` (MPa; plane
strain, so ``szz`` is the out-of-plane normal stress the constraint carries).  Both deformable
components (FEM and meshfree) compute their nodal stress this way and turn it into the
``[output]`` fields here, so the two agree by construction.  numpy only: importing this module
imports neither component.
"""

import numpy as np

__all__ = ["von_mises", "max_shear", "stress_fields", "STRESS_FIELDS"]

#: the ``[output] fields`` computed from the nodal stress
STRESS_FIELDS = ("stress", "von_mises", "shear_stress", "max_shear")


def von_mises(s):
    """Plane-strain von Mises stress (MPa) of ``s (..., 4)`` = ``sxx, syy, sxy, szz`` (MPa)."""
    xx, yy, xy, zz = s[..., 0], s[..., 1], s[..., 2], s[..., 3]
    return np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2) + 3.0 * xy * xy)


def max_shear(s):
    """Largest in-plane shear stress (MPa), ``sqrt(((sxx - syy) / 2)^2 + sxy^2)``, of
    ``s (..., 4)``: half the difference of the in-plane principal stresses, the shear on the
    planes normal to the model's plane (``szz`` does not enter; docs/physics.md §7.1)."""
    return np.hypot(0.5 * (s[..., 0] - s[..., 1]), s[..., 2])


def stress_fields(s, fields):
    """{field: array} of the requested stress fields of a nodal stress ``s (n, 4)`` MPa.

    Parameters
    ----------
    s : (n, 4) float, MPa
        ``sxx, syy, sxy, szz`` at the nodes.
    fields : sequence of str
        Requested ``[output]`` fields; those not in :data:`STRESS_FIELDS` are ignored.

    Returns
    -------
    dict
        ``stress`` (n, 4), ``von_mises`` (n,), ``shear_stress`` (n,) = sxy, ``max_shear``
        (n,), all MPa, for the requested ones.
    """
    out = {}
    if "stress" in fields:
        out["stress"] = np.array(s, dtype=np.float64)
    if "von_mises" in fields:
        out["von_mises"] = von_mises(s)
    if "shear_stress" in fields:
        out["shear_stress"] = s[:, 2].copy()
    if "max_shear" in fields:
        out["max_shear"] = max_shear(s)
    return out
