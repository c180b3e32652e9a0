"""The body protocol: what every body model hands to the interface and the integrator.

See docs/architecture.md for the table of members.  A component holds *all* bodies of one
model kind in flat arrays; the scene holds one component per kind that its case declares.
"""

import numpy as np

__all__ = ["Component", "edge_nodes", "eval_table", "table_arrays"]


class Component:
    """Base class of body components (rigid, fem, meshfree, springs).

    Subclasses set the static boundary arrays in their constructor and implement the step
    methods with numba kernels.  The base class only documents the protocol and provides
    neutral defaults.
    """

    kind = "abstract"
    #: (n_bodies,) int64 global body indices
    body_index = np.zeros(0, np.int64)
    #: (n_boundary,) int64 global body index of each boundary point
    boundary_body = np.zeros(0, np.int64)
    #: (n_seg, 2) int64 local boundary-point indices, material on the left of a -> b
    boundary_segments = np.zeros((0, 2), np.int64)
    #: (n_boundary,) float inverse mass a force on the point accelerates (0: immovable)
    boundary_inv_mass = np.zeros(0)
    #: (n_boundary,) bool: point belongs to a rigid body (the interface shares its mass by length)
    boundary_rigid = np.zeros(0, bool)
    #: (n_boundary,) float or None: consistent tributary length of a point divided by the
    #: half-sum of its two segments (None: 1 everywhere; P2 edges: 2/3 corner, 4/3 mid-side)
    boundary_weight = None

    @property
    def n_boundary(self):
        return len(self.boundary_body)

    @property
    def n_bodies(self):
        return len(self.body_index)

    # --- state and step -------------------------------------------------------------
    def init_state(self):
        """Return a dict of arrays: everything a step of this component changes."""
        raise NotImplementedError

    def kick(self, st, h, t):
        """Velocity update ``v += h M^-1 f`` (imposed DOFs take their load's velocity at t)."""
        raise NotImplementedError

    def drift(self, st, h, t):
        """Position update ``x += h v``."""
        raise NotImplementedError

    def compute_forces(self, st, t):
        """Zero the force accumulators and add internal, body and load forces at time t."""
        raise NotImplementedError

    def boundary_kinematics(self, st, x_out, v_out):
        """Write boundary-point positions and velocities into ``(n_boundary, 2)`` arrays."""
        raise NotImplementedError

    def add_boundary_forces(self, st, f):
        """Add forces ``f (n_boundary, 2)`` (N/m) on boundary points to this component's DOFs."""
        raise NotImplementedError

    # --- time step ------------------------------------------------------------------
    def omega2_bulk(self):
        """Largest squared angular frequency (1/µs^2) of the free component."""
        return 0.0

    def omega2_contact(self, st, rec):
        """Largest squared angular frequency added by the contact springs in ``rec``.

        ``rec`` is a dict of arrays describing candidate contacts (see
        ``hybrid.interface.Interface.contact_records``); each component reads the rows
        where one of its points is involved.
        """
        return 0.0

    def damping_rate(self):
        """Largest mass-proportional damping rate (1/µs) of its materials."""
        return 0.0

    # --- output ---------------------------------------------------------------------
    def energies(self, st):
        """Kinetic and elastic energy, µJ/m."""
        return 0.0, 0.0

    def load_reactions(self, st):
        """(n_loads, 2) float, N/m: the force each of its loads exerts on its body."""
        return np.zeros((0, 2))


def table_arrays(rows):
    """``[[t, a, b], ...]`` rows as arrays ``(t (n,), values (n, 2))``; "free" (None) is NaN.

    Convert once at set-up and pass the tuple to :func:`eval_table` in the step.
    """
    tt = np.array([r[0] for r in rows], float)
    vals = np.array([[np.nan if c is None else c for c in r[1:]] for r in rows], float)
    return tt, vals


def eval_table(rows, t):
    """Piecewise-linear value of a ``[[t, a, b], ...]`` table at time ``t``.

    ``rows`` may be the table itself or, faster, the ``(t, values)`` of :func:`table_arrays`.
    Components given as ``None`` ("free") return NaN.  Constant beyond the ends.

    Returns
    -------
    value : (2,) float
    slope : (2,) float, per µs
    """
    if isinstance(rows, tuple):
        tt, vals = rows
    else:
        tt, vals = table_arrays(rows)
    if len(tt) == 1 or t <= tt[0]:
        return vals[0].copy(), np.zeros(2)
    if t >= tt[-1]:
        return vals[-1].copy(), np.zeros(2)
    k = int(np.searchsorted(tt, t, side="right")) - 1
    w = (t - tt[k]) / (tt[k + 1] - tt[k])
    slope = (vals[k + 1] - vals[k]) / (tt[k + 1] - tt[k])
    return (1 - w) * vals[k] + w * vals[k + 1], slope


def edge_nodes(x, edge, spacing):
    """Indices of points within ``spacing / 2`` of an edge of their bounding box.

    Parameters
    ----------
    x : (n, 2) float, µm
    edge : {"top", "bottom", "left", "right"}
    spacing : float, µm
    """
    lo = x.min(axis=0)
    hi = x.max(axis=0)
    tol = 0.5 * spacing
    if edge == "bottom":
        m = x[:, 1] <= lo[1] + tol
    elif edge == "top":
        m = x[:, 1] >= hi[1] - tol
    elif edge == "left":
        m = x[:, 0] <= lo[0] + tol
    elif edge == "right":
        m = x[:, 0] >= hi[0] - tol
    else:
        raise ValueError(f"unknown edge {edge!r}")
    return np.flatnonzero(m).astype(np.int64)
