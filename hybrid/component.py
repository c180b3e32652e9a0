"""The body protocol: what every body model hands to the interface and the integrator.

See docs/architecture.md for the table of members.  A component holds *all* bodies of one
model kind in flat arrays; the scene holds one component per kind that its case declares.
"""

from abc import ABC, abstractmethod

import numpy as np

__all__ = ["Component"]


def body_table(gi, body):
    """The case table a body's messages name: ``bodies[gi]`` for a listed body, the
    generator's table for a generated one (``body["table"]``, set by `hybrid.scene`)."""
    return body.get("table", f"bodies[{gi}]")


class Component(ABC):
    """Base class of body components (rigid, fem, meshfree, and the test stand-in springs).

    Everything a component is (its static arrays, where it sits in the scene, whether it
    runs threaded kernels) is set in its construction and never written again; everything
    a step changes lives in the dict of arrays `init_state` returns.  The abstract methods
    are required; every other member has a declared default here, so callers never probe
    with ``hasattr``.  docs/architecture.md has the table of members.
    """

    #: model kind: "rigid", "fem", "meshfree", "springs"
    kind = "abstract"
    #: whether its boundary points move with deformable DOFs (its node groups are written
    #: under ``/nodes/<group>`` of the result file by `node_output`)
    deformable = False
    #: (n_bodies,) int64 global body indices
    body_index = np.zeros(0, np.int64)
    #: (n_bodies,) str: the case name of each of its bodies, in its body order
    body_names = ()
    #: (n_bodies,) str: the group of each of its bodies
    body_groups = ()
    #: (n_boundary,) int64 global body index of each boundary point
    boundary_body = np.zeros(0, np.int64)
    #: (n_boundary, 2) int64 local boundary-point indices, material on the left of a -> b
    boundary_segments = np.zeros((0, 2), np.int64)
    #: (n_boundary,) float inverse mass a force on the point accelerates (0: immovable)
    boundary_inv_mass = np.zeros(0)
    #: (n_boundary,) bool: point belongs to a rigid body (the interface shares its mass by length)
    boundary_rigid = np.zeros(0, bool)
    #: (n_boundary,) float or None: consistent tributary length of a point divided by the
    #: half-sum of its two segments (None: 1 everywhere; P2 edges: 2/3 corner, 4/3 mid-side)
    boundary_weight = None
    #: where its boundary points start in the scene's global boundary arrays (given to
    #: its construction by the scene: the points of the components before it)
    point_offset = 0
    #: the ``[[loads]]`` entries on its bodies, each a dict with the case ``index``; row k of
    #: `load_reactions` is ``loads[k]``
    loads = ()

    @classmethod
    def build(cls, run, materials, bodies, loads, base_dir=".", *, threads=1, point_offset=0):
        """Build from normalised case entries (the kinds the scene registers).

        Parameters
        ----------
        run : dict, the case's ``[run]``
        materials : dict name -> material dict
        bodies : list of (global body index, body dict)
        loads : list of (load index, load dict) acting on these bodies
        base_dir : str, the folder relative paths of the case resolve from
        threads : int, numba threads the scene runs with (> 1: threaded kernels)
        point_offset : int, see `point_offset`
        """
        raise NotImplementedError(f"{cls.__name__} is not built from case tables")

    @property
    def n_boundary(self):
        return len(self.boundary_body)

    @property
    def n_bodies(self):
        return len(self.body_index)

    @property
    def body_mass(self):
        """(n_bodies,) float: the mass of each body a rigid boundary point belongs to (the
        interface splits it along the boundary); 0 for deformable bodies, whose points carry
        their own `boundary_inv_mass`."""
        return np.zeros(self.n_bodies)

    # --- state and step -------------------------------------------------------------
    @abstractmethod
    def init_state(self):
        """Return a dict of arrays: everything a step of this component changes."""

    @abstractmethod
    def kick(self, st, h, t):
        """Velocity update ``v += h M^-1 f`` over a half step ending at time ``t`` (µs).

        Imposed DOFs (the velocity loads, frozen bodies) take their imposed velocity and
        the force this needs is the load's reaction.
        """

    @abstractmethod
    def drift(self, st, h, t):
        """Position update ``x += h v`` over ``[t, t + h]`` (µs)."""

    @abstractmethod
    def compute_forces(self, st, t):
        """Zero the force accumulators and add internal, body and load forces at time t."""

    @abstractmethod
    def boundary_kinematics(self, st, x_out, v_out):
        """Write boundary-point positions and velocities into ``(n_boundary, 2)`` arrays."""

    @abstractmethod
    def add_boundary_forces(self, st, f):
        """Add forces ``f (n_boundary, 2)`` (N/m) on boundary points to this component's DOFs."""

    def deactivate(self, st, global_bodies):
        """Freeze bodies (global indices; others are ignored): zero velocity, imposed from
        now on.  Returns the kinetic energy they carry away (µJ/m).

        Default: the kind cannot freeze its bodies (FEM); they keep moving, and leave only
        the contact detection (the interface's `deactivate_bodies`).
        """
        return 0.0

    # --- time step ------------------------------------------------------------------
    def omega2_bulk(self):
        """Largest squared angular frequency (1/µs^2) of the free component (0: no
        internal springs, as for rigid bodies)."""
        return 0.0

    @abstractmethod
    def omega2_contact(self, st, rec):
        """Largest squared angular frequency added by the contact springs in ``rec``.

        ``rec`` is a dict of arrays describing candidate contacts (see
        ``hybrid.interface.Interface.contact_records``); each component reads the rows
        where one of its points is involved.
        """

    def damping_rate(self):
        """Largest mass-proportional damping rate (1/µs) of its materials."""
        return 0.0

    def boundary_acceleration_bound(self, st):
        """Bound (µm/µs^2) on the acceleration of its boundary points at the state's forces,
        for ``[run] dt_contact_reach`` (`hybrid.integrate._motion_cap`). Default 0: a
        deformable body's step is bounded by its own critical step, over which its points
        move by its velocities and by displacements of the order of its elastic ones."""
        return 0.0

    def bulk_omega2_change(self, st):
        """Bound (1/µs^2) on how much the bulk's ``omega2_bulk`` has grown at the state's
        deformation (the tangent of a hyperelastic material under large strain,
        `hybrid.kernels.tangent`); 0 for materials whose stiffness does not change."""
        return 0.0

    def compute_forces_and_bulk_change(self, st, t):
        """`compute_forces`, then `bulk_omega2_change` at the same deformation (returned):
        for the force evaluation that a time-step estimate follows (`hybrid.integrate`).  A
        kind may compute both in one pass."""
        self.compute_forces(st, t)
        return self.bulk_omega2_change(st)

    # --- the assembled linearised operator (hybrid/spectrum.py) -----------------------
    #: state keys of its DOF velocity and DOF force arrays (the same shape): the operator
    #: moves its boundary points through `boundary_kinematics` with trial velocities in
    #: the first and reads `add_boundary_forces` from a zeroed second (None: no DOFs)
    dof_keys = None

    def dof_inv_mass(self, st):
        """Inverse mass of every DOF, shaped like ``st[dof_keys[0]]``; 0 where imposed."""
        raise NotImplementedError(f"the {self.kind} component offers no DOF masses")

    def stiffness_action(self, u, f):
        """``f -= K u``: the bulk stiffness at the reference state (small strain) applied
        to DOF displacements ``u`` (shaped like the DOF arrays).  Default: no internal
        springs (rigid bodies)."""

    def point_jacobian(self):
        """Sparse ``(2 n_boundary, n_dof)`` map of DOF velocities (flattened DOF arrays) to
        boundary-point velocities (x, y interleaved), when it is constant (deformable
        bodies); None where it turns with the body (rigid)."""
        return None

    # --- output ---------------------------------------------------------------------
    @abstractmethod
    def energies(self, st):
        """Kinetic and elastic energy, µJ/m."""

    def load_reactions(self, st, t):
        """(n_loads, 2) float, N/m: the force each of its loads exerts on its body at time
        ``t`` (µs, the state's time)."""
        return np.zeros((len(self.loads), 2))

    def node_reference(self):
        """{group: (N, 2) float} reference node positions (µm) of its deformable groups."""
        return {}

    def node_output(self, st, fields):
        """{group: {field: array}} of the requested node fields of its deformable groups."""
        return {}

    def node_damage(self, point_damage):
        """{group: (N,) float} node damage from the damage of its boundary points."""
        return {}

    def node_cells(self):
        """{group: {"cells", "cell_type", "body", "body_names"}} of its deformable groups."""
        return {}

    # --- the instability guard (hybrid/guard.py) ----------------------------------
    #: state keys of its node (rigid: body) arrays: (position-like, velocity, force); the
    #: guard names the largest velocity and force, and the row of a non-finite value
    node_keys = ()

    #: (n_bodies + 1,) int64: where each body's nodes start in its node arrays (deformable
    #: components; None: no node arrays)
    body_node = None

    def row_bodies(self):
        """(n_rows,) int64: the global body of each row of its ``node_keys`` arrays."""
        if self.body_node is None:
            return np.zeros(0, np.int64)
        return np.repeat(self.body_index, np.diff(self.body_node)).astype(np.int64)

    def describe_row(self, row):
        """``"body 'name' node k"`` (k counted within the body) of a row of its node arrays."""
        rb = self.row_bodies()
        if row >= len(rb):
            return f"{self.kind} row {row}"
        b = int(rb[row])
        first = int(np.flatnonzero(rb == b)[0])
        return f"body {self._name_of(b)!r} node {row - first}"

    def _name_of(self, global_body):
        return self.body_names[int(np.flatnonzero(self.body_index == global_body)[0])]

    def inverted(self, st):
        """True when the last step flagged inverted material (J <= 0); a few integer reads."""
        return False

    def inversion(self, st):
        """Where the material is inverted (a phrase for the guard's message), or None when
        no point is inverted any more (the flag came from a non-finite state)."""
        return None

    def frame_inversion(self, st):
        """Where the body is inverted by a check too costly for every step (a phrase for the
        guard's message), or None; called once per frame.  Default: nothing to check."""
        return None
