"""Stress and strain fields of meshfree grains for output (not used by the step)."""

import numpy as np

__all__ = ["gauss_stress", "gauss_stress_zz", "deformation_gradient"]


def deformation_gradient(comp, u):
    """F at every Gauss point, (n_g, 2, 2), from displacement parameters u (n, 2) µm."""
    own = np.repeat(np.arange(len(comp.gp_w)), np.diff(comp.gp_ptr))
    d = comp.gp_dphi.astype(np.float64)
    uj = u[comp.gp_nbr.astype(np.int64)]
    n_g = len(comp.gp_w)
    F = np.empty((n_g, 2, 2))
    for a in range(2):
        for b in range(2):
            F[:, a, b] = np.bincount(own, uj[:, a] * d[:, b], n_g)
    F[:, 0, 0] += 1.0
    F[:, 1, 1] += 1.0
    return F


def gauss_stress(comp, st):
    """Cauchy stress (n_g, 3) MPa (xx, yy, xy) and reference Gauss-point positions (n_g, 2) µm."""
    return gauss_stress_zz(comp, st)[0][:, :3], comp.gp_x


def gauss_stress_zz(comp, st):
    """Cauchy stress (n_g, 4) MPa (xx, yy, xy, zz; plane strain) and Gauss-point positions (n_g, 2) µm.

    Out of plane (stretch 1): neo-Hookean sigma_zz = lam ln J / J, linear elastic
    sigma_zz = lam tr(eps).
    """
    u = st["node_u"]
    F = deformation_gradient(comp, u)
    body = np.repeat(np.arange(len(comp.body_index)), np.diff(comp.body_gp))
    lam, mu, model = comp.body_lam[body], comp.body_mu[body], comp.body_model[body]
    J = F[:, 0, 0] * F[:, 1, 1] - F[:, 0, 1] * F[:, 1, 0]
    b = np.einsum("gij,gkj->gik", F, F)  # left Cauchy-Green
    eye = np.eye(2)[None]
    with np.errstate(divide="ignore", invalid="ignore"):
        nh = (mu[:, None, None] * (b - eye) + (lam * np.log(J))[:, None, None] * eye) / J[:, None, None]
    eps = 0.5 * (F + np.transpose(F, (0, 2, 1))) - eye
    le = lam[:, None, None] * np.trace(eps, axis1=1, axis2=2)[:, None, None] * eye + 2 * mu[:, None, None] * eps
    s = np.where((model == 0)[:, None, None], nh, le)
    with np.errstate(divide="ignore", invalid="ignore"):
        zz = np.where(model == 0, lam * np.log(J) / J, lam * np.trace(eps, axis1=1, axis2=2))
    return np.column_stack([s[:, 0, 0], s[:, 1, 1], s[:, 0, 1], zz]), comp.gp_x
