"""One FEM body from a mesh: scikit-fem bases, stiffness, lumped mass, element data.

Everything here runs once at set-up (scipy and scikit-fem are allowed); the step uses only
the flat arrays it produces.  DOF numbering: a *node* is a scalar DOF of the element
(vertices for P1/Q1, vertices then edge midpoints for P2); displacement DOF ``2 i + c``.
"""

import numpy as np
import scipy.sparse as sp

from hybrid.errors import CaseError

__all__ = ["discretize_body", "periodic_map", "ELEMENTS"]

ELEMENTS = ("P1", "P2", "Q1")


def _skfem_parts(points, cells, element):
    import skfem

    if element == "Q1":
        mesh = skfem.MeshQuad(points.T.copy(), cells.T.copy())
        elem = skfem.ElementQuad1()
    else:
        mesh = skfem.MeshTri(points.T.copy(), cells.T.copy())
        elem = skfem.ElementTriP1() if element == "P1" else skfem.ElementTriP2()
    return skfem, mesh, elem


def periodic_map(doflocs, x0, x1, tol):
    """Map every node to its representative: right-edge nodes onto their left twins.

    Parameters
    ----------
    doflocs : (n, 2) float, µm
    x0, x1 : float, µm
        Left and right edges (``x1 - x0`` is the period).
    tol : float, µm

    Returns
    -------
    rep : (n,) int64
        Reduced index of each node (nodes in ``[x0, x1)`` keep their order).
    n_red : int
    """
    n = len(doflocs)
    left = np.flatnonzero(np.abs(doflocs[:, 0] - x0) < tol)
    right = np.flatnonzero(np.abs(doflocs[:, 0] - x1) < tol)
    if len(left) != len(right):
        raise ValueError(f"{len(left)} nodes on the left edge, {len(right)} on the right")
    left = left[np.argsort(doflocs[left, 1])]
    right = right[np.argsort(doflocs[right, 1])]
    if len(left) and np.max(np.abs(doflocs[left, 1] - doflocs[right, 1])) > tol:
        raise ValueError("left and right edge nodes are not at the same heights")
    target = np.arange(n)
    target[right] = left
    keep = np.ones(n, bool)
    keep[right] = False
    red = np.full(n, -1, np.int64)
    red[keep] = np.arange(keep.sum())
    return red[target], int(keep.sum())


def discretize_body(points, cells, element, material, periodic=None, table=None):
    """Stiffness, lumped mass, element and boundary data of one body.

    Parameters
    ----------
    points : (N, 2) float, µm
    cells : (n_cells, 3 or 4) int64
    element : {"P1", "P2", "Q1"}
    material : dict
        ``{"model", "E" (MPa), "nu", "rho" (internal mass / µm^2), "damping" (1/µs)}``.
    periodic : (x0, x1) or None
        Join nodes on ``x = x1`` to their twins on ``x = x0``.

    Returns
    -------
    dict with keys ``X`` (n, 2) reference node positions (reduced), ``K`` (2n, 2n) csr,
    ``mass`` (n,), ``elem_nodes`` (ne, nb) int64, ``elem_dNdX`` (ne, nq, nb, 2),
    ``elem_w`` (ne, nq) µm^2, ``elem_N`` (ne, nq, nb), ``facets`` (nf, 2 or 3) boundary
    facets in reduced node indices oriented with material on the left (P2: a, b, mid),
    ``rep`` (n_full,) map of scikit-fem scalar DOFs to reduced nodes, ``basis`` vector basis,
    ``mesh``.
    """
    skfem, mesh, elem = _skfem_parts(points, cells, element)
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    vb = skfem.Basis(mesh, skfem.ElementVector(elem))
    p = 2 if element == "P2" else 1
    # element loop data: order 2(p-1) is exact for the linear case on affine triangles
    # (Q1: 2x2 Gauss); mass at order 2p
    sb = skfem.Basis(mesh, elem, intorder=max(2 * (p - 1), 2))
    mb = skfem.Basis(mesh, elem, intorder=2 * p)
    lam, mu = lame_parameters(material["E"], material["nu"])  # plane strain: the 3D values
    K = skfem.asm(linear_elasticity(lam, mu), vb).tocsr()
    doflocs = sb.doflocs.T.copy()
    n_full = len(doflocs)

    # lumped mass, element by element: row sums (P1, Q1) or HRZ (P2)
    rho = material["rho"]
    phi = np.array([np.asarray(mb.basis[i][0]) for i in range(mb.Nbfun)])  # (nb, ne, nq)
    dx = mb.dx  # (ne, nq)
    if element == "P2":
        diag = np.einsum("ieq,eq->ie", phi * phi, dx)
        m_el = dx.sum(axis=1)
        m_loc = diag * (m_el / diag.sum(axis=0))[None, :]
    else:
        m_loc = np.einsum("ieq,eq->ie", phi, dx)
    mass_full = np.zeros(n_full)
    np.add.at(mass_full, mb.element_dofs, rho * m_loc)

    # periodic join
    if periodic is not None:
        h = np.min(np.linalg.norm(points[cells[:, 1]] - points[cells[:, 0]], axis=1))
        try:
            rep, n_red = periodic_map(doflocs, periodic[0], periodic[1], 1e-6 * max(h, 1e-12)
                                      + 1e-9 * abs(periodic[1]))
        except ValueError as exc:
            raise CaseError(f"body spans the period but its mesh is not periodic ({exc})",
                            table=table)
    else:
        rep, n_red = np.arange(n_full, dtype=np.int64), n_full
    P = sp.csr_matrix((np.ones(n_full), (np.arange(n_full), rep)), shape=(n_full, n_red))
    P2 = sp.kron(P, sp.identity(2), format="csr")
    K = (P2.T @ K @ P2).tocsr()
    K.sum_duplicates()
    K.sort_indices()
    mass = np.zeros(n_red)
    np.add.at(mass, rep, mass_full)
    # reference positions: a joined node sits at its left twin
    left_first = np.ones(n_full, bool)
    if periodic is not None:
        left_first = np.abs(doflocs[:, 0] - periodic[1]) >= 1e-9 * max(1.0, abs(periodic[1]))
    X = np.zeros((n_red, 2))
    X[rep[left_first]] = doflocs[left_first]

    # element data for the element loop (neo-Hookean, stress output)
    grads = np.array([sb.basis[i][0].grad for i in range(sb.Nbfun)])  # (nb, 2, ne, nq)
    vals = np.array([np.asarray(sb.basis[i][0]) for i in range(sb.Nbfun)])  # (nb, ne, nq)
    elem_dNdX = np.ascontiguousarray(grads.transpose(2, 3, 0, 1))
    elem_N = np.ascontiguousarray(vals.transpose(1, 2, 0))
    elem_w = np.ascontiguousarray(sb.dx)
    elem_nodes = np.ascontiguousarray(rep[sb.element_dofs.T])

    # outer boundary facets, material on the left
    bf = mesh.boundary_facets()
    fn = mesh.facets[:, bf].T  # (nf, 2) vertex indices
    if periodic is not None:
        xa = mesh.p[0, fn]
        tolx = 1e-9 * max(1.0, abs(periodic[1] - periodic[0]))
        side = (np.all(np.abs(xa - periodic[0]) < tolx, axis=1)
                | np.all(np.abs(xa - periodic[1]) < tolx, axis=1))
        bf, fn = bf[~side], fn[~side]
    el = mesh.f2t[0, bf]
    centre = mesh.p[:, mesh.t[:, el]].mean(axis=1).T  # (nf, 2)
    a, b = mesh.p[:, fn[:, 0]].T, mesh.p[:, fn[:, 1]].T
    cross = (b[:, 0] - a[:, 0]) * (centre[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (centre[:, 0] - a[:, 0])
    fn = np.where((cross < 0)[:, None], fn[:, ::-1], fn)
    # vertex index == scalar DOF index for these elements (nodal DOFs come first)
    facets = rep[fn]
    if element == "P2":
        mid = rep[sb.facet_dofs[0, bf]]
        facets = np.column_stack([facets, mid])
    return {
        "X": X, "K": K, "mass": mass, "elem_nodes": elem_nodes.astype(np.int64),
        "elem_dNdX": elem_dNdX, "elem_w": elem_w, "elem_N": elem_N,
        "facets": facets.astype(np.int64), "rep": rep, "basis": vb, "mesh": mesh,
        "lam": lam, "mu": mu, "n_full": n_full,
    }
