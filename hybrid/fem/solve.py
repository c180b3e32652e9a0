"""Dynamic relaxation: the explicit solver run to a static state.

The component's own kick-drift-kick step (no interface) with mass-proportional damping,
stopped when the residual force on free DOFs falls below ``tol`` times the reference force.
Used by the Flamant verification (`hybrid/verify/fem.py`) and the FEM tests.
"""

import numpy as np

__all__ = ["relax", "lowest_omega"]


def lowest_omega(comp):
    """Lowest non-zero angular frequency (1/µs) of the constrained component (set-up, scipy).

    Rigid-body modes left free (pure traction problems) are skipped.
    """
    import scipy.sparse as sp
    from scipy.sparse.linalg import eigsh

    free = comp.inv_mass_free.reshape(-1) > 0
    d = sp.diags(1.0 / np.sqrt(np.repeat(comp.node_mass, 2)[free]))
    A = (d @ comp.K[free][:, free] @ d).tocsc()
    top = comp.omega2_bulk()
    if A.shape[0] <= 400:
        ev = np.linalg.eigvalsh(A.toarray())
    else:
        ev = eigsh(A, k=6, sigma=-1e-6 * top, which="LM", return_eigenvectors=False)
    ev = np.sort(ev[ev > 1e-9 * top])
    return float(np.sqrt(ev[0]))


def relax(comp, st, dt=None, damping=None, tol=1e-12, max_steps=200000, check=50, f_ref=None):
    """Run damped explicit steps until the free-DOF residual is below ``tol * f_ref``.

    Parameters
    ----------
    comp : FemComponent
    st : dict
        State from ``comp.init_state()`` (updated in place).
    dt : float, µs, optional
        Default: 0.9 of the critical step 2 / sqrt(omega2_bulk), lowered for damping.
    damping : float (1/µs) or "auto", optional
        Mass-proportional damping rate used during relaxation (restored afterwards);
        "auto": twice the lowest non-zero angular frequency (critical damping of the slowest
        mode), from :func:`lowest_omega`.
    tol : float
        Relative residual.
    f_ref : float, N/m, optional
        Reference force (default: the largest free-DOF force at the start).

    Returns
    -------
    steps : int
    residual : float
        Final relative residual.
    """
    saved = comp.node_damping.copy()
    if damping == "auto":
        damping = 2.0 * lowest_omega(comp)
    if damping is not None:
        comp.node_damping[:] = damping
        comp.refresh_damping()
    c = float(comp.node_damping.max()) if comp.n_nodes else 0.0
    if dt is None:
        w = np.sqrt(comp.omega2_bulk())
        z = 0.5 * c / w
        dt = 0.9 * (2.0 / w) * (np.sqrt(1 + z * z) - z)
    t = float(st["t"][0])
    comp.compute_forces(st, t)
    free = comp.inv_mass_free > 0
    if f_ref is None:
        f_ref = float(np.abs(st["node_f"][free]).max()) if free.any() else 1.0
        f_ref = f_ref if f_ref > 0 else 1.0
    try:
        for k in range(1, max_steps + 1):
            comp.kick(st, 0.5 * dt, t)
            comp.drift(st, dt, t)
            t += dt
            comp.compute_forces(st, t)
            comp.kick(st, 0.5 * dt, t)
            if k % check == 0:
                # residual without damping force: static equilibrium
                r = st["node_f"] + comp.node_mass[:, None] * comp.node_damping[:, None] * st["node_v"]
                res = np.abs(r[free]).max() / f_ref
                if res < tol:
                    return k, res
        return max_steps, res
    finally:
        comp.node_damping[:] = saved
        comp.refresh_damping()
