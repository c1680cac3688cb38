"""The world's step: the one place that knows the order of the kernels.

Per DEM step:
  1. core normals from the quaternions;
  2. broad phase: a Verlet neighbour list (pairs within R_o,i + R_o,j + skin; built on a
     two-level grid when the floes are unequal, :func:`sim.contact.broadphase.neighbour_grid`),
     rebuilt only when some floe has moved half the skin relative to the common drift
     since the last build (:func:`sim.contact.broadphase.displacement_bound`); it holds a superset
     of the overlapping pairs in the same (i, j) order, so the contact sums are those of a
     list rebuilt every step, bitwise. On buffer overflow return before any state changes, so
     that the caller can grow the buffers and repeat the step bitwise. With a hull, a
     floe-hull list (the floes within reach + skin of each hull disk,
     :func:`sim.contact.broadphase.hull_pairs`), rebuilt when a floe and a disk may have closed
     the skin (:func:`_hull_list`): a superset of the floes within reach, each floe's
     overlaps summed in disk order, so bitwise the sums of a search every step;
  3. hydrodynamics (buoyancy, drag force and moment, immersed volume for added mass,
     :func:`sim.step.parallel.hydro_block`);
  4. floe-floe contacts (narrow phase, forces, history merge), in three passes: each
     pair's force to a record, the contact list compacted, each floe's sum gathered in
     the order of the sorted list (:func:`sim.contact.forces.floe_floe_contacts`);
  5. floe-hull contacts (one combined contact per floe), the hull's ice load and the
     record of each contact's force on the hull (``Buffers.hc_*``); with
     lateral walls (``prm.walls``) the floe-wall contacts (:mod:`sim.contact.walls`);
  6. integration (gravity, added mass, exact free rotation after the torque kick,
     :func:`sim.step.integrate.integrate_block`);
  7. periodic wrap, history swap (the two contact lists trade roles, no copy); the hull:
     with a free vessel (``has_vessel`` and a "spread" or "turret" mooring)
     :func:`sim.ship.vessel.vessel_substep` advances the ship under this step's ice load and
     the hull disks follow its pose; otherwise the prescribed motion (a rigid mooring
     only ramps the thrusters) (:func:`_hull_kinematics`); the load record
     (:func:`_load_row`);
  8. every ``check_every`` steps: NaN/Inf and kinetic-energy blow-up checks
     (:func:`_check_floes`).

With ``StepParams.parallel`` the per-floe and per-pair kernels of 1, 3, 4 and 6 run on
numba's threads (:mod:`sim.step.parallel`), bitwise the same results for any thread count;
they are compiled in only with ``world_step(..., threads=True)`` (the serial step's
compilation skips them).

The kernels take the step's structures whole (:mod:`sim.step.state`: ``Floes``,
``FloeProps``, ``Buffers``, ``Hull``, ``StepParams``, also importable from here, and a
``ContactList`` for each of the previous and new contact lists, which trade roles). The
step's own helpers are inlined (``inline="always"``): a call pays for every array of its
structure arguments (~50 with ``Buffers``: reference counts, descriptors), and called, they
made the reference case's step ~10 % slower (~4 us per step). Inlining changes no
floating-point operation. The hydro and integration kernels on the structures are called
from the step's loop itself: inlined one helper deeper, they cost the reference case's
step ~0.5 us (~2 %) more.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..contact.broadphase import (
    displacement_bound,
    hull_candidates,
    index_neighbour_pairs,
    max_displacement,
    neighbour_cells,
    neighbour_pairs,
    wrap_periodic,
)
from ..contact.forces import (
    STATUS_CELL_OVERFLOW,
    STATUS_CONTACT_OVERFLOW,
    STATUS_ENERGY,
    STATUS_HULL_OVERFLOW,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_OVERFLOW,
    compact_pairs,
    floe_floe_contacts,
    floe_hull_contacts,
)
from ..contact.walls import floe_wall_contacts
from ..ice.hydro import HydroTable, drag_total_into
from ..rotation import normals_into, quat_mul_wxyz, quat_rotate_xyz, yaw_quat_into
from ..ship.mooring import KIND_RIGID
from ..ship.vessel import VesselKernelParams, VesselState, vessel_substep
from .integrate import integrate_block, kinetic_energy
from .parallel import (
    displacement_bound_par,
    gather_pair_forces_par,
    hydro_block,
    hydro_loads_par,
    integrate_floes_par,
    n_blocks,
    normals_into_par,
    pair_forces_par,
)
from .state import Buffers, ContactList, FloeProps, Floes, Hull, StepParams

# The layout of a load row (one a DEM step), (name, width), the one definition: hull ice
# force Fx Fy Fz [N] and moment Mx My Mz [N m] (world, about the reference point) | water
# drag on the floes x y z [N] | contacts | vessel: eta x y [m] psi [rad] | nu u v [m/s]
# r [rad/s] | realised thrust X Y [N] N [N m] | largest line tension [N] (the vessel's
# columns are zero without one). The names are the fields of sim.step.driver.LoadHistory.
LOAD_LAYOUT = (
    ("force", 3),
    ("moment", 3),
    ("drag", 3),
    ("n_contacts", 1),
    ("eta", 3),
    ("nu", 3),
    ("thrust", 3),
    ("max_tension", 1),
)


def _load_slices() -> dict[str, slice | int]:
    out: dict[str, slice | int] = {}
    start = 0
    for name, width in LOAD_LAYOUT:
        out[name] = start if width == 1 else slice(start, start + width)
        start += width
    return out


LOAD_SLICES = _load_slices()
"""Column of each load-row entry by name: a slice (3 columns) or an index (1 column)."""
LOAD_COLUMNS = sum(w for _, w in LOAD_LAYOUT)
# first columns, for the kernel (compile-time integer constants)
COL_FORCE = LOAD_SLICES["force"].start
COL_MOMENT = LOAD_SLICES["moment"].start
COL_DRAG = LOAD_SLICES["drag"].start
COL_CONTACTS = LOAD_SLICES["n_contacts"]
COL_ETA = LOAD_SLICES["eta"].start
COL_NU = LOAD_SLICES["nu"].start
COL_THRUST = LOAD_SLICES["thrust"].start
COL_TENSION = LOAD_SLICES["max_tension"]


@njit(cache=True)
def place_hull(hull: Hull) -> None:
    """Compute the hull disks' world centres and normals from its pose, in place."""
    q, bc, bn = hull.quat, hull.body_c, hull.body_n
    for k in range(bc.shape[0]):
        # scalars: a (3,) array per disk and call cost an allocation (~5 us per step)
        cx, cy, cz = quat_rotate_xyz(q, bc[k, 0], bc[k, 1], bc[k, 2])
        nx, ny, nz = quat_rotate_xyz(q, bn[k, 0], bn[k, 1], bn[k, 2])
        hull.world_c[k, 0] = hull.ref[0] + cx
        hull.world_c[k, 1] = hull.ref[1] + cy
        hull.world_c[k, 2] = hull.ref[2] + cz
        hull.world_n[k, 0] = nx
        hull.world_n[k, 1] = ny
        hull.world_n[k, 2] = nz


@njit(cache=True)
def _settle_history(
    buf: Buffers, flip: bool, status: int, steps: int, bad: int
) -> tuple[int, int, int]:
    """Leave the contact history in ``buf.prev_*`` and pass the step result through.

    The previous/new contact lists trade roles each step instead of being copied; after an
    odd number of trades (``flip``) the history lives in ``buf.new_*`` and is moved back.
    """
    if flip:
        for k in range(buf.n_prev[0]):
            buf.prev_i[k] = buf.new_i[k]
            buf.prev_j[k] = buf.new_j[k]
            for a in range(3):
                buf.prev_ft[k, a] = buf.new_ft[k, a]
            for a in range(4):
                buf.prev_warm[k, a] = buf.new_warm[k, a]
    return status, steps, bad


@njit(cache=True)
def _store_rows(src: np.ndarray, dst: np.ndarray) -> None:
    """Copy (k, 3) rows into ``dst`` in place: a list's positions at its build [m]."""
    for i in range(src.shape[0]):
        for a in range(3):
            dst[i, a] = src[i, a]


@njit(cache=True)
def _neighbour_list(
    floes: Floes,
    props: FloeProps,
    buf: Buffers,
    prm: StepParams,
    scratch: np.ndarray,
    part: np.ndarray,
    threads: bool | None = None,
) -> tuple[int, int]:
    """The step's candidate floe pairs: the neighbour list, rebuilt when due.

    Rebuilt when invalid or when the displacement bound b since the last build reaches
    0.49 skin (2 b < skin keeps every overlapping pair listed; the 2 % spares round-off).
    ``scratch`` (3,) receives the half ranges of the displacements [m]; ``part``
    (:func:`sim.step.parallel.n_blocks` (n), 6) is the threaded check's scratch (unused, and
    may be empty, when ``prm.parallel`` is False). ``threads``: as in :func:`world_step`.

    Returns:
        (STATUS_OK, number of pairs in ``buf.pair_i``, ``buf.pair_j``), or on overflow
        (STATUS_OVERFLOW, pairs needed) or (STATUS_CELL_OVERFLOW, cell entries needed in
        ``buf.nl_floes``); the list is then marked invalid.
    """
    pos = floes.pos
    if buf.nl_info[0] == 1:
        if threads is not None and prm.parallel:
            b = displacement_bound_par(pos, buf.nl_ref, prm.length, prm.width, scratch, part)
        else:
            b = displacement_bound(pos, buf.nl_ref, prm.length, prm.width, scratch)
        if b < 0.49 * prm.skin:
            return STATUS_OK, buf.nl_info[2]
    n_entries = neighbour_cells(floes, props, buf, prm)
    if n_entries < 0:
        buf.nl_info[0] = 0
        return STATUS_CELL_OVERFLOW, -n_entries
    n_pairs = neighbour_pairs(floes, props, buf, prm)
    if n_pairs < 0:
        buf.nl_info[0] = 0
        return STATUS_OVERFLOW, -n_pairs
    _store_rows(pos, buf.nl_ref)
    index_neighbour_pairs(buf, n_pairs, pos.shape[0])
    buf.nl_info[0] = 1
    buf.nl_info[1] += 1
    buf.nl_info[2] = n_pairs
    return STATUS_OK, n_pairs


@njit(cache=True)
def _hull_list(
    floes: Floes, props: FloeProps, buf: Buffers, hull: Hull, prm: StepParams
) -> tuple[int, int]:
    """The step's floe-hull candidates: the floe-hull list, rebuilt when due.

    Kept while d_f + d_h < 0.98 skin, d_f the largest floe displacement and d_h the largest
    hull-disk displacement since the build (a pair's distance changed by at most their
    sum; the 2 % spares round-off), and while d_f + d_o stays below the room that the
    hull's reach about its reference point (moved d_o since the build), the largest floe
    and the skin leave to half the domain: then a floe within reach now had, at the
    build, the same periodic image nearest the reference point. Otherwise rebuilt with
    the skin as margin (margin 0, and invalid at once, when the room is below the skin).

    Returns:
        (STATUS_OK, pairs), or (STATUS_HULL_OVERFLOW, pairs needed) with the list invalid.
    """
    pos = floes.pos
    m = hull.world_c.shape[0]
    ex = 0.0
    ey = 0.0
    for h in range(m):
        rad = hull.core[h] + hull.dil[h]
        ex = max(ex, abs(hull.world_c[h, 0] - hull.ref[0]) + rad)
        ey = max(ey, abs(hull.world_c[h, 1] - hull.ref[1]) + rad)
    room = min(0.5 * prm.length - ex, 0.5 * prm.width - ey) - prm.max_outer_radius - prm.skin
    if buf.hp_info[0] == 1:
        d_f = max_displacement(pos, buf.hp_ref, prm.length, prm.width)
        d_h2 = 0.0
        for h in range(m):
            d2 = 0.0
            for a in range(3):
                d2 += (hull.world_c[h, a] - buf.hp_ref_c[h, a]) ** 2
            d_h2 = max(d_h2, d2)
        d_o = np.sqrt((hull.ref[0] - buf.hp_ref_o[0]) ** 2 + (hull.ref[1] - buf.hp_ref_o[1]) ** 2)
        if d_f + np.sqrt(d_h2) < 0.98 * prm.skin and d_f + d_o < room:
            return STATUS_OK, buf.hp_info[2]
    keep = room > prm.skin
    n_pairs = hull_candidates(floes, props, buf, hull, prm, prm.skin if keep else 0.0)
    if n_pairs < 0:
        buf.hp_info[0] = 0
        return STATUS_HULL_OVERFLOW, -n_pairs
    _store_rows(pos, buf.hp_ref)
    _store_rows(hull.world_c, buf.hp_ref_c)
    for a in range(3):
        buf.hp_ref_o[a] = hull.ref[a]
    buf.hp_info[0] = 1 if keep and prm.skin > 0.0 else 0
    buf.hp_info[1] += 1
    buf.hp_info[2] = n_pairs
    return STATUS_OK, n_pairs


@njit(cache=True, inline="always")
def _follow_vessel(hull: Hull, vessel: VesselState) -> None:
    """The hull disks follow the ship: pose and rigid-body velocity of the reference point."""
    eta = vessel.eta
    nu = vessel.nu
    c = np.cos(eta[2])
    s = np.sin(eta[2])
    hull.ref[0] = eta[0]
    hull.ref[1] = eta[1]
    yaw_quat_into(eta[2], hull.quat)
    hull.vel[0] = c * nu[0] - s * nu[1]
    hull.vel[1] = s * nu[0] + c * nu[1]
    hull.vel[2] = 0.0
    hull.omega[0] = 0.0
    hull.omega[1] = 0.0
    hull.omega[2] = nu[2]
    place_hull(hull)


@njit(cache=True, inline="always")
def _prescribed_motion(hull: Hull, dt: float) -> None:
    """Advance the hull by its prescribed velocity and angular velocity over ``dt`` [s]."""
    wl = np.sqrt(hull.omega[0] ** 2 + hull.omega[1] ** 2 + hull.omega[2] ** 2)
    moving = wl > 0.0
    for a in range(3):
        if hull.vel[a] != 0.0:
            moving = True
        hull.ref[a] += dt * hull.vel[a]
    if wl > 0.0:
        # turned by wl dt about omega / wl: q <- (cos(wl dt / 2), sin(wl dt / 2) axis) q
        sh = np.sin(0.5 * (wl * dt))
        q0, q1, q2, q3 = quat_mul_wxyz(
            np.cos(0.5 * (wl * dt)),
            hull.omega[0] / wl * sh,
            hull.omega[1] / wl * sh,
            hull.omega[2] / wl * sh,
            hull.quat,
        )
        s = np.sqrt(q0**2 + q1**2 + q2**2 + q3**2)
        hull.quat[0] = q0 / s
        hull.quat[1] = q1 / s
        hull.quat[2] = q2 / s
        hull.quat[3] = q3 / s
    if moving:
        place_hull(hull)


@njit(cache=True, inline="always")
def _hull_kinematics(
    hull: Hull,
    vessel: VesselState,
    vprm: VesselKernelParams,
    hull_load: np.ndarray,
    current: np.ndarray,
    prm: StepParams,
) -> None:
    """The hull's motion over one step, after the step's contacts.

    With a vessel (``prm.has_vessel``) :func:`sim.ship.vessel.vessel_substep` advances the
    ship under ``hull_load`` (6,) [N, N m] and ``current`` (3,) [m/s]; a free one (a
    "spread" or "turret" mooring) carries the hull disks with its pose. Otherwise (or
    with a rigid mooring) the hull follows its prescribed motion.
    """
    if prm.has_vessel:
        vessel_substep(vessel, vprm, hull_load, current, prm.dt)
    if prm.has_hull and prm.has_vessel and vprm.kind != KIND_RIGID:
        _follow_vessel(hull, vessel)
    elif prm.has_hull:
        _prescribed_motion(hull, prm.dt)


@njit(cache=True, inline="always")
def _load_row(
    loads: np.ndarray,
    step: int,
    hull_load: np.ndarray,
    drag: np.ndarray,
    n_contacts: int,
    prm: StepParams,
    vessel: VesselState,
) -> None:
    """Write row ``step`` of ``loads`` (:data:`LOAD_LAYOUT`) at the end of a step.

    ``hull_load`` (6,): the hull's ice force [N] and moment [N m]; ``drag`` (3,): the
    floes' total drag [N]; the vessel's pose, velocity, thrust and largest line tension
    with ``prm.has_vessel`` (the columns are left as they are otherwise).
    """
    for a in range(6):  # force then moment
        loads[step, COL_FORCE + a] = hull_load[a]
    for a in range(3):
        loads[step, COL_DRAG + a] = drag[a]
    loads[step, COL_CONTACTS] = n_contacts
    if prm.has_vessel:
        tmax = 0.0
        for k in range(vessel.tension.shape[0]):
            if vessel.tension[k] > tmax:
                tmax = vessel.tension[k]
        for a in range(3):
            loads[step, COL_ETA + a] = vessel.eta[a]
            loads[step, COL_NU + a] = vessel.nu[a]
            loads[step, COL_THRUST + a] = vessel.thrust[a]
        loads[step, COL_TENSION] = tmax


@njit(cache=True, inline="always")
def _check_floes(
    floes: Floes, props: FloeProps, buf: Buffers, prm: StepParams, stats: np.ndarray
) -> tuple[int, int]:
    """NaN/Inf and kinetic-energy checks of the floe state; ``stats[3]``: the running KE max.

    Returns:
        (STATUS_OK, -1), (STATUS_NONFINITE, the first non-finite floe) or (STATUS_ENERGY,
        the floe of the largest m |v|^2).
    """
    pos, vel, omega = floes.pos, floes.vel, floes.omega
    n = pos.shape[0]
    for i in range(n):
        for a in range(3):
            if not (np.isfinite(pos[i, a]) and np.isfinite(vel[i, a])):
                return STATUS_NONFINITE, i
            if not np.isfinite(omega[i, a]):
                return STATUS_NONFINITE, i
    ke = kinetic_energy(vel, omega, buf.normals, props.mass, props.inertia)
    if ke > stats[3]:
        stats[3] = ke
    if ke > prm.ke_max:
        worst = 0
        emax = -1.0
        for i in range(n):
            e = props.mass[i] * (vel[i, 0] ** 2 + vel[i, 1] ** 2 + vel[i, 2] ** 2)
            if e > emax:
                emax = e
                worst = i
        return STATUS_ENERGY, worst
    return STATUS_OK, -1


@njit(cache=True)
def world_step(
    n_steps: int,
    floes: Floes,
    props: FloeProps,
    buf: Buffers,
    hull: Hull,
    prm: StepParams,
    table: HydroTable,
    current: np.ndarray,
    current_accel: np.ndarray,
    loads: np.ndarray,
    stats: np.ndarray,
    vessel: VesselState,
    vprm: VesselKernelParams,
    threads: bool | None = None,
) -> tuple[int, int, int]:
    """Advance the world by up to ``n_steps`` DEM steps.

    Args:
        n_steps: steps to take.
        floes, props, buf, hull, prm: state, constants, buffers, hull and scalars.
        table: the hydrodynamic table (:class:`sim.ice.hydro.HydroTable`).
        current: (3,) current [m/s] (z = 0).
        current_accel: (3,) dV_w/dt applied in the first step only [m/s^2] (the current
            changed since the last call).
        loads: (n_steps, LOAD_COLUMNS) output per step: hull ice force (3,) [N], moment
            (3,) [N m], total drag on the floes (3,) [N], number of contacts; with a vessel
            also its pose eta (3,) [m, m, rad], body velocity nu (3,) [m/s, m/s, rad/s],
            realised thrust (3,) [N, N, N m] and the largest line tension [N] at the end
            of the step (zeros without a vessel).
        stats: (4,) running maxima [floe overlap [m], overlap / (r_i + r_j), hull overlap
            [m], kinetic energy [J]].
        vessel, vprm: the ship's state and constants (:mod:`sim.ship.vessel`; placeholders
            when ``prm.has_vessel`` is False).
        threads: whether the threaded kernels (:mod:`sim.step.parallel`) are compiled in,
            a switch of the compilation: ``None`` (the default) types as ``none``, and numba
            prunes every ``threads is not None`` branch before typing, so the serial step
            compiles without them (they are most of a cold start's parallel lowering); with
            True, ``prm.parallel`` chooses at run time.

    Returns:
        (status, steps completed, offending floe or -1); status 0 ok, 1 pair buffer
        overflow (the step was not taken; the third entry: pairs needed), 2 NaN/Inf, 3
        interpenetration, 4 energy blow-up, 5 overflow of the neighbour list's cell entries
        ``buf.nl_floes`` (not taken; entries needed), 6 overflow of the floe-hull list
        ``buf.hp_floes`` (not taken; pairs needed), 7 no room for the step's hull contacts
        in ``buf.hc_idx``, ``buf.hc_force`` (not taken; rows needed). Each step's hull
        contacts are appended to that record (``buf.hc_idx[:, 0]`` the step's index in
        this call; :func:`sim.contact.forces.floe_hull_contacts`).
    """
    n = floes.pos.shape[0]
    zero3 = np.zeros(3)
    hull_load = np.zeros(6)
    prev = ContactList(buf.prev_i, buf.prev_j, buf.prev_ft, buf.prev_warm)
    new = ContactList(buf.new_i, buf.new_j, buf.new_ft, buf.new_warm)
    flip = np.bool_(False)  # typed bool, not a literal: one specialisation of the exits
    disp = np.empty(3)
    drag = np.empty(3)  # the floes' total drag, each step
    part = np.empty((n_blocks(n) if prm.parallel else 0, 6))  # the threaded check's ranges
    for step in range(n_steps):
        if threads is not None and prm.parallel:
            normals_into_par(floes.quat, buf.normals)
        else:
            normals_into(floes.quat, buf.normals)
        status, n_pairs = _neighbour_list(floes, props, buf, prm, disp, part, threads)
        if status != STATUS_OK:
            return _settle_history(buf, flip, status, step, n_pairs)
        n_hp = 0
        if prm.has_hull:
            status, n_hp = _hull_list(floes, props, buf, hull, prm)
            if status != STATUS_OK:
                return _settle_history(buf, flip, status, step, n_hp)
            # room in the contacts' record for every floe the list holds (a bound)
            need = buf.hc_n[0] + min(n_hp, n)
            if need > buf.hc_force.shape[0]:
                return _settle_history(buf, flip, np.int64(STATUS_CONTACT_OVERFLOW), step, need)
        # hydrodynamics first: it overwrites the force/torque accumulators (and buf.v_sub)
        if threads is not None and prm.parallel:
            hydro_loads_par(floes, props, buf, prm, table, current)
        else:
            hydro_block(0, n, floes, props, buf, prm, table, current)
        drag_total_into(buf.par_drag, n, drag)  # serially, in floe order
        if threads is not None and prm.parallel:
            pair_forces_par(floes, props, buf, prm, prev, n_pairs)
            n_new, status, bad = compact_pairs(props, buf, n_pairs, new, stats)
            if status == STATUS_OK:
                gather_pair_forces_par(buf)
        else:
            n_new, status, bad = floe_floe_contacts(
                floes, props, buf, prm, n_pairs, prev, new, stats
            )
        if status != STATUS_OK:
            return _settle_history(buf, flip, status, step, bad)
        hull_load[:] = 0.0
        n_hull = 0
        if prm.has_hull:
            r0 = buf.hc_n[0]
            n_hull, status, bad = floe_hull_contacts(floes, props, buf, hull, prm, hull_load, stats)
            if status != STATUS_OK:
                return _settle_history(buf, flip, status, step, bad)
            for r in range(r0, buf.hc_n[0]):
                buf.hc_idx[r, 0] = step
        if prm.walls:
            _, status, bad = floe_wall_contacts(floes, props, buf, prm)
            if status != STATUS_OK:
                return _settle_history(buf, flip, status, step, bad)
        accel = current_accel if step == 0 else zero3
        if threads is not None and prm.parallel:
            integrate_floes_par(floes, props, buf, prm, accel)  # and the periodic wrap
        else:
            integrate_block(0, n, floes, props, buf, prm, accel)
            wrap_periodic(floes.pos, prm.length, prm.width)
        # this step's contacts become the history of the next (swap, no copy)
        prev, new = new, prev
        flip = not flip
        buf.n_prev[0] = n_new
        _hull_kinematics(hull, vessel, vprm, hull_load, current, prm)
        _load_row(loads, step, hull_load, drag, n_new + n_hull, prm, vessel)
        if (step + 1) % prm.check_every == 0 or step == n_steps - 1:
            status, bad = _check_floes(floes, props, buf, prm, stats)
            if status != STATUS_OK:
                return _settle_history(buf, flip, status, step + 1, bad)
    return _settle_history(buf, flip, np.int64(STATUS_OK), n_steps, np.int64(-1))
