"""Small builders of case dicts shared by the tests."""

import copy
import os

import numpy as np


def rigid_case(bodies, contacts, duration=1e-3, dt="auto", dt_safety=0.1, output_interval=None,
               periodic_x=None, loads=(), density=2700.0, gravity=(0.0, 0.0), output=None):
    run = {"duration": duration, "dt": dt, "dt_safety": dt_safety}
    if output_interval is not None:
        run["output_interval"] = output_interval
    if periodic_x is not None:
        run["periodic_x"] = periodic_x
    if gravity != (0.0, 0.0):
        run["gravity"] = list(gravity)
    case = {
        "run": run,
        "materials": {"rock": {"model": "rigid", "density": density}},
        "bodies": [dict({"model": "rigid", "material": "rock"}, **b) for b in bodies],
        "contacts": list(contacts),
    }
    if loads:
        case["loads"] = list(loads)
    if output:
        case["output"] = output
    return copy.deepcopy(case)


def mc(a, b, k_n=1e6, mu=0.3, **kw):
    return dict({"between": [a, b], "law": "mohr-coulomb", "k_n": k_n, "mu": mu}, **kw)


def _first_value_difference(a, b):
    """None when ``a`` and ``b`` (dataset or attribute values) are the same, else why not:
    type, shape, dtype, then values (NaN equal to NaN, -0.0 not equal to 0.0)."""
    if isinstance(a, (bytes, str)) or isinstance(b, (bytes, str)):
        if type(a) is type(b) and a == b:
            return None
        if type(a) is not type(b):
            return f"{type(a).__name__} != {type(b).__name__}"
        k = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
        return f"strings differ from character {k}: {a[max(0, k - 20):k + 40]!r} != {b[max(0, k - 20):k + 40]!r}"
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return f"shape {a.shape} != {b.shape}"
    if a.dtype != b.dtype:
        return f"dtype {a.dtype} != {b.dtype}"
    if a.dtype.kind in "fc":
        same = (a == b) | (np.isnan(a) & np.isnan(b))
        if a.dtype.kind == "f":
            same &= np.isnan(a) | (np.signbit(a) == np.signbit(b))
    elif a.dtype.kind == "V":  # compound: compare the bytes of each element
        same = np.array([x.tobytes() == y.tobytes() for x, y in zip(a.ravel(), b.ravel())],
                        dtype=bool).reshape(a.shape)
    else:
        same = np.asarray(a == b, dtype=bool)
        if same.shape != a.shape:  # object arrays compared element by element
            same = np.array([x == y for x, y in zip(a.ravel(), b.ravel())], dtype=bool).reshape(a.shape)
    if same.all():
        return None
    k = np.unravel_index(int(np.flatnonzero(~same.ravel())[0]), a.shape) if a.shape else ()
    n = int((~same).sum())
    va, vb = (v.item() if a.dtype.kind in "biufc" else v for v in (a[k], b[k]))
    return f"{n} of {a.size} values differ, first at index {tuple(int(i) for i in k)}: {va!r} != {vb!r}"


def _only(ka, kb):
    a, b = sorted(set(ka) - set(kb)), sorted(set(kb) - set(ka))
    return ", ".join(([f"only in the first {a}"] if a else []) + ([f"only in the second {b}"] if b else []))


def assert_same_results(path_a, path_b, ignore=("/stats/wall_time_s",)):
    """Assert that two HDF5 result files hold the same groups, datasets and attributes, bit for
    bit; raise AssertionError naming the first difference.

    Every group and dataset is visited in sorted order from the root; for each, its attributes
    are compared first, then (datasets) shape, dtype and values -- NaN equals NaN, -0.0 does
    not equal 0.0, strings compare as strings -- or (groups) the names of its members.

    Parameters
    ----------
    path_a, path_b : str or path-like
    ignore : iterable of str
        Absolute names not compared: ``"/group/dataset"`` skips that object and everything
        under it, ``"/group/attr"`` the attribute ``attr`` of ``/group`` (root attributes:
        ``"/attr"``).  The default skips the run's wall time.
    """
    import h5py

    ignore = {"/" + p.strip("/") for p in ignore}

    def skipped(name):
        return any(name == p or name.startswith(p + "/") for p in ignore)

    def child(parent, key):
        return f"{parent.rstrip('/')}/{key}"

    def walk(ga, gb, name):
        ka = sorted(k for k in ga.attrs.keys() if not skipped(child(name, k)))
        kb = sorted(k for k in gb.attrs.keys() if not skipped(child(name, k)))
        if ka != kb:
            return f"attributes of {name}: {_only(ka, kb)}"
        for k in ka:
            d = _first_value_difference(ga.attrs[k], gb.attrs[k])
            if d:
                return f"attribute {k!r} of {name}: {d}"
        if isinstance(ga, h5py.Dataset) or isinstance(gb, h5py.Dataset):
            if not (isinstance(ga, h5py.Dataset) and isinstance(gb, h5py.Dataset)):
                return f"{name}: {type(ga).__name__} in the first, {type(gb).__name__} in the second"
            if ga.shape != gb.shape:
                return f"dataset {name}: shape {ga.shape} != {gb.shape}"
            if ga.dtype != gb.dtype:
                return f"dataset {name}: dtype {ga.dtype} != {gb.dtype}"
            d = _first_value_difference(ga[()], gb[()])
            return f"dataset {name}: {d}" if d else None
        ma = sorted(k for k in ga.keys() if not skipped(child(name, k)))
        mb = sorted(k for k in gb.keys() if not skipped(child(name, k)))
        if ma != mb:
            return f"members of {name}: {_only(ma, mb)}"
        for k in ma:
            d = walk(ga[k], gb[k], child(name, k))
            if d:
                return d
        return None

    with h5py.File(path_a, "r") as fa, h5py.File(path_b, "r") as fb:
        diff = walk(fa, fb, "/")
    if diff:
        raise AssertionError(f"{os.fspath(path_a)} and {os.fspath(path_b)} differ: {diff}")


def result_frames(path):
    """Frames in a result file, read with plain h5py (-1: no file yet, or not readable)."""
    import h5py

    try:
        with h5py.File(path, "r") as f:
            return len(f["time"])
    except (OSError, KeyError):
        return -1


def restored(scene, path):
    """The scene saved to a checkpoint at ``path`` and loaded back (a resumed run's start)."""
    from hybrid.io.checkpoint import load_checkpoint, save_checkpoint

    save_checkpoint(path, scene)
    return load_checkpoint(path)


def assert_same_state(a, b):
    """Two scenes at the same step, time and step size with every state array bit for bit."""
    assert a.state.step == b.state.step and a.state.t == b.state.t and a.state.dt == b.state.dt
    sa, sb = a.state.arrays(), b.state.arrays()
    assert sa.keys() == sb.keys()
    for k in sa:
        assert np.array_equal(sa[k], sb[k]), k
