"""The instability guard: stop a run whose state has gone wrong, and say where.

Three triggers, checked by the runner (``hybrid.runner.run``):

- an inverted element (FEM, J <= 0) or meshfree Gauss point, read from the components'
  flags after every step (a few integer reads); linear-elastic FEM elements, whose force
  kernel computes no J, are checked at every frame;
- a NaN or Inf in any array of the state, scanned at every frame;
- an energy balance error above ``[run] max_energy_error`` (default 5 %), at every frame.

Each raises `InstabilityError` with one message naming the step, the time, the body and
node where it happened, and the largest force and velocity of the scene (with their body
and node), so that a user sees at once whether a spring was too stiff for the step or a
body was launched.  The runner keeps the last good state (the previous frame) as a
checkpoint beside the result file.
"""

import warnings

import numpy as np

from .errors import SimulationError

__all__ = ["InstabilityError", "StabilityWarning", "check_step", "check_frame", "setup_warnings",
           "locate"]


class InstabilityError(SimulationError):
    """The state went wrong (non-finite, inverted, energy not conserved); the run stopped."""


class StabilityWarning(UserWarning):
    """A set-up choice that puts the run at risk (a fixed step above the critical step)."""


def locate(model, ci, row):
    """``"body 'name' node k"`` of row ``row`` of component ``ci``'s node arrays."""
    return model.components[ci].describe_row(row)


def _largest(model, state, which):
    """(value, where) of the largest finite row norm of the velocities (1) or forces (2)."""
    best, where = 0.0, "nowhere"
    for ci, (comp, cs) in enumerate(zip(model.components, state.comp)):
        keys = comp.node_keys
        if not keys or keys[which] not in cs:
            continue
        a = np.asarray(cs[keys[which]], float)
        if a.ndim != 2 or not len(a):
            continue
        n = np.sqrt(np.sum(a[:, :2] ** 2, axis=1))
        n[~np.isfinite(n)] = -1.0
        k = int(np.argmax(n))
        if n[k] > best:
            best, where = float(n[k]), locate(model, ci, k)
    return best, where


def _context(model, state):
    v, vw = _largest(model, state, 1)
    f, fw = _largest(model, state, 2)
    fs = f"{f:.4g} N/m ({fw})" if f > 0 else "0 N/m"
    vs = f"{v:.4g} m/s ({vw})" if v > 0 else "0 m/s"
    return (f"; largest force {fs}, largest velocity {vs}; "
            f"dt = {state.dt:.4g} us, critical step {state.dt_critical:.4g} us")


def _fail(model, state, what):
    raise InstabilityError(f"unstable at step {state.step}, t = {state.t:.6g} us: {what}"
                           + _context(model, state))


def _check_finite(model, state):
    """Raise `InstabilityError` naming the first non-finite array, row, body and node."""
    for ci, (comp, cs) in enumerate(zip(model.components, state.comp)):
        for key, a in cs.items():
            if a.dtype.kind != "f" or np.all(np.isfinite(a)):
                continue
            flat = a.reshape(len(a), -1) if a.ndim and len(a) else a.reshape(1, -1)
            bad = np.flatnonzero(~np.all(np.isfinite(flat), axis=1))
            where = (locate(model, ci, int(bad[0])) if key in comp.node_keys
                     else f"{comp.kind} array {key!r}")
            _fail(model, state, f"non-finite {key} in {where} ({len(bad)} rows)")
    iface = model.interface
    for key in ("x", "v", "f"):  # the boundary points (other interface arrays hold inf gaps)
        a = state.iface.get(key)
        if a is not None and not np.all(np.isfinite(a)):
            k = int(np.flatnonzero(~np.all(np.isfinite(a), axis=1))[0])
            _fail(model, state, f"non-finite interface {key} at boundary point {k} of body "
                  f"{model.body_names[iface.pt_body[k]]!r}")


def check_step(model, state):
    """Raise `InstabilityError` if a component flagged inverted material in the last step
    (or, when the flag comes from a NaN, name the non-finite array)."""
    if not any(comp.inverted(cs) for comp, cs in zip(model.components, state.comp)):
        return
    # an inverted point first (the cause; its NaN stress spreads in the same step), then a
    # non-finite state (a flag raised by NaN positions)
    for comp, cs in zip(model.components, state.comp):
        where = comp.inversion(cs) if comp.inverted(cs) else None
        if where is not None:
            _fail(model, state, where)
    _check_finite(model, state)
    _fail(model, state, "inverted material flagged (J <= 0) where the state is now finite")


def check_frame(model, state, energy, max_error, was_over=False, last=False):
    """Raise `InstabilityError` on a non-finite state, an inverted linear-elastic element
    (`Component.frame_inversion`), or on an energy balance error above
    ``max_error`` (a fraction; ``energy`` is ``hybrid.integrate.energies``) at this frame
    and at the frame before (``was_over``), or at the run's ``last`` frame.

    One frame over the limit is let through: an imposed velocity that jumps at t = 0 makes
    the ledger's first steps err in proportion to dt (measured: 59 % after the first step of
    a stretched grain at dt_safety 0.5, 3.6 % after 18 steps; the error falls with the
    step), while an unstable run stays over the limit with a growing error.

    Returns
    -------
    bool : this frame is over the limit
    """
    _check_finite(model, state)
    for comp, cs in zip(model.components, state.comp):
        where = comp.frame_inversion(cs)
        if where is not None:
            _fail(model, state, where)
    err = energy.get("error", 0.0)
    over = not np.isfinite(err) or abs(err) > max_error
    if over and (was_over or last):
        _fail(model, state, f"energy balance error {100 * abs(err):.3g} % exceeds "
              f"max_energy_error = {100 * max_error:.3g} % (energy not conserved: the step is "
              "too large for the stiffest spring, or a body was launched)")
    return over


def setup_warnings(model, state):
    """Warnings at set-up: a fixed step above the critical step, a step with no dynamic bound."""
    run = model.case.run
    if model.dt_mode == "fixed" and model.dt_fixed > state.dt_critical:
        warnings.warn(f"[run] dt = {model.dt_fixed:.4g} us exceeds the estimated critical step "
                      f"{state.dt_critical:.4g} us ({model.dt_fixed / state.dt_critical:.3g}x): "
                      "the run will likely blow up; use dt = \"auto\" or a smaller dt",
                      StabilityWarning, stacklevel=3)
    if model.dt_mode == "auto" and not np.isfinite(state.dt_critical) and not model.case.contacts:
        # with contacts declared the step is estimated again at every neighbour-list rebuild,
        # as soon as bodies come near; without, nothing will ever bound it
        cap = {"the output interval": run["output_interval"], "the duration": run["duration"]}
        why, val = min(cap.items(), key=lambda kv: kv[1])
        if state.dt < val:
            why = "a quarter of the contact skin over the fastest speed"
        warnings.warn(f"no spring, contact or damper bounds the step: dt = {state.dt:.4g} us "
                      f"({why}); the scene has no deformable body, contact law or damper that "
                      "could set it", StabilityWarning, stacklevel=3)
