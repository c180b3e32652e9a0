"""The ploughing scene of ``hybrid study substrates``: its matrix and its base models.

The scene (``cases/plough.toml``) is a rigid angular grain pressed into a flat-bottomed
layer of Voronoi grains (meshfree, bonded by the fatigue CZM) and slid along it, periodic
in x, under a base of one of six models (:data:`MODELS`).  The matrix layer has flat faces
on both sides (:func:`voronoi_slab`): the ploughed face, so that the grain is in contact
all along its path and the stress under it is not a chain of impacts on protruding cells,
and the face at the base, so that every base model meets the same layer along one
straight line.  The case file holds the layer's polygons; :func:`write_plough_case`
regenerates them.  docs/studies/substrates.md says why each choice was made.
"""

import math
import os

__all__ = ["MODELS", "CHECKS", "MODEL_LABELS", "REFERENCE", "voronoi_slab", "plough_case",
           "write_plough_case", "CASE_PATH", "period_and_layers"]

#: the base models, in the order of the tables and figures
MODELS = ("rigid", "fem-P1", "fem-P2", "fem-Q1", "meshfree", "thick-matrix", "fem-P2-fine",
          "fem-Q1-fine", "fem-P2-h4", "fem-P1-s0.5")
#: the checks, not base models of their own: (check, the run it is compared with, what it
#: measures): the reference's discretisation error, and the noise floor of the chaotic
#: dynamics (a smaller step, which changes nothing physical)
CHECKS = (("fem-P2-h4", "fem-P2-fine", "refinement of the reference (P2 h/4 vs h/2)"),
          ("fem-Q1-fine", "fem-P2-fine", "another element at h/2 (Q1 vs P2)"),
          ("fem-P1-s0.5", "fem-P1", "noise floor (P1, dt_safety 0.5 vs 0.6)"))
MODEL_LABELS = {
    "rigid": "rigid base", "fem-P1": "FEM P1", "fem-P2": "FEM P2", "fem-Q1": "FEM Q1",
    "meshfree": "meshfree continuum", "thick-matrix": "no base, thick matrix",
    "fem-P2-fine": "FEM P2, h/2 (reference)", "fem-Q1-fine": "FEM Q1, h/2 (check)",
    "fem-P2-h4": "FEM P2, h/4 (check)", "fem-P1-s0.5": "FEM P1, dt_safety 0.5 (check)",
}
#: the finest model: the reference every other one is compared with
REFERENCE = "fem-P2-fine"
#: the repository's case file of the scene
CASE_PATH = os.path.join(os.path.dirname(__file__), "..", "..", "cases", "plough.toml")

#: the slab's generation parameters (µm): period, layer, grain sizes, seeds
SLAB = {"length": 6.0, "layer": (0.0, 2.0), "deep": (2.0, 4.0), "mean": 1.2, "cv": 0.2,
        "seed": 11, "deep_seed": 12}


def period_and_layers():
    """(period, (y0, y1) of the ploughed layer, (y1, y2) of the base), µm."""
    return SLAB["length"], SLAB["layer"], SLAB["deep"]


def voronoi_slab(length, y0, y1, mean, cv, seed):
    """Voronoi grains filling ``[0, length] x [y0, y1]``, periodic in x, flat at both walls.

    The same machinery as the ``voronoi-matrix`` generator (seeds relaxed to a lognormal
    histogram of areas, tiny edges and acute corners cleaned on the shared vertex graph),
    but with a straight wall at ``y0`` too, where the generator keeps whole cells.

    Parameters
    ----------
    length : float, µm
        Period.
    y0, y1 : float, µm
        Walls.
    mean, cv : float
        Mean equivalent diameter (µm) and its coefficient of variation.
    seed : int

    Returns
    -------
    list of (k, 2) float arrays, µm, counter-clockwise
    """
    import numpy as np

    from hybrid.generate import sizes
    from hybrid.generate.clean import clean_cells
    from hybrid.generate.tessellation import Box, relax_to_areas, tessellate

    rng = np.random.default_rng(seed)
    from hybrid.case.check import Where

    spec = sizes.normalize_size({"distribution": "lognormal", "mean": float(mean), "cv": float(cv)},
                                Where("<slab>", "size"), cv)
    box = Box(0.0, length, y0, y1, True)
    n = max(4, int(round(box.area / (0.25 * math.pi * sizes.mean_size(spec, 2)))))
    d = sizes.stratified_sizes(spec, n, rng)
    target = 0.25 * math.pi * d * d
    target *= box.area / target.sum()
    seeds = np.column_stack([rng.uniform(0.0, length, n), rng.uniform(y0, y1, n)])
    band = min(length, 3.0 * float(sizes.quantile(spec, 0.99)))
    seeds, _ = relax_to_areas(seeds, target, box, band)
    vertices, cells = tessellate(seeds, box, band)
    tol = 1e-9 * max(length, y1 - y0)
    pinned = ((np.abs(vertices[:, 1] - y0) < tol) | (np.abs(vertices[:, 1] - y1) < tol)).astype(int)
    polys, _ = clean_cells(vertices, dict(enumerate(cells)), length, 0.1 * mean,
                           math.radians(30.0), pinned)
    return [polys[i] for i in sorted(polys)]


_HEAD = """\
# The ploughing scene of `hybrid study substrates` (docs/studies/substrates.md): a rigid
# angular grain (a pentagon with a 100-degree tip) pressed into a layer of Voronoi grains
# of cobalt (meshfree, bonded to each other and to the base by the fatigue CZM) and slid
# along it, periodic in x: one pass is one period (6 um) of sliding. 2D plane strain.
#
#   y in [2, 4]     the base: FEM P1 here, top edge fixed (the study swaps its model)
#   y in [0, 2]     the degradable layer, flat at both faces (10 grains, mean 1.2 um)
#   y < 0           the indenter, rigid, under a normal load of 10 N/m, its rotation held
#
# Stages: 0 - 0.05 us the indenter approaches (5 % of the load, its normal speed limited to
# 3 m/s by a damper with a dead band) and the load is ramped to 10 N/m; 0.05 - 0.07 us the
# sliding velocity is ramped to 50 m/s; then three passes (0.36 us).
# The grain polygons below are written by hybrid/study/_substrates_scene.py
# (write_plough_case; voronoi_slab with seed {seed}); edit that, not this list.
[run]
duration = {duration}
dt = "auto"
dt_safety = 0.6
output_interval = 0.004
seed = {seed}
periodic_x = {length}

[materials.cobalt]
model = "linear-elastic"
E = 2110.0
nu = 0.3
density = 8900.0

[materials.cobalt_grain]
model = "neo-hookean"
E = 2110.0
nu = 0.3
density = 8900.0

[materials.cobalt_rigid]
model = "rigid"
density = 8900.0

[materials.rock]
model = "rigid"
density = 2700.0

[[bodies]]
name = "base"
group = "base"
model = "fem"
material = "cobalt"
rectangle = [0.0, {y1}, {length}, {y2}]
node_spacing = 0.2
element = "P1"

[[loads]]
body = "base"
edge = "top"
fix = ["x", "y"]

[[bodies]]
name = "indenter"
group = "indenter"
model = "rigid"
material = "rock"
polygon = [[2.0, -1.57], [4.0, -1.57], [3.9, -0.77], [3.0, -0.02], [2.1, -0.77]]
node_spacing = 0.1

[[loads]]
body = "indenter"
force_table = [[0.0, 0.0, 0.5], [0.02, 0.0, 0.5], [0.05, 0.0, 10.0]]

[[loads]]
body = "indenter"
damper = [0.0, 10.0]        # N/m per m/s: F / c = 1 m/s beyond the band
dead_band = [0.0, 2.0]

[[loads]]
body = "indenter"
velocity_table = [[0.0, 0.0, "free"], [0.05, 0.0, "free"], [0.07, 50.0, "free"]]

[[contacts]]
between = ["grains", "grains"]
law = "czm-fatigue"
k0 = 1e6
p_lim = 100.0
delta_res = 0.002
dD_f = 0.001
p_f = 10.0                  # the ripple of the stiff bonds (a few MPa) is not counted
fatigue_mode = "tension"
after_break = {{ mu = 0.3, damping = 0.3 }}

[[contacts]]
between = ["grains", "base"]
law = "czm-fatigue"
k0 = 1e6
p_lim = 100.0
delta_res = 0.002
dD_f = 0.001
p_f = 10.0                  # the ripple of the stiff bonds (a few MPa) is not counted
fatigue_mode = "tension"
after_break = {{ mu = 0.3, damping = 0.3 }}

[[contacts]]
between = ["indenter", "grains"]
law = "mohr-coulomb"
k_n = 1e6
mu = 0.3
damping = 0.3

[[contacts]]
between = ["indenter", "base"]
law = "mohr-coulomb"
k_n = 1e6
mu = 0.3
damping = 0.3

[wear]
group = "grains"

[output]
fields = ["displacement", "stress", "damage"]
"""

_GRAIN = """
[[bodies]]
name = "{name}"
group = "grains"
model = "meshfree"
material = "cobalt_grain"
node_spacing = 0.2
options = {{ gauss_points = 3 }}
polygon = [{vertices}]
"""


def _grain_text(name, p):
    v = ", ".join(f"[{x:.6f}, {y:.6f}]" for x, y in p)
    return _GRAIN.format(name=name, vertices=v)


def write_plough_case(path=CASE_PATH):
    """Write ``cases/plough.toml``: the scene with its layer's grain polygons.

    Parameters
    ----------
    path : str
        Where to write it.
    """
    L, (y0, y1), (_, y2) = period_and_layers()
    text = _HEAD.format(duration=0.07 + 3 * L / 50.0, seed=SLAB["seed"], length=L, y1=y1, y2=y2)
    polys = voronoi_slab(L, y0, y1, SLAB["mean"], SLAB["cv"], SLAB["seed"])
    text += "".join(_grain_text(f"grain_{i:02d}", p) for i, p in enumerate(polys))
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


if __name__ == "__main__":
    write_plough_case()


def _base_case_tables():
    import tomllib

    with open(CASE_PATH, "rb") as f:
        return tomllib.load(f)


def plough_case(model, passes=3):
    """The ploughing scene's case tables with its base modelled as ``model``.

    Parameters
    ----------
    model : str
        One of :data:`MODELS`: ``"rigid"`` (a fixed rigid rectangle), ``"fem-P1"``,
        ``"fem-P2"``, ``"fem-Q1"`` (the FEM base of the case file, top edge fixed, element
        swapped), ``"fem-P2-fine"`` (P2 at half the node spacing: the reference), the
        checks of the reference ``"fem-Q1-fine"`` (Q1 at half the spacing) and
        ``"fem-P2-h4"`` (P2 at a quarter of it), ``"fem-P1-s0.5"`` (P1 at dt_safety 0.5
        instead of 0.6: the noise floor of the chaotic dynamics), ``"meshfree"`` (one
        meshfree body spanning the period, top edge fixed), ``"thick-matrix"`` (no base:
        a second layer of bonded Voronoi grains fills the base's place, bonded to a fixed
        rigid lid at the base's fixed edge).
    passes : int
        Passes of the indenter over the period (the run's duration).

    Returns
    -------
    dict
        Case tables for :func:`hybrid.load_case` (relative paths: none).
    """
    import copy

    if model not in MODELS:
        raise ValueError(f"unknown base model {model!r}; one of {', '.join(MODELS)}")
    if int(passes) != passes or passes < 1:
        raise ValueError(f"passes must be a positive integer, got {passes!r}")
    t = copy.deepcopy(_base_case_tables())
    L, _, (y1, y2) = period_and_layers()
    t["run"]["duration"] = round(0.07 + passes * L / 50.0, 9)
    k = next(i for i, b in enumerate(t["bodies"]) if b["name"] == "base")
    base = t["bodies"][k]
    if model.startswith("fem-"):
        base["element"] = model.split("-")[1]
        if model.endswith("-s0.5"):
            t["run"]["dt_safety"] = 0.5
        if model.endswith("-fine"):
            base["node_spacing"] = 0.5 * base["node_spacing"]
        elif model.endswith("-h4"):
            base["node_spacing"] = 0.25 * base["node_spacing"]
        return t
    t["loads"] = [ld for ld in t["loads"] if ld["body"] != "base"]
    rigid = {"name": "base", "group": "base", "model": "rigid", "material": "cobalt_rigid",
             "node_spacing": base["node_spacing"], "fixed": True}
    if model == "meshfree":
        base.pop("element")
        base["model"] = "meshfree"
        t["loads"].append({"body": "base", "edge": "top", "fix": ["x", "y"]})
    elif model == "rigid":
        t["bodies"][k] = {**rigid, "rectangle": [0.0, y1, L, y2]}
    else:  # thick-matrix
        t["bodies"][k] = {**rigid, "rectangle": [0.0, y2, L, y2 + 0.5]}
        h = next(b for b in t["bodies"] if b["group"] == "grains")
        for i, p in enumerate(voronoi_slab(L, y1, y2, SLAB["mean"], SLAB["cv"], SLAB["deep_seed"])):
            t["bodies"].append({**copy.deepcopy(h), "name": f"deep_{i:02d}", "group": "deep",
                                "polygon": [[float(a), float(b)] for a, b in p]})
        bond = next(c for c in t["contacts"] if c["between"] == ["grains", "grains"])
        for pair in (["grains", "deep"], ["deep", "deep"], ["deep", "base"]):
            t["contacts"].append({**copy.deepcopy(bond), "between": pair})
        mc = next(c for c in t["contacts"] if c["between"] == ["indenter", "grains"])
        t["contacts"].append({**copy.deepcopy(mc), "between": ["indenter", "deep"]})
    return t
