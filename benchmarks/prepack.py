"""Pre-packing the debris layer with pymunk: how much of the compaction stage it saves, and
whether the packed state is the same.

    python benchmarks/prepack.py -o DIR [--seeds 3 4 5] [--workers 2] [--thick --approach 1.2 | --wear]

For each seed, two runs of the wear demo's first stages (cases/wear_demo.toml):

* ``std-sS``: the demo as it is: the workpiece approaches the layer under 5 % of the load,
  at most 6 m/s (0 - 0.35 µs), the load is ramped to p_n L_x (0.35 - 0.6 µs) and held;
* ``pp-sS``: the same case with ``[prepack]`` (the layer packed against the matrix by
  pymunk's impulse solver, hybrid/generate/prepack.py) and its stages moved earlier:
  ``--approach-prepacked`` (0.05 µs) at 5 % of the load, the same 0.25 µs ramp, then held.

With ``--thick``, a layer of the paper's depth in debris sizes (``thick-std-sS``,
``thick-pp-sS``): the period doubled (32 µm), the debris layer 10 µm deep instead of 3 (five
median sizes, as the paper's 50 µm of 10 µm debris), the workpiece lowered by 7 µm, the
loads doubled with the period, and the matrix grains rigid (still bonded to each other and
to the FEM base: at 3.4 MPa the cobalt matrix strains by 0.2 %, and the debris' packing is
the question, not the matrix); give it a longer ``--approach`` (the layer closes by more).

Both stop ``--hold`` (0.05 µs) after the ramp, before sliding, the workpiece's x held still
throughout (as the demo holds it until its sliding ramp). Measured on every frame:
the workpiece's height and normal speed, the debris' kinetic energy; and at the end of each
stage (``jam``: the end of the approach; ``load``: full load, after the hold) the layer's
solid fraction between the workpiece and the matrix's lower envelope, the debris'
coordination (contacts between debris per debris, ``z_debris``; with the walls,
``z_total``) and the rattlers (debris with fewer than two contacts), with boundaries within
``--touch`` (0.005 µm, 2 % of the node spacing) counted as contacts
(`hybrid.generate.metrics.packing`). The jam time is the first frame after which the
workpiece's normal speed stays below ``--jam-speed`` (0.3 m/s, 5 % of the limiter's band)
to the end of the approach. The pre-packed layer is also measured as the solver left it
(frame 0). Writes DIR/prepack.csv (one row per run and stage) and DIR/prepack.png (the
workpiece's height and the debris' kinetic energy against time, both variants). Nothing
here is a test: CPU times are those of the machine it runs on.

With ``--wear`` it runs instead the whole wear demo (2 µs) at each seed as it is
(``wear-std-sS``) and pre-packed (``wear-pp-sS``: 0.05 µs of approach, the same ramp, the
sliding ramp and everything after moved ``--shift`` (0.3 µs) earlier, 0.3 µs shorter), and
compares them at the same time after the start of sliding: first ejection, steady wear
rate, final h_w and h_d, mean damage, roughness, energy ledger, CPU time, and the RMS
difference of h_w(t) and h_d(t) between the two runs of a seed beside the seed-to-seed
spread of the generated runs. Writes DIR/prepack_wear.csv and DIR/prepack_wear.png.
"""

import argparse
import copy
import csv
import os
import sys
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)
sys.path.insert(0, HERE)

COLUMNS = ["name", "seed", "prepack", "stage", "time_us", "jam_time_us", "fraction", "height_um",
           "z_debris", "z_total", "rattlers", "n_debris", "workpiece_speed_ms", "debris_ke",
           "cpu_time_s", "steps", "prepack_steps", "prepack_s", "status", "error"]
APPROACH, RAMP = 0.35, 0.25  # µs, the demo's stages
#: the thick layer: the period doubled, the debris layer 7 µm deeper (10 µm, five median
#: debris sizes: the paper's 50 µm of 10 µm debris)
THICK_PERIOD, THICK_DEPTH = 32.0, 7.0


def demo_tables(seed, prepacked, approach, hold, thick=False):
    """The wear demo's case tables, its approach ``approach`` µs long, up to ``hold`` µs
    after its load ramp; ``thick``: the thick layer (module docstring)."""
    with open(os.path.join(ROOT, "cases", "wear_demo.toml"), "rb") as fh:
        t = tomllib.load(fh)
    t = copy.deepcopy(t)
    t["run"]["seed"] = int(seed)
    t["run"]["duration"] = approach + RAMP + hold
    t["run"]["output_interval"] = 0.005
    loads = [ld for ld in t["loads"] if ld.get("body") == "workpiece"]
    force = next(ld for ld in loads if "force_table" in ld)
    assert force["force_table"] == [[0.0, 0.0, 2.72], [APPROACH, 0.0, 2.72], [APPROACH + RAMP, 0.0, 54.4]]
    scale = 1.0
    if thick:
        scale = THICK_PERIOD / t["run"]["periodic_x"]
        t["run"]["periodic_x"] = THICK_PERIOD
        t["materials"]["cobalt_rigid"] = {"model": "rigid", "density": t["materials"]["cobalt_grain"]["density"]}
        for b in t["bodies"]:
            x0, y0, x1, y1 = b["rectangle"]
            b["rectangle"] = [x0, y0, THICK_PERIOD, y1]
            if b["name"] == "workpiece":
                b["rectangle"] = [x0, y0 - THICK_DEPTH, THICK_PERIOD, y1 - THICK_DEPTH]
        for g in t["generators"]:
            if g["kind"] == "voronoi-matrix":
                g["model"], g["material"] = "rigid", "cobalt_rigid"
            else:
                g["y"] = [g["y"][0] - THICK_DEPTH, g["y"][1]]
        damper = next(ld for ld in loads if "damper" in ld)
        damper["damper"] = [0.0, damper["damper"][1] * scale]
    force["force_table"] = [[0.0, 0.0, 2.72 * scale], [approach, 0.0, 2.72 * scale],
                            [approach + RAMP, 0.0, 54.4 * scale]]
    # no sliding here: the workpiece's x held still throughout, as the demo holds it until
    # its sliding ramp (and the packing solver holds the pusher's)
    vel = next(ld for ld in loads if "velocity_table" in ld)
    assert vel["velocity_table"][:2] == [[0, 0, "free"], [0.65, 0, "free"]]
    t["loads"] = [ld for ld in t["loads"] if ld is not vel] + [{"body": "workpiece", "velocity": [0.0, "free"]}]
    if prepacked:
        t["prepack"] = {"group": "debris", "against": "grains", "pusher": "workpiece"}
    return t


def wear_tables(seed, prepacked, shift):
    """The whole wear demo at ``seed``; pre-packed: its stages ``shift`` µs earlier."""
    with open(os.path.join(ROOT, "cases", "wear_demo.toml"), "rb") as fh:
        t = tomllib.load(fh)
    t = copy.deepcopy(t)
    t["run"]["seed"] = int(seed)
    if prepacked:
        t["run"]["duration"] = round(t["run"]["duration"] - shift, 12)
        for ld in t["loads"]:
            if "force_table" in ld:
                assert ld["force_table"] == [[0.0, 0.0, 2.72], [APPROACH, 0.0, 2.72], [APPROACH + RAMP, 0.0, 54.4]]
                ld["force_table"] = [[0.0, 0.0, 2.72], [round(APPROACH - shift, 12), 0.0, 2.72],
                                     [round(APPROACH + RAMP - shift, 12), 0.0, 54.4]]
            if "velocity_table" in ld:
                assert ld["velocity_table"] == [[0, 0, "free"], [0.65, 0, "free"], [0.75, 50, "free"]]
                ld["velocity_table"] = [[0, 0, "free"], [round(0.65 - shift, 12), 0, "free"],
                                        [round(0.75 - shift, 12), 50, "free"]]
        t["prepack"] = {"group": "debris", "against": "grains", "pusher": "workpiece"}
    return t


def wear_main(a):
    """``--wear``: the whole demo, pre-packed against as generated (module docstring)."""
    from model_changes import point_row

    from hybrid.sweep import run_points

    points = []
    for s in a.seeds:
        points.append((f"wear-std-s{s}", wear_tables(s, False, a.shift)))
        points.append((f"wear-pp-s{s}", wear_tables(s, True, a.shift)))
    rows = run_points(points, a.out, workers=a.workers)
    got = {}
    for (name, _), r in zip(points, rows):
        if r["status"] == "failed":
            print(f"{name} failed: {r['error']}")
            continue
        m = point_row(r["result"])
        if "-pp-" in name:  # the same time after the start of sliding as the generated run
            m["t"] = m["t"] + a.shift
            m["first_ejection_us"] += a.shift
        got[name] = m
    cols = ["name", "seed", "prepack", "first_ejection_us", "steady_rate_um_per_us", "h_w_um", "h_d_um",
            "mean_damage", "Ra", "Rq", "balance_error", "steps", "cpu_time_s", "rms_h_w_um", "rms_h_d_um"]
    table = []
    for s in a.seeds:
        std, pp = got.get(f"wear-std-s{s}"), got.get(f"wear-pp-s{s}")
        for name, m in ((f"wear-std-s{s}", std), (f"wear-pp-s{s}", pp)):
            if m is None:
                continue
            row = {c: m.get(c, "") for c in cols}
            row.update(name=name, seed=s, prepack="-pp-" in name)
            if "-pp-" in name and std is not None:  # over the generated run's sliding frames
                keep = std["t"] >= APPROACH + RAMP + 0.05 - 1e-9
                for key in ("h_w", "h_d"):
                    mine = np.interp(std["t"][keep], m["t"], m[f"{key}_t"])
                    row[f"rms_{key}_um"] = float(np.sqrt(np.mean((mine - std[f"{key}_t"][keep]) ** 2)))
            table.append(row)
    stds = [got[f"wear-std-s{s}"] for s in a.seeds if f"wear-std-s{s}" in got]
    if len(stds) > 1:  # the generated runs' own spread between seeds, on the same frames
        keep = stds[0]["t"] >= APPROACH + RAMP + 0.05 - 1e-9
        for key in ("h_w", "h_d"):
            pairs = [np.sqrt(np.mean((x[f"{key}_t"][keep] - y[f"{key}_t"][keep]) ** 2))
                     for i, x in enumerate(stds) for y in stds[i + 1:]]
            print(f"seed-to-seed RMS difference of {key} (generated runs): "
                  + ", ".join(f"{v:.3f}" for v in pairs) + " um")
    path = os.path.join(a.out, "prepack_wear.csv")
    _write_csv(path, cols, table)
    print(f"{'run':>13} {'1st out':>7} {'rate':>6} {'h_w':>6} {'h_d':>6} {'mean D':>6} {'Ra':>6} {'ledger':>8} "
          f"{'CPU s':>6} {'rms h_w':>7} {'rms h_d':>7}")
    for r in table:
        f = lambda v, spec: format(v, spec) if isinstance(v, float) else format(str(v), ">" + spec.split(".")[0])  # noqa: E731
        print(f"{r['name']:>13} {f(r['first_ejection_us'], '7.2f')} {f(r['steady_rate_um_per_us'], '6.2f')} "
              f"{f(r['h_w_um'], '6.2f')} {f(r['h_d_um'], '6.2f')} {f(r['mean_damage'], '6.3f')} {f(r['Ra'], '6.3f')} "
              f"{f(r['balance_error'], '8.1e')} {f(float(r['cpu_time_s'] or 0), '6.0f')} "
              f"{f(r['rms_h_w_um'], '7.3f')} {f(r['rms_h_d_um'], '7.3f')}")
    _plot_wear(got, a.seeds, os.path.join(a.out, "prepack_wear.png"))
    print(f"wrote {path} and {os.path.join(a.out, 'prepack_wear.png')}")


def _write_csv(path, columns, rows):
    """Rows of dicts as a CSV, floats to 6 significant digits."""
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, columns)
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})


def _plot_wear(got, seeds, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for j, s in enumerate(seeds):
        for name, style in ((f"wear-std-s{s}", "--"), (f"wear-pp-s{s}", "-")):
            if name in got:
                m = got[name]
                label = f"seed {s}, " + ("pre-packed" if "-pp-" in name else "as generated")
                ax[0].plot(m["t"], m["h_w_t"], style, color=f"C{j}", label=label)
                ax[1].plot(m["t"], m["h_d_t"], style, color=f"C{j}", label=label)
    for k, what in enumerate(("h_w (wear level)", "h_d (damage level)")):
        ax[k].set_xlabel("t (µs; pre-packed runs moved by the shift: sliding starts at 0.65)")
        ax[k].set_title(what, fontsize=9)
        ax[k].axvline(0.65, color="0.5", ls=":", lw=1)
    ax[0].set_ylabel("depth below the initial mean surface (µm)")
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _frame_polygons(res, k):
    """Debris polygons, the workpiece's and the matrix's triangles at frame k."""
    debris = [res.rigid_frame(b, k)[0] for b in res.rigid if b.startswith("debris_")]
    work = [res.rigid_frame("workpiece", k)[0]]
    if "grains" in res.groups:  # meshfree grains: their triangles
        g = res.group("grains")
        x, _, active = res.group_frame("grains", k)
        return debris, work, list(res.unwrap(x, g["cells"][np.all(active[g["cells"]], axis=1)]))
    return debris, work, [res.rigid_frame(b, k)[0] for b in res.rigid if b.startswith("grains_")]


def analyse(path, end_approach, touch, jam_speed, step):
    """Per-frame traces and the packing at the jam and at full load of one result file."""
    from hybrid.generate.metrics import packing
    from hybrid.io.frames import open_result

    with open_result(path) as res:
        t = res.time
        wp = res.f["bodies/workpiece"]
        y = wp["position"][: len(t), 1]
        vy = wp["velocity"][: len(t), 1]
        names = [b for b in res.rigid if b.startswith("debris_")]
        ke = np.zeros(len(t))
        for b in names:
            g = res.f[f"bodies/{b}"]
            v = g["velocity"][: len(t)]
            ke += 0.5 * np.sum(v * v, axis=1)  # per unit mass: a speed measure (m^2/s^2)
        ke /= len(names)
        app = np.flatnonzero(t <= end_approach + 1e-9)
        fast = app[np.abs(vy[app]) >= jam_speed]
        k_jam = int(app[-1]) if len(fast) == 0 else min(int(fast[-1]) + 1, int(app[-1]))
        k_jam = 0 if len(fast) == 0 else k_jam
        out = {"t": t, "y": y, "vy": vy, "ke": ke, "t_jam": float(t[k_jam])}
        for stage, k in (("start", 0), ("jam", k_jam), ("load", len(t) - 1)):
            deb, work, tri = _frame_polygons(res, k)
            m = packing(deb, work, tri, res.period, touch, step)
            out[stage] = dict(m, time_us=float(t[k]), workpiece_speed_ms=float(abs(vy[k])), debris_ke=float(ke[k]))
        if res.has("prepack"):
            out["prepack"] = dict(res.f["prepack"].attrs)
        out["steps"] = int(res.f["stats"].attrs.get("steps", 0)) if res.has("stats") else 0
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--seeds", type=int, nargs="+", default=[3, 4, 5])
    ap.add_argument("--approach", type=float, default=APPROACH, help="µs of approach as generated")
    ap.add_argument("--approach-prepacked", type=float, default=0.05, help="µs of approach when pre-packed")
    ap.add_argument("--thick", action="store_true", help="the thick layer (module docstring)")
    ap.add_argument("--hold", type=float, default=0.05, help="µs at full load after the ramp")
    ap.add_argument("--touch", type=float, default=0.005, help="µm: boundaries this close are in contact")
    ap.add_argument("--jam-speed", type=float, default=0.3, help="m/s")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--wear", action="store_true", help="the whole demo (module docstring)")
    ap.add_argument("--shift", type=float, default=0.3, help="µs the pre-packed demo's stages move (--wear)")
    a = ap.parse_args(argv)
    if a.wear:
        os.makedirs(a.out, exist_ok=True)
        return wear_main(a)
    from hybrid.sweep import run_points

    os.makedirs(a.out, exist_ok=True)
    points = []
    for s in a.seeds:
        tag = "thick-" if a.thick else ""
        points.append((f"{tag}std-s{s}", demo_tables(s, False, a.approach, a.hold, a.thick)))
        points.append((f"{tag}pp-s{s}", demo_tables(s, True, a.approach_prepacked, a.hold, a.thick)))
    rows = run_points(points, a.out, workers=a.workers)
    table, traces = [], {}
    for (name, tables), r in zip(points, rows):
        seed, pre = int(tables["run"]["seed"]), "prepack" in tables
        base = {"name": name, "seed": seed, "prepack": pre, "status": r["status"], "error": r.get("error") or "",
                "cpu_time_s": r.get("cpu_time_s", "")}
        if r["status"] == "failed":
            table.append(base)
            continue
        end = a.approach_prepacked if pre else a.approach
        m = analyse(r["result"], end, a.touch, a.jam_speed, 0.05)
        traces[name] = m
        pk = m.get("prepack", {})
        for stage in ("start", "jam", "load"):
            s = m[stage]
            table.append(dict(base, stage=stage, time_us=s["time_us"], jam_time_us=m["t_jam"],
                              fraction=s["fraction"], height_um=s["height"], z_debris=s["z_debris"],
                              z_total=s["z_total"], rattlers=s["rattlers"], n_debris=s["n"],
                              workpiece_speed_ms=s["workpiece_speed_ms"], debris_ke=s["debris_ke"],
                              steps=m["steps"], prepack_steps=pk.get("steps", ""),
                              prepack_s=pk.get("seconds", "")))
    stem = "prepack_thick" if a.thick else "prepack"
    path = os.path.join(a.out, f"{stem}.csv")
    _write_csv(path, COLUMNS, table)
    print(f"{'run':>8} {'stage':>6} {'t us':>6} {'jam us':>7} {'phi':>6} {'h um':>6} {'Z_dd':>5} {'Z_all':>5} "
          f"{'ratt':>5} {'v m/s':>6} {'CPU s':>6}")
    for row in table:
        if "stage" not in row:
            print(f"{row['name']:>8} failed: {row['error']}")
            continue
        print(f"{row['name']:>8} {row['stage']:>6} {row['time_us']:6.3f} {row['jam_time_us']:7.3f} "
              f"{row['fraction']:6.3f} {row['height_um']:6.3f} {row['z_debris']:5.2f} {row['z_total']:5.2f} "
              f"{row['rattlers']:5.2f} {row['workpiece_speed_ms']:6.2f} {float(row['cpu_time_s'] or 0):6.0f}")
    _plot(traces, os.path.join(a.out, f"{stem}.png"))
    print(f"wrote {path} and {os.path.join(a.out, stem + '.png')}")


def _plot(traces, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    seeds = sorted({name.rsplit("-s", 1)[1] for name in traces})
    for name, m in sorted(traces.items()):
        pre = "pp-" in name
        colour = f"C{seeds.index(name.rsplit('-s', 1)[1])}"
        label = f"seed {name.rsplit('-s', 1)[1]}, " + ("pre-packed" if pre else "as generated")
        style = "-" if pre else "--"
        ax[0].plot(m["t"], m["y"], style, color=colour, label=label)
        ax[1].semilogy(m["t"], np.maximum(m["ke"], 1e-6), style, color=colour, label=label)
    ax[0].set_xlabel("t (µs)")
    ax[0].set_ylabel("workpiece centre y (µm)")
    ax[0].set_title("approach, load ramp, hold", fontsize=9)
    ax[1].set_xlabel("t (µs)")
    ax[1].set_ylabel("debris kinetic energy / mass (m²/s²)")
    ax[1].set_title("mean over the debris (floor 1e-6)", fontsize=9)
    ax[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
