"""Stress fields at the nodes of meshfree and FEM bodies (``[output] fields``).

Homogeneous states against closed forms (every component, von Mises, in-plane max shear),
the accuracy of the nodal projections for a linear stress field (interior and boundary
nodes), and the continuity of the nodal stress across bonded interfaces brought to rest.
The closed forms are written here from the constitutive laws, not taken from the code.
"""

import numpy as np
import pytest

import hybrid
from hybrid.stress import max_shear, von_mises

E, NU, RHO = 2110.0, 0.3, 8900.0
LAM, MU = E * NU / ((1 + NU) * (1 - 2 * NU)), E / (2 * (1 + NU))
STRESS = ["stress", "von_mises", "shear_stress", "max_shear"]


def _material(model, damping=0.0):
    return {"model": model, "E": E, "nu": NU, "density": RHO, "damping": damping}


def _body(name, model, rect, h, group="grains", element="P1"):
    b = {"name": name, "group": group, "model": model, "material": "m", "rectangle": list(rect),
         "node_spacing": h}
    if model == "fem":
        b["element"] = element
    return b


def _scene(bodies, material, contacts=(), loads=()):
    case = {"run": {"duration": 1.0, "dt_safety": 0.5}, "materials": {"m": material},
            "bodies": list(bodies), "contacts": list(contacts), "loads": list(loads)}
    return hybrid.build_scene(hybrid.load_case(case))


def _component(scene, kind):
    kinds = [c.kind for c in scene.model.components]
    k = kinds.index(kind)
    return scene.model.components[k], scene.state.comp[k]


def _nodal_stress(comp, st):
    """The stress fields of ``node_output`` of a component whose bodies form one group (its
    nodes in the component's order)."""
    (d,) = comp.node_output(st, STRESS).values()
    return d


def _closed_form(model, G):
    """Plane-strain Cauchy stress (sxx, syy, sxy, szz), MPa, of the uniform deformation
    gradient F = I + G: small strain for linear elastic, compressible neo-Hookean
    sigma = (mu (F F^T - I) + lam ln J I) / J, sigma_zz = lam ln J / J."""
    if model == "linear-elastic":
        eps = 0.5 * (G + G.T)
        s = LAM * np.trace(eps) * np.eye(2) + 2 * MU * eps
        return np.array([s[0, 0], s[1, 1], s[0, 1], LAM * np.trace(eps)])
    F = np.eye(2) + G
    J = np.linalg.det(F)
    s = (MU * (F @ F.T - np.eye(2)) + LAM * np.log(J) * np.eye(2)) / J
    return np.array([s[0, 0], s[1, 1], s[0, 1], LAM * np.log(J) / J])


def _uniaxial(S, theta=0.0):
    """Displacement gradient of the small-strain plane-strain uniaxial stress S along the
    direction theta (syy' = 0, szz = nu S)."""
    c, s = np.cos(theta), np.sin(theta)
    R = np.array([[c, -s], [s, c]])
    return R @ np.diag([(1 - NU**2) * S / E, -NU * (1 + NU) * S / E]) @ R.T


def _simple_shear(gamma):
    return np.array([[0.0, gamma], [0.0, 0.0]])


STATES = {
    "uniaxial": _uniaxial(2.0),           # strain ~1e-3
    "uniaxial-30deg": _uniaxial(2.0, np.pi / 6),
    "simple-shear": _simple_shear(1e-3),
    "large-shear": _simple_shear(0.2),   # finite strain: only the neo-Hookean closed form
}


def _impose(comp, st, G):
    """The linear displacement u = G X on every node (meshfree: the nodal parameters, which
    linear MLS reproduces exactly; FEM: the node positions)."""
    if comp.kind == "meshfree":
        st["node_u"][:] = comp.node_X @ G.T
    else:
        st["node_x"][:] = comp.node_X + comp.node_X @ G.T


def _check_uniform(d, s, tol):
    """Every field of the node output ``d`` against the uniform stress ``s`` (4,) MPa."""
    n = len(d["von_mises"])
    assert d["stress"].shape == (n, 4) and d["stress"].dtype == np.float64
    assert np.abs(d["stress"] - s).max() <= tol
    assert np.abs(d["shear_stress"] - s[2]).max() <= tol
    vm = np.sqrt(0.5 * ((s[0] - s[1]) ** 2 + (s[1] - s[3]) ** 2 + (s[3] - s[0]) ** 2) + 3 * s[2] ** 2)
    assert np.abs(d["von_mises"] - vm).max() <= tol
    tau = np.sqrt((0.5 * (s[0] - s[1])) ** 2 + s[2] ** 2)
    assert np.abs(d["max_shear"] - tau).max() <= tol


# ---------------------------------------------------------------------- the measures alone
def test_stress_measures_against_principal_stresses():
    rng = np.random.default_rng(4)
    s = rng.normal(0.0, 100.0, (200, 4))
    full = np.zeros((200, 3, 3))
    full[:, 0, 0], full[:, 1, 1], full[:, 2, 2] = s[:, 0], s[:, 1], s[:, 3]
    full[:, 0, 1] = full[:, 1, 0] = s[:, 2]
    dev = full - np.trace(full, axis1=1, axis2=2)[:, None, None] * np.eye(3) / 3
    assert np.allclose(von_mises(s), np.sqrt(1.5 * np.einsum("nij,nij->n", dev, dev)), rtol=1e-12)
    p = np.linalg.eigvalsh(full[:, :2, :2])  # in-plane principal stresses
    assert np.allclose(max_shear(s), 0.5 * (p[:, 1] - p[:, 0]), rtol=1e-12)
    # uniaxial: tau = S / 2 whatever the direction, and szz does not enter
    assert max_shear(np.array([[10.0, 0.0, 0.0, 3.0]]))[0] == 5.0
    assert max_shear(np.array([[7.5, 2.5, 4.330127018922193, -50.0]]))[0] == pytest.approx(5.0, rel=1e-12)


# -------------------------------------------------------------------- homogeneous states
BODIES = {
    "meshfree": lambda: [_body("a", "meshfree", [0, 0, 2, 1], 0.25),
                         _body("b", "meshfree", [3, 0, 4.5, 2], 0.3)],
    "fem-P1": lambda: [_body("a", "fem", [0, 0, 2, 1], 0.25, element="P1")],
    "fem-P2": lambda: [_body("a", "fem", [0, 0, 2, 1], 0.25, element="P2")],
    "fem-Q1": lambda: [_body("a", "fem", [0, 0, 2, 1], 0.25, element="Q1")],
}


@pytest.mark.parametrize("bodies, model, state", [
    (b, m, s) for b in BODIES for m in ("linear-elastic", "neo-hookean") for s in STATES
    if not (m == "linear-elastic" and s == "large-shear")])  # small strain: no 20 % shear
def test_stress_fields_homogeneous_state_at_every_node(bodies, model, state):
    """A uniform F gives the closed-form stress at every node, boundary nodes included: the
    lumped projection (meshfree) and the element mean (FEM) reproduce a uniform stress."""
    sc = _scene(BODIES[bodies](), _material(model))
    comp, st = _component(sc, "meshfree" if bodies == "meshfree" else "fem")
    G = STATES[state]
    _impose(comp, st, G)
    s = _closed_form(model, G)
    # round-off only: 1e-10 of the stress scale
    _check_uniform(_nodal_stress(comp, st), s, 1e-10 * np.abs(s).max())


@pytest.mark.parametrize("kind", ["meshfree", "fem"])
def test_stress_fields_neo_hookean_agrees_with_linear_to_first_order(kind):
    """Small-strain neo-Hookean = linear elastic + O(strain): the difference, relative to
    the stress, falls tenfold with the strain (checked at strains 1e-3 and 1e-4)."""
    bodies = BODIES["meshfree" if kind == "meshfree" else "fem-P1"]()
    rel = []
    for S in (2.0, 0.2):  # MPa: strains ~9e-4 and ~9e-5
        out = {}
        for model in ("linear-elastic", "neo-hookean"):
            comp, st = _component(_scene(bodies, _material(model)), kind)
            G = _uniaxial(S, 0.4) + _simple_shear(0.3 * S / E)
            _impose(comp, st, G)
            out[model] = _nodal_stress(comp, st)
        lin = _closed_form("linear-elastic", G)
        assert np.abs(out["linear-elastic"]["stress"] - lin).max() < 1e-10 * S
        rel.append(np.abs(out["neo-hookean"]["stress"] - lin).max() / S)
    strain = 2.0 / E
    print(f"{kind}: neo-Hookean - linear = {rel[0]:.2e} S at strain {strain:.1e}, ratio {rel[0] / rel[1]:.3f}")
    # measured: 4.9e-4 S at strain 9.5e-4 (half the strain), ratio 9.99 (both components)
    assert rel[0] < strain
    assert rel[0] / rel[1] == pytest.approx(10.0, rel=0.02)


# ------------------------------------------------------------- a linear stress field
def test_stress_fields_meshfree_projection_of_a_linear_field():
    """Lumped L2 projection of a linear stress given at the Gauss points: the nodal value is
    the stress at the phi_I-weighted centroid of the node's support.  Boundary nodes (their
    support is cut by the contour) are off by 0.6-0.9 h |grad s|, interior ones by at most
    0.04 h |grad s| (measured: 0.83, 0.65, 0.83 and 0.032, 0.030, 0.032 at h = 0.2, 0.1,
    0.05 µm): both first order in h."""
    from hybrid.meshfree.output import project_to_nodes
    from tests.meshfree.meshfree_cases import grains

    g = np.array([1.0, 0.5])  # MPa/µm
    for h in (0.2, 0.1, 0.05):
        comp = grains({"kind": "rectangle", "bounds": [0.0, 0.0, 4.0, 2.0]}, h)
        s = project_to_nodes(comp, (comp.gp_x @ g)[:, None])[:, 0]
        err = np.abs(s - comp.node_X @ g) / (h * np.linalg.norm(g))
        on = np.zeros(comp.n_nodes, bool)
        on[comp.boundary_node] = True
        print(f"h = {h}: boundary {err[on].max():.3f}, interior {err[~on].max():.3f} h |grad s|")
        assert 0.5 < err[on].max() < 1.0
        assert err[~on].max() < 0.05


@pytest.mark.parametrize("element", ["P1", "P2", "Q1"])
def test_stress_fields_fem_node_mean_of_a_linear_field(element):
    """u_x = a x^2 / 2 (sxx = (lam + 2 mu) a x, linear).  On the structured rectangle meshes
    a node inside the body is exact (its patch of elements is symmetric); a node on the
    contour sees its elements' centroids shifted inward: off by at most 0.5 h |grad s| (h the
    element size, = node_spacing), exactly 0.5 at the element vertices of the edges normal to
    the gradient (P2 mid-side nodes there: 1/3; on the edges along the gradient: P1 1/6,
    P2 2/9, Q1 0)."""
    a, h = 1e-3, 0.25
    comp, st = _component(_scene([_body("a", "fem", [0, 0, 4, 2], h, element=element)],
                                 _material("linear-elastic")), "fem")
    X = comp.node_X
    st["node_x"][:] = X
    st["node_x"][:, 0] += 0.5 * a * X[:, 0] ** 2
    s = _nodal_stress(comp, st)["stress"]
    grad = (LAM + 2 * MU) * a
    err = np.abs(s[:, 0] - grad * X[:, 0]) / (h * grad)
    on = np.zeros(comp.n_nodes, bool)
    on[comp.boundary_node] = True
    normal = np.isclose(X[:, 0], 0.0) | np.isclose(X[:, 0], 4.0)
    assert abs(err[normal].max() - 0.5) < 1e-9 and err[normal].min() > 1 / 3 - 1e-9
    assert err[on].max() < 0.5 + 1e-9
    assert err[~on].max() < 1e-9
    # syy = szz = lam a x and sxy = 0 inside the same way
    assert np.abs(s[~on, 1] - LAM * a * X[~on, 0]).max() < 1e-9 * grad
    assert np.abs(s[~on, 3] - LAM * a * X[~on, 0]).max() < 1e-9 * grad
    assert np.abs(s[:, 2]).max() < 1e-9 * grad


# ----------------------------------------------------- continuity across bonded interfaces
CZM = {"law": "czm", "k0": 1e6, "p_lim": 800.0, "delta_res": 0.002, "bond_gap": 0.01}
DAMPED = _material("linear-elastic", damping=400.0)  # 1/µs, about twice the lowest frequency


def _column(comp, st, x0):
    """Nodal stress (m, 4) and y (m,) of the nodes on the line x = x0, sorted by y."""
    s = _nodal_stress(comp, st)["stress"]
    i = np.flatnonzero(np.isclose(comp.node_X[:, 0], x0))
    i = i[np.argsort(comp.node_X[i, 1])]
    return s[i], comp.node_X[i, 1]


def _section_mean(s, y):
    """Trapezoidal mean over the section of nodal values s (m, k) at heights y (m,)."""
    w = np.diff(np.concatenate([[y[0]], 0.5 * (y[1:] + y[:-1]), [y[-1]]]))
    return w @ s / w.sum()


def _grain_pair_case(gap, h=0.125):
    """Two linear-elastic 2 x 1 µm meshfree grains side by side, bonded along x = 2 (the
    second starts at 2 + gap), the left edge held in x, the right edge pulled by 0.04 µm (a
    velocity ramp up and down over 0.02 µs): 1 % strain, sxx ~ 23 MPa."""
    d, T = 0.04, 0.01
    bodies = [_body("a", "meshfree", [0, 0, 2, 1], h), _body("b", "meshfree", [2 + gap, 0, 4 + gap, 1], h)]
    loads = [{"body": "a", "edge": "left", "fix": ["x"]},
             {"body": "b", "edge": "right",
              "velocity_table": [[0.0, 0.0, "free"], [T, d / T, "free"], [2 * T, 0.0, "free"]]}]
    return bodies, [dict(CZM, between=["grains", "grains"])], loads


def test_stress_fields_continuous_across_bonded_grains():
    """Two bonded meshfree grains in uniform tension, at rest: the nodal stress is uniaxial,
    sxx = the traction of the load's reaction, on both sides of the bond.

    The second grain starts 0.005 µm away (within bond_gap; bonds are stress-free at
    bonding), so that the corners of the bonded face do not coincide: see the next test.
    Measured at h = 0.125 µm: nodes on the bonded faces within 0.33 % of the traction, all
    nodes within 0.7 % (the loaded ends: MLS does not interpolate, so holding the nodal
    parameters of an edge is not exactly the linear field's condition there).  The bound,
    1 %, is the measured error with a margin for the residual motion of the relaxation."""
    bodies, contacts, loads = _grain_pair_case(0.005)
    sc = _scene(bodies, DAMPED, contacts, loads)
    comp, st = _component(sc, "meshfree")
    sc.step(4000)  # 0.11 µs: about twenty lowest-mode time constants
    R = comp.load_reactions(st, sc.state.t)[:, 0]
    assert abs(R[0] + R[1]) < 1e-3 * abs(R[1])  # at rest: the two reactions balance
    P = R[1] / 1.0  # MPa: the traction on the 1 µm high ends
    assert P == pytest.approx(E / (1 - NU**2) * 0.01, rel=0.01)
    s_uni = np.array([P, 0.0, 0.0, NU * P])
    left, ya = _column(comp, st, 2.0)
    right, yb = _column(comp, st, 2.005)
    assert np.allclose(ya, yb)
    err = max(np.abs(left - s_uni).max(), np.abs(right - s_uni).max()) / P
    print(f"bonded grains: P = {P:.4f} MPa, interface nodes within {err:.2e} P")
    assert err < 0.01
    assert np.abs(left - right).max() < 0.01 * P
    d = _nodal_stress(comp, st)
    assert np.abs(d["stress"] - s_uni).max() < 0.01 * P
    assert np.abs(d["max_shear"] - 0.5 * P).max() < 0.01 * P
    assert np.abs(d["von_mises"] - P * np.sqrt(1 - NU + NU**2)).max() < 0.01 * P


def test_stress_fields_continuous_across_grains_sharing_an_edge():
    """The same pair with the faces coinciding (corners shared, as in a Voronoi matrix).

    The node side's corner point lies at distance 0 from both segments of the other body
    that meet there; its bond must be made with the segment that faces it (a bond with the
    perpendicular side got tributary 0, the face carried 0.875 of its length at
    h = 0.125 µm and the nodal stress at the interface corners was off by ~50 %)."""
    bodies, contacts, loads = _grain_pair_case(0.0)
    sc = _scene(bodies, DAMPED, contacts, loads)
    comp, st = _component(sc, "meshfree")
    bonded = sc.state.iface["bond_len"].sum()
    sc.step(4000)
    P = comp.load_reactions(st, sc.state.t)[1, 0]
    left, _ = _column(comp, st, 2.0)
    err = np.abs(left - [P, 0.0, 0.0, NU * P]).max() / P
    assert bonded == pytest.approx(1.0, rel=1e-9) and err < 0.01, (bonded, err)


def test_stress_fields_continuous_from_grain_to_fem_block():
    """A meshfree grain bonded on a P1 block, pulled by a uniform traction P = 20 MPa (a
    pressure on the block's far edge, a dead load for linear elastic), the grain's other end
    held in x; at rest both sides of the bond carry the uniaxial stress P.

    Measured at h = 0.125 µm on the nodes of the bonded faces: the grain's within 2.5 % of P
    (its corners 4.3 %), the block's within 3.4 % (its corners 9.6 %); the means of the
    face traction (sxx, sxy) over the section within 0.3 %.  The bond forces are point forces of the grain's boundary points
    with their trapezoid weights, not the consistent traction on the MLS functions: the bond
    tractions swing near the face ends (0.84 P at the end bonds, 1.1 P next to them); the
    grain's smooth MLS field spreads that over its support, while a block node's stress is
    the mean of the one or two elements at it.  Bounds: 5 % (1.5 x the worst face node),
    12 % at the corners (1.25 x), 1 % for the means."""
    P = 20.0
    bodies = [_body("a", "meshfree", [0, 0, 2, 1], 0.125),
              _body("b", "fem", [2.005, 0, 4.005, 1], 0.125, group="base")]
    loads = [{"body": "a", "edge": "left", "fix": ["x"]},
             {"body": "b", "edge": "right", "pressure": -P}]
    sc = _scene(bodies, DAMPED, [dict(CZM, between=["grains", "base"])], loads)
    mf, ms = _component(sc, "meshfree")
    fe, fs = _component(sc, "fem")
    sc.step(10000)  # 0.09 µs
    assert mf.load_reactions(ms, sc.state.t)[0, 0] == pytest.approx(-P, rel=1e-4)  # at rest
    s_uni = np.array([P, 0.0, 0.0, NU * P])
    for name, (s, y), face, corner in (("grain", _column(mf, ms, 2.0), 0.05, 0.12),
                                       ("block", _column(fe, fs, 2.005), 0.05, 0.12)):
        err = np.abs(s - s_uni).max(axis=1) / P
        ends = np.isclose(y, 0.0) | np.isclose(y, 1.0)
        # the traction on the face (sxx, sxy): its mean over the section is P by equilibrium
        mean = np.abs(_section_mean(s[:, :3:2], y) - [P, 0.0]).max() / P
        print(f"{name}: face {err[~ends].max():.3f} P, corners {err[ends].max():.3f} P, "
              f"section mean of the traction {mean:.1e} P")
        assert err[~ends].max() < face and err[ends].max() < corner
        assert mean < 0.01
