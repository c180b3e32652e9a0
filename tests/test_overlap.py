"""Bodies overlapping at t = 0 are refused however deep (hybrid.scene._check_overlap with
hybrid.kernels.overlap): deep, across the periodic seam, for every body model; touching
bodies, preloads below 1 % of the skin, bonded samples and non-interacting groups pass."""

import copy

import numpy as np
import pytest

import hybrid
from hybrid.kernels.overlap import point_overlaps
from hybrid.scene import _check_overlap
from tests.helpers import mc, rigid_case
from tests.io.cases import deformable_case
from tests.test_wear_demo import _cut

MATERIALS = {"rock": {"model": "rigid", "density": 2700.0},
             "steel": {"model": "linear-elastic", "E": 2e5, "nu": 0.3, "density": 7800.0},
             "grain": {"model": "neo-hookean", "E": 2e5, "nu": 0.3, "density": 7800.0}}
MATERIAL = {"rigid": "rock", "fem": "steel", "meshfree": "grain"}


def _block_on_floor(floor_model="rigid", block_model="rigid", y=-1.0, contacts=None):
    """A 2 x 2 block with its bottom at ``y`` on a 10 x 5 floor whose top is y = 0."""
    floor = {"name": "floor", "group": "wall", "model": floor_model, "material": MATERIAL[floor_model],
             "rectangle": [0.0, -5.0, 10.0, 0.0], "node_spacing": 0.5}
    if floor_model == "rigid":
        floor["fixed"] = True
    block = {"name": "block", "group": "debris", "model": block_model, "material": MATERIAL[block_model],
             "rectangle": [3.0, y, 5.0, y + 2.0], "node_spacing": 0.5}
    return {"run": {"duration": 1e-3}, "materials": copy.deepcopy(MATERIALS), "bodies": [floor, block],
            "contacts": contacts if contacts is not None else [mc("debris", "wall")]}


@pytest.mark.parametrize("floor_model, block_model", [("rigid", "rigid"), ("fem", "rigid"), ("fem", "meshfree")])
def test_overlap_deep_block_refused(floor_model, block_model):
    """1 um deep, four times the skin: the contact skin alone never saw it."""
    with pytest.raises(hybrid.CaseError) as err:
        hybrid.build_scene(hybrid.load_case(_block_on_floor(floor_model, block_model)))
    msg = str(err.value)
    assert "'block'" in msg and "'floor'" in msg and "overlap at t = 0 by 1 um" in msg, msg
    assert err.value.table == "bodies" and err.value.key == "name" and err.value.value in ("block", "floor")


def _seam_case(period, shift):
    """Block a at x in [8.5, 9.9]; block b spans x in [-0.6, 1.0], so its left 0.5 um lies,
    in the periodic image, over a's right end (x in [9.4, 9.9]); both moved by ``shift``."""
    a = [[8.5, 0.0], [9.9, 0.0], [9.9, 1.0], [8.5, 1.0]]
    b = [[-0.6, 0.25], [1.0, 0.25], [1.0, 0.75], [-0.6, 0.75]]
    mv = lambda p: [[u + shift, v] for u, v in p]  # noqa: E731
    return rigid_case(bodies=[{"name": "a", "group": "debris", "polygon": mv(a), "node_spacing": 0.25},
                              {"name": "b", "group": "debris", "polygon": mv(b), "node_spacing": 0.25}],
                      contacts=[mc("debris", "debris")], periodic_x=period)


def test_overlap_across_periodic_seam_refused():
    """The same overlap across the seam and in the middle of the domain: same depth (the
    deepest node, b's left edge middle at (9.4, 0.5), is 0.5 um from a's faces)."""
    depth = []
    for shift in (0.0, -5.0):
        with pytest.raises(hybrid.CaseError, match=r"bodies '[ab]' and '[ab]' overlap at t = 0 by 0.5 um") as err:
            hybrid.build_scene(hybrid.load_case(_seam_case(10.0, shift)))
        depth.append(str(err.value))
    assert depth[0].split(" by ")[1].split(" um")[0] == depth[1].split(" by ")[1].split(" um")[0]
    hybrid.build_scene(hybrid.load_case(_seam_case(None, 0.0)))  # not periodic: apart


def _overlaps(scene):
    iface = scene.model.interface
    x = scene.state.iface["x"]
    other = np.empty(len(x), np.int64)
    depth = np.empty(len(x))
    point_overlaps(x, iface.seg, iface.pt_body, iface.body_group, iface.pair_law, iface.period, other, depth)
    return other, depth


@pytest.mark.parametrize("make", [deformable_case, _cut], ids=["deformable_case", "wear_demo_cut"])
def test_overlap_generated_bonded_sample_passes(make):
    """Meshfree grains bonded to each other and to an FEM base (and, in the wear demo cut,
    Voronoi grains, Fourier debris and the workpiece): the bonded faces' nodes lie on the
    other body (inside or outside by round-off), and none deeper than the tolerance."""
    scene = hybrid.build_scene(hybrid.load_case(make()))
    other, depth = _overlaps(scene)
    iface = scene.model.interface
    on_face = other >= 0
    assert on_face.sum() > 5  # the check saw the bonded faces: it can fail here
    assert depth.max() < 1e-9 < 0.01 * iface.skin
    assert len(scene.state.iface["bond_pt"]) > 0


def test_overlap_generated_sample_with_debris_pushed_in_refused():
    """The wear demo cut with its highest debris moved 2 um up into the matrix is refused."""
    scene = hybrid.build_scene(hybrid.load_case(_cut()))
    model, state = scene.model, scene.state
    iface = model.interface
    names = np.array(model.body_names)
    debris = [k for k, n in enumerate(names) if n.startswith("debris_")]
    x = state.iface["x"]
    top = max(debris, key=lambda k: x[iface.pt_body == k, 1].max())
    pts = iface.pt_body == top
    x[pts, 1] += 2.0 - x[pts, 1].max()  # its top at y = 2, the matrix is y in [0, 4]
    with pytest.raises(hybrid.CaseError, match=rf"'{names[top]}' and 'grains_\d+' overlap|"
                                               rf"'grains_\d+' and '{names[top]}' overlap"):
        _check_overlap(model, state)


@pytest.mark.parametrize("floor_model", ["rigid", "fem"])
def test_overlap_touching_and_shallow_preload_pass(floor_model):
    """Gap 0 and a preload of 0.4 % of the skin pass; 4 % of the skin is refused."""
    skin = hybrid.build_scene(hybrid.load_case(_block_on_floor(floor_model, y=0.0))).model.interface.skin
    hybrid.build_scene(hybrid.load_case(_block_on_floor(floor_model, y=-0.004 * skin)))
    with pytest.raises(hybrid.CaseError, match="overlap at t = 0"):
        hybrid.build_scene(hybrid.load_case(_block_on_floor(floor_model, y=-0.04 * skin)))


def test_overlap_groups_that_do_not_interact_may_overlap():
    """No [[contacts]] entry joins 'debris' and 'wall' (each meets a third group): the block
    may sit inside the floor, and two debris without a debris-debris entry may overlap."""
    case = _block_on_floor(y=-1.0, contacts=[mc("debris", "far"), mc("wall", "far")])
    case["bodies"].append({"name": "far", "group": "far", "model": "rigid", "material": "rock",
                           "rectangle": [20.0, 0.0, 21.0, 1.0], "node_spacing": 0.5})
    case["bodies"].append({"name": "block2", "group": "debris", "model": "rigid", "material": "rock",
                           "rectangle": [3.5, -0.5, 5.5, 1.5], "node_spacing": 0.5})
    hybrid.build_scene(hybrid.load_case(case))
    case["contacts"].append(mc("debris", "debris"))
    with pytest.raises(hybrid.CaseError, match="'block2?' and 'block2?' overlap"):
        hybrid.build_scene(hybrid.load_case(case))


# -- the kernel alone, against a brute-force crossing number -------------------------------------

def _chain(verts, spacing):
    v = np.asarray(verts, float)
    pts = []
    for k in range(len(v)):
        a, b = v[k], v[(k + 1) % len(v)]
        m = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing)))
        pts.append(a + (np.arange(m) / m)[:, None] * (b - a))
    return np.concatenate(pts)


def _boundary(bodies):
    """Closed chains of points per body -> points, segments, body of each point."""
    xs, segs, pb, off = [], [], [], 0
    for b, chains in enumerate(bodies):
        for p in chains:
            i = np.arange(len(p))
            xs.append(p)
            segs.append(np.column_stack([off + i, off + (i + 1) % len(p)]))
            pb.append(np.full(len(p), b))
            off += len(p)
    return np.concatenate(xs), np.concatenate(segs).astype(np.int64), np.concatenate(pb).astype(np.int64)


def _brute(x, seg, pt_body, body_group, pair_law, period):
    """O(n s): every point against every segment."""
    mi = (lambda d: d - period * np.floor(d / period + 0.5)) if period else (lambda d: d)
    sb = pt_body[seg[:, 0]]
    a, b = x[seg[:, 0]], x[seg[:, 1]]
    other = np.full(len(x), -1)
    depth = np.zeros(len(x))
    for i, (px, py) in enumerate(x):
        ua, ub = mi(a[:, 0] - px), mi(b[:, 0] - px)
        with np.errstate(invalid="ignore", divide="ignore"):
            yc = a[:, 1] + (b[:, 1] - a[:, 1]) * ua / (ua - ub)
        up = ((ua > 0) != (ub > 0)) & (yc > py)
        if period:  # the ends' images half a period away are no crossing
            up &= np.abs(ub - ua) < 0.5 * period
        dx, dy = mi(b[:, 0] - a[:, 0]), b[:, 1] - a[:, 1]
        rx, ry = mi(px - a[:, 0]), py - a[:, 1]
        t = np.clip((rx * dx + ry * dy) / (dx * dx + dy * dy), 0.0, 1.0)
        dist = np.hypot(rx - t * dx, ry - t * dy)
        for k in np.flatnonzero(np.bincount(sb[up], minlength=len(body_group)) % 2):
            if k != pt_body[i] and pair_law[body_group[pt_body[i]], body_group[k]] >= 0:
                d = dist[sb == k].min()
                if other[i] < 0 or d > depth[i]:
                    other[i], depth[i] = k, d
    return other, depth


@pytest.mark.parametrize("seed", range(4))
def test_overlap_kernel_matches_brute_force(seed):
    """Random non-convex (star) polygons, some with a hole, positions unwrapped by whole
    periods, a strip spanning the period, groups that do or do not interact."""
    rng = np.random.default_rng(seed)
    seen = 0
    for period in (10.0, 0.0):
        bodies = []
        spacing = rng.choice([0.1, 0.3, 1.0])
        for _ in range(rng.integers(4, 9)):
            c = rng.uniform([0.0, 0.0], [10.0, 6.0])
            ang = np.sort(rng.uniform(0.0, 2 * np.pi, rng.integers(5, 12)))
            r = rng.uniform(0.5, 2.5, len(ang))
            chains = [_chain(c + np.column_stack([r * np.cos(ang), r * np.sin(ang)]), spacing)]
            if rng.random() < 0.4:  # a hole, clockwise
                hole = np.linspace(0.0, -2 * np.pi, 7)[:-1]
                chains.append(_chain(c + 0.3 * r.min() * np.column_stack([np.cos(hole), np.sin(hole)]), spacing))
            bodies.append(chains)
        if period:  # a floor spanning the period: two chains closed across the seam
            xs = np.arange(40) * period / 40
            bodies.append([np.column_stack([xs, np.full(40, -0.5)]), np.column_stack([xs[::-1], np.full(40, 1.0)])])
        x, seg, pt_body = _boundary(bodies)
        if period:
            x[:, 0] += period * rng.integers(-2, 3, len(bodies))[pt_body]
        body_group = rng.integers(0, 3, len(bodies))
        pair_law = np.full((3, 3), -1, np.int64)
        for g, h in [(0, 0), (0, 1), (1, 2), (2, 2)]:
            pair_law[g, h] = pair_law[h, g] = 0
        other = np.empty(len(x), np.int64)
        depth = np.empty(len(x))
        point_overlaps(x, seg, pt_body, body_group, pair_law, period, other, depth)
        ref_other, ref_depth = _brute(x, seg, pt_body, body_group, pair_law, period)
        on_boundary = (depth < 1e-9) & (ref_depth < 1e-9)  # either side of a boundary
        seen += int((ref_other >= 0).sum())
        np.testing.assert_array_equal(other[~on_boundary], ref_other[~on_boundary])
        np.testing.assert_allclose(depth, ref_depth, atol=1e-12)
    assert seen > 10  # points inside other bodies were there to be found
