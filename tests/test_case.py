"""Tests of hybrid.case: validation, normalisation, errors, dict input, text round trip."""

import copy
import math
import sys
import tomllib
import types

import pytest

from hybrid.case import Case, load_case
from hybrid.case.check import Where
from hybrid.errors import CaseError

MINIMAL_TOML = """
[run]
duration = 2.0

[materials.rock]
model = "rigid"
density = 3000.0

[[bodies]]
name = "block"
group = "debris"
model = "rigid"
material = "rock"
rectangle = [0, 0, 10, 5]
node_spacing = 0.5
"""

MINIMAL_DICT = {
    "run": {"duration": 2},
    "materials": {"rock": {"model": "rigid", "density": 3000}},
    "bodies": [{"name": "block", "group": "debris", "model": "rigid", "material": "rock",
                "rectangle": (0.0, 0.0, 10.0, 5.0), "node_spacing": 0.5}],
}


def full_case():
    """A valid case using every table and every kind of load, contact law and shape."""
    return {
        "run": {"duration": 2.0, "dt": 1e-4, "dt_safety": 0.8, "output_interval": 0.05,
                "seed": 7, "periodic_x": 200.0, "gravity": [0.0, -9.81]},
        "materials": {
            "cobalt": {"model": "neo-hookean", "E": 2110.0, "nu": 0.3, "density": 8900.0,
                       "damping": 0.01},
            "wc": {"model": "linear-elastic", "E": 700000, "nu": 0.2, "density": 15600},
            "rock": {"model": "rigid", "density": 3000.0},
        },
        "bodies": [
            {"name": "lid", "group": "lid", "model": "rigid", "material": "rock",
             # clockwise on purpose: reoriented on load
             "polygon": [[0, 20], [0, 25], [200, 25], [200, 20]], "node_spacing": 0.5,
             "velocity": [1.0, 0.0], "angular_velocity": 0.01},
            {"name": "grain", "group": "grains", "model": "meshfree", "material": "cobalt",
             "disc": {"center": [100, 10], "radius": 2.5}, "node_spacing": 0.2,
             "options": {"support_nodes": 9, "coarsening": 2}},
            {"name": "base", "group": "base", "model": "fem", "material": "wc",
             "rectangle": [0, -10, 200, 0], "element": "Q1", "node_spacing": 1.0},
            {"name": "anvil", "group": "base", "model": "rigid", "material": "cobalt",
             "disc": {"center": [50, -30], "radius": 5, "sides": 12}, "node_spacing": 1.0,
             "fixed": True},
        ],
        "loads": [
            {"body": "base", "edge": "bottom", "fix": ["y", "x"]},
            {"body": "lid", "velocity": [50.0, "free"]},
            {"body": "lid", "force": [0.0, 680.0]},
            {"body": "grain", "edge": "top", "pressure": 3.4},
            {"body": "grain", "edge": "left",
             "velocity_table": [[0, 0, "free"], [0.5, 0, "free"], [1.0, 50, "free"]]},
            {"body": "anvil", "fix": ["x"]},
            {"body": "lid", "force_table": [[0, 0, "free"], [1, 0, "free"]]},
        ],
        "contacts": [
            {"between": ["lid", "grains"], "law": "mohr-coulomb", "k_n": 1e6, "mu": 0.3},
            {"between": ["grains", "grains"], "law": "czm-fatigue", "k0": 1e6, "p_lim": 800.0,
             "delta_res": 0.002, "dD_f": 0.05, "fatigue_mode": "tension",
             "after_break": {"mu": 0.4}},
            {"between": ["base", "grains"], "law": "czm", "k0": 1e6, "p_lim": 800,
             "delta_res": 0.002, "p_res": 10, "bond_gap": 0.02},
        ],
        "generators": [{"kind": "voronoi-matrix", "group": "grains", "material": "cobalt",
                        "y": [0.0, 8.0]}],
        "wear": {"group": "grains", "eject_distance": "half-size"},
        "output": {"fields": ["displacement", "velocity", "von_mises", "shear_stress",
                              "damage"], "contacts": True},
    }


# ---------------------------------------------------------------------------- valid cases


def test_case_minimal_defaults(tmp_path):
    path = tmp_path / "min.toml"
    path.write_text(MINIMAL_TOML)
    case = load_case(path)
    assert isinstance(case, Case)
    assert case.path == str(path) and case.base_dir == str(tmp_path)
    assert case.text == MINIMAL_TOML
    assert case.run == {"duration": 2.0, "dt": "auto", "dt_safety": 0.5,
                        "output_interval": 0.02, "seed": 0, "periodic_x": None,
                        "gravity": (0.0, 0.0), "checkpoint_interval": None,
                        "max_energy_error": 0.05, "threads": 1, "dt_estimate": "bounds",
                        "bond_mass_scaling": 0.0, "dt_contact_reach": "candidates",
                        "motion_frame": "lab"}
    assert case.materials == {"rock": {"model": "rigid", "E": None, "nu": None,
                                       "density": 3000.0, "damping": 0.0}}
    assert case.bodies == [{
        "name": "block", "group": "debris", "model": "rigid", "material": "rock",
        "shape": {"kind": "rectangle", "bounds": [0.0, 0.0, 10.0, 5.0]}, "element": None,
        "node_spacing": 0.5, "velocity": (0.0, 0.0), "angular_velocity": 0.0, "fixed": False,
        "options": {}}]
    assert case.loads == [] and case.contacts == [] and case.generators == []
    assert case.wear is None
    assert case.output == {"fields": ["displacement", "velocity"], "contacts": False}
    assert case.groups() == ["debris"]


def test_case_dict_equals_file(tmp_path):
    path = tmp_path / "min.toml"
    path.write_text(MINIMAL_TOML)
    from_dict = load_case(MINIMAL_DICT)
    assert from_dict.path == "<dict>"
    assert from_dict == load_case(path)


def test_case_full_normalised():
    case = load_case(full_case())
    assert case.run["gravity"] == (0.0, -9.81) and case.run["dt"] == 1e-4
    assert case.run["seed"] == 7 and case.run["periodic_x"] == 200.0
    lid, grain, base, anvil = case.bodies
    assert lid["shape"] == {"kind": "polygon",
                            "vertices": [[200.0, 20.0], [200.0, 25.0], [0.0, 25.0], [0.0, 20.0]]}
    assert lid["velocity"] == (1.0, 0.0) and lid["angular_velocity"] == 0.01
    assert grain["shape"] == {"kind": "disc", "center": [100.0, 10.0], "radius": 2.5,
                              "sides": 64}
    assert grain["options"] == {"support_nodes": 9, "gauss_points": 1, "boundary_gauss_points": 3,
                                "coarsening": 2.0,
                                "integration_correction": True, "table_dtype": "float64",
                                "min_node_mass": 0.0}
    assert base["element"] == "Q1" and base["shape"]["bounds"] == [0.0, -10.0, 200.0, 0.0]
    assert anvil["fixed"] is True and anvil["shape"]["sides"] == 12
    kinds = [(ld["index"], ld["body"], ld["edge"], ld["kind"]) for ld in case.loads]
    assert kinds == [(0, "base", "bottom", "fix"), (1, "lid", None, "velocity"),
                     (2, "lid", None, "force"), (3, "grain", "top", "pressure"),
                     (4, "grain", "left", "velocity_table"), (5, "anvil", None, "fix"),
                     (6, "lid", None, "force_table")]
    assert case.loads[0]["value"] == ["x", "y"]
    assert case.loads[1]["value"] == [50.0, None]
    assert case.loads[3]["value"] == 3.4
    assert case.loads[4]["value"] == [[0.0, 0.0, None], [0.5, 0.0, None], [1.0, 50.0, None]]
    mc, fat, czm = case.contacts
    assert mc == {"between": ["lid", "grains"], "law": "mohr-coulomb", "k_n": 1e6, "k_t": 1e6,
                  "mu": 0.3, "damping": 0.0}
    assert fat["dD_f"] == 0.05 and fat["fatigue_mode"] == "tension"
    assert fat["after_break"] == {"mu": 0.4, "damping": 0.0}
    assert fat["p_res"] == 0.0 and fat["p_f"] == 0.0 and fat["bond_gap"] == 0.01
    assert czm["dD_f"] == 0.0 and czm["p_res"] == 10.0 and czm["bond_gap"] == 0.02
    assert czm["after_break"] == {"mu": 0.3, "damping": 0.0}
    from hybrid.generate import validate_generator

    gen = validate_generator({"kind": "voronoi-matrix", "group": "grains", "material": "cobalt",
                              "y": [0.0, 8.0]}, Where("<dict>", "generators[0]"))
    gen["options"] = dict(grain["options"], support_nodes=8, coarsening=1.0)
    assert case.generators == [gen]
    assert case.wear == {"group": "grains", "eject_distance": "half-size"}
    assert case.output["contacts"] is True and len(case.output["fields"]) == 5
    assert case.groups() == ["base", "grains", "lid"]


def test_case_text_round_trips(tmp_path):
    case = load_case(full_case())
    assert load_case(tomllib.loads(case.text)) == case
    path = tmp_path / "full.toml"
    path.write_text(case.text)
    assert load_case(path) == case


def test_case_dict_input_is_copied():
    raw = full_case()
    case = load_case(raw)
    raw["bodies"][1]["options"]["support_nodes"] = 99
    raw["generators"][0]["y"][0] = 5
    assert case.bodies[1]["options"]["support_nodes"] == 9
    assert case.generators[0]["y"][0] == 0


def test_case_generator_validator_called(monkeypatch):
    calls = []

    def validate_generator(table, where):
        calls.append((dict(table), where))
        return {**table, "count": 3, "model": "rigid", "node_spacing": 0.5, "options": {}}

    fake = types.ModuleType("hybrid.generate")
    fake.validate_generator = validate_generator
    monkeypatch.setitem(sys.modules, "hybrid.generate", fake)
    case = load_case(full_case())
    assert calls == [({"kind": "voronoi-matrix", "group": "grains", "material": "cobalt",
                       "y": [0.0, 8.0]},
                      Where("<dict>", "generators[0]"))]
    assert case.generators[0]["count"] == 3


def test_case_generator_error_names_file(monkeypatch, tmp_path):
    def validate_generator(table, where):
        raise CaseError("must be > 0", None, where.table, "count", -1)

    fake = types.ModuleType("hybrid.generate")
    fake.validate_generator = validate_generator
    monkeypatch.setitem(sys.modules, "hybrid.generate", fake)
    raw = full_case()
    with pytest.raises(CaseError) as info:
        load_case(raw)
    assert str(info.value) == "<dict>: [generators[0]] count = -1: must be > 0"


def test_case_mesh_resolved_against_base_dir(tmp_path):
    (tmp_path / "meshes").mkdir()
    mesh = tmp_path / "meshes" / "base.msh"
    mesh.write_text("placeholder")
    raw = copy.deepcopy(MINIMAL_DICT)
    raw["materials"]["wc"] = {"model": "linear-elastic", "E": 7e5, "nu": 0.2, "density": 1.5e4}
    raw["bodies"].append({"name": "base", "group": "base", "model": "fem", "material": "wc",
                          "mesh": "meshes/base.msh", "element": "P2", "node_spacing": 1.0})
    case = load_case(raw, base_dir=tmp_path)
    assert case.bodies[1]["shape"] == {"kind": "mesh", "path": str(mesh)}
    assert case.bodies[1]["element"] == "P2"
    (tmp_path / "case.toml").write_text(case.text)
    assert load_case(tmp_path / "case.toml") == case
    with pytest.raises(CaseError, match="mesh file not found"):
        load_case(raw)  # from the current directory the relative path does not exist


def test_case_bool_refused_int_accepted():
    raw = copy.deepcopy(MINIMAL_DICT)
    raw["run"]["output_interval"] = 1
    assert load_case(raw).run["output_interval"] == 1.0
    raw["run"]["output_interval"] = True
    with pytest.raises(CaseError, match="boolean"):
        load_case(raw)


# ---------------------------------------------------------------------------- bad input


def _set(path, value):
    def mutate(case):
        node = case
        for p in path[:-1]:
            node = node[p]
        node[path[-1]] = value
    return mutate


def _delete(path):
    def mutate(case):
        node = case
        for p in path[:-1]:
            node = node[p]
        del node[path[-1]]
    return mutate


def _bodies(i, key, value):
    return _set(("bodies", i, key), value)


def _loads(i, key, value):
    return _set(("loads", i, key), value)


def _contacts(i, key, value):
    return _set(("contacts", i, key), value)


def _add_load(load):
    return lambda case: case["loads"].append(load)


def _dup_body(case):
    case["bodies"][1]["name"] = "lid"


def _dup_pair(case):
    case["contacts"].append({"between": ["grains", "lid"], "law": "mohr-coulomb", "k_n": 1.0,
                             "mu": 0.1})


_MISSING = object()

# (id, mutation, table, key, value, words of the message)
BAD = [
    ("duration_zero", _set(("run", "duration"), 0), "run", "duration", 0, "must be > 0"),
    ("duration_bool", _set(("run", "duration"), True), "run", "duration", True, "boolean"),
    ("duration_huge_int", _set(("run", "duration"), 10**400), "run", "duration", 10**400,
     "fits a float"),
    ("duration_missing", _delete(("run", "duration")), "run", "duration", _MISSING,
     "required key is missing"),
    ("dt_word", _set(("run", "dt"), "fast"), "run", "dt", "fast", '"auto" or a number'),
    ("dt_safety_above_1", _set(("run", "dt_safety"), 1.5), "run", "dt_safety", 1.5, "<= 1"),
    ("seed_negative", _set(("run", "seed"), -1), "run", "seed", -1, ">= 0"),
    ("seed_float", _set(("run", "seed"), 1.5), "run", "seed", 1.5, "integer"),
    ("periodic_nan", _set(("run", "periodic_x"), math.nan), "run", "periodic_x", math.nan,
     "finite"),
    ("gravity_short", _set(("run", "gravity"), [0.0]), "run", "gravity", [0.0], "2 numbers"),
    ("run_typo", _set(("run", "duraton"), 1.0), "run", "duraton", 1.0, "did you mean 'duration'"),
    ("unknown_table", _set(("runs",), {}), None, "runs", {}, "allowed keys: run, materials"),
    ("E_negative", _set(("materials", "cobalt", "E"), -1.0), "materials.cobalt", "E", -1.0,
     "must be > 0"),
    ("nu_half", _set(("materials", "cobalt", "nu"), 0.5), "materials.cobalt", "nu", 0.5, "< 0.5"),
    ("E_on_rigid", _set(("materials", "rock", "E"), 1e5), "materials.rock", "E", 1e5,
     'unknown key for model "rigid"'),
    ("material_model", _set(("materials", "wc", "model"), "steel"), "materials.wc", "model",
     "steel", "must be one of"),
    ("density_string", _set(("materials", "wc", "density"), "heavy"), "materials.wc",
     "density", "heavy", "must be a number"),
    ("duplicate_body", _dup_body, "bodies[1]", "name", "lid", "duplicate body name"),
    ("body_name_slash", _bodies(0, "name", "a/b"), "bodies[0]", "name", "a/b", "without '/'"),
    ("unknown_material", _bodies(0, "material", "unobtainium"), "bodies[0]", "material",
     "unobtainium", "unknown material"),
    ("deformable_rigid_material", _bodies(2, "material", "rock"), "bodies[2]", "material",
     "rock", "deformable material"),
    ("meshfree_rigid_material", _bodies(1, "material", "rock"), "bodies[1]", "material",
     "rock", "deformable material"),
    ("polygon_bow_tie", _bodies(0, "polygon", [[0, 0], [1, 1], [1, 0], [0, 1]]), "bodies[0]",
     "polygon", [[0, 0], [1, 1], [1, 0], [0, 1]], "intersect"),
    ("polygon_two_vertices", _bodies(0, "polygon", [[0, 0], [1, 1]]), "bodies[0]", "polygon",
     [[0, 0], [1, 1]], "at least 3 vertices"),
    ("polygon_collinear", _bodies(0, "polygon", [[0, 0], [1, 0], [2, 0]]), "bodies[0]",
     "polygon", [[0, 0], [1, 0], [2, 0]], "not simple"),
    ("polygon_closed", _bodies(0, "polygon", [[0, 0], [1, 0], [1, 1], [0, 0]]), "bodies[0]",
     "polygon", [[0, 0], [1, 0], [1, 1], [0, 0]], "repeats the first"),
    ("rectangle_inverted", _bodies(2, "rectangle", [0, 0, -1, 1]), "bodies[2]", "rectangle",
     [0, 0, -1, 1], "x1 > x0"),
    ("disc_radius_zero", _set(("bodies", 1, "disc", "radius"), 0), "bodies[1].disc", "radius",
     0, "must be > 0"),
    ("disc_sides_two", _set(("bodies", 1, "disc", "sides"), 2), "bodies[1].disc", "sides", 2,
     ">= 3"),
    ("two_shapes", _bodies(0, "rectangle", [0, 0, 1, 1]), "bodies[0]", "polygon, rectangle",
     [[[0, 20], [0, 25], [200, 25], [200, 20]], [0, 0, 1, 1]], "exactly one shape"),
    ("mesh_on_rigid", lambda c: (c["bodies"][0].pop("polygon"),
                                 c["bodies"][0].update(mesh="base.msh")),
     "bodies[0]", "mesh", "base.msh", 'for model "fem" only'),
    ("mesh_missing_file", lambda c: (c["bodies"][2].pop("rectangle"),
                                     c["bodies"][2].update(mesh="nowhere/base.msh")),
     "bodies[2]", "mesh", "nowhere/base.msh", "mesh file not found"),
    ("fem_polygon", lambda c: (c["bodies"][2].pop("rectangle"),
                               c["bodies"][2].update(polygon=[[0, -10], [200, -10], [0, 0]])),
     "bodies[2]", "polygon", [[0, -10], [200, -10], [0, 0]], "takes a rectangle or a mesh"),
    ("fem_disc", lambda c: (c["bodies"][2].pop("rectangle"), c["bodies"][2].pop("element"),
                            c["bodies"][2].update(disc={"center": [0, -20], "radius": 5})),
     "bodies[2]", "disc", {"center": [0, -20], "radius": 5}, "takes a rectangle or a mesh"),
    ("node_spacing_string", _bodies(1, "node_spacing", "0.1"), "bodies[1]", "node_spacing",
     "0.1", "must be a number"),
    ("angular_velocity_fem", _bodies(2, "angular_velocity", 1.0), "bodies[2]",
     "angular_velocity", 1.0, 'for model "rigid" only'),
    ("element_unknown", _bodies(2, "element", "P3"), "bodies[2]", "element", "P3",
     "must be one of"),
    ("element_on_meshfree", _bodies(1, "element", "P1"), "bodies[1]", "element", "P1",
     'for model "fem" only'),
    ("options_not_table", _bodies(1, "options", [1, 2]), "bodies[1]", "options", [1, 2],
     "must be a table"),
    ("load_unknown_body", _loads(0, "body", "ghost"), "loads[0]", "body", "ghost",
     "unknown body"),
    ("load_edge_on_rigid", _loads(1, "edge", "top"), "loads[1]", "edge", "top",
     "no edge"),
    ("load_edge_missing", _delete(("loads", 0, "edge")), "loads[0]", "edge", _MISSING,
     "required key is missing"),
    ("load_edge_unknown", _loads(0, "edge", "side"), "loads[0]", "edge", "side",
     "must be one of"),
    ("fix_z", _loads(0, "fix", ["z"]), "loads[0]", "fix", ["z"], '"x", "y"'),
    ("velocity_fre", _loads(1, "velocity", [1.0, "fre"]), "loads[1]", "velocity", "fre",
     'a number or "free"'),
    ("velocity_all_free", _loads(1, "velocity", ["free", "free"]), "loads[1]", "velocity",
     ["free", "free"], "does nothing"),
    ("table_not_increasing", _loads(4, "velocity_table", [[0, 0, "free"], [0, 1, "free"]]),
     "loads[4]", "velocity_table", [[0, 0, "free"], [0, 1, "free"]], "strictly increasing"),
    ("table_mixed_free", _loads(4, "velocity_table", [[0, 0, "free"], [1, 1, 2]]), "loads[4]",
     "velocity_table", [[0, 0, "free"], [1, 1, 2]], "every row or in none"),
    ("pressure_on_rigid", _add_load({"body": "lid", "pressure": 1.0}), "loads[7]", "pressure",
     1.0, "not on a rigid body"),
    ("force_on_deformable", _add_load({"body": "grain", "edge": "top", "force": [1, 2]}),
     "loads[7]", "force", [1, 2], "for rigid bodies"),
    ("load_two_conditions", _add_load({"body": "lid", "fix": ["y"], "force": [0, 1]}),
     "loads[7]", "fix, force", [["y"], [0, 1]], "exactly one of"),
    ("load_conflict", _add_load({"body": "base", "edge": "bottom", "fix": ["x"]}), "loads[7]",
     "fix", ["x"], "already imposed by loads[0]"),
    ("load_conflict_meshfree", _add_load({"body": "grain", "edge": "left",
                                          "velocity": [1.0, "free"]}), "loads[7]", "velocity",
     [1.0, "free"], "already imposed by loads[4]"),
    ("load_on_fixed_body", _add_load({"body": "anvil", "velocity": [1, 0]}), "loads[7]",
     "velocity", [1, 0], "is fixed"),
    ("contact_unknown_group", _contacts(0, "between", ["lid", "rocks"]), "contacts[0]",
     "between", ["lid", "rocks"], "unknown group 'rocks'"),
    ("contact_mu_negative", _contacts(0, "mu", -0.1), "contacts[0]", "mu", -0.1, ">= 0"),
    ("contact_damping_one", _contacts(0, "damping", 1.0), "contacts[0]", "damping", 1.0, "< 1"),
    ("contact_wrong_law_key", _contacts(0, "k0", 1e6), "contacts[0]", "k0", 1e6,
     "allowed keys: between, law, k_n"),
    ("contact_law_unknown", _contacts(0, "law", "coulomb"), "contacts[0]", "law", "coulomb",
     "must be one of"),
    ("czm_triangle", _contacts(1, "p_lim", 5000.0), "contacts[1]", "p_lim", 5000.0,
     "triangle is invalid"),
    ("czm_p_res_above_p_lim", _contacts(2, "p_res", 800.0), "contacts[2]", "p_res", 800.0,
     "< p_lim"),
    ("czm_with_fatigue", _contacts(2, "dD_f", 0.1), "contacts[2]", "dD_f", 0.1,
     'use "czm-fatigue"'),
    ("czm_fatigue_dDf_zero", _contacts(1, "dD_f", 0.0), "contacts[1]", "dD_f", 0.0,
     "must be > 0"),
    ("fatigue_mode_unknown", _contacts(1, "fatigue_mode", "both"), "contacts[1]",
     "fatigue_mode", "both", "'magnitude', 'tension'"),
    ("after_break_mu", _set(("contacts", 1, "after_break", "mu"), -0.1),
     "contacts[1].after_break", "mu", -0.1, ">= 0"),
    ("after_break_unknown", _set(("contacts", 1, "after_break", "k_n"), 1.0),
     "contacts[1].after_break", "k_n", 1.0, "allowed keys: mu, damping"),
    ("contact_pair_twice", _dup_pair, "contacts[3]", "between", ["grains", "lid"],
     "already set by contacts[0]"),
    ("generator_kind", _set(("generators", 0, "kind"), "sand"), "generators[0]", "kind", "sand",
     "must be one of"),
    ("generator_group_missing", _delete(("generators", 0, "group")), "generators[0]", "group",
     _MISSING, "required key is missing"),
    ("wear_group_unknown", _set(("wear", "group"), "dust"), "wear", "group", "dust",
     "unknown group"),
    ("wear_eject_word", _set(("wear", "eject_distance"), "half"), "wear", "eject_distance",
     "half", '"half-size"'),
    ("output_field_unknown", _set(("output", "fields"), ["strain"]), "output", "fields",
     ["strain"], "unknown field 'strain'"),
    ("output_contacts_int", _set(("output", "contacts"), 1), "output", "contacts", 1,
     "true or false"),
    ("bodies_not_array", _set(("bodies",), {"name": "x"}), None, "bodies", {"name": "x"},
     "array of tables"),
]


@pytest.mark.parametrize("mutate, table, key, value, words", [b[1:] for b in BAD],
                         ids=[b[0] for b in BAD])
def test_case_bad_input_names_place(mutate, table, key, value, words):
    raw = full_case()
    mutate(raw)
    with pytest.raises(CaseError) as info:
        load_case(raw)
    err = info.value
    text = str(err)
    assert err.file == "<dict>" and text.startswith("<dict>: ")
    assert err.table == table
    if table is not None:
        assert f"[{table}]" in text
    assert err.key == key and str(key) in text
    if value is _MISSING:
        assert err.value is CaseError._missing
    else:
        if isinstance(value, float) and math.isnan(value):
            assert math.isnan(err.value)
        else:
            assert err.value == value
        assert repr(value) in text
    assert words in text


def test_case_toml_syntax_error_names_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[run]\nduration = 2.0\nseed = = 3\n")
    with pytest.raises(CaseError) as info:
        load_case(path)
    assert str(path) in str(info.value) and "line 3" in str(info.value)
    assert "TOML syntax error" in str(info.value)


def test_case_missing_file_is_case_error(tmp_path):
    with pytest.raises(CaseError, match="case file not found"):
        load_case(tmp_path / "nope.toml")
    with pytest.raises(CaseError, match="cannot read"):
        load_case(tmp_path)  # a folder


def test_case_not_utf8_is_case_error(tmp_path):
    path = tmp_path / "latin.toml"
    path.write_bytes(b"[run]\nduration = 2.0 # \xe9\n")
    with pytest.raises(CaseError, match="UTF-8"):
        load_case(path)


def test_case_wrong_input_type_is_case_error():
    with pytest.raises(CaseError, match="path or a dict"):
        load_case(42)
    with pytest.raises(CaseError, match="keys must be strings"):
        load_case({**MINIMAL_DICT, 3: {}})
    with pytest.raises(CaseError, match="nothing to simulate"):
        load_case({"run": {"duration": 1.0}})


def test_case_unwritable_option_is_case_error():
    raw = copy.deepcopy(MINIMAL_DICT)
    raw["bodies"][0]["options"] = {"callback": None}
    with pytest.raises(CaseError) as info:
        load_case(raw)
    assert "bodies[0]" in str(info.value) and "cannot be written to TOML" in str(info.value)


def test_case_dict_accepts_numpy_and_paths(tmp_path):
    import numpy as np

    mesh = tmp_path / "base.msh"
    mesh.write_text("placeholder")
    raw = copy.deepcopy(MINIMAL_DICT)
    raw["run"]["gravity"] = np.array([0.0, -9.81])
    raw["run"]["seed"] = np.int64(4)
    raw["materials"]["wc"] = {"model": "linear-elastic", "E": np.float64(7e5), "nu": 0.2,
                              "density": 1.5e4}
    raw["bodies"].append({"name": "base", "group": "base", "model": "fem", "material": "wc",
                          "mesh": mesh, "node_spacing": 1.0})
    case = load_case(raw)
    assert case.run["gravity"] == (0.0, -9.81) and case.run["seed"] == 4
    assert case.bodies[1]["shape"]["path"] == str(mesh)
    assert load_case(tomllib.loads(case.text)) == case


def test_case_self_containing_dict_is_case_error():
    raw = copy.deepcopy(MINIMAL_DICT)
    raw["bodies"][0]["options"] = {}
    raw["bodies"][0]["options"]["me"] = raw["bodies"][0]["options"]
    with pytest.raises(CaseError, match="nested too deeply"):
        load_case(raw)


def _with_polygon(vertices):
    raw = copy.deepcopy(MINIMAL_DICT)
    del raw["bodies"][0]["rectangle"]
    raw["bodies"][0]["polygon"] = vertices
    return raw


def test_case_polygon_non_convex_kept_counter_clockwise():
    ell = [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]
    case = load_case(_with_polygon(ell))
    assert case.bodies[0]["shape"]["vertices"] == [[float(x), float(y)] for x, y in ell]
    reversed_case = load_case(_with_polygon(ell[::-1]))
    assert reversed_case.bodies[0]["shape"]["vertices"] == case.bodies[0]["shape"]["vertices"]


@pytest.mark.parametrize("vertices, words", [
    ([[0, 0], [2, 0], [2, 2], [1, 0], [0, 2]], "intersect"),        # touches edge 0 at (1, 0)
    ([[0, 0], [1, 0], [1, 1], [1, 1], [0, 1]], "coincide"),
    ([[0, 0], [1, 0], [1, 1], [0, True]], "boolean"),
    ([[0, 0], [1, 0], [1]], "pair [x, y]"),
    ([[0, 0], [1e300, 0], [0, 1e300]], "too large"),
])
def test_case_polygon_refused(vertices, words):
    with pytest.raises(CaseError) as info:
        load_case(_with_polygon(vertices))
    assert "[bodies[0]] polygon" in str(info.value) and words in str(info.value)


def test_case_case_passes_through():
    case = load_case(MINIMAL_DICT)
    assert load_case(case) is case


@pytest.mark.parametrize("body, options, key", [  # bodies[1] is meshfree, bodies[2] FEM
    (1, {"support": 2.5}, "support"),
    (1, {"support_nodes": 2}, "support_nodes"),
    (1, {"support_nodes": 8.5}, "support_nodes"),
    (1, {"gauss_points": 2}, "gauss_points"),
    (1, {"gauss_points": 4}, "gauss_points"),
    (1, {"coarsening": 0.5}, "coarsening"),
    (1, {"integration_correction": "yes"}, "integration_correction"),
    (1, {"table_dtype": "float16"}, "table_dtype"),
    (1, {"min_node_mass": 0.95}, "min_node_mass"),
    (2, {"grade_edge": "middle"}, "grade_edge"),
    (2, {"grade_ratio": 3.0}, "grade_ratio"),
    (2, {"grade_ratio": [1.2]}, "grade_ratio"),
    (2, {"max_spacing": 0.5}, "max_spacing"),
    (2, {"parallel": 1}, "parallel"),
    (2, {"paralel": True}, "paralel"),
])
def test_case_body_options_checked_on_load(body, options, key):
    raw = full_case()
    raw["bodies"][body]["options"] = options
    with pytest.raises(CaseError) as info:
        load_case(raw)
    assert info.value.table == f"bodies[{body}].options" and info.value.key == key


def test_case_fem_options_normalised():
    raw = full_case()
    raw["bodies"][2]["options"] = {"grade_edge": "top"}
    case = load_case(raw)
    assert case.bodies[2]["options"] == {"grade_edge": "top", "grade_ratio": 1.2,
                                         "max_spacing": None, "parallel": False}


def test_case_body_named_like_a_generated_one_refused_on_load():
    raw = full_case()
    raw["bodies"][0]["name"] = "grains_00012"
    with pytest.raises(CaseError) as info:
        load_case(raw)
    assert info.value.table == "bodies[0]" and info.value.key == "name"
    assert "generators[0]" in str(info.value)
    raw["bodies"][0]["name"] = "grains_12"  # not a generated name: five digits at least
    raw["loads"] = [ld for ld in raw["loads"] if ld["body"] != "lid"]
    load_case(raw)


def test_case_two_generators_of_one_group_refused_on_load():
    raw = full_case()
    raw["generators"].append(dict(raw["generators"][0]))
    with pytest.raises(CaseError) as info:
        load_case(raw)
    assert info.value.table == "generators[1]" and info.value.key == "group"


def test_case_fem_generator_refused_on_load():
    raw = full_case()
    raw["generators"][0]["model"] = "fem"
    with pytest.raises(CaseError) as info:
        load_case(raw)
    assert info.value.table == "generators[0]" and info.value.key == "model"
