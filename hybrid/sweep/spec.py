"""Sweep files: a base case, keys set at every point, and axes of values (docs/sweeps.md).

:func:`load_sweep` reads and validates a whole sweep (every point's case through
`hybrid.load_case`) before anything runs; :func:`run_sweep` runs its points with
`hybrid.sweep.run_points` and writes ``summary.csv``.
"""

import copy
import dataclasses
import difflib
import os

from ..errors import CaseError

__all__ = ["Sweep", "load_sweep", "run_sweep", "summarize_sweep", "write_summary", "SWEEP_KEYS", "AXIS_KEYS"]

SWEEP_KEYS = ("base", "combine", "set", "axes")
AXIS_KEYS = ("label", "key", "keys", "values")


@dataclasses.dataclass(frozen=True)
class Sweep:
    """A validated sweep.

    Attributes
    ----------
    path : str, the sweep file (``"<dict>"`` for a dict)
    base : str, the base case file, or ``"<inline>"``
    labels : tuple of str, one per axis (the summary's parameter columns)
    points : list of (str, hybrid.Case), the point names and their loaded cases
    params : list of dict, ``{label: value}`` of each point
    """

    path: str
    base: str
    labels: tuple
    points: list
    params: list

    @property
    def names(self):
        """The point names, in order."""
        return [n for n, _ in self.points]


def _err(msg, file, table=None, key=None, value=CaseError._missing):
    return CaseError(msg, file, table, key, value)


def _check_keys(table, allowed, file, where):
    for k in table:
        if k not in allowed:
            near = difflib.get_close_matches(str(k), allowed, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else f" (known: {', '.join(allowed)})"
            raise _err(f"unknown key{hint}", file, where, k)


def _read(path):
    import tomllib

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise _err("no such sweep file", path)
    with open(path, "rb") as fh:
        try:
            return tomllib.load(fh)
        except tomllib.TOMLDecodeError as e:
            raise _err(f"TOML syntax: {e}", path) from None


def _axes(raw, file):
    axes = raw.get("axes", [])
    if not isinstance(axes, list) or not axes or not all(isinstance(a, dict) for a in axes):
        raise _err("at least one [[axes]] table is needed (label, key or keys, values)", file, None, "axes")
    out = []
    for i, a in enumerate(axes):
        where = f"axes[{i}]"
        _check_keys(a, AXIS_KEYS, file, where)
        if ("key" in a) == ("keys" in a):
            raise _err("give exactly one of key (one address) and keys (a list of addresses)", file, where)
        keys = [a["key"]] if "key" in a else a["keys"]
        if not isinstance(keys, list) or not keys or not all(isinstance(k, str) and k for k in keys):
            raise _err("a non-empty list of key addresses (strings)", file, where, "keys", keys)
        values = a.get("values")
        if not isinstance(values, list) or not values:
            raise _err("a non-empty list of values", file, where, "values", values)
        label = a.get("label", keys[0].split(".")[-1].split("[")[0])
        if not isinstance(label, str) or not label:
            raise _err("a non-empty string", file, where, "label", label)
        out.append({"label": label, "keys": keys, "values": values, "where": where})
    labels = [a["label"] for a in out]
    dup = sorted({lab for lab in labels if labels.count(lab) > 1})
    if dup:
        raise _err(f"two axes have the label {dup[0]!r}: give each its own label", file, None, "axes")
    return out


def _combos(axes, combine, file):
    import itertools

    if combine == "product":
        return [list(c) for c in itertools.product(*(range(len(a["values"])) for a in axes))]
    lens = {len(a["values"]) for a in axes}
    if len(lens) > 1:
        sizes = ", ".join(f"{a['label']} {len(a['values'])}" for a in axes)
        raise _err(f"zipped axes need the same number of values ({sizes})", file, None, "combine", combine)
    n = lens.pop()
    return [[k] * len(axes) for k in range(n)]


def load_sweep(source, *, base=None):
    """Read and validate a sweep: every point's case is loaded before anything runs.

    Parameters
    ----------
    source : str or dict
        A sweep file (TOML) or the same tables as a dict: ``base`` (a case file, relative to
        the sweep file, or the case's tables inline), ``combine`` (``"product"``, default, or
        ``"zip"``), ``set`` (``{address: value}`` set at every point) and ``axes`` (a list
        of ``{label, key or keys, values}``).
    base : str, optional
        Another base case file (relative to the current folder), e.g. the full-scale
        ``cases/wear_paper.toml`` instead of the file's demo-scale base.

    Returns
    -------
    Sweep

    Raises
    ------
    CaseError
        One line naming the sweep file, the axis (or key), the point and the message.
    """
    from ..case import load_case
    from .keys import KeyPathError, set_key
    from .names import point_name

    if isinstance(source, dict):
        file, raw, folder = "<dict>", copy.deepcopy(source), os.getcwd()
    else:
        file = os.fspath(source)
        raw = _read(file)
        folder = os.path.dirname(os.path.abspath(file))
    _check_keys(raw, SWEEP_KEYS, file, None)
    if base is not None:
        base_file, base_dir = os.path.abspath(os.fspath(base)), None
    else:
        b = raw.get("base")
        if isinstance(b, str):
            base_file, base_dir = os.path.join(folder, b), None
        elif isinstance(b, dict):
            base_file, base_dir = None, folder
        else:
            raise _err("the base case: a case file (relative to the sweep file) or its tables", file, None, "base", b)
    if base_file is not None:
        import tomllib

        if not os.path.isfile(base_file):
            raise _err("no such base case file", file, None, "base", base_file)
        try:
            with open(base_file, "rb") as fh:
                tables = tomllib.load(fh)
        except tomllib.TOMLDecodeError as e:
            raise _err(f"TOML syntax: {e}", base_file) from None
        base_dir = os.path.dirname(base_file)
        base_name = os.path.relpath(base_file)
    else:
        tables, base_name = raw["base"], "<inline>"
    combine = raw.get("combine", "product")
    if combine not in ("product", "zip"):
        raise _err("'product' or 'zip'", file, None, "combine", combine)
    fixed = raw.get("set", {})
    if not isinstance(fixed, dict):
        raise _err("a table of {address = value}", file, None, "set", fixed)
    axes = _axes(raw, file)
    for addr, v in fixed.items():
        try:
            set_key(tables, addr, v)
        except KeyPathError as e:
            raise _err(str(e), file, "set", addr) from None
    try:
        load_case(copy.deepcopy(tables), base_dir=base_dir)
    except CaseError as e:
        inner = CaseError(e.message, None, e.table, e.key, e.value).line()
        raise _err(f"the base case {base_name} with [set]: {inner}", file) from None
    labels = [a["label"] for a in axes]
    points, params, seen = [], [], {}
    for combo in _combos(axes, combine, file):
        values = [a["values"][k] for a, k in zip(axes, combo)]
        name = point_name(labels, values)
        if name in seen:
            raise _err(f"points {seen[name]} and {combo} get the same name {name!r}: make the values "
                       "differ in their text", file, None, "axes")
        seen[name] = combo
        t = copy.deepcopy(tables)
        for a, v in zip(axes, values):
            for addr in a["keys"]:
                try:
                    set_key(t, addr, v)
                except KeyPathError as e:
                    raise _err(f"axis {a['label']!r}, point {name}: {e}", file, a["where"], "keys", addr) from None
        try:
            case = load_case(t, base_dir=base_dir)
        except CaseError as e:
            inner = CaseError(e.message, None, e.table, e.key, e.value).line()
            which = [a for a in axes if any(_touches(addr, e) for addr in a["keys"])] or axes
            ax = ", ".join(f"{a['label']!r} ({a['where']})" for a in which)
            raise _err(f"axis {ax}, point {name}: {inner}", file) from None
        points.append((name, case))
        params.append(dict(zip(labels, values)))
    return Sweep(path=file, base=base_name, labels=tuple(labels), points=points, params=params)


def _touches(address, err):
    """Whether an axis' address is the key a case error names (its last segment)."""
    last = address.split(".")[-1].split("[")[0]
    return err.key is not None and str(err.key) == last


def write_summary(rows, params, labels, path):
    """Write ``summary.csv``: name, the axes' values, status, error, the point's scalars.

    Parameters
    ----------
    rows : list of dict, from `run_points`
    params : list of dict, ``{label: value}`` per row
    labels : sequence of str, the parameter columns
    path : str
    """
    import csv

    from .summary import SUMMARY_KEYS

    cols = ["name", *labels, "status", "error", *SUMMARY_KEYS, "warnings", "result"]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for row, p in zip(rows, params):
            vals = []
            for c in cols:
                v = p[c] if c in p and c in labels else row.get(c)
                vals.append("" if v is None else (repr(v) if isinstance(v, float) else v))
            w.writerow(vals)
    return path


def _default_folder(sweep):
    return os.path.splitext(os.path.basename(sweep.path))[0] if sweep.path != "<dict>" else "sweep"


def summarize_sweep(sweep, folder=None):
    """Write ``folder/summary.csv`` from the result files already there, running nothing
    (a sweep still running elsewhere, on a cluster).  A complete point reads as
    ``"skipped"``, a point without a file as ``"missing"``, an unfinished one as
    ``"incomplete"`` (its scalars so far, ``completed`` false).

    Returns
    -------
    (list of dict, str): the rows and the summary CSV's path.
    """
    from .points import _one_line, _run_point, _summarise, point_case, result_state
    from .summary import point_summary

    if not isinstance(sweep, Sweep):
        sweep = load_sweep(sweep)
    folder = os.path.abspath(folder or _default_folder(sweep))
    rows = []
    for (name, case), p in zip(sweep.points, sweep.params):
        path = os.path.join(folder, f"{name}.h5")
        state = result_state(path)
        if state == "complete":
            row = _summarise(_run_point(name, *point_case(case, 1), path))
        else:
            row = {"name": name, "status": state, "error": None, "result": path, "warnings": ""}
            if state == "incomplete":
                try:
                    row.update(point_summary(path))
                    row["wear_note"] = f"unfinished, so far: {row['wear_status']} ({row['wear_note']})"
                    row["wear_status"] = "unfinished"
                except Exception as e:  # noqa: BLE001 - not readable yet: say so
                    row["error"] = _one_line(e)
        row["params"] = dict(p)
        rows.append(row)
    os.makedirs(folder, exist_ok=True)
    return rows, write_summary(rows, sweep.params, sweep.labels, os.path.join(folder, "summary.csv"))


def run_sweep(sweep, folder=None, *, workers=None, scheduler=None, progress=True, threads_per_worker=None):
    """Run a sweep's points into ``folder`` and write ``folder/summary.csv``.

    Parameters
    ----------
    sweep : Sweep, or a sweep file / dict for :func:`load_sweep`
    folder : str, optional
        Default: the sweep file's name without ``.toml``, in the current folder.
    workers, scheduler, progress, threads_per_worker
        As `hybrid.sweep.run_points`.

    Returns
    -------
    (list of dict, str): the rows of `run_points` (each with the point's parameters under
    ``params``) and the summary CSV's path.
    """
    from .points import run_points

    if not isinstance(sweep, Sweep):
        sweep = load_sweep(sweep)
    if folder is None:
        folder = _default_folder(sweep)
    rows = run_points(sweep.points, folder, workers=workers, scheduler=scheduler, progress=progress,
                      threads_per_worker=threads_per_worker)
    for row, p in zip(rows, sweep.params):
        row["params"] = dict(p)
    return rows, write_summary(rows, sweep.params, sweep.labels, os.path.join(folder, "summary.csv"))
