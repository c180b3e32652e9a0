"""The same case gives the same result file, bit for bit, whatever the number of numba threads.

A case with every component kind (FEM base, two bonded meshfree grains whose bonds break, a
rigid debris) runs through the command line in subprocesses with ``NUMBA_NUM_THREADS=1`` and
``=2``, with the threaded kernels switched on: the FEM body's ``options.parallel = true``
(`fem_bsr_forces_parallel`) from the case, and the meshfree bodies-in-parallel kernel
(`mls_internal_forces_parallel`), by building it with 2 threads in the subprocess.  Every group, dataset
and attribute must agree except the wall time.  The run-level setting ``[run] threads``
(which switches the meshfree threaded kernel on) gives the same file at 1 and 2.

The force kernels are also compiled for older x86-64 processors than the host (numba's
``NUMBA_CPU_NAME``: AVX without FMA, AVX2 with FMA) and must give the host's bits: no
``fastmath`` flag (reassociation follows the vector width, contraction the FMA unit).
docs/physics.md, "Determinism: threads and floating point".
"""

import os
import subprocess
import sys

import pytest

from hybrid.case.text import dumps
from tests.helpers import assert_same_results
from tests.io.cases import deformable_case

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: the command line, after switching the meshfree component's threaded kernel on (argv[1]:
#: "1" or "0") and reporting which force kernels the scene uses
_RUN = r"""
import sys
import hybrid.fem.component as fc
import hybrid.meshfree.component as mc

mf_parallel = sys.argv.pop(1) == "1"
build_mf, init_fem = mc.MeshfreeComponent.build.__func__, fc.FemComponent.init_state

def mf_build(cls, *args, **kw):
    kw["threads"] = 2 if mf_parallel else 1
    comp = build_mf(cls, *args, **kw)
    print(f"meshfree parallel {comp.parallel}", flush=True)
    return comp

def fem_state(self):
    print(f"fem parallel {self.parallel}", flush=True)
    return init_fem(self)

mc.MeshfreeComponent.build, fc.FemComponent.init_state = classmethod(mf_build), fem_state
from hybrid.cli import main
sys.exit(main())
"""


def _case(tmp_path):
    case = deformable_case(duration=0.02)
    base = next(b for b in case["bodies"] if b["model"] == "fem")
    base["options"] = {"parallel": True}
    case["run"]["threads"] = 2  # the count is then min(2, NUMBA_NUM_THREADS): 1 or 2
    path = tmp_path / "every_kind.toml"
    path.write_text(dumps(case))
    return path


def _run(tmp_path, case, threads, mf_parallel, name):
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    env["PYTHONPATH"] = ROOT + os.pathsep + env.get("PYTHONPATH", "")
    out = tmp_path / name
    r = subprocess.run([sys.executable, "-c", _RUN, "1" if mf_parallel else "0", "run", str(case),
                        "-o", str(out), "-q"], cwd=tmp_path, env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    # the threaded kernels really ran
    assert set(r.stdout.split()) == set(f"meshfree parallel {mf_parallel} fem parallel True".split()), r.stdout
    return out


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("determinism")
    case = _case(tmp)
    return {(th, mf): _run(tmp, case, th, mf, f"out_{th}_{int(mf)}.h5")
            for th, mf in ((1, True), (2, True), (2, False))}


def test_same_results_one_and_two_threads(results):
    assert_same_results(results[1, True], results[2, True])


def test_meshfree_threaded_kernel_same_as_serial(results):
    # every body's sums in one thread, in the serial kernel's order: the same bits
    assert_same_results(results[2, True], results[2, False])


def test_the_case_breaks_bonds_and_moves_every_kind(results):
    import h5py
    import numpy as np

    with h5py.File(results[1, True], "r") as f:
        assert f["stats"].attrs["completed"]
        assert {"base", "grains"} <= set(f["nodes"])
        assert "debris" in f["bodies"]
        damage = f["nodes/grains/damage"][-1]
        assert np.nanmax(damage) > 0.5  # bonds broke: the comparison covers the broken state


#: the FEM and meshfree force kernels on synthetic tables (rows of 4-24 blocks, Gauss points
#: of 3-40 neighbours, F near 1), every output written to argv[1] (.npz)
_KERNELS = r"""
import sys
import numpy as np
from hybrid.kernels.fem_force import fem_bsr_forces_parallel, fem_sym_forces
from hybrid.kernels.mls_force import mls_internal_forces, mls_internal_forces_parallel

rng = np.random.default_rng(7)
out = {}
n = 3000
for name, fn, sym in (("sym", fem_sym_forces, True), ("bsr", fem_bsr_forces_parallel, False)):
    rows = []
    for i in range(n):
        if sym:
            rows.append(np.unique(np.concatenate([[i], rng.integers(i, n, rng.integers(3, 24))])))
        else:
            rows.append(np.unique(rng.integers(0, n, rng.integers(4, 24))))
    indptr = np.concatenate([[0], np.cumsum([len(r) for r in rows])]).astype(np.uint32)
    indices = np.concatenate(rows).astype(np.uint32)
    blocks = rng.uniform(-1e5, 1e5, 4 * len(indices))
    X = rng.uniform(0.0, 50.0, 2 * n)
    x = X + rng.uniform(-1e-2, 1e-2, 2 * n)
    v, f_ext = rng.uniform(-1.0, 1.0, 2 * n), rng.uniform(-1.0, 1.0, 2 * n)
    mass, damping = rng.uniform(0.5, 2.0, n), rng.uniform(0.0, 0.1, n)
    f, v_force = np.zeros(2 * n), np.zeros(2 * n)
    fn(indptr, indices, blocks, x, X, v, mass, damping, np.array([0.0, -9.81e-12]), f_ext, v_force, True, f)
    out[name] = f
nb, per, ng = 6, 400, 500
body_gp = np.arange(nb + 1, dtype=np.int64) * ng
counts = rng.integers(3, 40, nb * ng)
gp_ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
body_of_gp = np.repeat(np.arange(nb), ng)
gp_nbr = (np.repeat(body_of_gp, counts) * per + rng.integers(0, per, gp_ptr[-1])).astype(np.uint32)
gp_dphi = rng.uniform(-1.0, 1.0, (gp_ptr[-1], 2))
gp_w = rng.uniform(0.01, 0.1, nb * ng)
u = rng.uniform(-1e-3, 1e-3, (nb * per, 2))
model = np.array([0, 1, 0, 1, 0, 0], dtype=np.int64)
lam, mu = rng.uniform(1e3, 2e3, nb), rng.uniform(5e2, 1e3, nb)
for name, fn in (("mls", mls_internal_forces), ("mls_parallel", mls_internal_forces_parallel)):
    f, bad = np.zeros((nb * per, 2)), np.zeros(1, dtype=np.int64)
    fn(body_gp, gp_ptr, gp_nbr, gp_dphi, gp_w, model, lam, mu, u, f, bad)
    assert bad[0] == 0
    out[name] = f
np.savez(sys.argv[1], **out)
"""

#: processors numba may compile for, with the host's /proc/cpuinfo flags their code needs
_TARGETS = {"sandybridge": {"avx", "sse4_2", "popcnt"},
            "haswell": {"avx", "avx2", "fma", "bmi1", "bmi2", "f16c", "movbe", "abm"}}


def _host_flags():
    try:
        with open("/proc/cpuinfo") as f:
            return set(next(line for line in f if line.startswith("flags")).split(":", 1)[1].split())
    except (OSError, StopIteration):
        return set()


def _kernel_outputs(tmp_path, cpu):
    env = dict(os.environ)
    env["PYTHONPATH"] = ROOT + os.pathsep + env.get("PYTHONPATH", "")
    if cpu is not None:  # the processor's own features, not the host's; a cache of its own
        # (entries for another processor in hybrid's __pycache__ make the next host run compile)
        env.update(NUMBA_CPU_NAME=cpu, NUMBA_CPU_FEATURES="", NUMBA_CACHE_DIR=str(tmp_path / "numba_cache"))
    out = tmp_path / f"kernels_{cpu or 'host'}.npz"
    r = subprocess.run([sys.executable, "-c", _KERNELS, str(out)], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    import numpy as np

    with np.load(out) as d:
        return {k: d[k] for k in d.files}


@pytest.mark.parametrize("cpu", sorted(_TARGETS))
def test_force_kernels_same_bits_on_older_processors(tmp_path, cpu):
    import numpy as np

    if not _TARGETS[cpu] <= _host_flags():
        pytest.skip(f"this processor cannot run code compiled for {cpu}")
    host, other = _kernel_outputs(tmp_path, None), _kernel_outputs(tmp_path, cpu)
    assert np.array_equal(host["mls"], host["mls_parallel"])
    for k in host:
        d = np.flatnonzero(host[k].ravel() != other[k].ravel())
        assert len(d) == 0, (f"{k}: {len(d)} of {host[k].size} forces differ between the host and "
                             f"{cpu} (a fastmath flag?), first {host[k].ravel()[d[0]]!r} != {other[k].ravel()[d[0]]!r}")


def test_assert_same_results_reports_first_difference(tmp_path):
    import h5py
    import numpy as np

    a, b = tmp_path / "a.h5", tmp_path / "b.h5"
    for p, x in ((a, 0.0), (b, -0.0)):
        with h5py.File(p, "w") as f:
            f.attrs["case"] = "same"
            f.create_dataset("g/v", data=np.array([np.nan, 1.0, x]))
            f.create_group("stats").attrs["wall_time_s"] = 1.0 if p == a else 2.0
    with pytest.raises(AssertionError, match=r"dataset /g/v: 1 of 3 values differ, first at index \(2,\)"):
        assert_same_results(a, b)
    assert_same_results(a, b, ignore=("/g/v", "/stats/wall_time_s"))
    with pytest.raises(AssertionError, match="attribute 'wall_time_s' of /stats"):
        assert_same_results(a, b, ignore=("/g",))
    with h5py.File(b, "a") as f:
        f.attrs["extra"] = 1
    with pytest.raises(AssertionError, match=r"attributes of /: only in the second \['extra'\]"):
        assert_same_results(a, b, ignore=("/g",))


def test_run_threads_setting_gives_the_same_file(tmp_path):
    """``[run] threads = 2`` (numba's count and the meshfree threaded kernel) against 1."""
    import hybrid

    outs = []
    for n in (1, 2):
        case = deformable_case(duration=0.02)
        case["run"]["threads"] = n
        path = tmp_path / f"threads_{n}.toml"
        path.write_text(dumps(case))
        sc = hybrid.build_scene(str(path))
        assert sc.model.component("meshfree").parallel is (n == 2)
        env = dict(os.environ, NUMBA_NUM_THREADS="2")
        env["PYTHONPATH"] = ROOT + os.pathsep + env.get("PYTHONPATH", "")
        out = tmp_path / f"threads_{n}.h5"
        r = subprocess.run([sys.executable, "-m", "hybrid.cli", "run", str(path), "-o", str(out), "-q"],
                           cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        outs.append(out)
    assert_same_results(*outs, ignore=("/stats/wall_time_s", "/case"))


def test_parallel_bond_kernel_gives_the_serial_bits():
    """The bonds' laws in parallel, then forces and energies added in bond order."""
    import numpy as np

    import hybrid
    from hybrid.kernels.bonds import bond_forces, bond_forces_parallel

    sc = hybrid.build_scene(deformable_case(duration=0.02))
    sc.step(1200)  # the debris has hit, bonds are damaged, some broken
    it, st = sc.model.interface, sc.state.iface
    assert np.any(st["bond_hist"][:, 0] > 0)
    outs = []
    for kern in (bond_forces, bond_forces_parallel):
        arrs = {k: st[k].copy() for k in ("bond_hist", "bond_pn", "bond_ptan", "bond_len")}
        f = np.full_like(st["f"], 0.25)
        e = np.array([0.0, 1.5])
        kern(st["x"], it.seg, it.period, st["bond_pt"], st["bond_seg"], st["bond_law"], st["bond_gap0"],
             st["bond_xi0"], it.czm_k0, it.czm_p_lim, it.czm_delta_res, it.czm_p_res, it.czm_dD_f,
             it.czm_p_f, it.czm_magnitude, arrs["bond_hist"], arrs["bond_pn"], arrs["bond_ptan"],
             arrs["bond_len"], f, e)
        outs.append((f, e, arrs))
    (f1, e1, a1), (f2, e2, a2) = outs
    assert np.array_equal(f1, f2) and np.array_equal(e1, e2)
    for k in a1:
        assert np.array_equal(a1[k], a2[k], equal_nan=True), k
