"""Load and validate a case (TOML file or dict) into a :class:`Case`.

The v1 contract, its extensions, every key, default and range, and the normalised forms
the scene builder reads are in ``docs/case-format.md``.
Everything is checked before :func:`load_case` returns; any violation raises
:class:`hybrid.errors.CaseError` naming the file, the table, the key and the value.
Values stay in case units (µm, µs, MPa, m/s, kg/m^3): the scene builder converts.
"""

import copy
import dataclasses
import os
import tomllib

import numpy as np

from hybrid.case.check import (
    LARGE,
    LENGTH_MAX,
    Where,
    about,
    as_real,
    check_extent,
    check_keys,
    check_polygon,
    get_bool,
    get_choice,
    get_int,
    get_name,
    get_one_of,
    get_real,
    get_vec2,
    node_estimate,
    x_extent,
)
from hybrid.case.loads import validate_loads
from hybrid.case.options import body_options
from hybrid.case.text import dumps, plain
from hybrid.errors import CaseError

__all__ = ["Case", "load_case"]

TABLES = ("run", "materials", "bodies", "loads", "contacts", "generators", "wear", "output", "prepack")
MATERIAL_MODELS = ("neo-hookean", "linear-elastic", "rigid")
#: ``[run] dt_estimate``: per-component bounds, or the assembled bulk + bond spectrum
DT_ESTIMATES = ("bounds", "lanczos")
#: ``[run] motion_frame`` (`hybrid.interface.Interface`)
MOTION_FRAMES = ("lab", "centred")
BODY_MODELS = ("rigid", "meshfree", "fem")
ELEMENTS = ("P1", "P2", "Q1")
SHAPES = ("polygon", "rectangle", "disc", "mesh")
LAWS = ("mohr-coulomb", "czm", "czm-fatigue")
GENERATOR_KINDS = ("voronoi-matrix", "fourier-debris")
FIELDS = ("displacement", "velocity", "von_mises", "shear_stress", "damage", "stress", "max_shear")
SEED_MAX = 2**63 - 1
SIDES_MAX = 100_000
#: most nodes of one body (estimated from its shape and node_spacing): far beyond what a run
#: can hold, refused on load instead of failing to allocate when the scene is built
NODES_MAX = 10_000_000


@dataclasses.dataclass(frozen=True)
class Case:
    """A validated case, every default filled (see ``docs/case-format.md``).

    Two cases are equal when their contents are (``path``, ``text`` and ``base_dir`` are
    not compared).

    Attributes
    ----------
    path : str
        The case file, or ``"<dict>"``.
    text : str
        The TOML text (a dict input is serialised).
    base_dir : str
        Folder relative paths (meshes) are resolved from.
    run, materials, bodies, loads, contacts, generators, wear, output
        The normalised tables.
    """

    path: str = dataclasses.field(compare=False)
    text: str = dataclasses.field(compare=False, repr=False)
    base_dir: str = dataclasses.field(compare=False)
    run: dict
    materials: dict
    bodies: list
    loads: list
    contacts: list
    generators: list
    wear: dict | None
    output: dict
    #: the normalised ``[prepack]`` table, or None (no pre-packing)
    prepack: dict | None = None

    def groups(self):
        """Sorted names of all groups (of bodies and generators)."""
        return sorted({b["group"] for b in self.bodies} | {g["group"] for g in self.generators})


def _run(w, t):
    check_keys(w, t, ("duration", "dt", "dt_safety", "output_interval", "seed", "periodic_x",
                      "gravity", "checkpoint_interval", "max_energy_error", "threads", "dt_estimate",
                      "bond_mass_scaling", "dt_contact_reach", "motion_frame"),
               required=("duration",))
    duration = get_real(w, t, "duration", gt=0)
    dt = t.get("dt", "auto")
    if dt != "auto":
        dt = as_real(w, "dt", dt, gt=0, what='"auto" or a number')
    return {
        "duration": duration,
        "dt": dt,
        "dt_safety": get_real(w, t, "dt_safety", 0.5, gt=0, le=1),
        "dt_estimate": get_choice(w, t, "dt_estimate", DT_ESTIMATES, "bounds"),
        "bond_mass_scaling": get_real(w, t, "bond_mass_scaling", 0.0, ge=0.0),
        "dt_contact_reach": _contact_reach(w, t),
        "motion_frame": get_choice(w, t, "motion_frame", MOTION_FRAMES, "lab"),
        "output_interval": get_real(w, t, "output_interval", duration / 100, gt=0),
        "seed": get_int(w, t, "seed", 0, lo=0, hi=SEED_MAX),
        "periodic_x": get_real(w, t, "periodic_x", None, gt=0),
        "gravity": get_vec2(w, t, "gravity", (0.0, 0.0)),
        "checkpoint_interval": get_real(w, t, "checkpoint_interval", None, gt=0),
        "max_energy_error": get_real(w, t, "max_energy_error", 0.05, gt=0),
        "threads": get_int(w, t, "threads", 1, lo=1, hi=1024),
    }


def _contact_reach(w, t):
    """``[run] dt_contact_reach``: ``"candidates"`` (every candidate contact counted, the
    default) or the reach as a fraction of the skin, in (0, 1]."""
    value = t.get("dt_contact_reach", "candidates")
    if value == "candidates":
        return value
    return as_real(w, "dt_contact_reach", value, gt=0.0, le=1.0,
                   what='"candidates" or a number in (0, 1]')


def _material(w, t):
    check_keys(w, t, ("model", "E", "nu", "density", "damping"), required=("model",))
    model = get_choice(w, t, "model", MATERIAL_MODELS)
    if model == "rigid":
        for key in ("E", "nu"):
            if key in t:
                w.fail('unknown key for model "rigid" (a rigid material has only density '
                       "and damping)", key, t[key])
        E = nu = None
    else:
        E = get_real(w, t, "E", gt=0, ge=1.0 / LARGE, le=LARGE)
        nu = get_real(w, t, "nu", gt=-1, lt=0.5)
    return {"model": model, "E": E, "nu": nu,
            "density": get_real(w, t, "density", gt=0, ge=1.0 / LARGE, le=LARGE),
            "damping": get_real(w, t, "damping", 0.0, ge=0)}


def _shape(w, t, model, base_dir):
    kind = get_one_of(w, t, SHAPES, "a body needs exactly one shape among")
    value = t[kind]
    if kind == "polygon":
        return {"kind": "polygon", "vertices": check_polygon(w, kind, value)}
    if kind == "rectangle":
        if not isinstance(value, (list, tuple)) or len(value) != 4:
            w.fail("must be a list of 4 numbers [x0, y0, x1, y1]", kind, value)
        b = [as_real(w, kind, v) for v in value]
        if not (b[2] > b[0] and b[3] > b[1]):
            w.fail("must satisfy x1 > x0 and y1 > y0", kind, value)
        with np.errstate(all="ignore"):
            sides = np.array([b[2] - b[0], b[3] - b[1]])
        check_extent(w, kind, value, np.reshape(b, (2, 2)), sides)
        return {"kind": "rectangle", "bounds": b}
    if kind == "disc":
        dw = w.sub("disc")
        check_keys(dw, value, ("center", "radius", "sides"), required=("center", "radius"))
        disc = {"kind": "disc", "center": list(get_vec2(dw, value, "center")),
                "radius": get_real(dw, value, "radius", gt=0, le=LENGTH_MAX),
                "sides": get_int(dw, value, "sides", 64, lo=3, hi=SIDES_MAX)}
        c, r, n = np.array(disc["center"]), disc["radius"], disc["sides"]
        check_extent(dw, "center", value["center"], c[None, :], np.array([np.inf]))
        check_extent(dw, "radius", value["radius"], np.array([c - r, c + r]),
                     np.array([2.0 * r * np.sin(np.pi / n)]))
        return disc
    if model != "fem":
        w.fail(f'a mesh is for model "fem" only (this body is "{model}")', kind, value)
    if not isinstance(value, str) or not value:
        w.fail("must be the path of a mesh file (a string)", kind, value)
    path = os.path.abspath(os.path.join(base_dir, os.path.expanduser(value)))
    if not os.path.isfile(path):
        w.fail(f"mesh file not found (looked for {path})", kind, value)
    return {"kind": "mesh", "path": path}


def _body(w, t, materials, base_dir):
    check_keys(w, t, ("name", "group", "model", "material", *SHAPES, "element", "node_spacing",
                      "velocity", "angular_velocity", "fixed", "options"),
               required=("name", "group", "model", "material", "node_spacing"))
    name = get_name(w, t, "name", "body name")
    group = get_name(w, t, "group", "group name")
    model = get_choice(w, t, "model", BODY_MODELS)
    material = t["material"]
    if not isinstance(material, str) or material not in materials:
        known = ", ".join(materials) or "none defined"
        w.fail(f"unknown material (materials: {known})", "material", material)
    if model != "rigid" and materials[material]["model"] == "rigid":
        w.fail(f'a "{model}" body needs a deformable material, not a rigid one', "material",
               material)
    shape = _shape(w, t, model, base_dir)
    element = None
    if model == "fem":
        if shape["kind"] not in ("rectangle", "mesh"):
            w.fail('an "fem" body takes a rectangle or a mesh (mesh a polygon or a disc first, '
                   "see meshes/make_meshes.py)", shape["kind"], t[shape["kind"]])
        element = get_choice(w, t, "element", ELEMENTS, "P1")
    elif "element" in t:
        w.fail('element is for model "fem" only', "element", t["element"])
    if model != "rigid":
        for key in ("angular_velocity", "fixed"):
            if key in t:
                w.fail(f'{key} is for model "rigid" only', key, t[key])
    if "options" in t and not isinstance(t["options"], dict):
        w.fail("must be a table", "options", t["options"])
    spacing = get_real(w, t, "node_spacing", gt=0, le=LENGTH_MAX)
    options = body_options(w.sub("options"), model, t.get("options", {}), spacing)
    n = node_estimate(shape, model, element, spacing)
    if n is not None and not n <= NODES_MAX:
        w.fail(f"gives this body {about(n)} nodes (at most {NODES_MAX:.0e}): raise node_spacing "
               "or make the body smaller", "node_spacing", t["node_spacing"])
    return {
        "name": name, "group": group, "model": model, "material": material, "shape": shape,
        "element": element, "node_spacing": spacing,
        "velocity": get_vec2(w, t, "velocity", (0.0, 0.0)),
        "angular_velocity": get_real(w, t, "angular_velocity", 0.0),
        "fixed": get_bool(w, t, "fixed", False),
        "options": options,
    }


def _after_break(w, t):
    check_keys(w, t, ("mu", "damping"))
    return {"mu": get_real(w, t, "mu", 0.3, ge=0), "damping": get_real(w, t, "damping", 0.0,
                                                                       ge=0, lt=1)}


def _contact(w, t, groups):
    check_keys(w, t, ("between", "law", "k_n", "k_t", "mu", "damping", "k0", "p_lim",
                      "delta_res", "p_res", "dD_f", "p_f", "fatigue_mode", "bond_gap",
                      "after_break"), required=("between", "law"))
    between = t["between"]
    if (not isinstance(between, (list, tuple)) or len(between) != 2
            or not all(isinstance(g, str) for g in between)):
        w.fail("must be a list of two group names", "between", between)
    for g in between:
        if g not in groups:
            w.fail(f"unknown group {g!r} (groups: {', '.join(sorted(groups)) or 'none'})",
                   "between", between)
    law = get_choice(w, t, "law", LAWS)
    out = {"between": list(between), "law": law}
    if law == "mohr-coulomb":
        check_keys(w, t, ("between", "law", "k_n", "k_t", "mu", "damping"))
        k_n = get_real(w, t, "k_n", gt=0, le=LARGE)
        out.update(k_n=k_n, k_t=get_real(w, t, "k_t", k_n, gt=0, le=LARGE),
                   mu=get_real(w, t, "mu", ge=0),
                   damping=get_real(w, t, "damping", 0.0, ge=0, lt=1))
        return out
    check_keys(w, t, ("between", "law", "k0", "p_lim", "delta_res", "p_res", "dD_f", "p_f",
                      "fatigue_mode", "bond_gap", "after_break"))
    k0 = get_real(w, t, "k0", gt=0, le=LARGE)
    p_lim = get_real(w, t, "p_lim", gt=0)
    delta_res = get_real(w, t, "delta_res", gt=0)
    if not p_lim / k0 < delta_res:
        w.fail(f"p_lim / k0 = {p_lim / k0:g} µm must be below delta_res = {delta_res:g} µm: "
               "the traction-separation triangle is invalid (softening would start after "
               "the bond has already broken)", "p_lim", t["p_lim"])
    p_res = get_real(w, t, "p_res", 0.0, ge=0)
    if not p_res < p_lim:
        w.fail(f"must be < p_lim = {p_lim:g}", "p_res", t["p_res"])
    if law == "czm-fatigue":
        dD_f = get_real(w, t, "dD_f", gt=0)
    else:
        dD_f = get_real(w, t, "dD_f", 0.0, ge=0)
        if dD_f != 0:
            w.fail('must be 0 or absent for law "czm" (use "czm-fatigue" for fatigue)',
                   "dD_f", t["dD_f"])
    out.update(k0=k0, p_lim=p_lim, delta_res=delta_res, p_res=p_res, dD_f=dD_f,
               p_f=get_real(w, t, "p_f", 0.0, ge=0),
               fatigue_mode=get_choice(w, t, "fatigue_mode", ("magnitude", "tension"),
                                       "magnitude"),
               bond_gap=get_real(w, t, "bond_gap", 0.01, ge=0),
               after_break=_after_break(w.sub("after_break"), t.get("after_break", {})))
    return out


def _generator(w, t, materials):
    check_keys(w, t, list(t) if isinstance(t, dict) else (), required=("kind", "group"))
    kind = get_choice(w, t, "kind", GENERATOR_KINDS)
    group = get_name(w, t, "group", "group name")
    from hybrid.generate import validate_generator

    try:
        table = dict(validate_generator(copy.deepcopy(t), w))
    except CaseError as err:
        raise err.with_file(w.file)
    # what the generated bodies take from the table: checked here, as for [[bodies]], so
    # that hybrid.generate.expand makes valid bodies by construction
    model, material = table["model"], table["material"]
    if model == "fem":
        w.fail('generated grains are polygons: a generator makes "rigid" or "meshfree" '
               'bodies (an "fem" body takes a rectangle or a mesh)', "model", t.get("model"))
    if not isinstance(material, str) or material not in materials:
        known = ", ".join(materials) or "none defined"
        w.fail(f"unknown material (materials: {known})", "material", material)
    if model != "rigid" and materials[material]["model"] == "rigid":
        w.fail(f'a "{model}" generator needs a deformable material, not a rigid one',
               "material", material)
    table["options"] = body_options(w.sub("options"), model, table["options"],
                                    table["node_spacing"])
    table["kind"], table["group"] = kind, group
    return table


def _wear(w, t, groups):
    check_keys(w, t, ("group", "eject_distance", "debris"), required=("group",))
    group = t["group"]
    if not isinstance(group, str) or group not in groups:
        w.fail(f"unknown group (groups: {', '.join(sorted(groups)) or 'none'})", "group", group)
    d = t.get("eject_distance", 1.15)
    if d != "half-size":
        d = as_real(w, "eject_distance", d, gt=0, what='a number or "half-size"')
    out = {"group": group, "eject_distance": d}
    if "debris" in t:  # the debris layer of the scaling numbers (hybrid/scaling.py)
        debris = t["debris"]
        if not isinstance(debris, str) or debris not in groups or debris == group:
            w.fail(f"must be a group other than the wear group (groups: {', '.join(sorted(groups))})",
                   "debris", debris)
        out["debris"] = debris
    return out


#: ``[prepack] max_steps``: most steps of the packing solver
PREPACK_STEPS_MAX = 10_000_000


def _prepack(w, t, bodies, generators, contacts, run):
    """``[prepack]``: which rigid group is packed, against what, by which body (see
    hybrid/generate/prepack.py and docs/case-format.md)."""
    check_keys(w, t, ("group", "against", "pusher", "gap", "max_steps"),
               required=("group", "against", "pusher"))
    if run["periodic_x"] is None:
        w.fail("pre-packing is for a layer periodic in x: set run.periodic_x", "group", t["group"])
    model = {b["group"]: b["model"] for b in bodies}
    model.update({g["group"]: g["model"] for g in generators})
    spacing = {b["group"]: b["node_spacing"] for b in bodies}
    spacing.update({g["group"]: g["node_spacing"] for g in generators})
    known = ", ".join(sorted(model))
    group = t["group"]
    if not isinstance(group, str) or group not in model:
        w.fail(f"unknown group (groups: {known})", "group", group)
    if model[group] != "rigid" or any(b["group"] == group and b["fixed"] for b in bodies):
        w.fail("the packed group must be made of free rigid bodies", "group", group)
    against = t["against"]
    if isinstance(against, str):
        against = [against]
    if (not isinstance(against, (list, tuple)) or not against
            or any(not isinstance(g, str) or g not in model or g == group for g in against)):
        w.fail(f"must be a group, or a list of groups, other than the packed one (groups: {known})",
               "against", t["against"])
    against = sorted(set(against))
    for b in bodies:
        if b["group"] in against and b["shape"]["kind"] == "mesh":
            w.fail(f"body {b['name']!r} of this group is a mesh: the bodies above the layer must be "
                   "polygons, rectangles or discs", "against", t["against"])
    pusher = t["pusher"]
    by_name = {b["name"]: b for b in bodies}
    if not isinstance(pusher, str) or pusher not in by_name:
        w.fail("must be the name of a [[bodies]] body", "pusher", pusher)
    pb = by_name[pusher]
    if pb["model"] != "rigid" or pb["fixed"] or pb["group"] == group or pb["group"] in against:
        w.fail("the pusher must be a free rigid body outside the packed group and the groups above",
               "pusher", pusher)
    gap = get_real(w, t, "gap", 0.01 * spacing[group], gt=0, le=LENGTH_MAX)
    if not gap < 0.5 * spacing[group]:
        w.fail(f"must be below half the group's node_spacing ({spacing[group]:g} um)", "gap", t["gap"])
    mu = {}  # the Mohr-Coulomb friction of the packed group with each side (0 without a law)
    for side, others in (("group", {group}), ("against", set(against)), ("pusher", {pb["group"]})):
        mu[side] = max((c["mu"] for c in contacts if c["law"] == "mohr-coulomb" and group in c["between"]
                        and (set(c["between"]) - {group} or {group}) <= others), default=0.0)
    return {"group": group, "against": against, "pusher": pusher, "gap": gap,
            "max_steps": get_int(w, t, "max_steps", 100_000, lo=1, hi=PREPACK_STEPS_MAX),
            "friction": mu}


def _output(w, t):
    check_keys(w, t, ("fields", "contacts"))
    fields = t.get("fields", ["displacement", "velocity"])
    if not isinstance(fields, (list, tuple)):
        w.fail("must be a list of field names", "fields", fields)
    for f in fields:
        if not isinstance(f, str) or f not in FIELDS:
            w.fail(f"unknown field {f!r}; fields: {', '.join(FIELDS)}", "fields", fields)
    if len(set(fields)) != len(fields):
        w.fail("a field is listed twice", "fields", fields)
    return {"fields": list(fields), "contacts": get_bool(w, t, "contacts", False)}


def _check_generated_names(top, bodies, generators):
    """Refuse names that a generator's bodies could take (``<group>_<number>``, five digits or
    more, see :func:`hybrid.generate.expand`): two generators of one group, or a body named
    like a generated one. Decided here, before any sample is generated."""
    first = {}
    for i, g in enumerate(generators):
        if g["group"] in first:
            top.sub(f"generators[{i}]").fail(
                f"generators[{first[g['group']]}] already makes the bodies of this group (their "
                "names are <group>_<number>): give each generator its own group", "group",
                g["group"])
        first[g["group"]] = i
    for i, b in enumerate(bodies):
        head, _, number = b["name"].rpartition("_")
        if head in first and len(number) >= 5 and number.isdigit() and number.isascii():
            top.sub(f"bodies[{i}]").fail(
                f"a name of the bodies generators[{first[head]}] makes (<group>_<number>): "
                "choose another name", "name", b["name"])


def _array_of_tables(w, raw, name):
    value = raw.get(name, [])
    if not isinstance(value, (list, tuple)):
        w.fail(f"must be an array of tables ([[{name}]])", name, value)
    return value


def _validate(raw, file, base_dir):
    top = Where(file)
    check_keys(top, raw, TABLES, required=("run",), what="case (a table of tables)")
    run = _run(top.sub("run"), raw["run"])
    mats = raw.get("materials", {})
    check_keys(top.sub("materials"), mats, mats if isinstance(mats, dict) else ())
    materials = {name: _material(top.sub(f"materials.{name}"), t) for name, t in mats.items()}
    bodies = []
    for i, t in enumerate(_array_of_tables(top, raw, "bodies")):
        b = _body(top.sub(f"bodies[{i}]"), t, materials, base_dir)
        if any(o["name"] == b["name"] for o in bodies):
            top.sub(f"bodies[{i}]").fail("duplicate body name", "name", b["name"])
        bodies.append(b)
    L = run["periodic_x"]
    for i, b in enumerate(bodies):  # a body spanning the period: at least two nodes along it
        width = x_extent(b["shape"]) if L is not None else None
        if width is not None and abs(width - L) <= 1e-9 * L and not b["node_spacing"] <= L / 2:
            top.sub(f"bodies[{i}]").fail(
                f"this body spans the period (run.periodic_x = {L:g} µm): node_spacing must be "
                f"at most half of it, {L / 2:g} µm", "node_spacing",
                raw["bodies"][i]["node_spacing"])
    generators = [_generator(top.sub(f"generators[{i}]"), t, materials)
                  for i, t in enumerate(_array_of_tables(top, raw, "generators"))]
    _check_generated_names(top, bodies, generators)
    if not bodies and not generators:
        top.fail("the case declares no [[bodies]] and no [[generators]]: nothing to simulate")
    groups = {b["group"] for b in bodies} | {g["group"] for g in generators}
    loads = validate_loads(top, _array_of_tables(top, raw, "loads"), bodies)
    contacts, pairs = [], {}
    for j, t in enumerate(_array_of_tables(top, raw, "contacts")):
        c = _contact(top.sub(f"contacts[{j}]"), t, groups)
        pair = frozenset(c["between"])
        if pair in pairs:
            top.sub(f"contacts[{j}]").fail(f"this pair of groups is already set by "
                                           f"contacts[{pairs[pair]}]", "between", t["between"])
        pairs[pair] = j
        contacts.append(c)
    wear = _wear(top.sub("wear"), raw["wear"], groups) if "wear" in raw else None
    output = _output(top.sub("output"), raw.get("output", {}))
    prepack = (_prepack(top.sub("prepack"), raw["prepack"], bodies, generators, contacts, run)
               if "prepack" in raw else None)
    return dict(run=run, materials=materials, bodies=bodies, loads=loads, contacts=contacts,
                generators=generators, wear=wear, output=output, prepack=prepack)


def _read(path):
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except FileNotFoundError:
        raise CaseError("case file not found", str(path)) from None
    except OSError as err:
        raise CaseError(f"cannot read the case file ({err.strerror or err})", str(path)) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise CaseError(f"not UTF-8 text (byte {err.start})", str(path)) from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CaseError(f"TOML syntax error: {err}", str(path)) from None
    return text, raw


def load_case(path_or_dict, *, base_dir=None):
    """Read, validate and normalise a case.

    Parameters
    ----------
    path_or_dict : str, os.PathLike, dict or Case
        A TOML case file, or the same content as a dict (tuples, numpy arrays accepted for
        lists); a :class:`Case` is returned as it is.
    base_dir : str, optional
        Folder relative paths (meshes) resolve from; default: the file's folder, or the
        current directory for a dict.

    Returns
    -------
    Case

    Raises
    ------
    CaseError
        On any invalid input (missing file, TOML syntax, unknown key, wrong type, out of
        range ...), naming the file, the table, the key and the value.
    """
    if isinstance(path_or_dict, Case) and base_dir is None:
        return path_or_dict
    if isinstance(path_or_dict, dict):
        file, text = "<dict>", None
        try:
            raw = plain(path_or_dict)
        except RecursionError:
            raise CaseError("the case is nested too deeply (or contains itself)", file) from None
        folder = os.getcwd()
    elif isinstance(path_or_dict, (str, os.PathLike)):
        file = os.fspath(path_or_dict)
        if isinstance(file, bytes):
            file = os.fsdecode(file)
        text, raw = _read(file)
        folder = os.path.dirname(os.path.abspath(file))
    else:
        raise CaseError(f"a case is a path or a dict, not a {type(path_or_dict).__name__}")
    if base_dir is not None:
        if not isinstance(base_dir, (str, os.PathLike)) or not os.path.isdir(base_dir):
            raise CaseError("base_dir must be an existing folder", file, None, "base_dir",
                            base_dir)
        folder = os.path.abspath(os.fspath(base_dir))
    try:
        tables = _validate(raw, file, folder)
    except RecursionError:
        raise CaseError("the case is nested too deeply", file) from None
    if text is None:
        text = dumps(raw, file)
    return Case(path=file, text=text, base_dir=folder, **tables)
