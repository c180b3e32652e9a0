"""[prepack]: the debris layer packed by pymunk's impulse solver before the run; the packing
measurements (solid fraction, coordination) it is judged by."""

import copy

import h5py
import numpy as np
import pytest

from hybrid.case import load_case
from hybrid.errors import CaseError
from hybrid.generate.metrics import overlapping_pairs, packing, touching_pairs
from hybrid.geometry import polygon_area, shape_polygon
from hybrid.scene import _all_bodies, build_scene

L = 20.0


def scene(**prepack):
    """A rigid ceiling (fixed), a 6 µm layer of Fourier debris under it, a pusher below."""
    t = {
        "run": {"duration": 0.002, "periodic_x": L, "seed": 1, "output_interval": 0.001},
        "materials": {"rock": {"model": "rigid", "density": 27.0},
                      "steel": {"model": "rigid", "density": 7800.0}},
        "bodies": [
            {"name": "ceiling", "group": "top", "model": "rigid", "material": "steel",
             "polygon": [[0.0, 0.0], [5.0, -0.4], [10.0, 0.3], [15.0, -0.2], [20.0, 0.0], [20.0, 2.0], [0.0, 2.0]],
             "node_spacing": 0.25, "fixed": True},
            {"name": "pusher", "group": "work", "model": "rigid", "material": "rock",
             "rectangle": [0.0, -10.0, L, -8.0], "node_spacing": 0.25},
        ],
        "generators": [{"kind": "fourier-debris", "group": "debris", "material": "rock", "node_spacing": 0.25,
                        "y": [-7.9, -1.9], "size": {"distribution": "lognormal", "median": 2.0, "cv": 0.3},
                        "solid_fraction": 0.6}],
        "contacts": [{"between": [a, b], "law": "mohr-coulomb", "k_n": 1e6, "mu": mu, "damping": 0.3}
                     for a, b, mu in (("debris", "debris", 0.3), ("debris", "top", 0.5), ("debris", "work", 0.5))],
        "prepack": {"group": "debris", "against": "top", "pusher": "pusher", **prepack},
    }
    return t


@pytest.fixture(scope="module")
def packed():
    case = load_case(scene())
    before = copy.deepcopy(case)
    plain = load_case({k: v for k, v in scene().items() if k != "prepack"})
    bodies0, none = _all_bodies(plain)
    bodies, info = _all_bodies(case)
    assert none is None
    return case, before, bodies0, bodies, info


def polys(bodies, group):
    return [shape_polygon(b["shape"]) for b in bodies if b["group"] == group]


def test_prepack_validates_and_fills_defaults():
    case = load_case(scene())
    p = case.prepack
    assert p["against"] == ["top"] and p["pusher"] == "pusher" and p["group"] == "debris"
    assert p["gap"] == pytest.approx(0.0025)  # 1 % of the debris' node spacing
    assert p["friction"] == {"group": 0.3, "against": 0.5, "pusher": 0.5}
    assert load_case({k: v for k, v in scene().items() if k != "prepack"}).prepack is None


def test_prepack_jams_the_layer_without_overlap(packed):
    case, _, bodies0, bodies, info = packed
    assert info["jammed"] and info["debris"] == len(polys(bodies, "debris")) > 10 and info["attempts"] == 1
    assert info["max_overlap"] <= 0.1 * case.prepack["gap"] * 1.01  # the solver's slop
    everything = polys(bodies, "debris") + polys(bodies, "top") + polys(bodies, "work")
    assert overlapping_pairs(everything, period=L) == []
    # the pusher rose, the layer closed: it touches the ceiling and the pusher
    rise = shape_polygon(bodies[1]["shape"])[:, 1].max() - shape_polygon(bodies0[1]["shape"])[:, 1].max()
    assert rise == pytest.approx(info["rise"]) and rise > 1.0
    touch = 2.0 * case.prepack["gap"]
    assert len(touching_pairs(polys(bodies, "debris"), polys(bodies, "top"), touch, L)) >= 2
    assert len(touching_pairs(polys(bodies, "debris"), polys(bodies, "work"), touch, L)) >= 2
    before = packing(polys(bodies0, "debris"), polys(bodies0, "work"), polys(bodies0, "top"), L, touch, 0.05)
    after = packing(polys(bodies, "debris"), polys(bodies, "work"), polys(bodies, "top"), L, touch, 0.05)
    assert after["fraction"] > 1.3 * before["fraction"]
    assert before["z_total"] == 0 and after["z_total"] > 1.5 and after["rattlers"] < 0.5
    # the contacts are closed to within the gap, not near misses: four times the reach, the same
    wide = packing(polys(bodies, "debris"), polys(bodies, "work"), polys(bodies, "top"), L, 4 * touch, 0.05)
    assert wide["z_total"] == after["z_total"]


def test_prepack_moves_debris_rigidly_and_nothing_else(packed):
    _, _, bodies0, bodies, _ = packed
    for b0, b1 in zip(bodies0, bodies):
        assert b0["name"] == b1["name"]
        p0, p1 = shape_polygon(b0["shape"]), shape_polygon(b1["shape"])
        if b0["group"] == "debris":  # a rotation and a translation: every distance kept
            d0 = np.hypot(*(p0[:, None] - p0[None]).transpose(2, 0, 1))
            d1 = np.hypot(*(p1[:, None] - p1[None]).transpose(2, 0, 1))
            assert np.allclose(d0, d1, atol=1e-9)
            assert polygon_area(p1) == pytest.approx(polygon_area(p0), rel=1e-12)
        elif b0["name"] == "pusher":  # moved up only
            assert np.allclose(p1[:, 0], p0[:, 0]) and np.ptp(p1[:, 1] - p0[:, 1]) < 1e-12
        else:
            assert b0 == b1


def test_prepack_is_deterministic(packed):
    _, _, _, bodies, _ = packed
    again, _ = _all_bodies(load_case(scene()))
    assert [b["shape"] for b in again] == [b["shape"] for b in bodies]


def test_prepacked_scene_builds_runs_and_records_the_pack(tmp_path, capsys):
    from hybrid.cli import main
    from hybrid.runner import run

    out = tmp_path / "pp.h5"
    run(load_case(scene()), str(out), progress=False)
    with h5py.File(out, "r") as f:
        g = f["prepack"].attrs
        assert bool(g["jammed"]) and g["steps"] > 0 and g["rise"] > 1.0 and g["debris"] > 10
        steps, debris = int(g["steps"]), int(g["debris"])
    assert main(["info", str(out)]) == 0
    assert f"prepack         {debris} debris jammed after {steps} solver steps" in capsys.readouterr().out


@pytest.mark.parametrize("change, key, words", [
    (lambda t: t["run"].pop("periodic_x"), "group", "periodic"),
    (lambda t: t["prepack"].update(group="nothing"), "group", "unknown group"),
    (lambda t: t["prepack"].update(against=["debris"]), "against", "other than the packed one"),
    (lambda t: t["prepack"].update(against=[]), "against", "a group, or a list"),
    (lambda t: t["prepack"].update(pusher="ceiling"), "pusher", "free rigid body"),
    (lambda t: t["prepack"].update(pusher="debris_00000"), "pusher", "[[bodies]]"),
    (lambda t: t["prepack"].update(gap=0.2), "gap", "half the group's node_spacing"),
    (lambda t: t["prepack"].update(gap=-1.0), "gap", ""),
    (lambda t: t["prepack"].update(max_steps=0), "max_steps", ""),
    (lambda t: t["prepack"].update(speed=1.0), "speed", "unknown key"),
    (lambda t: t["prepack"].pop("pusher"), "pusher", "missing"),
])
def test_prepack_refuses_bad_tables(change, key, words):
    t = scene()
    change(t)
    with pytest.raises(CaseError) as e:
        load_case(t)
    assert e.value.table == "prepack" and e.value.key == key
    assert words.lower() in str(e.value).lower()


def test_prepack_refuses_a_deformable_layer():
    t = scene()
    t["materials"]["soft"] = {"model": "neo-hookean", "E": 1000.0, "nu": 0.3, "density": 27.0}
    t["generators"][0].update(model="meshfree", material="soft")
    with pytest.raises(CaseError, match="free rigid bodies"):
        load_case(t)


def test_prepack_refuses_a_layer_that_is_not_between_pusher_and_ceiling():
    t = scene()
    t["bodies"][1]["rectangle"] = [0.0, -5.0, L, -3.0]  # the pusher inside the layer
    with pytest.raises(CaseError, match="must lie below the debris") as e:
        _all_bodies(load_case(t))
    assert e.value.table == "prepack"
    t = scene()
    t["bodies"][0]["polygon"] = [[0.0, -6.0], [20.0, -6.0], [20.0, 2.0], [0.0, 2.0]]  # ceiling in the layer
    with pytest.raises(CaseError, match="not below the lower surface of top"):
        _all_bodies(load_case(t))


def test_prepack_drops_an_attempt_that_leaves_overlaps(monkeypatch):
    import hybrid.generate.prepack as pp

    first = pp.ATTEMPTS[0]
    # too strong a push for too few iterations: the jammed layer overlaps by 0.06 µm
    monkeypatch.setattr(pp, "ATTEMPTS", ((20.0, 5),))
    with pytest.raises(CaseError, match="overlapping by 0.05.* in each of its 1 attempts"):
        _all_bodies(load_case(scene()))
    monkeypatch.setattr(pp, "ATTEMPTS", ((20.0, 5), first))
    bodies, info = _all_bodies(load_case(scene()))
    assert info["attempts"] == 2 and info["max_overlap"] <= 0.1 * 0.0025 * 1.01
    assert overlapping_pairs(polys(bodies, "debris") + polys(bodies, "work"), period=L) == []


def test_prepack_says_when_the_layer_does_not_jam():
    with pytest.raises(CaseError, match="did not jam in 50 steps"):
        _all_bodies(load_case(scene(max_steps=50)))


# the measurements


def square(x, y, s=1.0):
    return np.array([[x, y], [x + s, y], [x + s, y + s], [x, y + s]], float)


def test_touching_pairs_counts_contact_within_touch_and_across_the_seam():
    a, b, far = square(0, 0), square(1.001, 0), square(5, 5)
    assert touching_pairs([a, b, far], touch=0.002).tolist() == [[0, 1]]
    assert touching_pairs([a, b, far], touch=0.0005).tolist() == []
    assert touching_pairs([a, square(0.5, 0.5)], touch=0.0).tolist() == [[0, 1]]  # overlap touches
    seam = [square(0, 0), square(8.9995, 0)]
    assert touching_pairs(seam, touch=0.001, period=10.0).tolist() == [[0, 1]]
    assert touching_pairs(seam, touch=0.001).tolist() == []
    # a corner on an edge, at an angle: the distance is the segments', not their midpoints'
    tilted = np.array([[2.0, 1.0004], [2.5, 1.6], [1.5, 1.6]])
    assert touching_pairs([square(1.9, 0), tilted], touch=0.0005).tolist() == [[0, 1]]
    assert touching_pairs([square(1.9, 0), tilted], touch=0.0003).tolist() == []
    walls = touching_pairs([a, far], [square(0, -1.0005, 10)], touch=0.001)
    assert walls.tolist() == [[0, 0]]


def test_packing_of_a_row_of_squares_between_two_plates():
    row = [square(i, 0) for i in range(4)]
    floor = [np.array([[0, -1], [4, -1], [4, 0], [0, 0]], float)]
    ceiling = [np.array([[0, 1], [4, 1], [4, 2], [0, 2]], float)]
    m = packing(row, floor, ceiling, 4.0, 1e-6, 0.05)
    # every square touches its two neighbours (one across the seam) and both plates
    assert m == pytest.approx({"fraction": 1.0, "height": 1.0, "z_debris": 2.0, "z_total": 4.0,
                               "rattlers": 0.0, "n": 4})
    ceiling2 = [c + [0.0, 1.0] for c in ceiling]
    half = packing(row[::2], floor, ceiling2, 4.0, 1e-6, 0.05)  # two squares, a gap between
    assert half == pytest.approx({"fraction": 0.25, "height": 2.0, "z_debris": 0.0, "z_total": 1.0,
                                  "rattlers": 1.0, "n": 2})
