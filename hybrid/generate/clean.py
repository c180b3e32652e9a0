"""Cleaning of a Voronoi tessellation: tiny edges and acute angles, on the shared vertex graph.

Cells are lists of ``(vertex, shift)`` rows over one array of vertices (see
:func:`hybrid.generate.tessellation.tessellate`); two cells that share an edge share its two
vertex ids. Every operation edits that graph, never one polygon alone, so both sides of an
edge always change together:

* a tiny edge (shorter than ``min_edge``) is collapsed: its two vertices become one, at
  their midpoint (a vertex on a wall stays on the wall), in every cell that holds them;
* an acute corner (interior angle below ``min_angle``) is cut: two new vertices are placed
  on its two edges at distance ``s`` from the corner, *inserted into the neighbour cells'
  copies of those edges too*, and the corner vertex is dropped from that cell only. The
  small triangle between the cut and the corner is left empty (the "artificial porosity" of
  PACKING2D samples); the neighbours still meet the cut cell along the rest of both edges.
  Corners on a wall (the flat top of the matrix) are not cut, so the wall stays straight.
"""

import math

import numpy as np

from hybrid.geometry import polygon_area

__all__ = ["clean_cells"]


class _Graph:
    def __init__(self, vertices, cells, period, pinned):
        self.V = [np.asarray(v, float) for v in vertices]
        self.L = 0.0 if period is None else float(period)
        self.cells = {c: [tuple(map(int, r)) for r in rows] for c, rows in cells.items()}
        self.pinned = list(pinned)
        self.inc = {}
        for c, rows in self.cells.items():
            for v, _ in rows:
                self.inc.setdefault(v, set()).add(c)

    def pos(self, v, s):
        p = self.V[v]
        return np.array([p[0] + s * self.L, p[1]])

    def add_vertex(self, p_canon, pin):
        self.V.append(np.asarray(p_canon, float))
        self.pinned.append(pin)
        return len(self.V) - 1

    # ---------------------------------------------------------------- tiny edges
    def edges(self):
        out = []
        for c, rows in self.cells.items():
            n = len(rows)
            for k in range(n):
                (a, sa), (b, sb) = rows[k], rows[(k + 1) % n]
                d = self.pos(b, sb) - self.pos(a, sa)
                out.append((math.hypot(d[0], d[1]), a, sa, b, sb))
        return out

    def collapse(self, a, sa, b, sb):
        delta = sb - sa
        if a == b:
            return False
        for c in self.inc[b] & self.inc[a]:
            if len(self.cells[c]) <= 3:
                return False
        pa, pb = self.V[a], self.V[b] + [delta * self.L, 0.0]
        if self.pinned[a] > self.pinned[b]:
            new = pa
        elif self.pinned[b] > self.pinned[a]:
            new = pb
        else:
            new = 0.5 * (pa + pb)
        self.V[a] = new
        self.pinned[a] = max(self.pinned[a], self.pinned[b])
        for c in self.inc.pop(b):
            rows = [(a, s - delta) if v == b else (v, s) for v, s in self.cells[c]]
            ded = [r for k, r in enumerate(rows) if r != rows[k - 1]] if len(rows) > 1 else rows
            self.cells[c] = ded
            self.inc[a].add(c)
        return True

    def collapse_short_edges(self, min_edge):
        n_done = 0
        while True:
            cand = sorted(e for e in self.edges() if e[0] < min_edge)
            used, did = set(), 0
            for _, a, sa, b, sb in cand:
                if a in used or b in used or a not in self.inc or b not in self.inc:
                    continue
                if self.collapse(a, sa, b, sb):
                    used.update((a, b))
                    did += 1
            n_done += did
            if did == 0:
                return n_done

    # ------------------------------------------------------------ acute corners
    def split_edge(self, u, su, v, sv, t):
        """Insert a vertex at ``u + t (v - u)`` in every cell holding the edge ``u - v``."""
        p = self.pos(u, su) + t * (self.pos(v, sv) - self.pos(u, su))
        w = self.add_vertex(p - [su * self.L, 0.0], 0)
        self.inc[w] = set()
        for c in self.inc[u] & self.inc[v]:
            rows = self.cells[c]
            n = len(rows)
            for k in range(n):
                (x, sx), (y, sy) = rows[k], rows[(k + 1) % n]
                if {x, y} == {u, v}:
                    off = sx - (su if x == u else sv)
                    if (x == u and sy - off == sv) or (x == v and sy - off == su):
                        rows.insert(k + 1, (w, su + off))
                        self.inc[w].add(c)
                        break
        return w

    def angles(self, rows):
        p = np.array([self.pos(v, s) for v, s in rows])
        a = np.roll(p, 1, axis=0) - p
        b = np.roll(p, -1, axis=0) - p
        cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
        dot = np.sum(a * b, axis=1)
        ang = np.arctan2(np.abs(cross), dot)  # angle between the two edges, in [0, pi]
        convex = cross < 0  # CCW polygon: next edge turns left at a convex corner
        return np.where(convex, ang, 2 * np.pi - ang), p

    def cut_acute(self, min_angle, min_edge):
        n_cut = 0
        for c in list(self.cells):
            for _ in range(64):
                rows = self.cells[c]
                if len(rows) < 3:
                    break
                ang, p = self.angles(rows)
                ang[[self.pinned[v] > 0 for v, _ in rows]] = np.inf  # wall corners stay: walls stay flat
                k = int(np.argmin(ang))
                theta = ang[k]
                if theta >= min_angle:
                    break
                n = len(rows)
                (v, sv), (u1, s1), (u2, s2) = rows[k], rows[k - 1], rows[(k + 1) % n]
                l1 = np.linalg.norm(p[k - 1] - p[k])
                l2 = np.linalg.norm(p[(k + 1) % n] - p[k])
                s = max(min_edge, min_edge / (2.0 * math.sin(max(theta, 1e-6) / 2.0)))
                s = min(s, 0.5 * l1, 0.5 * l2)
                self.split_edge(v, sv, u1, s1, s / l1)
                self.split_edge(v, sv, u2, s2, s / l2)
                rows = self.cells[c]
                self.cells[c] = [r for r in rows if r[0] != v]
                self.inc[v].discard(c)
                n_cut += 1
        return n_cut


def clean_cells(vertices, cells, period, min_edge, min_angle, pinned):
    """Remove tiny edges and acute angles from the cells, consistently across shared edges.

    Parameters
    ----------
    vertices : (nv, 2) float, µm
    cells : dict of int -> (k, 2) int array
        The cells to clean, as ``(vertex, shift)`` rows, counter-clockwise.
    period : float or None
        Period in x (µm), or None.
    min_edge : float
        µm: edges shorter than this are collapsed (0 disables).
    min_angle : float
        rad: convex corners sharper than this are cut (0 disables).
    pinned : (nv,) int
        Number of walls each vertex lies on (a merge keeps the more pinned vertex in place).

    Returns
    -------
    polygons : dict of int -> (k, 2) float, µm, counter-clockwise
    info : dict with ``collapsed`` (number of edges collapsed) and ``cut`` (corners cut)
    """
    g = _Graph(vertices, cells, period, pinned)
    collapsed = g.collapse_short_edges(min_edge) if min_edge > 0 else 0
    cut = g.cut_acute(min_angle, min_edge) if min_angle > 0 else 0
    polys = {}
    for c, rows in g.cells.items():
        p = np.array([g.pos(v, s) for v, s in rows])
        if polygon_area(p) < 0:
            p = p[::-1]
        polys[c] = p
    return polys, {"collapsed": collapsed, "cut": cut}
