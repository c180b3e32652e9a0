"""Contact and the critical step of meshfree grains: the bound against the exact eigenvalue,
and the energy of a block dropped on a rigid floor at dt_safety 0.5 and 0.1."""

import numpy as np
import pytest
import scipy.linalg as sl

import hybrid
from hybrid.integrate import energies
from hybrid.meshfree.stability import linear_stiffness, point_stiffness


def _drop(y0=0.01, dt_safety=0.5, duration=0.02):
    return {"run": {"duration": duration, "dt_safety": dt_safety, "output_interval": duration},
            "materials": {"co": {"model": "neo-hookean", "E": 2110.0, "nu": 0.3, "density": 8900.0},
                          "r": {"model": "rigid", "density": 2700.0}},
            "bodies": [{"name": "floor", "group": "w", "model": "rigid", "material": "r", "rectangle": [-5, -2, 15, 0],
                        "node_spacing": 0.25, "fixed": True},
                       {"name": "blk", "group": "g", "model": "meshfree", "material": "co",
                        "rectangle": [0, y0, 4, 2 + y0], "node_spacing": 0.25, "velocity": [0.0, -1.0]}],
            "contacts": [{"between": ["g", "w"], "law": "mohr-coulomb", "k_n": 1e6, "mu": 0.0}]}


def test_contact_step_bound_covers_exact_eigenvalue_of_block_on_floor():
    sc = hybrid.build_scene(_drop())
    comp = sc.model.component("meshfree")
    rec = sc.model.interface.contact_records(sc.state.iface)
    k = point_stiffness(comp, rec)
    assert (k > 0).sum() == 17  # the whole bottom face is a candidate
    n = comp.n_nodes
    Kc = np.zeros((2 * n, 2 * n))
    for b in np.nonzero(k)[0]:
        s = slice(comp.b_ptr[b], comp.b_ptr[b + 1])
        j = 2 * comp.b_nbr[s] + 1  # normal (y) springs
        Kc[np.ix_(j, j)] += k[b] * np.outer(comp.b_phi[s], comp.b_phi[s])
    K = linear_stiffness(comp).toarray() + Kc
    exact = sl.eigh(K, np.diag(np.repeat(comp.node_mass, 2)), eigvals_only=True)[-1]
    bound = comp.omega2_bulk() + comp.omega2_contact(sc.state.comp[sc.model.components.index(comp)], rec)
    assert exact <= bound <= 1.3 * exact
    assert sc.state.dt_critical == pytest.approx(2 / np.sqrt(bound), rel=1e-9)


def test_contact_step_drop_energy_error_shrinks_with_the_step():
    """The residual error is the penalty's entry/exit error, ~ k l (v dt)^2 per point: it
    depends on the impact phase and falls with dt^2 (FEM blocks show the same at equal dt)."""
    errs = {}
    for dts in (0.5, 0.1):
        e = []
        for y0 in (0.010, 0.0102, 0.0104):
            sc = hybrid.build_scene(_drop(y0, dts))
            while sc.state.t < 0.02:
                sc.step()
            e.append(abs(energies(sc.model, sc.state)["error"]))
        errs[dts] = max(e)
    assert errs[0.5] < 0.05
    assert errs[0.1] < 2e-3
    assert errs[0.1] < 0.2 * errs[0.5]
