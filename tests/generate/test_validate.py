"""validate_generator: defaults, and one-line CaseErrors naming file, table, key, value."""

import pytest

from hybrid.case.check import Where
from hybrid.errors import CaseError
from hybrid.generate import validate_generator

WHERE = Where("case.toml", "generators[0]")


def matrix(**kw):
    return {"kind": "voronoi-matrix", "group": "grains", "material": "cobalt", "y": [0.0, 20.0], **kw}


def debris(**kw):
    return {"kind": "fourier-debris", "group": "debris", "material": "rock", "y": [-52.0, -2.0], **kw}


def test_validate_matrix_defaults():
    t = validate_generator(matrix(), WHERE)
    assert t["model"] == "meshfree" and t["node_spacing"] == 0.1
    assert t["size"]["distribution"] == "lognormal"
    assert t["min_angle_deg"] == 30.0 and t["min_edge"] == pytest.approx(0.23, rel=1e-3)
    assert t["keep_fraction"] == 0.25 and t["x"] is None


def test_validate_debris_defaults():
    t = validate_generator(debris(), WHERE)
    assert t["model"] == "rigid" and t["orientation"] == "random"
    assert (t["D2"], t["D3"], t["D8"], t["a"], t["b"]) == (0.15, 0.08, 0.04, -2.0, -2.0)
    assert t["vertices"] == "auto" and t["solid_fraction"] == 0.45


@pytest.mark.parametrize(
    "table, key",
    [
        (matrix(kind="voronoi"), "kind"),
        (matrix(model="springs"), "model"),
        (matrix(colour="red"), "colour"),
        ({"kind": "voronoi-matrix", "group": "g", "y": [0, 1]}, "material"),
        (matrix(material=3), "material"),
        (matrix(y=[5.0, 1.0]), "y"),
        (matrix(y=[0.0, 1.0]), "y"),
        (matrix(node_spacing=0.0), "node_spacing"),
        (matrix(size=2.3), "size"),
        (matrix(size={"distribution": "gamma"}), "size.distribution"),
        (matrix(size={"mean": 2.3, "median": 2.0}), "size.median"),
        (matrix(size={"mean": -1.0}), "size.mean"),
        (matrix(size={"mean": 2.3, "spread": 1.0}), "size.spread"),
        (matrix(min_angle_deg=95.0), "min_angle_deg"),
        (matrix(min_edge=5.0), "min_edge"),
        (matrix(max_iterations=1.5), "max_iterations"),
        (debris(solid_fraction=0.95), "solid_fraction"),
        (debris(D2=0.6, D3=0.3, D8=0.1), "D2"),
        (debris(orientation="up"), "orientation"),
        (debris(vertices=10), "vertices"),
        (debris(size={"distribution": "bimodal", "modes": [2.0]}), "size.modes"),
        (debris(size={"distribution": "bimodal", "modes": [2.0, -20.0]}), "size.modes"),
        (debris(size={"distribution": "bimodal", "modes": [2.0, 20.0], "median": 50.0}), "size.median"),
        (debris(size={"distribution": "table", "sizes": [1, 2], "passing": [0.0, 0.5]}), "size.passing"),
    ],
)
def test_validate_rejects_bad_input_naming_the_key(table, key):
    # a key of the size table is named in its own table, generators[0].size
    sub, _, key = key.rpartition(".")
    with pytest.raises(CaseError) as e:
        validate_generator(table, WHERE)
    if key == "size":
        sub, key = "size", None
    assert e.value.key == key
    assert e.value.file == "case.toml"
    assert e.value.table == "generators[0]" + (f".{sub}" if sub else "")
    assert "\n" not in str(e.value)


def test_validate_bimodal_median_sets_weights():
    t = validate_generator(debris(size={"distribution": "bimodal", "modes": [2.0, 20.0], "median": 10.0}), WHERE)
    from hybrid.generate.sizes import quantile

    assert float(quantile(t["size"], 0.5)) == pytest.approx(10.0, rel=1e-3)
    assert sum(t["size"]["weights"]) == pytest.approx(1.0)
