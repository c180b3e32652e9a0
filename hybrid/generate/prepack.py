"""``[prepack]``: pack a layer of rigid debris with pymunk's impulse solver before the run.

The debris (rigid polygons of one group), the pusher below them (a rigid body moved along
y only, its x and angle held) and the bodies above them (held fixed: their edges are static
segments) are copied into a pymunk space; the pusher is driven up at a limited speed until
the layer jams against the bodies above, and the debris' final positions and angles, and
the pusher's rise, replace those of the case. The penalty DEM then starts from that state
(docs/physics.md section 8, "Pre-packing the debris layer"; keys in docs/case-format.md).

Periodic in x: each debris has two kinematic images at +-L that follow it; a debris touches
its neighbour across the seam through the neighbour's image. An image is kinematic
(infinitely heavy for what it touches), so the dynamics across the seam are not those of the
periodic cell, but a resting (jammed) state is: every contact across the seam is met twice,
once from each side, with the same geometry.

The solver's shapes are the polygons rounded by ``gap / 2`` (a concave polygon is cut into
convex pieces first), so the packed polygons keep about ``gap`` between them: the penalty
contacts start open by that much, and the load closes them.

pymunk is imported only when a case has a ``[prepack]`` table.
"""

import math
import time

import numpy as np

from hybrid.generate.metrics import equivalent_diameters
from hybrid.geometry import polygon_area, shape_polygon

__all__ = ["prepack", "PrepackError"]

#: the pusher's largest rise per solver step, in median debris diameters
RISE_PER_STEP = 2e-3
#: the debris' largest speed, diameters per step (keeps each step's motion small)
SPEED_CAP = 1e-2
#: the fraction of the velocity kept per step: a weak drag, so that a loose debris comes to
#: rest within a few hundred steps while the pusher rises by a fraction of a diameter
DAMPING = 0.99
#: the attempts, in order: the pusher's force (as the speed it would give the debris' whole
#: mass in one step, over its rise per step) and the solver's iterations per step. The force
#: must push the layer against the drag and stay small enough for the impulse solver to
#: keep the rounded shapes within the slop once the layer jams: at 2, the 60 debris of a
#: 10 µm layer (2 µm debris) jam with overlaps up to 0.1 µm and a rise 20 % too large; at
#: 0.2 and 40 iterations that layer is clean, but the paper's 48 debris of 10 µm (about 70
#: convex pieces each) still overlap by 0.9 µm. An attempt whose shapes overlap by more
#: than half the gap is dropped and the next one (a quarter of the force, four times the
#: iterations) starts again from the case's positions.
ATTEMPTS = ((0.2, 40), (0.05, 160), (0.0125, 640))
#: jammed: the pusher rose by less than this many diameters over the last JAM_WINDOW steps
JAM_RISE = 1e-5
JAM_WINDOW = 200


class PrepackError(ValueError):
    """The pack cannot be set up or does not jam (a message for the case's [prepack])."""


def _convex_pieces(v, tolerance):
    """Convex pieces of a CCW polygon (itself when convex): pymunk's shapes are convex."""
    import pymunk.autogeometry as ag

    line = [tuple(map(float, p)) for p in v] + [tuple(map(float, v[0]))]
    try:
        parts = ag.convex_decomposition(line, tolerance)
    except AssertionError:  # a degenerate contour: its hull (never smaller than the grain)
        parts = [ag.to_convex_hull(line, 0.0)]
    out = []
    for part in parts:
        p = np.asarray([tuple(q) for q in part], float)
        if len(p) > 1 and np.allclose(p[0], p[-1]):
            p = p[:-1]
        if len(p) >= 3 and abs(polygon_area(p)) > 0:
            out.append(p)
    return out


def _shift_shape(shape, dy):
    """A normalised shape moved by dy in y."""
    kind = shape["kind"]
    if kind == "rectangle":
        x0, y0, x1, y1 = shape["bounds"]
        return dict(shape, bounds=[x0, y0 + dy, x1, y1 + dy])
    if kind == "disc":
        cx, cy = shape["center"]
        return dict(shape, center=[cx, cy + dy])
    return dict(shape, vertices=[[float(x), float(y) + dy] for x, y in shape["vertices"]])


def _friction(mu_pair, mu_own):
    """A shape's friction so that pymunk's product with the debris' own sqrt(mu_group) is
    the pair's coefficient."""
    return mu_pair / mu_own if mu_own > 0 else 0.0


def prepack(bodies, table, period, log=None):
    """Pack the debris of ``table["group"]`` (see the module docstring).

    Parameters
    ----------
    bodies : list of dict
        Every body of the scene (normalised tables, generated ones included).
    table : dict
        The normalised ``[prepack]`` table: ``group``, ``against`` (list of groups),
        ``pusher`` (a body name), ``gap`` (µm), ``max_steps``, ``friction`` (``{"group",
        "against", "pusher"}``: the debris' Mohr-Coulomb mu with each other, with the bodies
        above and with the pusher).
    period : float, µm
    log : callable(str) or None

    Returns
    -------
    bodies : list of dict
        A new list: the debris and the pusher moved, every other body unchanged.
    info : dict
        ``steps`` (of the attempt kept), ``attempts`` (1 when the first was clean),
        ``jammed`` (bool), ``rise`` (µm, the pusher's), ``seconds`` (wall, every attempt),
        ``debris`` (count), ``max_overlap`` (µm, deepest overlap of the solver's rounded
        shapes at the end: at most the slop, 0.1 x gap, when clean).

    Raises
    ------
    PrepackError
        When the layer is not between the pusher and the bodies above, does not jam in
        ``max_steps`` steps, or every attempt leaves overlaps.
    """
    t0 = time.perf_counter()
    group, against, pusher_name = table["group"], set(table["against"]), table["pusher"]
    L = float(period)
    idx = [i for i, b in enumerate(bodies) if b["group"] == group]
    wall = [shape_polygon(b["shape"]) for b in bodies if b["group"] in against]
    ip = next(i for i, b in enumerate(bodies) if b["name"] == pusher_name)
    polys = [shape_polygon(bodies[i]["shape"]) for i in idx]
    pv = shape_polygon(bodies[ip]["shape"])
    d = float(np.median(equivalent_diameters(polys)))
    _check_layer(polys, wall, pv, pusher_name, against, L, d)
    gap = float(table["gap"])
    # convex pieces may cover a concave polygon by gap / 4: never less
    pieces = [_convex_pieces(p, 0.25 * gap) for p in polys]
    worst = []
    for k, (force, iterations) in enumerate(ATTEMPTS):
        placed, rise, steps, overlap = _attempt(polys, pieces, d, wall, pv, table, L, force, iterations)
        if overlap <= 0.5 * gap:
            break
        worst.append(overlap)
    else:
        raise PrepackError(f"the packing solver left the debris overlapping by {min(worst):.3g} um or more "
                           f"(at most {0.5 * gap:.3g} um, half the gap, is accepted) in each of its "
                           f"{len(ATTEMPTS)} attempts: raise gap, or give the debris fewer vertices")
    out = list(bodies)
    for i, new in zip(idx, placed):
        out[i] = dict(bodies[i], shape={"kind": "polygon", "vertices": new.tolist()})
    out[ip] = dict(bodies[ip], shape=_shift_shape(bodies[ip]["shape"], rise))
    info = {"steps": steps, "attempts": k + 1, "jammed": True, "rise": rise,
            "seconds": time.perf_counter() - t0, "debris": len(idx), "max_overlap": overlap}
    if log is not None:
        log(f"prepack: {len(idx)} debris jammed after {steps} solver steps (attempt {k + 1}), the pusher "
            f"rose {rise:.4g} um ({info['seconds']:.2f} s)")
    return out, info


def _check_layer(polys, wall, pv, pusher_name, against, L, d):
    """The layer lies above the pusher and under the lower surface of the bodies above."""
    from hybrid.roughness import profile

    y_push = float(pv[:, 1].max())
    y_low = min(float(p[:, 1].min()) for p in polys)
    if not y_push <= y_low + 1e-9 * max(1.0, abs(y_low)):
        raise PrepackError(f"the pusher {pusher_name!r} (top at y = {y_push:.6g} um) must lie below "
                           f"the debris (lowest at y = {y_low:.6g} um)")
    xs_env, z_env = profile(wall, L, 0.5 * d)
    centre = np.array([p.mean(axis=0) for p in polys])
    ceiling = -np.interp(np.mod(centre[:, 0], L), np.r_[xs_env, L], np.r_[z_env, z_env[0]])
    k = int(np.argmax(centre[:, 1] - ceiling))
    if not centre[k, 1] < ceiling[k]:
        raise PrepackError(f"a debris (centre at ({centre[k, 0]:.6g}, {centre[k, 1]:.6g}) um) is not below "
                           f"the lower surface of {', '.join(sorted(against))} (at y = {ceiling[k]:.6g} um there)")


def _attempt(polys, pieces, d, wall, pv, table, L, force_factor, iterations):
    """One packing from the case's positions (``pieces``: each debris' convex pieces, ``d``:
    their median diameter): the debris' new polygons, the pusher's rise (µm), the solver
    steps, the deepest overlap of the rounded shapes (µm)."""
    import pymunk

    friction = table["friction"]
    mu = math.sqrt(friction["group"])
    gap = float(table["gap"])
    areas = np.array([polygon_area(p) for p in polys])
    y_push = float(pv[:, 1].max())
    y_low = min(float(p[:, 1].min()) for p in polys)
    y_high = max(float(p[:, 1].max()) for p in polys)
    y_wall = min(float(w[:, 1].min()) for w in wall)

    space = pymunk.Space()
    space.iterations = int(iterations)
    space.damping = DAMPING
    space.collision_slop = 0.1 * gap
    r = 0.5 * gap
    REAL, IMAGE, STATIC, PUSH = 1, 2, 4, 8
    # the bodies above: their edges, with their images at +-L, static segments
    margin = 2.0 * max(float(np.ptp(p[:, 0])) for p in polys)
    hi = y_wall + (y_high - y_low) + 2.0 * d  # no debris reaches an edge above this
    for w in wall:
        a, b = w, np.roll(w, -1, axis=0)
        keep = np.minimum(a[:, 1], b[:, 1]) <= hi
        for s in (-L, 0.0, L):
            for p, q in zip(a[keep], b[keep]):
                if max(p[0], q[0]) + s < -margin or min(p[0], q[0]) + s > L + margin:
                    continue
                seg = pymunk.Segment(space.static_body, (p[0] + s, p[1]), (q[0] + s, q[1]), r)
                seg.friction = _friction(friction["against"], mu)
                seg.elasticity = 0.0
                seg.filter = pymunk.ShapeFilter(categories=STATIC, mask=REAL)
                space.add(seg)

    # the pusher: a box under the period and its margins, moving in y only
    total_mass = float(areas.sum())
    pb = pymunk.Body(total_mass, float("inf"))
    pb.position = (0.0, 0.0)
    xs = (float(pv[:, 0].min()) - margin - L, float(pv[:, 0].max()) + margin + L)
    box = pymunk.Poly(pb, [(xs[0], y_push - d), (xs[1], y_push - d), (xs[1], y_push), (xs[0], y_push)],
                      radius=r)
    box.friction = _friction(friction["pusher"], mu)
    box.elasticity = 0.0
    box.filter = pymunk.ShapeFilter(categories=PUSH, mask=REAL)
    space.add(pb, box)

    reals, images = [], []
    for p, parts in zip(polys, pieces):
        c = p.mean(axis=0)
        body = pymunk.Body()
        body.position = (float(c[0]), float(c[1]))
        shapes = []
        for piece in parts:
            s = pymunk.Poly(body, [tuple(q - c) for q in piece], radius=r)
            s.density = 1.0
            s.friction = mu
            s.elasticity = 0.0
            s.filter = pymunk.ShapeFilter(categories=REAL, mask=REAL | IMAGE | STATIC | PUSH)
            shapes.append(s)
        space.add(body, *shapes)
        reals.append((body, c))
        pair = []
        for shift in (-L, L):
            k = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            k.position = (float(c[0]) + shift, float(c[1]))
            ks = []
            for s in shapes:
                g = pymunk.Poly(k, s.get_vertices(), radius=r)
                g.friction = mu
                g.elasticity = 0.0
                g.filter = pymunk.ShapeFilter(categories=IMAGE, mask=REAL)
                ks.append(g)
            space.add(k, *ks)
            pair.append((k, shift))
        images.append(pair)

    v_rise = RISE_PER_STEP * d
    v_cap = SPEED_CAP * d
    force = force_factor * total_mass * v_rise
    history = []
    jammed = False
    steps = 0
    for steps in range(1, int(table["max_steps"]) + 1):
        pb.apply_force_at_world_point((0.0, force), pb.position)
        space.step(1.0)
        pb.velocity = (0.0, min(max(pb.velocity.y, 0.0), v_rise))
        for (body, _), pair in zip(reals, images):
            v = body.velocity
            sp = math.hypot(v.x, v.y)
            if sp > v_cap:
                body.velocity = (v.x * v_cap / sp, v.y * v_cap / sp)
            x = body.position.x
            if x >= L:
                body.position = (x - L, body.position.y)
            elif x < 0.0:
                body.position = (x + L, body.position.y)
            for k, shift in pair:
                k.position = (body.position.x + shift, body.position.y)
                k.angle = body.angle
                k.velocity = body.velocity
                k.angular_velocity = body.angular_velocity
        history.append(pb.position.y)
        if steps > JAM_WINDOW and history[-1] - history[-1 - JAM_WINDOW] < JAM_RISE * d:
            jammed = True
            break
    if not jammed:
        raise PrepackError(f"the layer did not jam in {steps} steps of the packing solver (the pusher "
                           f"rose {pb.position.y:.4g} um): raise max_steps, or check that the "
                           "bodies above close the layer")
    rise = float(pb.position.y)
    # deepest overlap of the rounded shapes (the solver's slop): the polygons keep gap - it
    overlap = 0.0
    for shape in space.shapes:  # bounding boxes of the bodies moved across the seam
        shape.cache_bb()
    for body, _ in reals:
        for shape in body.shapes:
            for hit in space.shape_query(shape):
                if hit.shape.body is not body:
                    for pt in hit.contact_point_set.points:
                        overlap = max(overlap, -float(pt.distance))
    placed = []
    for (body, c), p in zip(reals, polys):
        ca, sa = math.cos(body.angle), math.sin(body.angle)
        q = p - c
        new = np.column_stack([ca * q[:, 0] - sa * q[:, 1], sa * q[:, 0] + ca * q[:, 1]])
        placed.append(new + [body.position.x, body.position.y])
    return placed, float(pb.position.y), steps, overlap
