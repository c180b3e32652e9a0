"""What ``hybrid study substrates`` measures on a result file of the ploughing scene.

Two stress profiles of the layer, in the frame of the indenter and averaged over the
frames of full-speed sliding, from the nodal Cauchy stress ``/nodes/grains/stress``:

- *lateral*: sigma_yy of the layer's nodes whose reference depth lies in
  :data:`BAND` (just inside the ploughed face), binned by their x distance to the indenter
  (minimum image, :data:`LATERAL_BIN` wide, over the whole period);
- *depth*: sigma_yy of the nodes within :data:`UNDER` of the indenter in x, binned by their
  reference y (:data:`DEPTH_BIN` wide) from the ploughed face to the base.

The error of a model is the relative L2 distance of its two profiles, concatenated, to the
reference's (:func:`profile_error`).  Damage: the node damage ``/nodes/grains/damage`` (a
bond's D on its nodes, the largest where several meet) of the layer's bonded nodes at the
last frame (:func:`damage_summary`).  numpy and h5py are imported inside the functions.
"""

__all__ = ["BAND", "UNDER", "LATERAL_BIN", "DEPTH_BIN", "HIST_BINS", "stress_profiles",
           "profile_error", "bonded_nodes", "damage_summary", "T_SLIDE"]

#: µm: reference depth band of the lateral profile (from the ploughed face y = 0)
BAND = (0.1, 0.5)
#: µm: half-width in x of the column of the depth profile
UNDER = 0.5
#: µm: bin widths of the lateral and depth profiles
LATERAL_BIN = 0.25
DEPTH_BIN = 0.2
#: µs: the indenter slides at full speed from this time (cases/plough.toml)
T_SLIDE = 0.07
#: damage histogram bin edges
HIST_BINS = (0.0, 1e-3, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0 - 1e-9, 1.0)


def _binned(key, value, edges):
    """Mean of ``value`` per bin of ``key``: (len(edges) - 1,) float, NaN where empty."""
    import numpy as np

    k = np.digitize(key, edges) - 1
    ok = (k >= 0) & (k < len(edges) - 1)
    s = np.bincount(k[ok], weights=value[ok], minlength=len(edges) - 1)
    n = np.bincount(k[ok], minlength=len(edges) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, s / np.maximum(n, 1), np.nan)


def stress_profiles(path, group="grains", indenter="indenter", t_from=T_SLIDE,
                    layer=(0.0, 2.0)):
    """The lateral and depth profiles of sigma_yy under the indenter, averaged over frames.

    Parameters
    ----------
    path : str
        Result file of the ploughing scene, with ``stress`` and ``displacement`` saved.
    group : str
        The layer's group.
    indenter : str
        The rigid indenter's body name.
    t_from : float, µs
        First time of the averaged frames.
    layer : (float, float), µm
        The layer's reference y range (the depth profile's extent).

    Returns
    -------
    dict
        ``x`` (n_x,) µm, bin centres of the lateral profile (x - x_indenter);
        ``lateral`` (n_x,) MPa; ``y`` (n_y,) µm, bin centres of the depth profile;
        ``depth`` (n_y,) MPa; ``frames`` (int), the number of frames averaged.
    """
    import h5py
    import numpy as np
    import tomllib

    with h5py.File(path, "r") as f:
        L = float(tomllib.loads(f.attrs["case"])["run"]["periodic_x"])
        t = f["time"][:]
        sel = np.nonzero(t >= t_from - 1e-12)[0]
        if len(sel) == 0:
            raise ValueError(f"{path}: no frame at t >= {t_from} µs")
        g = f[f"nodes/{group}"]
        ref = g["reference_position"][:]
        u = g["displacement"][sel[0]:sel[-1] + 1]
        syy = g["stress"][sel[0]:sel[-1] + 1, :, 1]
        xi = f[f"bodies/{indenter}/position"][sel[0]:sel[-1] + 1, 0]
    x = ref[None, :, 0] + u[:, :, 0] - xi[:, None]
    x -= L * np.round(x / L)
    y_ref = np.broadcast_to(ref[None, :, 1], x.shape)
    ex = np.arange(-0.5 * L, 0.5 * L + 1e-9, LATERAL_BIN)
    band = (y_ref >= layer[0] + BAND[0]) & (y_ref < layer[0] + BAND[1])
    lateral = _binned(x[band], syy[band], ex)
    ey = np.arange(layer[0], layer[1] + 1e-9, DEPTH_BIN)
    col = np.abs(x) < UNDER
    depth = _binned(y_ref[col], syy[col], ey)
    return {"x": 0.5 * (ex[1:] + ex[:-1]), "lateral": lateral,
            "y": 0.5 * (ey[1:] + ey[:-1]), "depth": depth, "frames": int(len(sel))}


def profile_error(prof, ref):
    """Relative L2 distance of two sets of profiles (lateral and depth concatenated).

    ``e = sqrt(sum_k (s_k - r_k)^2 / sum_k r_k^2)`` over the bins k that both fill.

    Parameters
    ----------
    prof, ref : dict
        :func:`stress_profiles` of a model and of the reference (same bins).

    Returns
    -------
    dict
        ``stress_error`` (both profiles), ``lateral_error``, ``depth_error`` (each alone),
        dimensionless; NaN when no bin is shared.
    """
    import numpy as np

    def rel(a, b):
        ok = np.isfinite(a) & np.isfinite(b)
        den = float(np.sum(b[ok] ** 2))
        return float(np.sqrt(np.sum((a[ok] - b[ok]) ** 2) / den)) if ok.any() and den > 0 else float("nan")

    a = np.concatenate([prof["lateral"], prof["depth"]])
    b = np.concatenate([ref["lateral"], ref["depth"]])
    return {"stress_error": rel(a, b), "lateral_error": rel(prof["lateral"], ref["lateral"]),
            "depth_error": rel(prof["depth"], ref["depth"])}


def bonded_nodes(case, group="grains"):
    """Which nodes of a meshfree group carry a bond at t = 0 (their damage is a bond's).

    Parameters
    ----------
    case : hybrid.Case or dict
    group : str

    Returns
    -------
    (N,) bool, in the order of ``/nodes/<group>`` of the case's result file
    """
    import numpy as np

    import hybrid

    scene = hybrid.build_scene(case)
    iface, st = scene.model.interface, scene.state.iface
    mark = np.zeros(iface.n_points)
    if "bond_pt" in st and len(st["bond_pt"]):
        mark[st["bond_pt"]] = 1.0
        seg = iface.seg[st["bond_seg"]]
        mark[seg[:, 0]] = 1.0
        mark[seg[:, 1]] = 1.0
    comp = scene.model.component("meshfree")
    d = comp.node_damage(mark[comp.point_offset:comp.point_offset + comp.n_boundary])
    return np.asarray(d[group]) > 0.5


def damage_summary(path, bonded, group="grains", base_y=2.0, h=0.2):
    """Damage of the layer's bonded nodes at the last frame.

    Parameters
    ----------
    path : str
        Result file with ``damage`` saved.
    bonded : (N,) bool
        :func:`bonded_nodes` of its case.
    group : str
    base_y : float, µm
        Reference y of the layer's face at the base: nodes within ``h / 2`` of it are the
        base interface's.
    h : float, µm
        The layer's node spacing.

    Returns
    -------
    dict
        ``mean_D`` (all bonded nodes), ``mean_D_base`` (those at the base interface),
        ``broken_fraction`` (D = 1), ``hist`` (counts in :data:`HIST_BINS`), ``D`` (the
        bonded nodes' damage, (n,) float), ``D_nodes`` ((N,) float, NaN where not bonded)
        and ``ejected`` (grains).
    """
    import h5py
    import numpy as np

    with h5py.File(path, "r") as f:
        D = f[f"nodes/{group}/damage"][-1]
        ref = f[f"nodes/{group}/reference_position"][:]
        ejected = int(f["wear/ejected"][-1]) if "wear/ejected" in f else 0
    D_nodes = np.where(bonded, D, np.nan)
    D = D[bonded]
    at_base = np.abs(ref[bonded, 1] - base_y) < 0.5 * h
    hist, _ = np.histogram(D, bins=np.array(HIST_BINS))
    mean_base = float(D[at_base].mean()) if at_base.any() else float("nan")
    return {"mean_D": float(D.mean()), "mean_D_base": mean_base,
            "broken_fraction": float(np.mean(D >= 1.0 - 1e-9)), "hist": hist, "D": D, "D_nodes": D_nodes,
            "ejected": ejected}
