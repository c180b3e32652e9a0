"""One grain's reference tables: nodes, Gauss points with grad phi, boundary points with phi."""

import numpy as np

from hybrid.geometry import shape_polygon
from hybrid.meshfree.geometry import (
    boundary_chains,
    boundary_quadrature,
    gauss_points,
    interior_nodes,
    triangulate,
)
from hybrid.meshfree.shape import consistent_correction, mls_tables, support_radii

__all__ = ["grain_tables"]


def _rows(ptr, nbr, phi, rows):
    """The CSR rows ``rows`` of (ptr, nbr, phi) as a new CSR table."""
    cnt = ptr[rows + 1] - ptr[rows]
    new_ptr = np.zeros(len(rows) + 1, dtype=np.int64)
    np.cumsum(cnt, out=new_ptr[1:])
    idx = np.repeat(ptr[rows] - new_ptr[:-1], cnt) + np.arange(new_ptr[-1])
    return new_ptr, np.ascontiguousarray(nbr[idx]), np.ascontiguousarray(phi[idx])


def grain_tables(shape, spacing, options, period=None):
    """Everything a grain needs, in its own local node numbering.

    Parameters
    ----------
    shape : dict
        Normalised shape (see `hybrid.geometry.shape_polygon`).
    spacing : float, µm
    options : dict
        The body's normalised options (`hybrid/case/options.py`).
    period : float or None
        Period of x if the body spans it (then its ends are joined).

    Returns
    -------
    dict with keys
        ``nodes`` (n, 2) µm; ``area`` (n,) µm^2 (integral of phi_I: lumped-mass weights);
        ``gp_w`` (n_g,) µm^2; ``gp_ptr`` (n_g + 1,); ``gp_nbr`` (nnz,) int64; ``gp_dphi``
        (nnz, 2) 1/µm; ``gp_x`` (n_g, 2) µm; ``b_x`` (n_b, 2) µm; ``b_ptr``; ``b_nbr``;
        ``b_phi``; ``b_node`` (n_b,) the node each boundary point sits on; ``segments`` (n_s, 2); ``b_length`` (n_b,) tributary length µm;
        ``vc_before``, ``vc_after`` (µm) the integration-consistency error without / with
        the correction; ``radius`` (n,) µm; ``gp_phi`` (nnz,) phi at the Gauss points
        (output projection); ``n_ptr, n_nbr, n_phi`` phi of every node at every node's
        reference position (output: MLS does not interpolate); ``tri`` (n_t, 3) int64 the
        background triangles (node indices, counter-clockwise once a periodic body's
        corners are minimum-imaged in x): the cells of result files.
    """
    verts = shape_polygon(shape)
    cn, bpoint, segments = boundary_chains(verts, spacing, period)
    inner = interior_nodes(verts, spacing, options["coarsening"], period)
    nodes = np.concatenate([cn, inner])
    # node order for locality: rows of about one spacing, then x
    order = np.lexsort((nodes[:, 0], np.round((nodes[:, 1] - nodes[:, 1].min()) / spacing)))
    rank = np.empty(len(nodes), dtype=np.int64)
    rank[order] = np.arange(len(nodes))
    nodes = np.ascontiguousarray(nodes[order])
    bpoint = rank[bpoint]
    b_x = np.ascontiguousarray(nodes[bpoint])

    tri, tri_shift = triangulate(nodes, verts, period)
    on_contour = np.zeros(len(nodes), bool)
    on_contour[bpoint] = True
    gp_x, gp_w = gauss_points(nodes, tri, tri_shift, options["gauss_points"], on_contour,
                              options["boundary_gauss_points"])
    radius = support_radii(nodes, options["support_nodes"], period)
    try:
        gp_ptr, gp_nbr, gp_dx, gp_phi, gp_dphi = mls_tables(gp_x, nodes, radius, period)
        n_ptr, n_nbr, _, n_phi, _ = mls_tables(nodes, nodes, radius, period)
    except ValueError as exc:
        raise ValueError(f"{exc} (node_spacing {spacing}, {len(nodes)} nodes)") from None

    # boundary points are contour nodes: their rows of the node table
    b_ptr, b_nbr, b_phi = _rows(n_ptr, n_nbr, n_phi, bpoint)
    area = np.bincount(gp_nbr, weights=gp_phi * np.repeat(gp_w, np.diff(gp_ptr)), minlength=len(nodes))

    # boundary integrals int phi_I n ds for the consistency condition
    q, nw = boundary_quadrature(b_x, segments, 3, period)
    q_ptr, q_nbr, _, q_phi, _ = mls_tables(q, nodes, radius, period)
    bint = np.zeros((len(nodes), 2))
    np.add.at(bint, q_nbr, q_phi[:, None] * np.repeat(nw, np.diff(q_ptr), axis=0))
    if options["integration_correction"]:
        vc_before, vc_after = consistent_correction(gp_ptr, gp_nbr, gp_dx, gp_w, gp_dphi, bint, len(nodes))
    else:
        r = bint.copy()
        np.subtract.at(r, gp_nbr, np.repeat(gp_w, np.diff(gp_ptr))[:, None] * gp_dphi)
        vc_before = vc_after = float(np.abs(r).max())

    d = b_x[segments[:, 1]] - b_x[segments[:, 0]]
    if period is not None:
        d[:, 0] -= period * np.round(d[:, 0] / period)
    seg_len = np.hypot(d[:, 0], d[:, 1])
    b_length = 0.5 * (np.bincount(segments[:, 0], seg_len, len(b_x)) + np.bincount(segments[:, 1], seg_len, len(b_x)))
    return {
        "nodes": nodes,
        "area": area,
        "radius": radius,
        "gp_x": gp_x,
        "gp_w": gp_w,
        "gp_ptr": gp_ptr,
        "gp_nbr": gp_nbr,
        "gp_dphi": gp_dphi,
        "gp_phi": gp_phi,
        "n_ptr": n_ptr,
        "n_nbr": n_nbr,
        "n_phi": n_phi,
        "b_node": bpoint,
        "b_x": b_x,
        "b_ptr": b_ptr,
        "b_nbr": b_nbr,
        "b_phi": b_phi,
        "segments": segments,
        "b_length": b_length,
        "vc_before": vc_before,
        "vc_after": vc_after,
        "tri": tri,
    }
