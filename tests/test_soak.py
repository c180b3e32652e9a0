"""Soak: the wear demo killed five times at random moments and resumed each time ends with
the result file of an uninterrupted run, bit for bit (slow: two demo runs, about 5 min on
two cores, the reference beside the interrupted one)."""

import os
import random
import subprocess
import sys
import time

import h5py
import pytest

from hybrid.io.checkpoint import checkpoint_path, read_position
from tests.helpers import assert_same_results
from tests.helpers import result_frames as _frames

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _cmd(case, out, *extra):
    return [sys.executable, "-m", "hybrid.cli", "run", case, "-o", out, "-q", *extra]


@pytest.mark.slow
def test_soak_wear_demo_killed_five_times(tmp_path):
    text = open(os.path.join(ROOT, "cases/wear_demo.toml")).read()
    assert "\n[run]\n" in text
    text = text.replace("\n[run]\n", "\n[run]\ncheckpoint_interval = 0.05\n", 1)
    case = tmp_path / "wear_demo.toml"
    case.write_text(text)
    ref, out = str(tmp_path / "ref.h5"), str(tmp_path / "soak.h5")
    reference = subprocess.Popen(_cmd(str(case), ref), cwd=ROOT, stderr=subprocess.PIPE, text=True)
    rng = random.Random(20261215)
    # five moments spread over the whole run (approach, load ramp, sliding, bonds breaking,
    # ejections): a frame count to reach, then a random fraction of a frame's wall time
    targets = sorted(rng.sample(range(3, 105), 5))
    kills = []
    for k, target in enumerate(targets):
        p = subprocess.Popen(_cmd(str(case), out, *(["--resume"] if k else [])), cwd=ROOT,
                             stderr=subprocess.PIPE, text=True)
        t0 = time.time()
        while _frames(out) < target or read_position(checkpoint_path(out)) is None:
            assert p.poll() is None, p.stderr.read()
            assert time.time() - t0 < 900
            time.sleep(0.05)
        time.sleep(rng.uniform(0.0, 2.0))
        assert p.poll() is None, "the run ended before it was killed"
        p.kill()
        p.wait()
        with h5py.File(out, "r") as f:  # plain h5py after every kill
            kills.append((len(f["time"]), read_position(checkpoint_path(out))["frames"]))
    r = subprocess.run(_cmd(str(case), out, "--resume"), cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert reference.wait() == 0, reference.stderr.read()
    print("frames in the file / in the checkpoint at each kill:", kills)
    assert len({k[0] for k in kills}) == 5 and all(n >= t for (n, _), t in zip(kills, targets))
    assert_same_results(ref, out)
