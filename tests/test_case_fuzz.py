"""Property tests: a mutated case loads (and builds) or raises CaseError, never anything else.

Two fuzzers, the cases they found (``REGRESSIONS``), and the command line:

* ``test_case_fuzz_only_case_or_case_error``: ``load_case`` alone on a case of every table
  (generators and body options included: load_case checks them all);
* ``test_case_fuzz_build_only_scene_or_case_error``: ``load_case`` then ``build_scene`` on a
  small case that builds in a fraction of a second and holds every model (rigid polygon,
  rectangle and disc; meshfree with every option; fem P1, P2, Q1 and a mesh file), both
  generators (a Voronoi matrix and a Fourier debris layer), both contact laws (czm with its
  fatigue keys, mohr-coulomb), every kind of load and the wear probe. Mutations: delete a
  key, replace a value (wrong types, zero, negative, NaN, inf, huge, tiny, strings, lists,
  tables), add a key, duplicate an entry, swap two values, empty a table or list, move a
  table into another array;
* ``test_case_fuzz_regressions_are_case_errors``: the failures the fuzzers and sweeps of
  every key with such values found (tracebacks before), each now a one-line CaseError;
* ``test_case_fuzz_cli_refuses_bad_case``: ``hybrid run BAD.toml -o out.h5`` prints one line
  on stderr, nothing on stdout, exits with 2 and writes nothing.

The values drawn for the build fuzzer avoid the valid-but-expensive middle ground (a node
spacing of 1e-3 µm on a 12 µm body, a body 10^4 µm long, 10^5 relaxation iterations):
positive numbers are 1e-300 and below, 0.2 to 61, or 1e20 and beyond, where the load-time
size guards refuse them.
"""

import copy
import math
import os
import subprocess
import sys
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hybrid
from hybrid.case import Case, load_case
from hybrid.errors import CaseError

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

VALID = tomllib.loads("""
[run]
duration = 2.0
dt = "auto"
output_interval = 0.1
seed = 3
periodic_x = 200.0
gravity = [0.0, -9.81]
checkpoint_interval = 0.5
max_energy_error = 0.05

[materials.cobalt]
model = "neo-hookean"
E = 2110.0
nu = 0.3
density = 8900.0

[materials.rock]
model = "rigid"
density = 3000.0

[[bodies]]
name = "lid"
group = "lid"
model = "rigid"
material = "rock"
polygon = [[0.0, 20.0], [200.0, 20.0], [200.0, 25.0], [0.0, 25.0]]
node_spacing = 0.5
velocity = [1.0, 0.0]

[[bodies]]
name = "grain"
group = "grains"
model = "meshfree"
material = "cobalt"
disc = { center = [100.0, 10.0], radius = 2.5, sides = 16 }
node_spacing = 0.2
options = { support_nodes = 9 }

[[bodies]]
name = "base"
group = "base"
model = "fem"
material = "cobalt"
rectangle = [0.0, -10.0, 200.0, 0.0]
element = "Q1"
node_spacing = 1.0

[[loads]]
body = "base"
edge = "bottom"
fix = ["x", "y"]

[[loads]]
body = "lid"
velocity = [50.0, "free"]

[[loads]]
body = "lid"
force = [0.0, 680.0]

[[loads]]
body = "grain"
edge = "top"
velocity_table = [[0.0, 0.0, "free"], [1.0, 5.0, "free"]]

[[loads]]
body = "grain"
edge = "left"
pressure = 3.4

[[contacts]]
between = ["lid", "grains"]
law = "mohr-coulomb"
k_n = 1e6
mu = 0.3

[[contacts]]
between = ["grains", "grains"]
law = "czm-fatigue"
k0 = 1e6
p_lim = 800.0
delta_res = 0.002
dD_f = 0.05
after_break = { mu = 0.3 }

[[generators]]
kind = "fourier-debris"
group = "grains"
material = "rock"
y = [30.0, 50.0]
x = [0.0, 40.0]

[wear]
group = "grains"
eject_distance = 1.15

[output]
fields = ["displacement", "damage"]
contacts = true
""")

WORDS = ["free", "auto", "half-size", "rigid", "fem", "meshfree", "neo-hookean", "P1", "Q1",
         "x", "y", "top", "left", "lid", "grains", "base", "grain", "cobalt", "rock",
         "czm", "mohr-coulomb", "tension", "", "a/b", " lid"]

scalars = st.one_of(
    st.none(), st.booleans(),
    st.integers(min_value=-10, max_value=10), st.integers(min_value=-(10**400), max_value=10**400),
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, -1.0, 1e308, 0.5, 1.0]),
    st.text(max_size=6), st.sampled_from(WORDS),
)
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.sampled_from(WORDS + ["k_n", "name"]),
                                                 inner, max_size=3)), max_leaves=8)


def _paths(node, prefix=()):
    """Every path (tuple of keys / indices) into the nested case."""
    out = [prefix]
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, prefix + (i,))
    return out


def _get(node, path):
    for p in path:
        node = node[p]
    return node


def _mutate(data, case):
    paths = _paths(case)[1:]
    path = data.draw(st.sampled_from(paths), label="path")
    parent = _get(case, path[:-1])
    last = path[-1]
    action = data.draw(st.sampled_from(["delete", "replace", "add_key", "duplicate"]),
                       label="action")
    if action == "delete":
        del parent[last]
    elif action == "replace":
        parent[last] = data.draw(values, label="value")
    elif action == "add_key":
        target = _get(case, path)
        if isinstance(target, dict):
            key = data.draw(st.sampled_from(["extra", "k_n", "name", "mesh", "edge", "fixed"]))
            target[key] = data.draw(values, label="value")
        else:
            parent[last] = data.draw(values, label="value")
    else:
        if isinstance(parent, list):
            parent.append(copy.deepcopy(parent[last]))
        else:
            parent[last] = copy.deepcopy(parent[last])


def _has_nan(obj):
    if isinstance(obj, float):
        return math.isnan(obj)
    if isinstance(obj, dict):
        return any(_has_nan(v) for v in obj.values())
    if isinstance(obj, (list, tuple)):
        return any(_has_nan(v) for v in obj)
    return False


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), n_mutations=st.integers(min_value=1, max_value=3))
def test_case_fuzz_only_case_or_case_error(data, n_mutations):
    case = copy.deepcopy(VALID)
    for _ in range(n_mutations):
        _mutate(data, case)
    try:
        loaded = load_case(case)
    except CaseError:
        return
    assert isinstance(loaded, Case)
    again = load_case(tomllib.loads(loaded.text))
    if not _has_nan(case):
        assert again == loaded


def test_case_fuzz_valid_case_loads():
    assert isinstance(load_case(copy.deepcopy(VALID)), Case)


# --------------------------------------------------------------------------------------
# load and build: every model, both generators, both laws, every load, the wear probe
# --------------------------------------------------------------------------------------

#: a small periodic cell (period 12 µm): fem base on top, a meshfree Voronoi matrix under
#: it, a rigid Fourier debris layer, a rigid lid at the bottom; the other bodies stand
#: apart above the base (y >= 20)
BUILD_TOML = """
[run]
duration = 0.01
dt = "auto"
dt_safety = 0.5
output_interval = 0.005
seed = 3
periodic_x = 12.0
gravity = [0.0, -9.81]
checkpoint_interval = 0.005
max_energy_error = 0.05

[materials.cobalt]
model = "neo-hookean"
E = 2110.0
nu = 0.3
density = 8900.0

[materials.wc]
model = "linear-elastic"
E = 7000.0
nu = 0.2
density = 15600.0
damping = 0.01

[materials.rock]
model = "rigid"
density = 3000.0
damping = 0.0

[[bodies]]
name = "lid"
group = "lid"
model = "rigid"
material = "rock"
rectangle = [0.0, -13.0, 12.0, -12.0]
node_spacing = 0.5

[[bodies]]
name = "block"
group = "tools"
model = "rigid"
material = "rock"
polygon = [[1.0, 20.0], [3.0, 20.0], [3.0, 22.0], [1.0, 22.0]]
node_spacing = 0.5
velocity = [1.0, 0.0]
angular_velocity = 0.001

[[bodies]]
name = "anvil"
group = "tools"
model = "rigid"
material = "wc"
disc = { center = [5.0, 21.0], radius = 1.0, sides = 8 }
node_spacing = 0.5
fixed = true

[[bodies]]
name = "grain"
group = "tools"
model = "meshfree"
material = "cobalt"
disc = { center = [9.0, 21.0], radius = 1.0, sides = 12 }
node_spacing = 0.4
options = { support_nodes = 8, gauss_points = 3, coarsening = 1.0, integration_correction = true, table_dtype = "float64" }

[[bodies]]
name = "base"
group = "base"
model = "fem"
material = "wc"
rectangle = [0.0, 5.0, 12.0, 7.0]
element = "Q1"
node_spacing = 1.0
options = { grade_edge = "bottom", grade_ratio = 1.2, max_spacing = 2.0, parallel = false }

[[bodies]]
name = "slab"
group = "tools"
model = "fem"
material = "cobalt"
rectangle = [0.5, 25.0, 3.5, 27.0]
element = "P2"
node_spacing = 1.0

[[bodies]]
name = "plate"
group = "tools"
model = "fem"
material = "wc"
rectangle = [4.5, 25.0, 7.5, 27.0]
element = "P1"
node_spacing = 1.0

[[bodies]]
name = "meshed"
group = "tools"
model = "fem"
material = "cobalt"
mesh = "small.msh"
element = "P2"
node_spacing = 1.0

[[loads]]
body = "base"
edge = "top"
fix = ["x", "y"]

[[loads]]
body = "anvil"
fix = ["x", "y"]

[[loads]]
body = "lid"
velocity = [5.0, "free"]

[[loads]]
body = "lid"
force = [0.0, 12.0]

[[loads]]
body = "lid"
damper = [0.0, 12.0]
dead_band = [0.0, 4.0]

[[loads]]
body = "block"
velocity_table = [[0.0, 0.0, "free"], [0.005, 1.0, "free"]]

[[loads]]
body = "block"
force_table = [[0.0, 0.0, 1.0], [0.01, 0.0, 2.0]]

[[loads]]
body = "block"
damper_table = [[0.0, 1.0, 1.0], [0.005, 0.0, 0.0]]
dead_band = [0.5, 0.5]

[[loads]]
body = "grain"
edge = "top"
velocity = [1.0, "free"]

[[loads]]
body = "grain"
edge = "left"
pressure = 3.4

[[loads]]
body = "slab"
edge = "bottom"
velocity_table = [[0.0, 0.0, 0.0], [0.01, 1.0, 0.0]]

[[loads]]
body = "plate"
edge = "right"
pressure = -1.0

[[loads]]
body = "meshed"
edge = "left"
fix = ["x"]

[[contacts]]
between = ["lid", "debris"]
law = "mohr-coulomb"
k_n = 1e5
k_t = 5e4
mu = 0.3
damping = 0.1

[[contacts]]
between = ["grains", "grains"]
law = "czm-fatigue"
k0 = 1e5
p_lim = 800.0
delta_res = 0.02
p_res = 10.0
dD_f = 0.05
p_f = 1.0
fatigue_mode = "tension"
bond_gap = 0.01
after_break = { mu = 0.3, damping = 0.05 }

[[contacts]]
between = ["grains", "base"]
law = "czm"
k0 = 1e5
p_lim = 800.0
delta_res = 0.02

[[contacts]]
between = ["debris", "grains"]
law = "mohr-coulomb"
k_n = 1e5
mu = 0.5

[[contacts]]
between = ["tools", "tools"]
law = "mohr-coulomb"
k_n = 1e5
mu = 0.2

[[generators]]
kind = "voronoi-matrix"
group = "grains"
model = "meshfree"
material = "cobalt"
node_spacing = 0.6
y = [0.0, 5.0]
size = { distribution = "constant", value = 3.0 }
keep_fraction = 0.25
min_angle_deg = 30.0
min_edge = 0.3
size_tolerance = 0.1
max_iterations = 20
depth_margin = 3.0
options = { gauss_points = 3 }

[[generators]]
kind = "fourier-debris"
group = "debris"
model = "rigid"
material = "rock"
node_spacing = 0.5
x = [0.0, 12.0]
y = [-10.0, -4.0]
size = { distribution = "lognormal", median = 2.5, cv = 0.2 }
solid_fraction = 0.4
D2 = 0.15
D3 = 0.08
D8 = 0.04
a = -2.0
b = -2.0
n_max = 12
vertices = "auto"
orientation = "random"
fit_margin = 0.02
size_tolerance = 0.1
max_iterations = 20

[wear]
group = "grains"
eject_distance = 1.15
debris = "debris"

[output]
fields = ["displacement", "velocity", "damage", "stress", "max_shear"]
contacts = true
"""

#: the other size distributions, swapped in by the fuzzer
SIZES = [
    {"distribution": "constant", "value": 2.5},
    {"distribution": "lognormal", "mean": 2.5, "sigma": 0.2},
    {"distribution": "bimodal", "modes": [2.0, 3.0], "sigma": [0.1, 0.2], "weights": [1.0, 2.0]},
    {"distribution": "bimodal", "modes": [2.0, 3.0], "sigma": 0.1, "median": 2.5},
    {"distribution": "table", "sizes": [2.0, 2.5, 3.0], "passing": [0.0, 0.5, 1.0]},
]

#: every key of every table (added by the fuzzer where it does not belong)
KEYS = sorted({
    "duration", "dt", "dt_safety", "output_interval", "seed", "periodic_x", "gravity",
    "checkpoint_interval", "max_energy_error", "model", "E", "nu", "density", "damping",
    "name", "group", "material", "polygon", "rectangle", "disc", "mesh", "element",
    "node_spacing", "velocity", "angular_velocity", "fixed", "options", "center", "radius",
    "sides", "body", "edge", "fix", "velocity_table", "pressure", "force", "force_table",
    "damper", "damper_table", "dead_band", "between", "law", "k_n", "k_t", "mu", "k0", "p_lim",
    "delta_res", "p_res", "dD_f", "p_f", "fatigue_mode", "bond_gap", "after_break", "kind",
    "x", "y", "size", "keep_fraction", "min_angle_deg", "min_edge", "size_tolerance",
    "max_iterations", "depth_margin", "solid_fraction", "D2", "D3", "D8", "a", "b", "n_max",
    "vertices", "orientation", "fit_margin", "distribution", "mean", "median", "cv", "sigma",
    "modes", "weights", "sizes", "passing", "value", "eject_distance", "debris", "fields",
    "contacts", "support_nodes", "gauss_points", "coarsening", "integration_correction",
    "table_dtype", "grade_edge", "grade_ratio", "max_spacing", "parallel", "extra",
})

BUILD_WORDS = WORDS + [
    "P2", "linear-elastic", "wc", "tools", "debris", "bottom", "right", "czm-fatigue",
    "magnitude", "voronoi-matrix", "fourier-debris", "random", "lognormal", "bimodal",
    "table", "constant", "float32", "float64", "stress", "damage", "velocity", "max_shear",
    "small.msh", "garbage.msh", "meshes/base_demo.msh", "no/such/file.msh", "block", "meshed",
    "anvil", "slab",
]

#: keys whose valid values cost time in proportion: the fuzzer gives them no huge numbers
#: (the generators' `max_iterations`: every value up to its bound, 10^5, is valid, and 10^5
#: seed moves take minutes)
COSTLY = {"max_iterations"}

_numbers = st.one_of(
    st.sampled_from([0, 0.0, -0.0, -1, -1.0, 1, 2, 3, 8, 12, 0.5, 0.25, 0.85, 1.5, 5.0, 60, 61,
                     1e20, 1e300, 1e308, -1e308, 1e-300, 5e-324, math.nan, math.inf, -math.inf,
                     2**63 - 1, 2**63, 10**400, -(10**400)]),
    st.floats(min_value=0.2, max_value=5.0), st.floats(min_value=-5.0, max_value=0.0),
    st.integers(min_value=-3, max_value=12),
)
_small_numbers = st.one_of(
    st.sampled_from([0, 0.0, -1, 1, 2, 3, 0.5, 1e-300, math.nan, math.inf, -math.inf, 1.5]),
    st.floats(min_value=-5.0, max_value=5.0), st.integers(min_value=-3, max_value=40))
_leaf = st.one_of(st.none(), st.booleans(), _numbers, st.sampled_from(BUILD_WORDS),
                  st.text(max_size=4))
build_values = st.one_of(
    _leaf, st.sampled_from(SIZES),
    st.recursive(_leaf, lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.dictionaries(st.sampled_from(KEYS), inner, max_size=3)), max_leaves=6))
small_values = st.one_of(st.none(), st.booleans(), _small_numbers, st.sampled_from(BUILD_WORDS))

ARRAYS = ("bodies", "loads", "contacts", "generators")


def _mutate_build(data, case):
    """One random mutation of ``case`` in place."""
    def draw(strategy, label):  # a copy: a sampled table must not be changed in SIZES
        return copy.deepcopy(data.draw(strategy, label=label))

    paths = _paths(case)[1:]
    path = data.draw(st.sampled_from(paths), label="path")
    parent = _get(case, path[:-1])
    last = path[-1]
    action = data.draw(st.sampled_from(["delete", "replace", "replace", "add_key", "duplicate",
                                        "swap", "empty", "move"]), label="action")
    vals = small_values if last in COSTLY else build_values
    if action == "delete":
        del parent[last]
    elif action == "replace":
        parent[last] = draw(vals, "value")
    elif action == "add_key":
        target = _get(case, path)
        if isinstance(target, dict):
            key = data.draw(st.sampled_from(KEYS), label="key")
            target[key] = draw(small_values if key in COSTLY else build_values, "value")
        else:
            parent[last] = draw(vals, "value")
    elif action == "duplicate":
        if isinstance(parent, list):
            parent.append(copy.deepcopy(parent[last]))
        else:
            parent[last] = copy.deepcopy(parent[last])
    elif action == "swap":  # two tables, lists or strings trade places (numbers do not:
        # a density of 15600 as a period of 15600 µm is valid and slow to build)
        other = data.draw(st.sampled_from(paths), label="other")
        if other[:len(path)] == path or path[:len(other)] == other:
            return
        o_parent = _get(case, other[:-1])
        a, b = parent[last], o_parent[other[-1]]
        if not all(isinstance(v, (dict, list, str)) for v in (a, b)):
            return
        parent[last], o_parent[other[-1]] = b, a
    elif action == "empty":
        target = parent[last]
        parent[last] = type(target)() if isinstance(target, (list, dict, str)) else []
    else:  # move an entry of one array of tables into another (or the run table)
        src = data.draw(st.sampled_from([a for a in ARRAYS if case.get(a)] or ["run"]),
                        label="from")
        dst = data.draw(st.sampled_from(ARRAYS + ("run", "wear", "output")), label="to")
        if not isinstance(case.get(src), list) or not case[src]:
            return
        item = case[src].pop(data.draw(st.integers(0, len(case[src]) - 1), label="index"))
        if isinstance(case.get(dst), list):
            case[dst].append(item)
        else:
            case[dst] = item


@pytest.fixture(scope="module")
def build_case(tmp_path_factory):
    """The buildable case as a dict, and the folder of its mesh files (its ``base_dir``):
    ``small.msh`` (the mesh body), ``meshes/base_demo.msh`` (a valid mesh wider than the
    period) and ``garbage.msh`` (not a mesh)."""
    import shutil

    import meshio

    from hybrid.fem.meshing import rectangle_mesh

    folder = tmp_path_factory.mktemp("fuzz")
    pts, cells = rectangle_mesh((8.5, 25.0, 11.5, 27.0), 1.0, "triangle")
    meshio.write(str(folder / "small.msh"), meshio.Mesh(np.column_stack([pts, np.zeros(len(pts))]),
                                                        [("triangle", cells)]),
                 file_format="gmsh22", binary=True)
    (folder / "meshes").mkdir()
    shutil.copy(os.path.join(ROOT, "meshes", "base_demo.msh"), folder / "meshes")
    (folder / "garbage.msh").write_text("not a mesh\n")
    return tomllib.loads(BUILD_TOML), str(folder)


def _load_and_build(case, base_dir):
    """Load and build; the scene, or None when refused with a CaseError."""
    try:
        return hybrid.build_scene(load_case(case, base_dir=base_dir))
    except CaseError as err:
        assert "\n" not in str(err), str(err)
        return None


def test_case_fuzz_build_case_builds(build_case):
    case, folder = build_case
    scene = _load_and_build(copy.deepcopy(case), folder)
    assert scene is not None
    kinds = {c.kind for c in scene.model.components}
    assert {"rigid", "fem", "meshfree"} <= kinds
    names = scene.model.body_names
    assert any(n.startswith("grains_") for n in names)
    assert any(n.startswith("debris_") for n in names)
    loads = load_case(copy.deepcopy(case), base_dir=folder).loads
    assert {ld["kind"] for ld in loads} == {"fix", "velocity", "velocity_table", "force",
                                           "force_table", "pressure", "damper", "damper_table"}


@settings(max_examples=600, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=st.data(), n_mutations=st.integers(min_value=1, max_value=3))
def test_case_fuzz_build_only_scene_or_case_error(build_case, data, n_mutations):
    case, folder = build_case
    case = copy.deepcopy(case)
    for _ in range(n_mutations):
        _mutate_build(data, case)
    _load_and_build(case, folder)


# --------------------------------------------------------------------------------------
# what the fuzzers found: each a one-line CaseError now (before: the exception named)
# --------------------------------------------------------------------------------------

DELETE = object()

#: (edits of the build case as (path, value), words of the error's line); the bug it was
#: before in the comment
REGRESSIONS = [
    # fem options of the wrong type: TypeError in float(), OverflowError, a float taken for
    # a flag (silently)
    ([(("bodies", 4, "options", "max_spacing"), [])], ["[bodies[4].options]", "max_spacing"]),
    ([(("bodies", 4, "options", "grade_ratio"), {"a": 1})], ["[bodies[4].options]", "grade_ratio"]),
    ([(("bodies", 4, "options", "grade_ratio"), 10**400)], ["[bodies[4].options]", "grade_ratio"]),
    ([(("bodies", 4, "options", "parallel"), -2.2e-16)], ["[bodies[4].options]", "parallel"]),
    # a file no meshio reader takes: SystemExit(1) from meshio, its messages on stdout/stderr
    ([(("bodies", 7, "mesh"), "garbage.msh")], ["[bodies[7]]", "mesh", "cannot be read"]),
    # nodes beyond any memory: ValueError (numpy sizes) in the fem mesher and rigid sampler,
    # OverflowError in the meshfree geometry
    ([(("bodies", 4, "node_spacing"), 1e-300)], ["[bodies[4]]", "node_spacing", "nodes"]),
    ([(("bodies", 1, "node_spacing"), 1e-300)], ["[bodies[1]]", "node_spacing", "nodes"]),
    ([(("bodies", 4, "rectangle", 2), 1e308)], ["[bodies[4]]", "rectangle", "too large"]),
    ([(("bodies", 3, "disc", "radius"), 1e308)], ["[bodies[3].disc]", "radius"]),
    # coordinates beyond float resolution: ValueError in the contact grid, QhullError
    ([(("bodies", 2, "disc", "center", 0), 1e308)], ["[bodies[2].disc]", "center", "too large"]),
    ([(("bodies", 3, "disc", "center", 1), 1e308)], ["[bodies[3].disc]", "center", "too large"]),
    # edges whose squared length underflows: ZeroDivisionError, ValueError in the detection
    ([(("bodies", 4, "rectangle", 2), 1e-300)], ["[bodies[4]]", "rectangle", "edge"]),
    ([(("bodies", 2, "disc", "radius"), 1e-300)], ["[bodies[2].disc]", "radius", "edge"]),
    # a node spacing beyond any size: NaN rows in the fem mesher (ValueError)
    ([(("bodies", 5, "node_spacing"), 1e308)], ["[bodies[5]]", "node_spacing"]),
    # a body spanning the period with one node along it: zero-length segments,
    # ZeroDivisionError in the contact detection
    ([(("bodies", 4, "node_spacing"), 13.0), (("bodies", 4, "options"), DELETE)],
     ["[bodies[4]]", "node_spacing", "period"]),
    # moduli, densities and stiffnesses that overflow: ArpackError, ZeroDivisionError
    ([(("materials", "cobalt", "E"), 1e308)], ["[materials.cobalt]", "E"]),
    ([(("materials", "cobalt", "E"), 5e-324)], ["[materials.cobalt]", "E"]),
    ([(("materials", "cobalt", "density"), 1e-300)], ["[materials.cobalt]", "density"]),
    ([(("contacts", 1, "k0"), 1e200)], ["[contacts[1]]", "k0"]),
    # generators: numbers too large for a float (OverflowError in math.isfinite)
    ([(("generators", 0, "min_edge"), 10**400)], ["[generators[0]]", "min_edge"]),
    ([(("generators", 1, "x"), [0, 10**400])], ["[generators[1]]", "x"]),
    ([(("generators", 1, "size", "cv"), 10**400)], ["[generators[1].size]", "cv"]),
    ([(("generators", 1, "size", "cv"), 1e308)], ["[generators[1].size]", "grain area"]),
    # a required interval given as None (dict input): TypeError
    ([(("generators", 0, "y"), None)], ["[generators[0]]", "y"]),
    # grains beyond count, or of sizes whose squares overflow or vanish: OverflowError,
    # ZeroDivisionError, NaN seeds (ValueError), QhullError
    ([(("run", "periodic_x"), 1e308)], ["[generators (grains)]", "grains"]),
    ([(("run", "periodic_x"), 1e-300)], ["[generators (grains)]", "x", "wide"]),
    ([(("generators", 0, "y"), [0.0, 1e308])], ["[generators[0]]", "y", "too large"]),
    ([(("generators", 1, "y"), [-1e308, -4.0])], ["[generators[1]]", "y", "too large"]),
    ([(("generators", 1, "y"), [-4.000001, -4.0])], ["[generators[1]]", "y", "thick"]),
    ([(("run", "periodic_x"), DELETE), (("generators", 0, "x"), [0.0, 12.0]),
      (("generators", 1, "x"), [0.0, 1e-6])], ["[generators[1]]", "x", "wide"]),
    ([(("generators", 0, "size", "value"), 1e-300), (("generators", 0, "min_edge"), DELETE)],
     ["[generators[0].size]", "grain area"]),
    ([(("generators", 1, "size", "median"), 1e-300)], ["[generators[1].size]", "grain area"]),
    ([(("generators", 1, "size", "median"), 1e308)], ["[generators[1].size]", "grain area"]),
    ([(("generators", 1, "size", "median"), 0.01)], ["[generators[1]]", "size", "grains"]),
    ([(("generators", 1, "node_spacing"), 1e-300)], ["[generators[1]]", "node_spacing"]),
    # contour points or seed moves beyond any use: a huge allocation, a hang
    ([(("generators", 1, "vertices"), 2**63)], ["[generators[1]]", "vertices"]),
    ([(("generators", 0, "max_iterations"), 1e20)], ["[generators[0]]", "max_iterations"]),
    # a generator's material unknown (KeyError in the rigid component), or rigid for a
    # meshfree matrix (refused when built, naming a generated body: bodies[8])
    ([(("generators", 1, "material"), "x")], ["[generators[1]]", "material"]),
    ([(("generators", 0, "material"), "rock")], ["[generators[0]]", "material"]),
]


def _edit(case, edits):
    for path, value in edits:
        parent = _get(case, path[:-1])
        if value is DELETE:
            del parent[path[-1]]
        else:
            parent[path[-1]] = value
    return case


@pytest.mark.parametrize("edits, words", REGRESSIONS,
                         ids=[" ".join(f"{'.'.join(map(str, p))}={v!r:.12}" for p, v in e)
                              for e, _ in REGRESSIONS])
def test_case_fuzz_regressions_are_case_errors(build_case, edits, words):
    case, folder = build_case
    case = _edit(copy.deepcopy(case), edits)
    with pytest.raises(CaseError) as info:
        hybrid.build_scene(load_case(case, base_dir=folder))
    line = str(info.value)
    assert "\n" not in line and all(w in line for w in words), line


def test_case_fuzz_regression_orientation_huge_builds(build_case):
    # a fixed orientation of 1e308 rad lost the contour's angles (math domain error): now
    # taken modulo 2 pi
    case, folder = build_case
    case = _edit(copy.deepcopy(case), [(("generators", 1, "orientation"), 1e308)])
    assert _load_and_build(case, folder) is not None


# --------------------------------------------------------------------------------------
# the command line: one line on stderr, exit status 2, no result file
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("edits, words", [
    # refused by load_case
    ([(("bodies", 4, "node_spacing"), -1.0)], ["[bodies[4]]", "node_spacing"]),
    # refused when the scene is built: a file that is not a mesh (meshio exited, printing)
    ([(("bodies", 7, "mesh"), "garbage.msh")], ["[bodies[7]]", "mesh"]),
    # refused when the scene is built, after a valid mesh was read (meshio printed a blank
    # line on stdout and warnings on stderr): the debris overlap the lid moved into them
    ([(("bodies", 0, "rectangle"), [0.0, -9.0, 12.0, -5.0])], ["overlap"]),
], ids=["load", "garbage-mesh", "overlap"])
def test_case_fuzz_cli_refuses_bad_case(build_case, tmp_path, edits, words):
    from hybrid.case.text import dumps

    case, folder = build_case
    case = _edit(copy.deepcopy(case), edits)
    for body in case["bodies"]:  # the case file is elsewhere: its meshes by absolute path
        if "mesh" in body:
            body["mesh"] = os.path.join(folder, body["mesh"])
    bad = tmp_path / "BAD.toml"
    bad.write_text(dumps(case))
    r = subprocess.run([sys.executable, "-m", "hybrid.cli", "run", str(bad), "-o", "out.h5"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("hybrid: ") and "BAD.toml" in lines[0], r.stderr
    assert all(w in lines[0] for w in words), lines[0]
    assert r.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["BAD.toml"]
