"""A checkpoint is one write of the State, and resuming from it is bit for bit."""

import numpy as np

import hybrid
from hybrid.io.checkpoint import load_checkpoint, save_checkpoint


def _compare(a, b):
    aa, bb = a.arrays(), b.arrays()
    assert set(aa) == set(bb)
    for k in aa:
        np.testing.assert_array_equal(aa[k], bb[k], err_msg=k)
    assert a.scalars() == b.scalars()


def test_checkpoint_resume_bit_for_bit_demo(tmp_path):
    sc = hybrid.build_scene("cases/demo.toml")
    sc.step(300)
    path = tmp_path / "c.h5"
    save_checkpoint(path, sc)
    sc.step(700)
    back = load_checkpoint(path)
    assert back.state.step == 300
    back.step(700)
    _compare(sc.state, back.state)


def test_checkpoint_resume_bit_for_bit_bonded(tmp_path):
    from tests.test_wear import _row_of_grains

    sc = hybrid.build_scene(_row_of_grains())
    sc.step(150)
    save_checkpoint(tmp_path / "c.h5", sc)
    sc.step(400)
    back = load_checkpoint(tmp_path / "c.h5")
    back.step(400)
    _compare(sc.state, back.state)
    assert np.any(sc.state.iface["bond_hist"][:, 0] > 0)  # damage happened after the checkpoint
