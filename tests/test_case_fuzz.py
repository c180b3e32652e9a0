"""Property test: a mutated case either loads or raises CaseError, never anything else."""

import copy
import math
import sys
import tomllib
from unittest import mock

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hybrid.case import Case, load_case
from hybrid.errors import CaseError

VALID = tomllib.loads("""
[run]
duration = 2.0
dt = "auto"
output_interval = 0.1
seed = 3
periodic_x = 200.0
gravity = [0.0, -9.81]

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
options = { support = 2.5 }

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
count = 4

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
    # generator tables pass through unvalidated (hybrid.generate tests its own validator)
    with mock.patch.dict(sys.modules, {"hybrid.generate": None}):
        try:
            loaded = load_case(case)
        except CaseError:
            return
        assert isinstance(loaded, Case)
        again = load_case(tomllib.loads(loaded.text))
    if not _has_nan(case):
        assert again == loaded


def test_case_fuzz_valid_case_loads():
    with mock.patch.dict(sys.modules, {"hybrid.generate": None}):
        assert isinstance(load_case(copy.deepcopy(VALID)), Case)
