"""How far the tangent of a hyperelastic material has moved from its reference value at F.

The critical step of the bulk is computed once, on the small-strain stiffness K_0 at the
reference state (`hybrid.meshfree.stability`, `hybrid.fem.component`).  Under large
compression the neo-Hookean tangent ``A = dP/dF`` grows without bound (as J -> 0 and as
the smallest principal stretch -> 0) and a step safe at the reference state is no longer
safe.  With ``K_t = sum_g w_g B_g^T A(F_g) B_g`` and ``G = sum_g w_g B_g^T B_g`` (the
gradient Gram matrix of the discretisation),

    lambda_max(M^-1 K_t) <= lambda_max(M^-1 K_0) + max_g |A(F_g) - A(1)| lambda_max(M^-1 G)

(Weyl), so the estimate adds ``max_g |A(F_g) - A(1)|`` times the Gram eigenvalue to the
bulk term (docs/physics.md, section 2, "The tangent at large strains").

For ``P = mu F + (lam ln J - mu) F^-T`` (plane strain, ``W = mu/2 (I1 - 3) - mu ln J +
lam/2 (ln J)^2``), with ``G = F^-T``:

    A(F)[H] = mu H + lam (G : H) G + (mu - lam ln J) G H^T G,   A(1)[H] = mu H + lam tr(H) 1 + mu H^T,

    |A(F) - A(1)| <= lam |G - 1|_F (|G|_F + sqrt 2) + mu |G - 1|_F (|G|_2 + 1) + lam |ln J| |G|_2^2,

``|G|_2^2 = 1 / c_min``, ``c_min`` the smallest eigenvalue of ``C = F^T F``, and
``|G|_F^2 = tr C / J^2`` in 2D.  It is 0 at ``F = 1``.
"""

import numpy as np
from numba import njit

__all__ = ["neo_hookean_tangent_change"]


@njit(cache=True, inline="always")
def neo_hookean_tangent_change(lam, mu, f00, f01, f10, f11):
    """Bound (MPa) on the operator norm of ``dP/dF (F) - dP/dF (1)`` of the compressible
    neo-Hookean material (plane strain, Lamé constants ``lam``, ``mu``); inf where J <= 0."""
    J = f00 * f11 - f01 * f10
    if not J > 0.0:
        return np.inf
    tr = f00 * f00 + f01 * f01 + f10 * f10 + f11 * f11
    disc = np.sqrt(max(0.25 * tr * tr - J * J, 0.0))
    # smallest eigenvalue of C, written so that it keeps its digits when it is small
    c_min = J * J / (0.5 * tr + disc)
    # G - 1 = F^-T - 1
    iJ = 1.0 / J
    e = np.sqrt((f11 * iJ - 1.0) ** 2 + (f10 * iJ) ** 2 + (f01 * iJ) ** 2 + (f00 * iJ - 1.0) ** 2)
    g2 = np.sqrt(1.0 / c_min)
    gf = np.sqrt(tr) * iJ
    return lam * e * (gf + np.sqrt(2.0)) + mu * e * (g2 + 1.0) + lam * abs(np.log(J)) * g2 * g2
