"""The frozen part of a scene: components, interface, bookkeeping of names and loads."""

from dataclasses import dataclass

__all__ = ["Model"]


@dataclass(frozen=True)
class Model:
    """What a step reads and never changes (built by ``hybrid.scene.build_scene``).

    Attributes
    ----------
    case : hybrid.case.Case
    components : tuple of Component, one per body model present in the case
    interface : hybrid.interface.Interface
    bodies : tuple of dict, the case's bodies with the generated ones, global body order
    body_names : tuple of str, global body order
    body_component : tuple of int, component of each body
    group_names : tuple of str
    load_slots : tuple of (component index, row), per case load, where its reaction is read
    omega2_bulk : tuple of float, 1/µs^2: each component's ``omega2_bulk()`` at set-up
    threads : int, numba's thread count for this scene (``[run] threads``, capped)
    dt_mode : "auto" or "fixed"
    dt_fixed : float, µs (fixed mode)
    dt_safety : float
    dt_estimate : "bounds" or "lanczos" (``[run] dt_estimate``, `hybrid.integrate`)
    bond_mass_scaling : float, ``[run] bond_mass_scaling`` (0: off; `hybrid.mass_scaling`)
    dt_contact_reach : float or None, ``[run] dt_contact_reach``: the Mohr-Coulomb springs the
        estimate counts are those within this fraction of the skin, estimated again whenever
        a boundary point has moved half of it (None: every candidate, at rebuilds only)
    prepack : dict or None, what ``[prepack]`` did at set-up (`hybrid.generate.prepack`)
    """

    case: object
    components: tuple
    interface: object
    bodies: tuple
    body_names: tuple
    body_component: tuple
    group_names: tuple
    load_slots: tuple
    omega2_bulk: tuple
    threads: int = 1
    dt_mode: str = "auto"
    dt_fixed: float = 0.0
    dt_safety: float = 0.5
    dt_estimate: str = "bounds"
    bond_mass_scaling: float = 0.0
    dt_contact_reach: float | None = None
    prepack: dict | None = None

    def component(self, kind):
        """The component of one model kind, or None when the scene has none."""
        for c in self.components:
            if c.kind == kind:
                return c
        return None
