"""Kernels of rigid bodies: Newton-Euler update in 2D, boundary points, forces on them.

Gather means bodies -> boundary points (`rigid_boundary_kinematics`), scatter boundary
points -> bodies (`rigid_scatter`), as for every component.

DOF layout: ``q (n_bodies, 3)`` = (x, y, theta) in µm, µm, rad; ``u (n_bodies, 3)`` =
(vx, vy, omega) in m/s, m/s, rad/µs; ``mass (n_bodies, 3)`` = (m, m, I) in internal mass
units (1e-6 kg/m) and mass·µm^2; forces ``(n_bodies, 3)`` = (fx, fy, torque) in N/m, N/m·µm.
"""

import numpy as np
from numba import njit

__all__ = [
    "rigid_kick",
    "rigid_drift",
    "rigid_boundary_kinematics",
    "rigid_scatter",
]


@njit(cache=True)
def rigid_kick(h, mass, imposed, target, f_if, f_ext, f_damp, u, reaction, work):
    """Half-step velocity update, with imposed DOFs and their reactions.

    Parameters
    ----------
    h : float, µs
    mass : (nb, 3) float
    imposed : (nb, 3) bool, DOF follows ``target``
    target : (nb, 3) float, imposed velocity at the end of this half step
    f_if, f_ext, f_damp : (nb, 3) float, interface, external and damping forces
    u : (nb, 3) float, updated in place
    reaction : (nb, 3) float, out: force (and torque) the constraint exerts
    work : (2,) float, accumulated: [0] external work (loads, gravity, constraints),
        [1] energy dissipated by mass-proportional damping; µJ/m
    """
    nb = u.shape[0]
    for b in range(nb):
        for d in range(3):
            ub = u[b, d]
            fsum = f_if[b, d] + f_ext[b, d] + f_damp[b, d]
            if imposed[b, d]:
                ua = target[b, d]
                r = mass[b, d] * (ua - ub) / h - fsum
            else:
                ua = ub + h * fsum / mass[b, d]
                r = 0.0
            reaction[b, d] = r
            vm = 0.5 * (ua + ub) * h
            work[0] += (f_ext[b, d] + r) * vm
            work[1] -= f_damp[b, d] * vm
            u[b, d] = ua


@njit(cache=True)
def rigid_drift(h, u, q):
    """``q += h u`` for all bodies."""
    nb = q.shape[0]
    for b in range(nb):
        for d in range(3):
            q[b, d] += h * u[b, d]


@njit(cache=True)
def rigid_boundary_kinematics(q, u, pt_body, pt_r0, x, v):
    """Positions and velocities of boundary points.

    Parameters
    ----------
    q, u : (nb, 3) float
    pt_body : (np,) int64, local body index of each point
    pt_r0 : (np, 2) float, µm, point offset from the centre of mass at theta = 0
    x, v : (np, 2) float, out, µm and m/s
    """
    n = pt_body.shape[0]
    nb = q.shape[0]
    cs = np.empty((nb, 2))
    for b in range(nb):  # one rotation per body, not per point
        cs[b, 0] = np.cos(q[b, 2])
        cs[b, 1] = np.sin(q[b, 2])
    for i in range(n):
        b = pt_body[i]
        c = cs[b, 0]
        s = cs[b, 1]
        rx = c * pt_r0[i, 0] - s * pt_r0[i, 1]
        ry = s * pt_r0[i, 0] + c * pt_r0[i, 1]
        x[i, 0] = q[b, 0] + rx
        x[i, 1] = q[b, 1] + ry
        w = u[b, 2]
        v[i, 0] = u[b, 0] - w * ry
        v[i, 1] = u[b, 1] + w * rx


@njit(cache=True)
def rigid_scatter(q, pt_body, pt_r0, f, f_if):
    """Scatter boundary-point forces to body forces and torques (serial: deterministic).

    Parameters
    ----------
    f : (np, 2) float, N/m
    f_if : (nb, 3) float, accumulated (fx, fy, torque about the centre of mass)
    """
    n = pt_body.shape[0]
    nb = q.shape[0]
    cs = np.empty((nb, 2))
    for b in range(nb):
        cs[b, 0] = np.cos(q[b, 2])
        cs[b, 1] = np.sin(q[b, 2])
    for i in range(n):
        fx = f[i, 0]
        fy = f[i, 1]
        if fx == 0.0 and fy == 0.0:
            continue
        b = pt_body[i]
        c = cs[b, 0]
        s = cs[b, 1]
        rx = c * pt_r0[i, 0] - s * pt_r0[i, 1]
        ry = s * pt_r0[i, 0] + c * pt_r0[i, 1]
        f_if[b, 0] += fx
        f_if[b, 1] += fy
        f_if[b, 2] += rx * fy - ry * fx
