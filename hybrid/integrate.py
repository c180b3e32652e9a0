"""Explicit time integration for every component: velocity Verlet (kick-drift-kick).

Velocity Verlet is the central-difference scheme with velocities at whole steps: second
order, symplectic for conservative forces (no energy drift on a closed contact), one force
evaluation per step, and velocities at the same instant as positions for the energy ledger
and the output.  Velocity-dependent forces (damping, friction) use the half-step velocity.

Time step (``dt = "auto"``): ``dt_safety`` times the critical step of the whole system,
recomputed at each neighbour-list rebuild from the candidate contacts.  Between rebuilds no
new pair can come into contact, so the estimate holds until the next rebuild; the step
follows the contacts instead of assuming the worst case at set-up, which keeps it tight on
a single closed contact and safe in a dense packing.
"""

import time

import numpy as np

__all__ = ["initialise", "step", "critical_dt", "energies", "Profile", "LIMIT_TERMS", "limit_text", "mass_scaler"]


class Profile:
    """Wall time per component and phase of the step (``hybrid run --profile``).

    Passed to `step` (``profile=``) it is filled; ``report()`` returns the rows.
    """

    def __init__(self):
        self.t = {}
        self.n = 0

    def add(self, key, dt):
        self.t[key] = self.t.get(key, 0.0) + dt

    def report(self):
        total = sum(self.t.values()) or 1.0
        rows = sorted(self.t.items(), key=lambda kv: -kv[1])
        return [(k, v, v / total, v / max(self.n, 1)) for k, v in rows]


def _timed(prof, key, fn, *args):
    if prof is None:
        return fn(*args)
    t0 = time.perf_counter()
    out = fn(*args)
    prof.add(key, time.perf_counter() - t0)
    return out


#: the terms that can bound the step (``/timestep/term`` codes, docs/case-format.md)
LIMIT_TERMS = ("none", "bulk", "bonds", "contact", "damping")


def _estimate(model, state, change=None):
    """(critical step µs, limiter): the limiter is ``[term, component, body, point, law]``
    (int64, -1 where it does not apply), ``term`` an index into `LIMIT_TERMS`.  ``change``:
    the components' `bulk_omega2_change` at the state, if the force evaluation made it."""
    iface = model.interface
    rec = _reachable(model, iface.contact_records(state.iface)) if iface.active else {"count": 0}
    if model.bond_mass_scaling > 0.0 or model.dt_estimate == "lanczos":
        return _estimate_assembled(model, state, rec, change)
    w2 = 0.0
    rate = 0.0
    best = (-1.0, -1, 0.0)  # (total, component, its contact part)
    change = _bulk_changes(model, state, change)
    for ci, (c, cs) in enumerate(zip(model.components, state.comp)):
        bulk, cont = model.omega2_bulk[ci] + change[ci], c.omega2_contact(cs, rec)
        if bulk + cont > best[0]:
            best = (bulk + cont, ci, cont)
        w2 = max(w2, bulk + cont)
        rate = max(rate, c.damping_rate())
    lim = np.full(5, -1, np.int64)
    if w2 <= 0.0:
        # no spring: only the explicit damping bounds the step (the limit of the formula
        # below as omega -> 0 at a fixed rate)
        lim[0] = 4 if rate > 0.0 else 0
        return (2.0 / rate if rate > 0.0 else np.inf), lim
    total, ci, cont = best
    lim[1] = ci
    if cont < total - cont:
        lim[0] = 1
    else:
        lim[2:] = _stiffest_record(model, ci, rec)
        lim[0] = 2 if lim[4] >= 0 and iface.law_is_czm[lim[4]] else 3
    return _critical(model, w2, rate, rec), lim


def _bulk_changes(model, state, given=None):
    """Each component's bound on the stiffening of its bulk at the state's strain
    (`bulk_omega2_change`: a tangent pass over every Gauss point), computed by an estimate
    that follows a neighbour-list rebuild.  With ``dt_contact_reach`` the estimates made
    between two rebuilds, for the contacts' reach only (`_moved_past_reach`), keep the
    value of the rebuild's estimate, as a step of the default mode keeps its whole estimate
    until the next rebuild (``state.timestep["bulk_change"]`` = [rebuild count, one value
    per component], saved in checkpoints).  ``given``: the values at the state's
    deformation that the force evaluation before the estimate made in its own pass
    (`_forces`), used instead of a pass of their own."""
    si = state.iface
    key = float(si["n_rebuilds"][0]) if "n_rebuilds" in si else -1.0
    old = state.timestep.get("bulk_change")
    if given is not None:
        change = np.asarray(given, np.float64)
        state.timestep["bulk_change"] = np.r_[key, change]
        return change
    if (model.dt_contact_reach is not None and key >= 0.0 and old is not None
            and len(old) == len(model.components) + 1 and old[0] == key):
        return old[1:]
    change = np.array([c.bulk_omega2_change(cs) for c, cs in zip(model.components, state.comp)], np.float64)
    state.timestep["bulk_change"] = np.r_[key, change]
    return change


def _critical(model, w2, rate, rec):
    """The critical step of the largest squared frequency ``w2`` (1/µs^2) with contact
    damping and the mass-proportional ``rate`` (1/µs): (2 / w) (sqrt(1 + zeta^2) - zeta)."""
    w = np.sqrt(w2)
    zeta = (model.interface.max_zeta if rec["count"] else 0.0) + rate / (2.0 * w)
    return 2.0 / w * (np.sqrt(1.0 + zeta * zeta) - zeta)


#: the assembled eigenvalue is computed again once the intact bonds have fallen below this
#: fraction of those it held (removing bonds only lowers it: the refresh keeps it tight)
LANCZOS_REFRESH = 0.9


def _bonded_spectrum(model, state):
    """``state.timestep["lanczos"]`` = [omega^2 (1/µs^2), intact bonds, component, body,
    row, computations]: the assembled bulk + bond eigenvalue (`hybrid.spectrum`), computed
    at set-up and again when the intact bonds fall below `LANCZOS_REFRESH` of its count;
    ``state.timestep["lanczos_coupled"]`` (n_components,) the components it acts on."""
    from .spectrum import largest_bonded_eigenvalue

    ts = state.timestep
    intact = _intact_bonds(state)
    old = ts.get("lanczos")
    if old is None or intact < LANCZOS_REFRESH * old[1]:
        w2, (ci, body, row), nb, coupled = largest_bonded_eigenvalue(model, state)
        n = old[5] + 1 if old is not None else 1
        ts["lanczos"] = np.array([w2, nb, ci, body, row, n], np.float64)
        ts["lanczos_coupled"] = coupled
    return ts["lanczos"], ts["lanczos_coupled"].astype(bool)


def _intact_bonds(state):
    """The number of bonds of the state that have not broken."""
    from .laws.czm import HIST_BROKEN

    si = state.iface
    return int(np.count_nonzero(si["bond_hist"][:, HIST_BROKEN] == 0.0)) if "bond_hist" in si else 0


def _bonded_part(model, state):
    """(omega^2 of bulk + intact bonds, the components it acts on, [term, component, body]):
    with ``bond_mass_scaling`` the cap ``max omega^2_bulk + 1 / alpha`` of the scaled mass
    (`hybrid.mass_scaling`), else the assembled eigenvalue (`_bonded_spectrum`)."""
    sms = mass_scaler(model, state)
    if sms is not None:
        return sms.omega2_cap(), sms.coupled, (2 if sms.n_bonds else 1, -1, -1)
    spec, coupled = _bonded_spectrum(model, state)
    return float(spec[0]), coupled, (2 if spec[1] > 0 else 1, int(spec[2]), int(spec[3]))


def mass_scaler(model, state):
    """The `hybrid.mass_scaling.BondMassScaling` of the state's intact bonds (built on first
    use, kept in ``state.scratch``; bonds that break are dropped from its factor, and it is
    built again once too many have), or None when it is off."""
    if not model.bond_mass_scaling > 0.0:
        return None
    from .mass_scaling import BondMassScaling

    sms = state.scratch.get("mass_scaling")
    if sms is not None and sms.acts_on(state) and sms.n_intact != _intact_bonds(state):
        state.scratch.pop("kick_correction", None)  # made before the bonds broke
        if not sms.drop_broken():
            sms = None
    if sms is None or not sms.acts_on(state):
        try:
            sms = state.scratch["mass_scaling"] = BondMassScaling(model, state)
        except ValueError as exc:
            from .errors import CaseError

            raise CaseError(str(exc), file=model.case.path, table="run", key="bond_mass_scaling",
                            value=model.bond_mass_scaling) from None
    return sms


def _estimate_assembled(model, state, rec, change=None):
    """``dt_estimate = "lanczos"`` or ``bond_mass_scaling`` (docs/physics.md section 2).

    The Mohr-Coulomb springs of the candidate contacts not held by an intact bond are
    bounded by each component's `omega2_contact` on those records, b_c: the pair shares
    make them a block-diagonal bound, by component, of the coupled springs (Young's
    inequality).  On the components the assembled bulk + bond operator acts on, its
    eigenvalue L adds to them (Weyl); the other components see only their own b_c:
    omega^2 <= max(L + max_coupled b_c, max_others b_c).
    """
    w2_bonded, coupled, where = _bonded_part(model, state)
    lim = np.full(5, -1, np.int64)
    mc = _select(rec, ~rec["skip"]) if rec["count"] else rec
    best = (-1.0, -1, 0.0, 0.0)  # (total, component, its Mohr-Coulomb part, its stiffening)
    rate = 0.0
    change = _bulk_changes(model, state, change)
    for ci, (c, cs) in enumerate(zip(model.components, state.comp)):
        b = c.omega2_contact(cs, mc)
        g = change[ci]  # the tangent at large strain, added (Weyl)
        total = b + g + (w2_bonded if coupled[ci] else 0.0)
        if total > best[0]:
            best = (total, ci, b, g)
        rate = max(rate, c.damping_rate())
    w2, ci, b, g = best
    if w2 <= 0.0:
        lim[0] = 4 if rate > 0.0 else 0
        return (2.0 / rate if rate > 0.0 else np.inf), lim
    if g > w2 - g:
        lim[0], lim[1] = 1, ci  # the stiffened bulk
    elif b < w2 - b:
        lim[0] = where[0]
        lim[1] = where[1] if where[1] >= 0 else ci
        lim[2] = where[2]
    else:
        lim[1] = ci
        lim[2:] = _stiffest_record(model, ci, mc)
        lim[0] = 3
    return _critical(model, w2, rate, rec), lim


def _reachable(model, rec):
    """The candidate records the estimate counts.

    ``[run] dt_contact_reach = f``: the records whose gap is below ``f`` times the skin,
    those in contact at the last force evaluation (``closed``), and every record of a
    cohesive law (a bond pulls open); `_moved_past_reach` estimates again before any other
    can close.  Absent (None): every candidate, which holds until the next rebuild.
    """
    f = model.dt_contact_reach
    if f is None or not rec["count"]:
        return rec
    iface = model.interface
    keep = (rec["gap"] < f * iface.skin) | rec["closed"] | iface.law_is_czm[rec["law"]]
    return _select(rec, keep)


def _moved_past_reach(model, state):
    """With ``dt_contact_reach = f``: whether the next step could close a record that the
    last estimate left out.  Such a record had a gap of at least ``f skin`` (`_reachable`);
    a gap shrinks by at most the displacement of its point plus that of its segment's
    ends, so the estimate holds while ``2 (d + s) <= f skin``, d the largest displacement of
    a boundary point since the estimate and s a bound on the next step's (`_next_drift`).
    An estimate caps the step so that ``s <= f skin / 4`` (`_motion_cap`): it holds for at
    least its own step."""
    f = model.dt_contact_reach
    iface = model.interface
    if f is None or not iface.active:
        return False
    x0 = state.timestep.get("x_est")
    x = state.iface["x"]
    if x0 is None or x0.shape != x.shape:
        return True
    v, a = _vmax(model, state), _amax(model, state)
    return 2.0 * (iface.moved(x, x0) + _next_drift(state.dt, state.dt, v, a)) > f * iface.skin


def _next_drift(h, h_prev, v, a):
    """Bound on a boundary point's displacement over the next step of ``h`` (µm): its drift
    velocity is the last one, ``v`` (the half step's, `Interface.gather_kinematics`), plus
    the two half kicks ``(h_prev + h) / 2`` at the current forces' acceleration ``a``."""
    return h * (v + max(h, h_prev) * a)


def _vmax(model, state):
    """Largest speed of a boundary point (µm/µs), or with ``[run] motion_frame = "centred"``
    its largest distance from a common velocity (`Interface.speed_bound`)."""
    return model.interface.speed_bound(state.iface["v"])


def _amax(model, state):
    """Bound on the acceleration of a boundary point (µm/µs^2) at the current forces."""
    return max((c.boundary_acceleration_bound(cs) for c, cs in zip(model.components, state.comp)),
               default=0.0)


def _select(rec, keep):
    """The contact records where ``keep`` (count,) bool holds."""
    out = {k: v[keep] for k, v in rec.items() if k != "count"}
    out["count"] = int(np.count_nonzero(keep))
    return out


def _stiffest_record(model, ci, rec):
    """(body, point, law) of the candidate spring with the largest single-spring omega^2 on
    component ``ci`` (``f k w``, f the pair share of ``Interface.contact_records``)."""
    if not rec.get("count"):
        return -1, -1, -1
    comp_of = np.asarray(model.body_component, np.int64)
    k = np.maximum(rec["k_n"], rec["k_t"])
    wa = np.where(comp_of[rec["a_body"]] == ci, rec["a_share"] * k * rec["a_w"], -1.0)
    wb = np.where(comp_of[rec["b_body"]] == ci, rec["b_share"] * k * rec["b_w"], -1.0)
    ia, ib = int(np.argmax(wa)), int(np.argmax(wb))
    if max(wa[ia], wb[ib]) < 0.0:
        return -1, -1, -1
    if wa[ia] >= wb[ib]:
        return int(rec["a_body"][ia]), int(rec["a_point"][ia]), int(rec["law"][ia])
    end = rec["b_point1"][ib] if rec["xi"][ib] > 0.5 else rec["b_point0"][ib]
    return int(rec["b_body"][ib]), int(end), int(rec["law"][ib])


def critical_dt(model, state):
    """Critical step (µs) of the current configuration.

    omega^2 <= max over components of (bulk omega^2 + its growth at large strain + contact
    omega^2); with a damping ratio
    zeta the bound is (2 / omega) (sqrt(1 + zeta^2) - zeta), zeta the largest contact damping
    ratio plus the mass-proportional rate c / (2 omega).
    """
    return _estimate(model, state)[0]


def _note_limit(model, state, dt_c, lim):
    """Keep what bounds the step (``state.timestep``): the latest estimate, the smallest
    since the last frame and what bounded it, and the count of estimates per term."""
    ts = state.timestep
    if "limit" not in ts:
        ts.update(limit=np.full(5, -1, np.int64), frame_min=np.full(1, np.inf),
                  frame_limit=np.full(5, -1, np.int64), counts=np.zeros(len(LIMIT_TERMS), np.int64))
    ts["limit"][:] = lim
    ts["counts"][max(int(lim[0]), 0)] += 1
    if dt_c < ts["frame_min"][0]:
        ts["frame_min"][0] = dt_c
        ts["frame_limit"][:] = lim


def limit_text(model, lim):
    """Words for a limiter ``[term, component, body, point, law]``."""
    term = LIMIT_TERMS[int(lim[0])] if lim[0] >= 0 else "none"
    if term in ("none", "damping"):
        return term
    comp = model.components[int(lim[1])].kind if lim[1] >= 0 else "?"
    if term == "bulk":
        return f"bulk waves of the {comp} bodies"
    words = f"{term} on the {comp} side"
    if lim[4] >= 0:
        words += " (" + "-".join(model.case.contacts[int(lim[4])]["between"]) + ")"
    if lim[2] >= 0:
        words += f", body {model.body_names[int(lim[2])]!r}"
    if lim[3] >= 0:
        first = int(np.flatnonzero(model.interface.pt_body == lim[2])[0]) if lim[2] >= 0 else 0
        words += f" boundary point {int(lim[3]) - first}"
    return words


def _motion_cap(model, state):
    """Largest step whose drift (`_next_drift`: velocity and acceleration) moves no boundary
    point by more than a quarter of the skin; with ``dt_contact_reach = f``, of ``f`` times
    that (half of the reach for a pair), so that a record the estimate left out cannot
    close within the step that follows it (`_moved_past_reach`)."""
    iface = model.interface
    if not iface.active:
        return np.inf
    f = model.dt_contact_reach
    return _drift_cap(model, state, 0.25 * iface.skin * (1.0 if f is None else f))


def _drift_cap(model, state, c):
    """The largest step ``h`` whose drift bound ``h (v + max(h, h_prev) a)`` is at most ``c``
    (µm), v and a the largest speed and acceleration bound of a boundary point (`_vmax`,
    `_amax`), h_prev the current step."""
    v, a = _vmax(model, state), _amax(model, state)
    if a > 0.0:
        h = 2.0 * c / (v + np.sqrt(v * v + 4.0 * a * c))  # _next_drift(h, h, v, a) = c
        if np.isfinite(state.dt) and state.dt > h:  # the kick of the step before counts too
            h = min(h, c / (v + state.dt * a))
        return h
    return c / v if v > 0 else np.inf


def _choose_dt(model, state, change=None):
    """A new estimate and step; ``change`` as in `_estimate`."""
    f = model.dt_contact_reach
    if f is not None and model.interface.active:
        _refresh_candidates(model, state, f)
    state.dt_critical, lim = _estimate(model, state, change)
    if f is not None and model.interface.active:
        state.timestep["x_est"] = state.iface["x"].copy()
    _note_limit(model, state, state.dt_critical, lim)
    if model.dt_mode == "fixed":
        state.dt = model.dt_fixed
    else:
        dt = model.dt_safety * state.dt_critical
        run = model.case.run
        cap = min(_motion_cap(model, state), run["output_interval"], run["duration"])
        state.dt = float(min(dt, cap))
    state.dt_min = min(state.dt_min, state.dt_critical)


def _refresh_candidates(model, state, f):
    """With ``dt_contact_reach = f``: rebuild the candidate lists before an estimate once a
    boundary point has moved ``(1 - f) skin / 2`` since the last rebuild.  A pair outside the
    lists was at least a skin apart at that rebuild; with this, it has closed in by at most
    ``(1 - f) skin`` at the estimate and by ``f skin`` more before the next one
    (`_moved_past_reach`), so it cannot touch while the estimate, which does not count it,
    holds."""
    iface, si = model.interface, state.iface
    if len(si.get("x_ref", ())) and 2.0 * iface.moved(si["x"], si["x_ref"]) > (1.0 - f) * iface.skin:
        iface.rebuild(si)


def _kick_correction(sms, state):
    """`BondMassScaling.kick_correction` of the current forces, made once per force
    evaluation (`_forces` drops it) and by the scaling that made it: the second half kick of
    a step and the first of the next share one solve."""
    got = state.scratch.get("kick_correction")
    if got is None or got[0] is not sms:
        got = state.scratch["kick_correction"] = (sms, sms.kick_correction())
    return got[1]


def _forces(model, state, dt, prof=None):
    """Forces at the state's positions: (whether the candidate lists were rebuilt, the
    components' `bulk_omega2_change` if so, else None).

    The boundary points are gathered, and the lists rebuilt, before the components' own
    forces (which they do not read): after a rebuild an estimate follows, and the meshfree
    forces then make its tangent pass in their own pass over the Gauss points."""
    t = state.t
    state.scratch.pop("kick_correction", None)
    iface = model.interface
    rebuilt = False
    if iface.active:
        _timed(prof, "interface: gather", iface.gather_kinematics, state.iface, state.comp)
        if _timed(prof, "interface: rebuild check", iface.needs_rebuild, state.iface):
            _timed(prof, "interface: rebuild", iface.rebuild, state.iface)
            rebuilt = True
    change = None
    if rebuilt:
        change = [_timed(prof, f"{c.kind}: internal forces", c.compute_forces_and_bulk_change, cs, t)
                  for c, cs in zip(model.components, state.comp)]
    else:
        for c, cs in zip(model.components, state.comp):
            _timed(prof, f"{c.kind}: internal forces", c.compute_forces, cs, t)
    if iface.active:
        _timed(prof, "interface: laws", iface.contact_forces, state.iface, dt)
        _timed(prof, "interface: scatter", iface.scatter_forces, state.iface, state.comp)
    return rebuilt, change


def initialise(model, state):
    """Forces at t = 0 and the first step size."""
    state.ledger = {"external_work": 0.0, "dissipated": 0.0, "removed": 0.0}
    _choose_dt(model, state, _forces(model, state, 0.0)[1])
    state.ledger["energy0"] = energies(model, state)["total"]


def step(model, state, dt=None, profile=None):
    """Advance one step of ``dt`` (µs; default the scene's current step).

    ``profile``: a `Profile` that adds the wall time of every phase (None: not timed).
    """
    h = state.dt if dt is None else dt
    comps = model.components
    prof = profile
    sms = mass_scaler(model, state)
    if sms is not None:
        corr = _timed(prof, "mass scaling", _kick_correction, sms, state)
    for c, cs in zip(comps, state.comp):
        _timed(prof, f"{c.kind}: kick", c.kick, cs, 0.5 * h, state.t + 0.5 * h)
    if sms is not None:
        _timed(prof, "mass scaling", sms.apply, corr, 0.5 * h)
    for c, cs in zip(comps, state.comp):
        _timed(prof, f"{c.kind}: drift", c.drift, cs, h, state.t)
    state.t += h
    rebuilt, change = _forces(model, state, h, prof)
    if sms is not None:
        corr = _timed(prof, "mass scaling", _kick_correction, sms, state)
    for c, cs in zip(comps, state.comp):
        _timed(prof, f"{c.kind}: kick", c.kick, cs, 0.5 * h, state.t)
    if sms is not None:
        _timed(prof, "mass scaling", sms.apply, corr, 0.5 * h)
    state.step += 1
    if prof is not None:
        prof.n += 1
    if model.dt_mode == "auto" and (rebuilt or _moved_past_reach(model, state)):
        _timed(prof, "time step estimate", _choose_dt, model, state, change)
    elif rebuilt:
        state.dt_critical, lim = _estimate(model, state, change)
        _note_limit(model, state, state.dt_critical, lim)
        state.dt_min = min(state.dt_min, state.dt_critical)


def energies(model, state):
    """The energy ledger (µJ/m): kinetic, elastic, contact, dissipated, removed, external work.

    ``balance`` = kinetic + elastic + contact + dissipated + removed - external_work, which a
    conservative integration keeps at its initial value; ``error`` is its change divided by
    the largest energy involved.
    """
    kin = ela = ext = diss = 0.0
    sms = mass_scaler(model, state)
    if sms is not None:
        kin += sms.added_kinetic()
    for c, cs in zip(model.components, state.comp):
        k, e = c.energies(cs)
        kin += k
        ela += e
        w = cs.get("work")
        if w is not None:
            ext += float(w[0])
            diss += float(w[1])
    contact = 0.0
    si = state.iface
    if "energy" in si:
        contact = float(si["energy"][0])
        diss += float(si["diss"].sum())
    for key in ("bond_energy",):
        if key in si:
            contact += float(si[key][0])
    if "bond_diss" in si:
        diss += float(si["bond_diss"][0])
    removed = state.ledger.get("removed", 0.0)
    total = kin + ela + contact + diss + removed - ext
    out = {"kinetic": kin, "elastic": ela, "contact": contact, "dissipated": diss,
           "removed": removed, "external_work": ext, "total": total}
    e0 = state.ledger.get("energy0", total)
    # energies below 1e-9 µJ/m are round-off for any scene of this code (a 1 µm grain
    # at 1 mm/s carries 4e-6 µJ/m): a floor keeps a scene at rest from reporting noise / noise
    scale = max(abs(kin), abs(ela), abs(contact), abs(diss), abs(ext), abs(e0), 1e-9)
    out["error"] = (total - e0) / scale
    return out
