"""Small result files for the geometry, export and report tests."""

import copy

CZM = {"law": "czm", "k0": 1e6, "p_lim": 800.0, "delta_res": 0.002}


def deformable_case(element="P2", duration=0.02, periodic=True, fields=("displacement", "von_mises", "damage")):
    """An FEM base (8 x 2 µm, periodic in x by default) with two meshfree grains bonded to it
    and to each other; a rigid pentagon (non-convex) hits the left grain, the right grain is
    pulled up by its top edge, so bonds break and stress builds within 0.02 µs."""
    case = {
        "run": {"duration": duration, "output_interval": duration / 20},
        "materials": {"co": {"model": "linear-elastic", "E": 211000.0, "nu": 0.3, "density": 8900.0},
                      "gr": {"model": "neo-hookean", "E": 211000.0, "nu": 0.3, "density": 8900.0},
                      "r": {"model": "rigid", "density": 8900.0}},
        "bodies": [{"name": "base", "group": "base", "model": "fem", "material": "co", "element": element,
                    "rectangle": [0.0, -2.0, 8.0, 0.0], "node_spacing": 0.5},
                   {"name": "g0", "group": "grains", "model": "meshfree", "material": "gr",
                    "rectangle": [0.0, 0.0, 4.0, 1.0], "node_spacing": 0.25},
                   {"name": "g1", "group": "grains", "model": "meshfree", "material": "gr",
                    "rectangle": [4.0, 0.0, 8.0, 1.0], "node_spacing": 0.25},
                   {"name": "debris", "group": "debris", "model": "rigid", "material": "r",
                    "polygon": [[1.0, 1.3], [3.0, 1.02], [2.5, 2.5], [2.0, 1.8], [1.2, 2.4]],
                    "node_spacing": 0.1, "velocity": [0.0, -20.0]}],
        "loads": [{"body": "base", "edge": "bottom", "fix": ["x", "y"]},
                  {"body": "g1", "edge": "top", "velocity": [0.0, 3.0]}],
        "contacts": [dict(CZM, between=["grains", "base"]), dict(CZM, between=["grains", "grains"]),
                     {"between": ["debris", "grains"], "law": "mohr-coulomb", "k_n": 1e6, "mu": 0.3}],
        "output": {"fields": list(fields)},
    }
    if periodic:
        case["run"]["periodic_x"] = 8.0
    return copy.deepcopy(case)
