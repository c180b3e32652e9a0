"""FEM kernels: symmetric block-CSR force against the full matrix, and jitted against
pure Python (NUMBA_DISABLE_JIT=1)."""

import os
import subprocess
import sys

import numpy as np
import pytest

from fem_cases import body, build, kernel_run, load

HERE = os.path.dirname(os.path.abspath(__file__))


@pytest.mark.parametrize("element", ["P1", "P2", "Q1"])
def test_fem_kernels_symmetric_and_threaded_forces_equal_full_stiffness(element):
    loads = [load(0, "bottom", "fix", ["x", "y"])]
    c = build([body([0, 0, 3, 2], 0.4, element)], loads, gravity=(0.0, -1e8))
    cp = build([body([0, 0, 3, 2], 0.4, element, options={"parallel": True})], loads,
               gravity=(0.0, -1e8))
    assert c.k_symmetric and not cp.k_symmetric
    assert c.k_indices.dtype == np.uint32
    # the upper triangle holds about half the blocks
    assert len(c.k_indices) < 0.6 * len(cp.k_indices)
    rng = np.random.default_rng(1)
    x = c.node_X + 1e-3 * rng.standard_normal(c.node_X.shape)
    u = (x - c.node_X).reshape(-1)  # the displacement the kernels see
    ref = -(c.K @ u).reshape(-1, 2) + c.node_mass[:, None] * c.gravity
    scale = (abs(c.K) @ np.abs(u)).max()  # size of the terms summed
    for comp in (c, cp):
        st = comp.init_state()
        st["node_x"][:] = x
        comp.compute_forces(st, 0.0)
        assert np.abs(st["node_f"] - ref).max() < 1e-14 * scale
        e = comp.energies(st)[1]
        assert e == pytest.approx(0.5 * u @ (c.K @ u), rel=1e-13)


def test_fem_kernels_jitted_equal_pure_python(tmp_path):
    path = tmp_path / "nojit.npz"
    code = ("import sys, numpy as np; sys.path.insert(0, %r); from fem_cases import kernel_run; "
            "np.savez(%r, **kernel_run())" % (HERE, str(path)))
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=300,
                   cwd=os.path.dirname(os.path.dirname(HERE)))
    jit = kernel_run()
    nojit = np.load(path)
    assert set(nojit.files) == set(jit)
    for key, a in jit.items():
        b = nojit[key]
        scale = max(np.abs(a).max(), 1e-300)
        # fastmath may reorder sums: equal to round-off
        assert np.abs(a - b).max() <= 1e-11 * scale, key
    # the run did move and stress every body
    for key, a in jit.items():
        if key.endswith("_work"):
            assert a[0] != 0 and a[1] > 0, key
