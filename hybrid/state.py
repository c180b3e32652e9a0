"""Everything a step changes, in one object: a checkpoint is one write of it."""

import dataclasses
from dataclasses import dataclass, field

import numpy as np

__all__ = ["State"]


@dataclass
class State:
    """Time, step count, per-component arrays, interface arrays and the energy ledger.

    Attributes
    ----------
    t : float, µs
    step : int
    dt : float, µs, the current step
    dt_critical : float, µs, the latest critical-step estimate
    comp : list of dict of arrays, one per component (same order as ``Model.components``)
    iface : dict of arrays (boundary arrays, candidate lists, contact history)
    ledger : dict of float, accumulated energies (µJ/m) not held by the components
    wear : dict of arrays, the wear probe's memory (ejected grains, where they broke free)
    timestep : dict of arrays, what bounds the step (``hybrid.integrate._note_limit``)
    scratch : dict, objects derived from the arrays and rebuilt from them when missing (the
        factorised mass matrix of ``bond_mass_scaling``); not saved in checkpoints
    """

    t: float = 0.0
    step: int = 0
    dt: float = 0.0
    dt_critical: float = np.inf
    dt_min: float = np.inf
    comp: list = field(default_factory=list)
    iface: dict = field(default_factory=dict)
    ledger: dict = field(default_factory=dict)
    wear: dict = field(default_factory=dict)
    timestep: dict = field(default_factory=dict)
    scratch: dict = field(default_factory=dict)

    def __deepcopy__(self, memo):
        """A copy of everything but ``scratch`` (derived objects, rebuilt on demand)."""
        import copy

        out = State()
        for f in dataclasses.fields(self):
            if f.name != "scratch":
                setattr(out, f.name, copy.deepcopy(getattr(self, f.name), memo))
        return out

    def arrays(self):
        """Flat mapping ``name -> array`` of every array in the state (for checkpoints)."""
        out = {}
        for k, d in enumerate(self.comp):
            for n, a in d.items():
                out[f"comp{k}/{n}"] = a
        for n, a in self.iface.items():
            out[f"iface/{n}"] = a
        for n, a in self.wear.items():
            out[f"wear/{n}"] = a
        for n, a in self.timestep.items():
            out[f"timestep/{n}"] = a
        return out

    def scalars(self):
        """Time, step counters and the ledger: the non-array part of the state."""
        out = {"t": self.t, "step": self.step, "dt": self.dt, "dt_critical": self.dt_critical,
               "dt_min": self.dt_min}
        out.update({f"ledger/{k}": v for k, v in self.ledger.items()})
        return out
