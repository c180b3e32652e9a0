"""The frozen part of a scene: components, interface, bookkeeping of names and loads."""

from dataclasses import dataclass, field

__all__ = ["Model"]


@dataclass
class Model:
    """What a step reads and never changes.

    Attributes
    ----------
    case : hybrid.case.Case
    components : list of Component, one per body model present in the case
    interface : hybrid.interface.Interface
    body_names : list of str, global body order
    body_component : list of int, component of each body
    group_names : list of str
    load_slots : list of (component index, row), per case load, where its reaction is read
    dt_mode : "auto" or "fixed"
    dt_fixed : float, µs (fixed mode)
    dt_safety : float
    """

    case: object
    components: list
    interface: object
    body_names: list
    body_component: list
    group_names: list
    load_slots: list
    dt_mode: str = "auto"
    dt_fixed: float = 0.0
    dt_safety: float = 0.5
    extras: dict = field(default_factory=dict)

    def component(self, kind):
        """The component of one model kind, or None when the scene has none."""
        for c in self.components:
            if c.kind == kind:
                return c
        return None
