"""Light-node mass: a grain's lumped mass moved onto its lightest nodes (``min_node_mass``).

The fastest mode of a bonded grain sits on its lightest boundary node (a sharp Voronoi
corner carries a tenth of the median node mass), so the critical step scales with the
square root of that mass.  ``min_node_mass = f`` raises every node of a grain lighter than
``f`` times the grain's median node mass to that floor and takes the added mass from the
nodes above the floor, each in proportion to its excess: the grain's mass is unchanged (and
with it the momentum of any rigid motion), its centre of mass and moment of inertia move a
little, and both are reported (docs/physics.md section 7.2).
"""

import numpy as np

__all__ = ["raise_light_nodes", "FloorError"]


class FloorError(ValueError):
    """A grain cannot pay its light nodes' floor (``grain``: its index)."""

    def __init__(self, grain, message):
        super().__init__(message)
        self.grain = grain


def raise_light_nodes(mass, X, body_node, floor):
    """Raise light nodes to ``floor`` times their grain's median node mass, in place.

    Parameters
    ----------
    mass : (n,) float, node masses (changed in place)
    X : (n, 2) float, µm, reference node positions
    body_node : (n_bodies + 1,) int64, node offsets of the grains
    floor : (n_bodies,) float, the fraction of the median (0: the grain is left as it is)

    Returns
    -------
    (n_bodies, 2) float
        Relative change of the polar moment of inertia about the centre of mass, and the
        fraction of the grain's mass moved.

    Raises
    ------
    FloorError
        When the nodes above the floor of grain ``grain`` cannot give what its light nodes
        need (more than half of their excess).
    """
    out = np.zeros((len(floor), 2))
    for k in np.flatnonzero(floor > 0):  # set-up only: one pass per grain
        a, b = body_node[k], body_node[k + 1]
        m = mass[a:b]
        x = X[a:b]
        level = floor[k] * np.median(m)
        need = np.maximum(level - m, 0.0)
        spare = np.maximum(m - level, 0.0)
        total = need.sum()
        if total == 0.0:
            continue
        if total > 0.5 * spare.sum():
            raise FloorError(int(k), f"raising the light nodes to {floor[k]:g} x the median node "
                             "mass takes more than half of what the other nodes have above it")
        i0 = _polar_inertia(m, x)
        new = m + need - total * spare / spare.sum()
        out[k] = _polar_inertia(new, x) / i0 - 1.0, total / m.sum()
        mass[a:b] = new
    return out


def _polar_inertia(m, x):
    c = (m @ x) / m.sum()
    d = x - c
    return float(m @ np.einsum("ij,ij->i", d, d))
