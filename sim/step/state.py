"""The world step's structures: floe state and constants, buffers, hull and step scalars.

NamedTuples of arrays and scalars, passed whole into the kernels (numba types each as a
heterogeneous tuple; a field access costs nothing after compilation). Kept apart from
:mod:`sim.step.world_step` so that the contact kernels (:mod:`sim.contact.forces`) can
name them without an import circle.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Floes(NamedTuple):
    """Floe state (structure of arrays), world frame.

    Attributes:
        pos: (n, 3) centres [m]. quat: (n, 4) orientations (w, x, y, z), body -> world.
        vel: (n, 3) velocities [m/s]. omega: (n, 3) angular velocities [rad/s].
    """

    pos: np.ndarray
    quat: np.ndarray
    vel: np.ndarray
    omega: np.ndarray


class FloeProps(NamedTuple):
    """Per-floe constants of the world step.

    mass (n,) [kg], inertia (n, 2) (I_1, I_3) [kg m^2], core_radius, dil_radius and
    outer_radius (n,) [m], kind (n,) int64 index of the hydro table.
    """

    mass: np.ndarray
    inertia: np.ndarray
    core_radius: np.ndarray
    dil_radius: np.ndarray
    outer_radius: np.ndarray
    kind: np.ndarray


class Buffers(NamedTuple):
    """Contact lists (fixed capacity), histories and scratch arrays.

    ``n_prev`` (1,) holds the length of the previous contact list (prev_i, prev_j, prev_ft,
    prev_warm; the new list new_* likewise);
    ``hull_ft`` (n, 3) the floe-hull tangential histories [N]; ``hull_prev`` (n,) the floes
    touching the hull after the last step (``n_hull_prev`` (1,) of them, sorted), a superset
    of the floes with a non-zero ``hull_ft`` row. Neighbour list: ``pair_i``, ``pair_j``
    hold it, ``nl_ref`` (n, 3) the centres at its build [m], ``nl_cell_start`` and
    ``nl_floes`` the cell lists of its build grid (:func:`sim.contact.broadphase.build_level_cells`:
    n entries plus the large floes' footprints), ``nl_info`` (3,) int64 [valid (0: rebuild at the
    next step), builds so far, pairs in the list]; whoever moves, reorders or replaces
    floes or pair buffers outside the step sets ``nl_info[0] = 0``. ``nl_counts`` (2,)
    int64: the work of the last build (:func:`sim.contact.broadphase.floe_pairs` ``counts``).
    ``par_i_start``, ``par_j_start`` (n + 1,) and ``par_j_pairs`` (capacity,): the list's
    index by floe; ``par_code``, ``par_delta`` (capacity,) and ``par_record`` (capacity,
    PAIR_RECORD) the per-pair results of the floe-floe pass 1; ``par_drag`` (n, 3) the floes' drag
    (:func:`sim.contact.forces.floe_floe_contacts`, :mod:`sim.step.parallel`). Floe-hull list
    (:func:`_hull_list`): ``hp_start`` (m + 1,) and ``hp_floes`` (capacity,) int64 the
    floes of each hull disk, ``hp_ref`` (n, 3) the floe centres, ``hp_ref_c`` (m, 3) the
    disk centres and ``hp_ref_o`` (3,) the hull's reference point at its build [m],
    ``hp_info`` (3,) int64 [valid, builds so far, pairs]. Floes or a hull moved outside
    the step need nothing (the check measures the displacements from the stored build
    positions); whoever reorders or replaces the floes sets ``hp_info[0] = 0``.
    ``wall_ft`` (n, 3): each floe's tangential force history against a lateral wall [N]
    (:mod:`sim.contact.walls`; zero rows without walls).
    The record of the hull contacts (:func:`sim.contact.forces.floe_hull_contacts`, one
    row per touching floe and DEM step, in the order the hull load sums them): ``hc_idx``
    (capacity, 3) int64 [DEM step of the kernel call, floe row, hull disk of the floe's
    largest overlap], ``hc_force`` (capacity, 3) the contact's force on the hull [N], world;
    ``hc_n`` (1,) int64 the rows written (the step returns before a step whose contacts
    might not fit, as for the other buffers; the caller reads and resets it);
    ``hull_disk`` (n,) int64 scratch: each touching floe's disk of largest overlap.
    """

    pair_i: np.ndarray
    pair_j: np.ndarray
    prev_i: np.ndarray
    prev_j: np.ndarray
    prev_ft: np.ndarray
    prev_warm: np.ndarray
    new_i: np.ndarray
    new_j: np.ndarray
    new_ft: np.ndarray
    new_warm: np.ndarray
    n_prev: np.ndarray
    hull_ft: np.ndarray
    cell_of: np.ndarray
    cell_start: np.ndarray
    cell_floes: np.ndarray
    normals: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    v_sub: np.ndarray
    work_w: np.ndarray
    work_n: np.ndarray
    work_p: np.ndarray
    work_d: np.ndarray
    touched: np.ndarray
    hull_prev: np.ndarray
    n_hull_prev: np.ndarray
    nl_ref: np.ndarray
    nl_cell_start: np.ndarray
    nl_floes: np.ndarray
    nl_info: np.ndarray
    nl_counts: np.ndarray
    par_i_start: np.ndarray
    par_j_start: np.ndarray
    par_j_pairs: np.ndarray
    par_code: np.ndarray
    par_delta: np.ndarray
    par_record: np.ndarray
    par_drag: np.ndarray
    hp_start: np.ndarray
    hp_floes: np.ndarray
    hp_ref: np.ndarray
    hp_ref_c: np.ndarray
    hp_ref_o: np.ndarray
    hp_info: np.ndarray
    wall_ft: np.ndarray
    hc_idx: np.ndarray
    hc_force: np.ndarray
    hc_n: np.ndarray
    hull_disk: np.ndarray


class Hull(NamedTuple):
    """A rigid hull of dilated disks and its motion (prescribed, or the vessel's).

    Attributes:
        body_c, body_n: (m, 3) disk centres [m] and normals in the hull frame.
        core, dil: (m,) disk R and r [m].
        ref: (3,) world position of the reference point (midship, centreline, z = 0) [m].
        quat: (4,) orientation, hull -> world.
        vel: (3,) velocity of the reference point [m/s]; omega: (3,) angular velocity
            [rad/s] (prescribed, or set from the vessel's nu each step).
        world_c, world_n: (m, 3) disk centres and normals in the world frame (derived).
        disk_force: (m, 3) ice force on each disk in the last step [N], world frame, with
            ``StepParams.disk_loads`` (each floe's combined contact shared out over its
            disks in proportion to their overlaps; the rows sum to the hull's ice force to
            round-off); left as it is otherwise. With ``disk_loads`` also, each step:
        disk_sum, disk_abs_sum: (m, 3) running sums of disk_force and of |disk_force| [N].
        disk_side: (m,) int64 the side of each disk (0 centreline, 1 port y' > 0, 2
            starboard y' < 0).
        side_rec: (k, 2) per step the world-y force on the port and the starboard disks [N],
            written at row ``side_n[0]`` (then incremented) while it is below k.
        side_n: (1,) int64 the rows of ``side_rec`` written.
    """

    body_c: np.ndarray
    body_n: np.ndarray
    core: np.ndarray
    dil: np.ndarray
    ref: np.ndarray
    quat: np.ndarray
    vel: np.ndarray
    omega: np.ndarray
    world_c: np.ndarray
    world_n: np.ndarray
    disk_force: np.ndarray
    disk_sum: np.ndarray
    disk_abs_sum: np.ndarray
    disk_side: np.ndarray
    side_rec: np.ndarray
    side_n: np.ndarray


class StepParams(NamedTuple):
    """Scalars of the step: time step, domain, grid, contact, water, checks and flags.

    ``max_outer_radius``: the largest floe bounding radius R + r [m] (hull search reach).
    ``has_vessel``: the hull is a ship of :mod:`sim.ship.vessel` (thrusters and mooring step
    with the world; with a "spread" or "turret" mooring it moves under the ice load).
    ``skin``: neighbour-list skin [m]; its build grid
    (:func:`sim.contact.broadphase.neighbour_grid`):
    ``nl_split`` the largest outer radius of a small floe [m], ``nlx``, ``nly`` the fine
    cells (no smaller than 2 nl_split + skin), ``nbx``, ``nby`` the coarse cells of the
    larger floes (no smaller than 2 max R_o + skin; 0, 0: one level). ``parallel``: the
    per-floe and per-pair kernels run on numba's threads (:mod:`sim.step.parallel`; bitwise the
    serial results). ``walls``: lateral walls at y = 0 and y = ``wall_width`` [m]
    (:mod:`sim.contact.walls`; ``width`` is then the period, the channel plus a wall slab).
    ``disk_loads``: fill ``Hull.disk_force`` each step (a diagnostic; the loads are the same).
    """

    dt: float
    length: float
    width: float
    ncx: int
    ncy: int
    kn: float
    kt: float
    mu: float
    mu_hull: float
    zeta: float
    rho_w: float
    gravity: float
    drag_coef: float
    added_mass_coef: float
    ke_max: float
    check_every: int
    max_outer_radius: float
    has_hull: bool
    has_vessel: bool
    skin: float
    nl_split: float
    nlx: int
    nly: int
    nbx: int
    nby: int
    parallel: bool
    walls: bool = False
    wall_width: float = 0.0
    disk_loads: bool = False


class ContactList(NamedTuple):
    """One floe-floe contact list, sorted by (i, j): a view of two of ``Buffers``' arrays.

    The step's previous and new lists (``Buffers.prev_*``, ``Buffers.new_*``) trade roles
    each step; a ContactList names the arrays of one role so that a kernel cannot mix them.

    Attributes:
        i, j: (capacity,) int64 floe indices of each contact, i < j.
        ft: (capacity, 3) tangential force of each contact [N].
        warm: (capacity, 4) the warm start of each contact's geometry at the next step: the
            circle holding its closest rim point (1: floe i's, 2: floe j's, 0: none) and
            that point relative to the floe's centre [m]
            (:func:`sim.contact.geometry.contact_geometry_warm`).
    """

    i: np.ndarray
    j: np.ndarray
    ft: np.ndarray
    warm: np.ndarray
