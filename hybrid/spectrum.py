"""The largest eigenvalue of the assembled bulk + bond operator (``[run] dt_estimate =
"lanczos"``, docs/physics.md section 10).

The operator is ``A = M^-1/2 (K_bulk + K_bond) M^-1/2`` over the DOFs of every component
(rigid translations and rotations included), matrix-free:

* ``K_bulk u``: each component's `stiffness_action` (the small-strain stiffness at the
  reference state; rigid bodies have none);
* ``K_bond u``: the boundary points move by ``J u`` (each component's `boundary_kinematics`
  fed with ``u`` as its DOF velocities), every intact bond pulls its point towards its
  segment point ``(1 - xi0) x_s0 + xi0 x_s1`` with an isotropic spring
  ``max(k_n, k_t) * l`` (its law's stiffness times its tributary length: a bound of the
  law's ``k_n n n^T + k_t t t^T`` whatever the turn of its frame), and the point forces go
  back through ``J^T`` (`add_boundary_forces` into a zeroed force array).

Imposed DOFs carry no mass (their rows are zero).  Lanczos (ARPACK) gives the largest
eigenvalue; its Ritz value approaches it from below, so the result is raised by the
residual norm of the Ritz pair, an upper bound on the distance to the nearest eigenvalue.
Removing a bond or freezing a grain cannot raise the largest eigenvalue (Weyl; a principal
submatrix), so the value stays an upper bound until it is refreshed; a broken bond's
contact enters the Mohr-Coulomb part of the estimate at the next rebuild.
"""

import numpy as np

__all__ = ["BondedOperator", "largest_bonded_eigenvalue", "coupled_components"]


class BondedOperator:
    """``A = M^-1/2 (K_bulk + K_bond) M^-1/2`` of a scene's state (see the module).

    Parameters
    ----------
    model : hybrid.model.Model
    state : hybrid.state.State
        Read at construction (masses, imposed DOFs, positions, intact bonds).
    """

    def __init__(self, model, state):
        self.model = model
        self.state = state
        self.parts = []  # (component, its state, DOF shape, sqrt inverse mass flat, offset)
        off = 0
        for c, cs in zip(model.components, state.comp):
            if c.dof_keys is None:
                if c.n_boundary:
                    raise ValueError(f"the {c.kind} component offers no DOFs: the assembled "
                                     'estimate (dt_estimate = "lanczos") cannot include it')
                continue
            w = np.asarray(c.dof_inv_mass(cs), np.float64)
            self.parts.append((c, cs, w.shape, np.sqrt(w).ravel(), off))
            off += w.size
        self.n = off
        si = state.iface
        iface = model.interface
        self.n_points = iface.n_points if iface.active else 0
        if "bond_pt" in si and len(si["bond_pt"]):
            from hybrid.laws.czm import HIST_BROKEN

            intact = si["bond_hist"][:, HIST_BROKEN] == 0.0
            law = si["bond_law"][intact]
            self.bond_a = si["bond_pt"][intact]
            seg = si["bond_seg"][intact]
            self.bond_s0 = iface.seg[seg, 0]
            self.bond_s1 = iface.seg[seg, 1]
            self.bond_xi = si["bond_xi0"][intact]
            self.bond_k = np.maximum(iface.law_kn[law], iface.law_kt[law]) * si["bond_len"][intact]
        else:
            self.bond_a = np.zeros(0, np.int64)
        self.n_bonds = len(self.bond_a)

    def _point_motion(self, u_parts):
        """(n_points, 2): boundary-point displacements ``J u``."""
        d = np.zeros((self.n_points, 2))
        x = np.zeros((self.n_points, 2))
        for (c, cs, _, _, _), u in zip(self.parts, u_parts):
            if c.n_boundary == 0:
                continue
            sl = slice(c.point_offset, c.point_offset + c.n_boundary)
            trial = dict(cs)
            trial[c.dof_keys[0]] = u
            c.boundary_kinematics(trial, x[sl], d[sl])
        return d

    def _bond_forces(self, d):
        """(n_points, 2): the bond springs' forces of the point displacements ``d``."""
        f = np.zeros_like(d)
        xi = self.bond_xi[:, None]
        r = d[self.bond_a] - (1.0 - xi) * d[self.bond_s0] - xi * d[self.bond_s1]
        fr = -self.bond_k[:, None] * r
        np.add.at(f, self.bond_a, fr)
        np.add.at(f, self.bond_s0, -(1.0 - xi) * fr)
        np.add.at(f, self.bond_s1, -xi * fr)
        return f

    def matvec(self, x):
        """``A x`` for a flat vector of all free DOFs (zero rows on imposed DOFs)."""
        x = np.ravel(x)
        u_parts, f_parts = [], []
        for c, cs, shape, s, off in self.parts:
            u_parts.append(np.ascontiguousarray((s * x[off:off + s.size]).reshape(shape)))
            f_parts.append(np.zeros(shape))
        for (c, cs, _, _, _), u, f in zip(self.parts, u_parts, f_parts):
            c.stiffness_action(u, f)
        if self.n_bonds:
            fp = self._bond_forces(self._point_motion(u_parts))
            for (c, cs, shape, _, _), f in zip(self.parts, f_parts):
                if c.n_boundary == 0:
                    continue
                trial = dict(cs)
                trial[c.dof_keys[1]] = f
                c.add_boundary_forces(trial, np.ascontiguousarray(fp[c.point_offset:c.point_offset + c.n_boundary]))
        y = np.empty(self.n)
        for (c, cs, shape, s, off), f in zip(self.parts, f_parts):
            y[off:off + s.size] = -s * f.ravel()
        return y

    def locate(self, vec):
        """(component index, global body, DOF row) where a mode vector is largest."""
        k = int(np.argmax(np.abs(vec)))
        for c, cs, shape, s, off in self.parts:
            if off <= k < off + s.size:
                ci = self.model.components.index(c)
                row = (k - off) // (shape[1] if len(shape) > 1 else 1)
                rb = c.row_bodies()
                return ci, int(rb[row]) if row < len(rb) else -1, int(row)
        return -1, -1, -1


def coupled_components(model, op):
    """(n_components,) bool: the components the operator ``op`` acts on (a bulk stiffness,
    or a point of an intact bond)."""
    out = np.array([w > 0.0 for w in model.omega2_bulk], bool)
    if op.n_bonds:
        pts = np.concatenate([op.bond_a, op.bond_s0, op.bond_s1])
        for ci, c in enumerate(model.components):
            lo, hi = c.point_offset, c.point_offset + c.n_boundary
            out[ci] |= bool(np.any((pts >= lo) & (pts < hi)))
    return out


def largest_bonded_eigenvalue(model, state, tol=1e-4):
    """Largest eigenvalue of the bulk + bond operator (1/µs^2) and where its mode sits.

    Returns
    -------
    omega2 : float, 1/µs^2
        The Lanczos Ritz value raised by its residual norm (an upper bound on the distance
        to the nearest eigenvalue).
    where : (component index, global body, DOF row) of the mode's largest entry
    n_bonds : int, the intact bonds the operator holds
    coupled : (n_components,) bool, see `coupled_components`
    """
    from scipy.sparse.linalg import LinearOperator, eigsh

    op = BondedOperator(model, state)
    coupled = coupled_components(model, op)
    if op.n == 0:
        return 0.0, (-1, -1, -1), 0, coupled
    if op.n <= 600:
        a = np.column_stack([op.matvec(e) for e in np.eye(op.n)])
        val, vec = np.linalg.eigh(0.5 * (a + a.T))
        return float(max(val[-1], 0.0)), op.locate(vec[:, -1]), op.n_bonds, coupled
    lin = LinearOperator((op.n, op.n), matvec=op.matvec, dtype=np.float64)
    v0 = np.random.default_rng(0).standard_normal(op.n)
    val, vec = eigsh(lin, k=1, which="LA", tol=tol, v0=v0)
    lam, q = float(val[0]), vec[:, 0]
    res = float(np.linalg.norm(op.matvec(q) - lam * q))
    return max(lam + res, 0.0), op.locate(q), op.n_bonds, coupled
