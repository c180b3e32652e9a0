"""The engine's kernels give the same numbers interpreted (NUMBA_DISABLE_JIT=1) and compiled."""

import json
import os
import subprocess
import sys

import numpy as np

_SCRIPT = r"""
import json, sys
import numpy as np
import hybrid
from tests.test_wear import _row_of_grains
out = {}
r = hybrid.verify.impacts.flat_impact(a=2.0, spacing=0.5, dt_safety=0.2)
out["flat"] = [r["duration"], r["rebound"], r["steps"]]
sc = hybrid.build_scene(_row_of_grains())
sc.step(60)
out["bonded_q"] = sc.state.comp[0]["q"].ravel().tolist()
out["bonded_D"] = sc.state.iface["bond_hist"][:, 0].tolist()
print(json.dumps(out))
"""


def _run(nojit):
    env = dict(os.environ)
    if nojit:
        env["NUMBA_DISABLE_JIT"] = "1"
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    r = subprocess.run([sys.executable, "-c", "import hybrid.verify.impacts\n" + _SCRIPT], cwd=root, env=env,
                       capture_output=True, text=True, check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_kernels_same_without_jit():
    a, b = _run(False), _run(True)
    np.testing.assert_allclose(a["flat"], b["flat"], rtol=1e-12)
    np.testing.assert_allclose(a["bonded_q"], b["bonded_q"], rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(a["bonded_D"], b["bonded_D"], rtol=1e-9, atol=1e-12)
