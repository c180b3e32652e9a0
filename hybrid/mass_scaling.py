"""Selective mass scaling of the bonds: ``M' = M + alpha K_bond`` (``[run] bond_mass_scaling``).

The intact bonds are isotropic springs ``k_b = max(k_n, k_t) l`` between a point and its
segment point at xi0 (as in `hybrid.spectrum`): ``K_bond = B^T diag(k) B`` with ``B = G J``,
G the (2 n_bonds, 2 n_points) difference of each bond's point and segment point and J the
(2 n_points, n_dof) map of DOF velocities to boundary-point velocities (each deformable
component's `point_jacobian`, constant).  With ``M' = M + alpha K_bond``:

* a rigid translation of the whole bonded assembly has B v = 0: it keeps its mass exactly,
  and so does any motion that does not open a bond;
* every bond's spring is read against at least ``alpha k_b``: ``v^T K_bond v <= v^T M' v /
  alpha``, so the bonds add at most ``1 / alpha`` to omega^2 (``alpha = 1 / (c max
  omega^2_bulk)``, c the setting);
* the kick solves ``M' dv = h f`` exactly by Woodbury: ``dv = dv0 - M^-1 B^T S^-1 B dv0``
  with ``dv0 = h M^-1 f`` the lumped kick every component already makes and
  ``S = diag(1 / (alpha k)) + B M^-1 B^T`` (2 n_bonds square, sparse: bonds that share
  nodes), factorised once (SuperLU) and solved by `hybrid.kernels.sparse_solve` (a few ms
  on the paper's bonds, against 18 ms for SuperLU's own solve);
* a bond that breaks leaves S by a downdate of the same factor (`drop_broken`): the system
  of the remaining bonds is S with the broken bonds' rows R and columns removed, whose
  solution is ``y = S^-1 r - Z C^-1 (S^-1 r)_R`` with ``Z = S^-1 E_R`` (a solve per row,
  made once) and ``C = Z_R`` (symmetric positive definite, m x m); so that ``y_R = 0``
  and the other rows solve the smaller system exactly.  S is factorised anew once more
  than `MAX_DROPPED_ROWS` rows are dropped.  Which bonds the factor holds is kept in the
  state (``bms_factored``), so a resumed run drops the same rows from the same factor;
* both half kicks of a force evaluation share one solve: the correction of ``dv0 = s M^-1
  f`` is ``s`` times that of ``M^-1 f`` (`kick_correction`, made from the forces, so that a
  resumed run makes it from the checkpoint's forces with the same bits);
* the kinetic energy is ``v^T M' v / 2``: the ledger adds ``alpha sum_b k_b |B_b v|^2 / 2``.

Imposed DOFs keep their imposed velocities (their columns of B are dropped).  Bonds on rigid
bodies (whose J turns with them) are refused.
"""

import numpy as np

from hybrid.kernels.sparse_solve import dense_cholesky, drop_rows, lu_factors, lu_solve

__all__ = ["BondMassScaling", "MAX_DROPPED_ROWS"]

#: rows of broken bonds dropped from a factor of S before S is factorised anew: each costs a
#: solve when its bond breaks and ``2 n`` flops per kick, n the rows of S (docs/physics.md
#: section 2)
MAX_DROPPED_ROWS = 16


class BondMassScaling:
    """The factorised ``S`` of `hybrid.mass_scaling` for the intact bonds of a state.

    Parameters
    ----------
    model : hybrid.model.Model (``bond_mass_scaling`` > 0)
    state : hybrid.state.State
    """

    def __init__(self, model, state):
        import scipy.sparse as sp
        from scipy.sparse.linalg import splu

        from hybrid.laws.czm import HIST_BROKEN

        iface = model.interface
        si = state.iface
        self._states = list(state.comp)
        self.parts = []  # (component, its state, DOF shape, offset, size)
        jac_blocks = []
        off = 0
        for c, cs in zip(model.components, state.comp):
            if c.dof_keys is None:
                continue
            shape = cs[c.dof_keys[0]].shape
            size = int(np.prod(shape))
            self.parts.append((c, cs, shape, off, size))
            if c.n_boundary:
                J = c.point_jacobian()
                if J is not None:
                    jac_blocks.append((c.point_offset, off, J.tocoo()))
            off += size
        n_dof = off
        n_pts = iface.n_points
        rows, cols, vals = [], [], []
        covered = np.zeros(n_pts, bool)
        for p0, d0, J in jac_blocks:
            rows.append(J.row + 2 * p0)
            cols.append(J.col + d0)
            vals.append(J.data)
            covered[p0:p0 + J.shape[0] // 2] = True
        if rows:
            J = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                              shape=(2 * n_pts, n_dof))
        else:
            J = sp.csr_matrix((2 * n_pts, n_dof))
        intact = si["bond_hist"][:, HIST_BROKEN] == 0.0
        self.n_intact = int(np.count_nonzero(intact))
        law = si["bond_law"]
        # a bond of zero tributary length has no spring: nothing to scale
        intact &= np.maximum(iface.law_kn[law], iface.law_kt[law]) * si["bond_len"] > 0.0
        # the factor's bonds: those of the state's last factor while few of them have
        # broken since (they are then dropped from it), else the intact ones
        old = si.get("bms_factored")
        if (old is not None and old.shape == intact.shape and not np.any(intact & ~old)
                and 2 * np.count_nonzero(old & ~intact) <= MAX_DROPPED_ROWS):
            intact = old.copy()
        si["bms_factored"] = intact.copy()
        #: the bond (of the interface's arrays) of each pair of rows of S
        self.bond_index = np.flatnonzero(intact)
        a = si["bond_pt"][intact]
        seg = si["bond_seg"][intact]
        s0, s1 = iface.seg[seg, 0], iface.seg[seg, 1]
        if not (covered[a].all() and covered[s0].all() and covered[s1].all()):
            raise ValueError("bond_mass_scaling: a bond joins a rigid body (its point map turns "
                             "with the body); scale only bonds between deformable bodies")
        xi = si["bond_xi0"][intact]
        law = si["bond_law"][intact]
        k = np.maximum(iface.law_kn[law], iface.law_kt[law]) * si["bond_len"][intact]
        nb = len(a)
        br = np.repeat(np.arange(2 * nb).reshape(nb, 2), 3, axis=0).reshape(nb, 3, 2)
        pts = np.stack([a, s0, s1], axis=1)
        w = np.stack([np.ones(nb), -(1.0 - xi), -xi], axis=1)
        G = sp.csr_matrix((np.repeat(w[:, :, None], 2, axis=2).ravel(),
                           (br.ravel(), (2 * pts[:, :, None] + np.arange(2)).ravel())),
                          shape=(2 * nb, 2 * n_pts))
        minv = np.concatenate([np.asarray(c.dof_inv_mass(cs), np.float64).ravel() for c, cs, *_ in self.parts])
        free = minv > 0.0
        B = (G @ J).tocsc()
        # the DOFs the bonds move: free ones in a bonded point's support (the others keep
        # their lumped kick, and are never read)
        touched = np.flatnonzero(free & (np.diff(B.indptr) > 0))
        B = B[:, touched].tocsr()
        bulk = max(model.omega2_bulk) if len(model.omega2_bulk) else 0.0
        if not bulk > 0.0:
            raise ValueError("bond_mass_scaling needs a bulk stiffness to scale to (a deformable body)")
        self.alpha = 1.0 / (model.bond_mass_scaling * bulk)
        self.k = np.repeat(k, 2)
        self.free = touched
        self.minv = minv[touched]
        # per component: (its DOF array, flat view, the rows of `free` in it, their local index)
        self._where = []
        self._force_keys = []  # the force array beside each entry of _where
        for c, cs, shape, off, size in self.parts:
            lo, hi = np.searchsorted(touched, [off, off + size])
            if hi > lo:
                if not cs[c.dof_keys[0]].flags.c_contiguous:
                    raise ValueError(f"the {c.kind} component's DOF velocities are not contiguous")
                self._where.append((c.dof_keys[0], cs, lo, hi, touched[lo:hi] - off))
                self._force_keys.append(c.dof_keys[1])
        self.B = B
        self.BT = B.T.tocsr()
        S = sp.diags(1.0 / (self.alpha * self.k)) + (B @ sp.diags(self.minv) @ self.BT)
        # minimum degree on S + S^T: half the fill of the default column ordering on the
        # paper's scene (1.9e6 against 3.3e6 entries in L + U, 21 against 29 ms a solve)
        # (its factors only are kept, as the arrays of `hybrid.kernels.sparse_solve`)
        self._factors = lu_factors(splu(S.tocsc(), permc_spec="MMD_AT_PLUS_A")) if nb else None
        self.n_dof = n_dof
        self.n_bonds = nb
        self._si = si
        self._rows = np.zeros(0, np.int64)  # the dropped rows, ascending
        self._Z = {}  # row -> its column of S^-1
        self._down = None  # (rows, Z (n, m), L) of `drop_rows`, or None
        self._k_live = self.k
        self.bulk = bulk
        #: (n_components,) bool: the components bulk and scaled bonds act on
        self.coupled = np.array([w > 0.0 for w in model.omega2_bulk], bool)
        for ci, comp in enumerate(model.components):
            lo, hi = comp.point_offset, comp.point_offset + comp.n_boundary
            self.coupled[ci] |= bool(np.any((pts >= lo) & (pts < hi)))
        if nb and not self.drop_broken():
            raise AssertionError("more dropped rows than the factor was chosen for")

    def drop_broken(self):
        """Drop the rows of the factor's bonds that have broken since it was made (`_solve`
        then solves the system of the remaining ones); False, with nothing changed, when
        that would make more than `MAX_DROPPED_ROWS` (S is then factorised anew)."""
        from hybrid.laws.czm import HIST_BROKEN

        hist = self._si["bond_hist"][:, HIST_BROKEN]
        broken = hist[self.bond_index] != 0.0
        rows = np.flatnonzero(np.repeat(broken, 2))
        if len(rows) > MAX_DROPPED_ROWS:
            return False
        self.n_intact = int(np.count_nonzero(hist == 0.0))
        if np.array_equal(rows, self._rows):
            return True
        n = 2 * self.n_bonds
        for r in rows:
            if r not in self._Z:
                e = np.zeros(n)
                e[r] = 1.0
                self._Z[int(r)] = self._solve(e, dropped=False)
        self._rows = rows
        if len(rows):
            Z = np.ascontiguousarray(np.stack([self._Z[int(r)] for r in rows], axis=1))
            self._down = (rows, Z, dense_cholesky(np.ascontiguousarray(Z[rows, :])))
        else:
            self._down = None
        self._k_live = self.k.copy()
        self._k_live[rows] = 0.0
        return True

    def acts_on(self, state):
        """Whether this scaling reads and writes the arrays of ``state`` (it keeps the
        component and interface dicts of the state it was built on)."""
        return (state.iface is self._si and len(state.comp) == len(self._states)
                and all(a is b for a, b in zip(state.comp, self._states)))

    def velocities(self):
        """The velocities of the DOFs the bonds move (`free` order, a copy)."""
        v = np.empty(len(self.free))
        for key, cs, lo, hi, idx in self._where:
            v[lo:hi] = cs[key].reshape(-1)[idx]
        return v

    def _solve(self, r, dropped=True):
        """``S^-1 r`` of the remaining bonds (the dropped rows 0), or with ``dropped=False``
        of the factor's own S."""
        y = lu_solve(*self._factors, np.ascontiguousarray(r, np.float64))
        if dropped and self._down is not None:
            drop_rows(y, *self._down)
        return y

    def kick_correction(self):
        """``c = M^-1 B^T S^-1 B M^-1 f`` on the DOFs the bonds move (`free` order), f the
        components' current forces: the kick ``v += s M'^-1 f`` is the lumped kick followed
        by ``v -= s c`` (`apply`).  None without bonds."""
        if self._factors is None:
            return None
        a = np.empty(len(self.free))
        for (_, cs, lo, hi, idx), fkey in zip(self._where, self._force_keys):
            a[lo:hi] = cs[fkey].reshape(-1)[idx]
        a *= self.minv
        return self.minv * (self.BT @ self._solve(self.B @ a))

    def apply(self, c, s):
        """``v -= s c`` on the DOFs the bonds move (after the lumped kick of ``s``)."""
        if c is None:
            return
        for key, cs, lo, hi, idx in self._where:
            v = cs[key].reshape(-1)
            v[idx] -= s * c[lo:hi]

    def added_kinetic(self):
        """``alpha sum_b k_b |B_b v|^2 / 2`` (µJ/m): the kinetic energy the added mass carries."""
        if self._factors is None:
            return 0.0
        bv = self.B @ self.velocities()
        return 0.5 * self.alpha * float(np.sum(self._k_live * bv * bv))

    def omega2_cap(self):
        """The bound of bulk + scaled bonds, 1/µs^2: ``max omega^2_bulk + 1 / alpha``."""
        return self.bulk + 1.0 / self.alpha
