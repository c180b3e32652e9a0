"""``[run] motion_frame = "centred"``: the neighbour-list rebuild and the step's motion cap
measure displacements and speeds from a common translation of all boundary points
(hybrid.interface.Interface.moved, speed_bound)."""

import numpy as np
import pytest

import hybrid
from hybrid.case import load_case
from hybrid.errors import CaseError
from hybrid.kernels.detection import max_centred_displacement, max_centred_speed, max_displacement, min_image
from tests.helpers import mc, rigid_case


def _pairwise_max(d):
    """Largest |d_i - d_j| over all pairs of rows of ``d`` (n, 2)."""
    diff = d[:, None, :] - d[None, :, :]
    return float(np.sqrt(np.max(np.einsum("ijk,ijk->ij", diff, diff))))


@pytest.mark.parametrize("seed", range(20))
def test_two_points_approach_by_at_most_twice_the_centred_displacement(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 60))
    period = 10.0 if seed % 2 else 0.0
    x0 = rng.uniform(0.0, 10.0, (n, 2))
    shift = rng.uniform(-3.0, 3.0, 2)  # a common translation, then each point's own motion
    d = shift + rng.normal(0.0, float(rng.uniform(0.0, 1.0)), (n, 2))
    x = x0 + d
    if period:
        x[:, 0] %= period  # the points that crossed the seam come back in at the other end
    r = max_centred_displacement(x, x0, period)
    dd = x - x0
    dd[:, 0] = [min_image(v, period) for v in dd[:, 0]]
    assert _pairwise_max(dd) <= 2.0 * r * (1.0 + 1e-12)
    assert r <= max_displacement(x, x0, period) * (1.0 + 1e-12)
    # the centre of the range is within sqrt(2) of the best common translation's radius
    assert r <= np.sqrt(2.0) * 0.5 * _pairwise_max(dd) * (1.0 + 1e-12) + 1e-15
    v = rng.normal(0.0, 5.0, (n, 2)) + rng.uniform(-50.0, 50.0, 2)
    assert _pairwise_max(v) <= 2.0 * max_centred_speed(v) * (1.0 + 1e-12)


def test_a_common_translation_moves_nothing():
    rng = np.random.default_rng(1)
    x0 = rng.uniform(0.0, 10.0, (40, 2))
    x = x0 + [4.0, -1.5]
    x[:, 0] %= 10.0
    assert max_centred_displacement(x, x0, 10.0) < 1e-12
    assert max_displacement(x, x0, 10.0) == pytest.approx(np.hypot(4.0, 1.5))
    # a workpiece at 2 over a still base: half of it
    x = x0.copy()
    x[:20, 0] += 2.0
    assert max_centred_displacement(x, x0, 0.0) == pytest.approx(1.0)
    assert max_centred_speed(np.zeros((0, 2))) == 0.0


def _slide(frame=None, duration=0.06):
    """Twelve rigid discs in two rows between a fixed wall and a lid pressed at 1 MPa and
    sliding at 20 m/s without friction, periodic in x: the discs start at rest."""
    period = 12.3
    bodies = [{"name": "wall", "group": "wall", "rectangle": [0.0, -2.0, period, 0.0],
               "node_spacing": 0.25, "fixed": True},
              {"name": "lid", "group": "lid", "rectangle": [0.0, 4.1, period, 5.1],
               "node_spacing": 0.25, "velocity": [20.0, -1.0]}]
    for row in range(2):
        for k in range(6):
            c = [1.05 + 2.05 * k + 0.5 * row, 1.02 + 2.02 * row]
            bodies.append({"name": f"d{row}{k}", "group": "debris", "disc": {"center": c, "radius": 1.0},
                           "node_spacing": 0.2})
    case = rigid_case(bodies, [mc("wall", "debris"), mc("debris", "debris"), mc("lid", "debris", mu=0.0)],
                      duration=duration, dt_safety=0.5, output_interval=duration / 4, periodic_x=period,
                      loads=[{"body": "lid", "force": [0.0, -1.0 * period]},
                             {"body": "lid", "velocity": [20.0, "free"]}])
    if frame is not None:
        case["run"]["motion_frame"] = frame
    return case


def test_the_key_is_lab_by_default_and_refused_otherwise():
    assert load_case(_slide()).run["motion_frame"] == "lab"
    assert load_case(_slide("centred")).run["motion_frame"] == "centred"
    for bad in ("centered", 1, "moving"):
        with pytest.raises(CaseError, match="motion_frame"):
            load_case(_slide(bad))


def _fresh_close_pairs(iface, st, within):
    """(point, segment) pairs that a rebuild at the current positions would list and whose
    distance is below ``within`` (µm)."""
    depth, cell = iface.detection_reach(st)
    cnt = np.zeros(1, np.int64)
    cand_pt, cand_seg = iface._detect(st["x"], iface.seg, iface.pt_body, iface.pt_group, st["pt_active"],
                                      iface.pt_corner, iface.body_rank, iface.pair_law, iface.period,
                                      iface.skin, cell, iface.max_cells, cnt, depth, iface.piece_len)
    x = st["x"]
    a, b = x[iface.seg[cand_seg, 0]], x[iface.seg[cand_seg, 1]]
    p = x[cand_pt]
    ab, ap = b - a, p - a
    ab[:, 0] -= iface.period * np.floor(ab[:, 0] / iface.period + 0.5)
    ap[:, 0] -= iface.period * np.floor(ap[:, 0] / iface.period + 0.5)
    xi = np.clip(np.einsum("ij,ij->i", ap, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    e = ap - xi[:, None] * ab
    close = np.sqrt(np.einsum("ij,ij->i", e, e)) < within
    return set(zip(cand_pt[close].tolist(), cand_seg[close].tolist()))


def _listed_pairs(st):
    start, gpt = st["grp_start"], st["grp_pt"]
    pt = np.repeat(gpt, np.diff(start))
    return set(zip(pt.tolist(), st["cand_seg"].tolist()))


def test_no_close_pair_is_missing_from_the_lists_of_a_sliding_scene():
    """Between rebuilds every pair within a tenth of the skin (a rebuild at the current
    positions would list it) is among the listed candidates, and the lists are rebuilt less
    often than when motion is measured in the lab frame."""
    sc = hybrid.build_scene(_slide("centred"))
    iface, st = sc.model.interface, sc.state
    assert iface.motion_frame == "centred"
    checked = 0
    while st.t < 0.06:
        sc.step()
        close = _fresh_close_pairs(iface, st.iface, 0.1 * iface.skin)
        missing = close - _listed_pairs(st.iface)
        assert not missing, (st.t, sorted(missing)[:5])
        checked += len(close)
    assert checked > 1000
    centred = int(st.iface["n_rebuilds"][0])
    lab = hybrid.build_scene(_slide())
    while lab.state.t < 0.06:
        lab.step()
    # the lid slides at 20 m/s over discs moving at a few m/s and a still wall
    assert centred < 0.7 * int(lab.state.iface["n_rebuilds"][0])
