"""The compiled kernels are cached per version of the package's numba sources.

Numba checks only the source file of the function it compiled, so a kernel that inlines a
function of another module kept its old machine code when only that module changed (found
when `contact_geometry.tributary` changed under `contact_forces.mohr_coulomb_forces`).
`hybrid/_kernel_cache.py` keys the cache folder on a hash of every module that uses numba.
"""

import os

import numba

import hybrid  # noqa: F401  (configures the cache)
from hybrid._kernel_cache import configure, kernel_source_hash


def _tree(tmp_path, kernel="x = 1\n", other="y = 2\n"):
    (tmp_path / "pkg").mkdir(exist_ok=True)
    (tmp_path / "pkg" / "k.py").write_text("from numba import njit\n" + kernel)
    (tmp_path / "pkg" / "plain.py").write_text(other)
    return str(tmp_path / "pkg")


def test_the_hash_follows_the_numba_modules_only(tmp_path):
    root = _tree(tmp_path)
    h0 = kernel_source_hash(root)
    assert h0 == kernel_source_hash(root)
    _tree(tmp_path, other="y = 3\n")  # a module without numba: same kernels
    assert kernel_source_hash(root) == h0
    _tree(tmp_path, kernel="x = 2\n")  # an inlined helper changed: a new cache
    assert kernel_source_hash(root) != h0


def test_import_points_numba_at_the_folder_of_these_sources(tmp_path, monkeypatch):
    from hybrid.kernels import contact_forces

    assert numba.config.CACHE_DIR.endswith("kernels-" + kernel_source_hash())
    assert contact_forces.mohr_coulomb_forces._cache._cache_path.startswith(numba.config.CACHE_DIR)
    old = numba.config.CACHE_DIR
    try:
        monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
        path = configure(_tree(tmp_path))
        assert path == os.path.join(str(tmp_path / "mine"), "kernels-" + kernel_source_hash(_tree(tmp_path)))
        assert os.path.isdir(path) and numba.config.CACHE_DIR == path
        assert os.environ["NUMBA_CACHE_DIR"] == path
        # a worker process inherits the variable: its own import keeps the folder, not nested
        assert configure(_tree(tmp_path)) == path
    finally:
        numba.config.CACHE_DIR = old


def test_import_hybrid_does_not_import_numba():
    """A sweep's worker sets NUMBA_NUM_THREADS after ``import hybrid``: numba must start
    later (it refuses another thread count once its pool is up)."""
    import subprocess
    import sys

    code = "import sys, hybrid; print('numba' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "False"
