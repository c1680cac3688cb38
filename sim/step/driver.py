"""The Python-side simulation: builds the world from a Scenario and drives its step.

Frame: world x, y horizontal in the periodic domain [0, L_x) x [0, L_y), z up, calm water
surface z = 0. Quaternions (w, x, y, z) map body to world.
"""

from __future__ import annotations

import functools
import hashlib
import math
import os
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..checks import integer, nonneg, real_in
from ..contact.broadphase import build_cells, grid_shape, level_cells, min_image_xy, neighbour_grid
from ..contact.forces import (
    PAIR_RECORD,
    STATUS_CELL_OVERFLOW,
    STATUS_CONTACT_OVERFLOW,
    STATUS_ENERGY,
    STATUS_HULL_OVERFLOW,
    STATUS_INTERPENETRATION,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_OVERFLOW,
)
from ..contact.walls import wall_period
from ..errors import SimulationError
from ..ice import floe, hydro, table_cache
from ..ice.floe_distribution import draw_floes, pack_floes
from ..ice.icefield import generate_ice_field
from ..params import Scenario
from ..polygon import polygon_area
from ..rotation import normals_into, quat_from_yaw, yaw_of_quat
from ..ship.mooring import KIND_RIGID
from ..ship.vessel import (
    VesselSnapshot,
    VesselState,
    dummy_vessel,
    make_vessel_state,
    vessel_kernel_params,
)
from . import window_run
from .capacity import check_field_memory, check_hull_fits, planned_floes
from .floe_set import NewFloes, replace_floes
from .hull_contacts import (
    RECORD_ROWS,
    HullContacts,
    floe_impulses,
    grown_record,
    join_contacts,
    no_contacts,
    record_buffers,
    take_contacts,
)
from .inflow import IceInflow
from .inflow_xy import IceInflowXY
from .integrate import kinetic_energy
from .state import Buffers, FloeProps, Floes, Hull, StepParams
from .state_check import check_state, check_vessel_shapes, finite_copy, nonfinite_quantity
from .world_step import LOAD_COLUMNS, LOAD_SLICES, place_hull, world_step

_TABLES: dict[tuple[float, float], Any] = {}
_CHUNK = 200  # DEM steps per kernel call
# keys of Simulation.get_state that from_state needs
STATE_KEYS = (
    "step_count", "pos", "quat", "vel", "omega", "contact_i", "contact_j", "contact_ft",
    "hull_ft", "hull_ref", "hull_quat", "hull_vel", "hull_omega", "current", "current_accel",
    "stats", "last", "has_hull", "scenario_fingerprint",
)  # fmt: skip
_FAILURES = {  # world_step status -> (message, SimulationError.reason)
    STATUS_NONFINITE: ("non-finite floe state", "nonfinite"),
    STATUS_INTERPENETRATION: ("interpenetrating cores (overlap >= r_i + r_j)", "interpenetration"),
    STATUS_ENERGY: ("kinetic energy blow-up", "energy"),
}


class LoadHistory(NamedTuple):
    """Hull load record of a run, one row per DEM step (world frame).

    Attributes:
        t: (m,) time at the end of each step [s].
        force: (m, 3) ice force on the hull [N].
        moment: (m, 3) ice moment on the hull about its reference point [N m].
        drag: (m, 3) total water drag on the floes [N].
        n_contacts: (m,) number of contacts (floe-floe pairs + floes touching the hull).
        eta: (m, 3) vessel pose x, y [m], psi [rad] (zeros without a vessel).
        nu: (m, 3) vessel body velocity u, v [m/s], r [rad/s].
        thrust: (m, 3) realised thrust, body frame [N, N, N m].
        max_tension: (m,) largest mooring line tension [N].
    """

    t: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    drag: np.ndarray
    n_contacts: np.ndarray
    eta: np.ndarray
    nu: np.ndarray
    thrust: np.ndarray
    max_tension: np.ndarray


def _cache_dir() -> Path | None:
    """Directory of the on-disk table cache (``ICESHIP_CACHE_DIR``; "" disables it)."""
    d = os.environ.get("ICESHIP_CACHE_DIR")
    if d == "":
        return None
    return Path(d) if d else Path.home() / ".cache" / "iceship"


def hydro_table(core_radius: float, dil_radius: float, n_h: int | None = None) -> Any:
    """The hydrodynamic table of a floe size, built once per process and size.

    Tables are also cached on disk (exact float64 copies), keyed by the size, the h node
    count (None: the default, an h step <= 5 mm) and :func:`_table_source_key`, so that a
    new process does not rebuild them (~2 s each). A stored table that is unreadable or
    disagrees with its size and node counts is rebuilt, with a line on stderr
    (:func:`sim.ice.table_cache.read_table`).
    """
    key = (float(core_radius), float(dil_radius)) + (() if n_h is None else (int(n_h),))
    if key in _TABLES:
        return _TABLES[key]
    table = None
    cdir = _cache_dir()
    path = None
    if cdir is not None:
        nh = "" if n_h is None else f"_nh{int(n_h)}"
        path = cdir / f"hydro_{key[0]!r}_{key[1]!r}{nh}_{_table_source_key()}.npz"
        table = table_cache.read_table(path, core_radius, dil_radius, n_h)
    if table is None:
        table = hydro.build_hydro_table(core_radius, dil_radius, n_h=n_h)
        if path is not None:
            table_cache.write_table(path, table)
    _TABLES[key] = table
    return table


@functools.lru_cache(maxsize=1)
def _table_source_key() -> str:
    """Hash of everything that enters a hydrodynamic table besides the floe size.

    The table's code (``sim/ice/hydro.py``), the floe volume it stores (``sim/ice/floe.py``) and
    the numpy and numba versions whose arithmetic computes it.
    """
    import numba

    h = hashlib.sha256()
    for mod in (hydro, floe):
        h.update(Path(mod.__file__).read_bytes())
    h.update(f"numpy {np.__version__} numba {numba.__version__}".encode())
    return h.hexdigest()[:16]


@functools.lru_cache(maxsize=16)
def hull_geometry(params: Any) -> Any:
    """The built hull of frozen ``HullParams``, once per process."""
    from ..ship.hull import build_hull

    return build_hull(params)


def _real_array(name: str, value: Any) -> np.ndarray:
    """A float64 copy of real numbers (complex, boolean, text or object input refused)."""
    raw = np.asarray(value)
    if raw.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be an array of real numbers, got dtype {raw.dtype}")
    return np.array(raw, dtype=np.float64, copy=True)


def _as_array(name: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    arr = _real_array(name, value)
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


def _floe_classes(value: Any, n: int, k: int) -> np.ndarray:
    """Check explicit floe classes: (n,) integers in [0, k) (None: all class 0 when k = 1)."""
    if value is None:
        if k != 1:
            raise ValueError(
                f"floe_classes must be given with explicit positions and ice.distribution: "
                f"(n,) integers in [0, {k})"
            )
        return np.zeros(n, dtype=np.int64)
    a = np.asarray(value)
    if a.shape != (n,) or a.dtype.kind not in "iu" or (n and (a.min() < 0 or a.max() >= k)):
        raise ValueError(
            f"floe_classes must be ({n},) integers in [0, {k}) (size * n_thicknesses + "
            f"thickness of ice.distribution), got {value!r}"
        )
    return a.astype(np.int64)


def _given_floes(
    positions: Any, velocities: Any, floe_classes: Any, k: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The explicit floes, checked.

    Returns:
        (positions (n, 3) [m], velocities (n, 3) [m/s] (default zero), classes (n,) int64
        among the ``k`` classes).
    """
    pos = _real_array("positions", positions)
    if pos.ndim != 2 or pos.shape[1] != 3:
        raise ValueError(f"positions must have shape (n, 3), got {pos.shape}")
    if not np.all(np.isfinite(pos)):
        raise ValueError("positions must be finite")
    n = pos.shape[0]
    vel = np.zeros((n, 3)) if velocities is None else _as_array("velocities", velocities, (n, 3))
    return pos, vel, _floe_classes(floe_classes, n, k)


def _initial_rotation(
    orientations: Any, angular_velocities: Any, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """The floes' initial orientations and angular velocities, checked.

    Returns:
        (orientations (n, 4) unit quaternions (default level; renormalised), angular
        velocities (n, 3) world frame [rad/s] (default zero)).
    """
    quat = np.zeros((n, 4))
    quat[:, 0] = 1.0
    if orientations is not None:
        quat = _as_array("orientations", orientations, (n, 4))
        norms = np.linalg.norm(quat, axis=1)
        if np.any(np.abs(norms - 1.0) > 1e-6):
            raise ValueError("orientations must be unit quaternions (|q| = 1 within 1e-6)")
        quat /= norms[:, None]
    omega = (
        np.zeros((n, 3))
        if angular_velocities is None
        else _as_array("angular_velocities", angular_velocities, (n, 3))
    )
    return quat, omega


def scenario_fingerprint(scenario: Scenario) -> dict[str, str]:
    """Digests of the parts of a scenario a saved state is valid for (see ``from_state``).

    The physics a state's arrays depend on: ice (floe size, mass), water density,
    hydrodynamic coefficients, contact law, domain, DEM time step, hull and vessel. Not the
    current (the state carries it), the hull's pose (carried), the run length, the field's
    recipe (concentration, n_floes, variant: the state holds the floes) or the solver's
    bookkeeping (check and sort intervals, buffer capacity).

    Returns:
        {part: first 16 hex digits of the sha256 of its repr}.
    """
    parts = {
        "ice": scenario.ice,
        "water.density": scenario.water.density,
        "hydro": scenario.hydro,
        "contact": scenario.contact,
        "domain": scenario.domain.fingerprint_repr(),
        "solver.dt": scenario.solver.dt,
        "hull": scenario.hull,
        "vessel": scenario.vessel,
    }
    if scenario.domain.lateral_walls:  # the periodic domain's parts stay as they were
        parts["domain.lateral_walls"] = True
    return {
        k: hashlib.sha256((v if isinstance(v, str) else repr(v)).encode()).hexdigest()[:16]
        for k, v in parts.items()
    }


class Simulation:
    """A DEM simulation of floes (and optionally the hull) built from a :class:`Scenario`.

    Args:
        scenario: the set-up.
        seed: seed of the ice field generator (``numpy.random.default_rng(seed)``).
        positions: optional (n, 3) explicit floe centres [m] instead of a generated field.
        velocities: optional (n, 3) [m/s]; default the current for a generated field, zero
            for explicit positions.
        orientations: optional (n, 4) unit quaternions; default level (1, 0, 0, 0).
        angular_velocities: optional (n, 3) world frame [rad/s]; default zero.
        floe_classes: optional (n,) class of each explicit floe with ``ice.distribution``
            (``size * n_thicknesses + thickness``, see ``IceParams.class_radii``); a
            generated field draws its own.
    """

    def __init__(
        self,
        scenario: Scenario,
        seed: int | None = 0,
        positions: np.ndarray | None = None,
        velocities: np.ndarray | None = None,
        orientations: np.ndarray | None = None,
        angular_velocities: np.ndarray | None = None,
        floe_classes: np.ndarray | None = None,
    ) -> None:
        if not isinstance(scenario, Scenario):
            raise ValueError(f"scenario must be a sim.Scenario, got {scenario!r}")
        if seed is not None:
            seed = integer("seed", seed, 0)
        self.scenario = scenario
        self.seed = seed
        ice, dom = scenario.ice, scenario.domain
        cls_core, cls_dil = ice.class_radii()  # (k,) per floe class; one without a distribution
        cls_outer = cls_core + cls_dil
        outer = float(cls_outer.max())  # the largest floe's reach
        if min(dom.length, dom.width) < 4.0 * outer:
            raise ValueError(
                f"domain.length and domain.width must be >= 2 floe diameters "
                f"({4 * outer:.3g} m), got {dom.length} x {dom.width} m"
            )
        if positions is None:
            check_field_memory(
                planned_floes(
                    dom.length, dom.width, float(cls_outer.min()), ice.concentration,
                    scenario.n_floes,
                ),
                "domain",
            )  # fmt: skip
        # the y period: the domain, or with lateral walls the channel plus a wall slab
        self._period_w = wall_period(dom.width, outer) if dom.lateral_walls else dom.width
        hull_ref, hull_quat = self._place_hull(outer)
        # fresh inflow: the box is a window on the tiled field (sim.step.inflow)
        self._inflow: IceInflow | None = None
        if dom.ice_inflow == "fresh":
            if seed is None or scenario.n_floes is not None:
                raise ValueError(
                    'domain.ice_inflow="fresh" needs an integer seed (the tiles\') and '
                    "n_floes None (the concentration sets the ice)"
                )
            flow = IceInflowXY if dom.window == "follow_xy" else IceInflow
            self._inflow = flow(scenario, seed)
        if positions is None:
            if floe_classes is not None:
                raise ValueError("floe_classes needs explicit positions (a field draws its own)")
            if self._inflow is not None:
                pos, vel, cls = self._inflow.initial(self)
                if velocities is not None:
                    vel = _as_array("velocities", velocities, (pos.shape[0], 3))
            else:
                pos, vel, cls = self._generated_floes(seed, outer, cls_outer, velocities)
        else:
            pos, vel, cls = _given_floes(positions, velocities, floe_classes, cls_core.size)
        n = pos.shape[0]
        quat, omega = _initial_rotation(orientations, angular_velocities, n)
        pos[:, 0] %= dom.length
        pos[:, 1] %= self._period_w
        self._floes = Floes(pos, quat, vel, omega)
        self._set_floe_props(cls, cls_core, cls_dil, cls_outer)
        skin = float(scenario.solver.neighbour_skin)
        # cells for the small floes, a coarse grid and footprints for the few large ones
        nlg = neighbour_grid(self._props.outer_radius, outer, dom.length, self._period_w, skin)
        self._prm = self._step_params(n, outer, nlg)
        self._make_vessel(hull_ref, hull_quat)
        sol = scenario.solver
        cap = int(sol.contact_capacity) or max(64, 4 * n)
        self._buf = self._make_buffers(n, cap, nlg.n_entries, self._hull.world_c.shape[0])
        self._current = np.array([*scenario.water.current, 0.0])
        self._current_accel = np.zeros(3)
        self._failed: SimulationError | None = None  # set by a failed step: no more steps
        # a spread-moored ship may yaw: its fit in the domain is checked after each call,
        # unless the circle the hull sweeps fits (then every heading does)
        self._yaw_checked = (
            scenario.vessel is not None
            and scenario.vessel.mooring.kind == "spread"
            and not self._fits_every_heading()
        )
        self._stats = np.zeros(4)
        self._step_count = 0
        self._last = np.zeros(LOAD_COLUMNS)
        # internal storage order: row k holds the caller's floe _ids[k] (None: identity)
        self._ids: np.ndarray | None = None
        self._rank: np.ndarray | None = None  # internal row of each caller's floe
        self._sort_steps = 0
        if sol.sort_interval > 0.0 and n >= int(sol.sort_min_floes):
            self._sort_steps = max(1, int(round(sol.sort_interval / sol.dt)))
        self._inflow_done = 0  # the step count of the last window update (none at the start)
        # each storage row's run-unique floe id, and the next id to give (hull_contacts)
        self._uid = np.arange(n, dtype=np.int64)
        self._next_uid = n
        self._contacts = no_contacts()  # the hull contacts of the last step() call

    # ------------------------------------------------------------------ construction
    def _place_hull(self, outer: float) -> tuple[np.ndarray, np.ndarray]:
        """Set the hull geometry (None without a hull) and the hull at its start pose.

        Args:
            outer: the largest floe's bounding radius R + r [m] (the fit check's margin).

        Returns:
            (reference point (3,) [m], orientation (4,) hull -> world) of the start pose.
        """
        scenario, dom = self.scenario, self.scenario.domain
        self.hull_geometry = None
        hull_quat = np.array([1.0, 0.0, 0.0, 0.0])
        hull_ref = np.zeros(3)
        if scenario.hull is not None:
            self.hull_geometry = hull_geometry(scenario.hull)
            # a turret-moored ship weathervanes and a DP ship has no lines (any heading); a
            # spread-moored one is held near its station heading, which step() checks; a
            # towed one keeps its heading
            vp = scenario.vessel
            can_turn = vp is not None and vp.mooring.free_heading and vp.towing is None
            check_hull_fits(
                self.hull_geometry,
                None if can_turn else scenario.hull_heading,
                dom.length,
                dom.width,
                outer,
            )
            if scenario.hull_position is None:
                hull_ref[:2] = (0.5 * dom.length, 0.5 * dom.width)
            else:
                hull_ref[:2] = scenario.hull_position
            hull_quat = quat_from_yaw(scenario.hull_heading)
        self._hull = self._make_hull(hull_ref, hull_quat)
        return hull_ref, hull_quat

    def _generated_floes(
        self, seed: int | None, outer: float, cls_outer: np.ndarray, velocities: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The generated field outside the hull.

        Floes of one size on a jittered lattice, or with ``ice.distribution`` drawn and
        packed; level, at rest in the water, drifting with the current unless
        ``velocities`` are given.

        Returns:
            (positions (n, 3) [m], velocities (n, 3) [m/s], classes (n,) int64).
        """
        scenario = self.scenario
        ice, dom, dist = scenario.ice, scenario.domain, scenario.ice.distribution
        rng = np.random.default_rng(seed)
        exclude = self.hull_waterline_world() if self.hull_geometry is not None else None
        if dom.lateral_walls:
            if dist is not None:
                raise ValueError("domain.lateral_walls needs floes of one size (ice.distribution)")
            return self._walled_floes(rng, outer, exclude, velocities)
        if dist is None:
            xy = generate_ice_field(
                rng,
                dom.length,
                dom.width,
                outer,
                concentration=None if scenario.n_floes is not None else ice.concentration,
                n_floes=scenario.n_floes,
                exclude=exclude,
                exclude_margin=0.5,
            )
            cls = np.zeros(xy.shape[0], dtype=np.int64)
        else:
            if scenario.n_floes is not None:
                raise ValueError(
                    "n_floes must be None with ice.distribution (the concentration sets "
                    "the ice area)"
                )
            excl_area = 0.0 if exclude is None else abs(polygon_area(exclude))
            area = ice.concentration * (dom.length * dom.width - excl_area)
            _, _, cls = draw_floes(rng, dist, area)
            xy = pack_floes(
                rng, dom.length, dom.width, cls_outer[cls], dist, exclude, exclude_margin=0.5
            )
        n = xy.shape[0]
        pos = np.zeros((n, 3))
        pos[:, :2] = xy
        pos[:, 2] = scenario.class_floe_heights()[cls]
        vel = np.zeros((n, 3))
        vel[:, :2] = scenario.water.current
        if velocities is not None:
            vel = _as_array("velocities", velocities, (n, 3))
        return pos, vel, cls

    def _walled_floes(
        self, rng: np.random.Generator, outer: float, exclude: Any, velocities: Any
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The generated field in a walled channel: the concentration of the channel.

        The periodic lattice is laid in the channel narrowed by one floe radius at each
        wall and moved in by that radius, so that no floe starts against a wall; its count
        is the channel's concentration, C (L W - A_hull) / (pi (R + r)^2), as in a periodic
        domain of the channel's size.
        """
        sc, dom = self.scenario, self.scenario.domain
        excl_area = 0.0 if exclude is None else abs(polygon_area(exclude))
        n = sc.n_floes
        if n is None:
            n = int(round(sc.ice.concentration * (dom.length * dom.width - excl_area)
                          / (math.pi * outer**2)))  # fmt: skip
        shifted = None if exclude is None else exclude - np.array([0.0, outer])
        xy = generate_ice_field(
            rng, dom.length, dom.width - 2.0 * outer, outer, n_floes=n,
            exclude=shifted, exclude_margin=0.5,
        )  # fmt: skip
        xy[:, 1] += outer
        pos = np.zeros((xy.shape[0], 3))
        pos[:, :2] = xy
        pos[:, 2] = sc.level_floe_height
        vel = np.zeros_like(pos)
        vel[:, :2] = sc.water.current
        if velocities is not None:
            vel = _as_array("velocities", velocities, pos.shape)
        return pos, vel, np.zeros(xy.shape[0], dtype=np.int64)

    def _set_floe_props(
        self,
        cls: np.ndarray,
        cls_core: np.ndarray,
        cls_dil: np.ndarray,
        cls_outer: np.ndarray,
    ) -> None:
        """The floes' constants and the hydrodynamic tables of the classes present.

        Args:
            cls: (n,) int64 class of each floe.
            cls_core, cls_dil, cls_outer: (k,) R, r and R + r of each class [m].
        """
        ice, dist = self.scenario.ice, self.scenario.ice.distribution
        # the classes present: one hydrodynamic table each, stacked; a floe's kind indexes it
        # (with fresh inflow every class, as any may flow in)
        if self.scenario.domain.ice_inflow == "fresh":
            present = np.arange(cls_core.size, dtype=np.int64)
        else:
            present = np.unique(cls) if cls.size else np.zeros(1, dtype=np.int64)
        old = getattr(self, "_class_of_kind", None)
        if old is None or not np.array_equal(old, present):
            # several classes share one h node count (the smallest floe's at a <= 5 mm step:
            # the same relative resolution for the larger ones, and one stack of equal tables)
            n_h = None if dist is None else hydro.default_n_h(float(cls_outer.min()))
            tables = [hydro_table(cls_core[k], cls_dil[k], n_h) for k in present]
            self._table = tables[0] if len(tables) == 1 else hydro.stack_hydro_tables(tables)
        self._class_of_kind = present
        kind = np.searchsorted(present, cls).astype(np.int64)
        m = np.array([floe.floe_mass(cls_core[k], cls_dil[k], ice.density) for k in present])
        ii = np.array([floe.floe_inertia(cls_core[k], cls_dil[k], ice.density) for k in present])
        self._props = FloeProps(
            mass=m[kind],
            inertia=np.ascontiguousarray(ii.reshape(-1, 2)[kind]),
            core_radius=cls_core[present][kind],
            dil_radius=cls_dil[present][kind],
            outer_radius=cls_outer[present][kind],
            kind=kind,
        )

    def _step_params(self, n: int, outer: float, nlg: Any) -> StepParams:
        """The step's scalars for ``n`` floes of largest bounding radius ``outer`` [m].

        ``nlg``: the neighbour list's grid (:func:`sim.contact.broadphase.neighbour_grid`).
        """
        scenario = self.scenario
        dom, sol, con, hyd = scenario.domain, scenario.solver, scenario.contact, scenario.hydro
        ncx, ncy = grid_shape(dom.length, self._period_w, 2.0 * outer)
        return StepParams(
            dt=float(sol.dt),
            length=float(dom.length),
            width=float(self._period_w),
            ncx=int(ncx),
            ncy=int(ncy),
            kn=float(con.normal_stiffness),
            kt=float(con.tangential_stiffness),
            mu=float(con.friction),
            mu_hull=float(con.hull_mu),
            zeta=float(con.damping_ratio),
            rho_w=float(scenario.water.density),
            gravity=float(hyd.gravity),
            drag_coef=float(hyd.drag_coefficient),
            added_mass_coef=float(hyd.added_mass_coefficient),
            ke_max=float(sol.max_kinetic_energy_per_floe * max(n, 1)),
            check_every=int(sol.check_every),
            max_outer_radius=float(outer),
            has_hull=self.hull_geometry is not None,
            has_vessel=scenario.vessel is not None,
            skin=float(sol.neighbour_skin),
            nl_split=nlg.r_split,
            nlx=nlg.ncx,
            nly=nlg.ncy,
            nbx=nlg.mcx,
            nby=nlg.mcy,
            parallel=bool(sol.parallel),
            walls=bool(dom.lateral_walls),
            wall_width=float(dom.width),
        )

    def _make_hull(self, ref: np.ndarray, quat: np.ndarray) -> Hull:
        g = self.hull_geometry
        if g is None:
            z3 = np.zeros((1, 3))
            body_c, body_n, core, dil = z3, np.array([[0.0, 0.0, 1.0]]), np.ones(1), np.ones(1)
        else:
            body_c = np.ascontiguousarray(g.centres, dtype=np.float64)
            body_n = np.ascontiguousarray(g.normals, dtype=np.float64)
            core = np.ascontiguousarray(g.core_radius, dtype=np.float64)
            dil = np.ascontiguousarray(g.dilation_radius, dtype=np.float64)
        m = body_c.shape[0]
        hull = Hull(
            body_c=body_c,
            body_n=body_n,
            core=core,
            dil=dil,
            ref=np.array(ref, dtype=np.float64),
            quat=np.array(quat, dtype=np.float64),
            vel=np.zeros(3),
            omega=np.zeros(3),
            world_c=np.zeros((m, 3)),
            world_n=np.zeros((m, 3)),
            disk_force=np.zeros((m, 3)),
            disk_sum=np.zeros((m, 3)),
            disk_abs_sum=np.zeros((m, 3)),
            disk_side=np.where(body_c[:, 1] > 1e-9, 1, np.where(body_c[:, 1] < -1e-9, 2, 0)),
            side_rec=np.zeros((0, 2)),
            side_n=np.zeros(1, np.int64),
        )
        place_hull(hull)
        return hull

    def _make_vessel(self, ref: np.ndarray, quat: np.ndarray) -> None:
        vp = self.scenario.vessel
        if vp is None:
            self._vessel, self._vprm = dummy_vessel()
            return
        heading = yaw_of_quat(quat)
        station = np.array([ref[0], ref[1], heading])
        self._vessel = make_vessel_state(vp, self.hull_geometry, station)
        self._vprm = vessel_kernel_params(vp, self.hull_geometry, self.scenario.water.density)

    @staticmethod
    def _make_buffers(
        n: int, cap: int, nl_entries: int, m: int, hc_rows: int = RECORD_ROWS
    ) -> Buffers:
        ncell = 1  # grown lazily by _ensure_cells
        return Buffers(
            pair_i=np.zeros(cap, np.int64),
            pair_j=np.zeros(cap, np.int64),
            prev_i=np.zeros(cap, np.int64),
            prev_j=np.zeros(cap, np.int64),
            prev_ft=np.zeros((cap, 3)),
            prev_warm=np.zeros((cap, 4)),
            new_i=np.zeros(cap, np.int64),
            new_j=np.zeros(cap, np.int64),
            new_ft=np.zeros((cap, 3)),
            new_warm=np.zeros((cap, 4)),
            n_prev=np.zeros(1, np.int64),
            hull_ft=np.zeros((n, 3)),
            cell_of=np.zeros(n, np.int64),
            cell_start=np.zeros(ncell + 1, np.int64),
            cell_floes=np.zeros(n, np.int64),
            normals=np.zeros((n, 3)),
            force=np.zeros((n, 3)),
            torque=np.zeros((n, 3)),
            v_sub=np.zeros(n),
            work_w=np.zeros(n),
            work_n=np.zeros((n, 3)),
            work_p=np.zeros((n, 3)),
            work_d=np.zeros(n),
            touched=np.zeros(n, np.int64),
            hull_prev=np.zeros(n, np.int64),
            n_hull_prev=np.zeros(1, np.int64),
            nl_ref=np.zeros((n, 3)),
            nl_cell_start=np.zeros(ncell + 1, np.int64),
            nl_floes=np.zeros(nl_entries, np.int64),
            nl_info=np.zeros(3, np.int64),  # neighbour list invalid: built at the first step
            nl_counts=np.zeros(2, np.int64),
            par_i_start=np.zeros(n + 1, np.int64),
            par_j_start=np.zeros(n + 1, np.int64),
            par_j_pairs=np.zeros(cap, np.int64),
            par_code=np.zeros(cap, np.int64),
            par_delta=np.zeros(cap),
            par_record=np.zeros((cap, PAIR_RECORD)),
            par_drag=np.zeros((n, 3)),
            hp_start=np.zeros(m + 1, np.int64),
            hp_floes=np.zeros(max(64, 16 * m), np.int64),  # grown on STATUS_HULL_OVERFLOW
            hp_ref=np.zeros((n, 3)),
            hp_ref_c=np.zeros((m, 3)),
            hp_ref_o=np.zeros(3),
            hp_info=np.zeros(3, np.int64),  # floe-hull list invalid: built at the first step
            wall_ft=np.zeros((n, 3)),
            hull_disk=np.zeros(n, np.int64),
            **record_buffers(hc_rows),  # grown on STATUS_CONTACT_OVERFLOW
        )

    def _ensure_cells(self) -> None:
        nc = self._prm.ncx * self._prm.ncy
        if self._buf.cell_start.shape[0] != nc + 1:
            self._buf = self._buf._replace(cell_start=np.zeros(nc + 1, np.int64))
        p = self._prm
        nc = level_cells(p.nlx, p.nly, p.nbx, p.nby)
        if self._buf.nl_cell_start.shape[0] != nc + 1:
            self._buf = self._buf._replace(nl_cell_start=np.zeros(nc + 1, np.int64))

    def _grow(self, needed: int) -> None:
        """Grow the contact buffers to hold ``needed`` pairs, keeping the history."""
        b = self._buf
        cap = max(int(needed * 1.5) + 16, 2 * b.pair_i.shape[0])
        k = int(b.n_prev[0])

        def grow(a: np.ndarray) -> np.ndarray:
            out = np.zeros((cap, *a.shape[1:]), a.dtype)
            out[:k] = a[:k]
            return out

        self._buf = b._replace(
            pair_i=np.zeros(cap, np.int64),
            pair_j=np.zeros(cap, np.int64),
            prev_i=grow(b.prev_i),
            prev_j=grow(b.prev_j),
            prev_ft=grow(b.prev_ft),
            prev_warm=grow(b.prev_warm),
            new_i=np.zeros(cap, np.int64),
            new_j=np.zeros(cap, np.int64),
            new_ft=np.zeros((cap, 3)),
            new_warm=np.zeros((cap, 4)),
        )
        self._buf = self._buf._replace(
            par_j_pairs=np.zeros(cap, np.int64),
            par_code=np.zeros(cap, np.int64),
            par_delta=np.zeros(cap),
            par_record=np.zeros((cap, PAIR_RECORD)),
        )
        self._buf.nl_info[0] = 0  # the pair buffers are new: rebuild the list

    # ------------------------------------------------------------------ stepping
    def step(self, n_steps: int = 1) -> np.ndarray:
        """Advance by ``n_steps`` DEM steps.

        Returns:
            (n_steps, LOAD_COLUMNS = 20) per-step loads: hull ice force (3,) [N], moment
            (3,) [N m], floe drag (3,) [N], contact count; vessel eta (3,), nu (3,),
            realised thrust (3,), largest line tension [N] (zeros without a vessel).

        Raises:
            ValueError: ``n_steps`` not an integer >= 0.
            SimulationError: NaN/Inf (floes, hull loads, the ship's pose, velocity, thrust or
                line tensions; the message names it), interpenetrating cores or energy blow-up. The
                simulation is then failed: every later call raises at once, without
                advancing (:meth:`from_state` rebuilds one from a saved state).
        """
        n_steps = integer("n_steps", n_steps, 0)
        if self._failed is not None:
            raise SimulationError(
                f"the simulation failed earlier ({self._failed}) and cannot advance; rebuild it "
                "with Simulation.from_state(scenario, state) from a state saved before",
                self.t,
                self._failed.floe,
                self._failed.reason,
            )
        self._ensure_cells()
        out = np.zeros((n_steps, LOAD_COLUMNS))
        done = 0
        t_prm = self._table
        contacts: list[HullContacts] = []
        self._contacts = no_contacts()
        while done < n_steps:
            k = min(_CHUNK, n_steps - done)
            fused = False
            if self._inflow is not None:
                # window updates fall on fixed step counts, however the run is split
                r = self._step_count % self._inflow.every
                fused = window_run.fused(self)  # quiet updates passed in the kernel
                if r == 0 and self._step_count != self._inflow_done:
                    if not (fused and window_run.pass_due_update(self)):
                        self._update_window()
                        fused = window_run.fused(self)
                if not fused:
                    k = min(k, self._inflow.every - r)
            if self._sort_steps:
                # sorts fall on fixed step counts, however the run is split into calls
                r = self._step_count % self._sort_steps
                if r == 0:
                    self._sort_by_cell()
                k = min(k, self._sort_steps - r)
            loads = out[done : done + k]
            step0 = self._step_count
            try:
                if fused:
                    status, steps, bad = window_run.run(self, k, loads)
                else:
                    status, steps, bad = world_step(
                        k,
                        self._floes,
                        self._props,
                        self._buf,
                        self._hull,
                        self._prm,
                        t_prm,
                        self._current,
                        self._current_accel,
                        loads,
                        self._stats,
                        self._vessel,
                        self._vprm,
                        True if self._prm.parallel else None,  # None: compiled without threads
                    )
            except ArithmeticError as e:  # e.g. a division by zero of a broken state
                self._failed = SimulationError(
                    f"the kernel step failed ({type(e).__name__}: {e})", self.t, -1, "nonfinite"
                )
                raise self._failed from None
            taken = take_contacts(self._buf, self._uid, step0)
            if taken is not None:
                contacts.append(taken)
            if steps > 0:
                self._current_accel = np.zeros(3)
                self._step_count += steps
                if self._inflow is not None:
                    self._inflow.steps += steps
                self._last = loads[steps - 1].copy()
                done += steps
            # the kernel checks the floes; the loads and the ship are checked here
            what = None
            if status not in _FAILURES:
                what = nonfinite_quantity(loads[:steps], self._vessel if self.has_vessel else None)
            if what is not None:
                self._failed = SimulationError(f"{what} is not finite", self.t, -1, "nonfinite")
                raise self._failed
            if status == STATUS_OVERFLOW:
                self._grow(bad)
                continue
            if status == STATUS_CELL_OVERFLOW:
                self._buf = self._buf._replace(nl_floes=np.zeros(bad, np.int64))
                continue
            if status == STATUS_HULL_OVERFLOW:
                self._buf = self._buf._replace(
                    hp_floes=np.zeros(
                        max(int(bad * 1.5) + 16, 2 * self._buf.hp_floes.size), np.int64
                    )
                )
                continue
            if status == STATUS_CONTACT_OVERFLOW:
                self._buf = grown_record(self._buf, bad)
                continue
            if status == STATUS_OK and self._yaw_checked:
                self._check_yawed_hull()
            if status != STATUS_OK:
                msg, reason = _FAILURES[status]
                if self._ids is not None and bad >= 0:
                    bad = self._ids[bad]  # the caller's floe index
                self._failed = SimulationError(msg, self.t, int(bad), reason)
                raise self._failed
        self._contacts = join_contacts(contacts)
        return out

    @property
    def floe_ids(self) -> np.ndarray:
        """(n,) int64 each floe's id, unique in the run and kept for the floe's life.

        Public order. The floes of the start hold 0 .. n - 1; a floe added later (the fresh
        ice window's, :meth:`add_floes`) the next unused value (:mod:`sim.step.hull_contacts`).
        """
        return self._public(self._uid)

    def hull_contacts(self) -> HullContacts:
        """The floe-hull contacts of the last :meth:`step` call, one row per floe and DEM step.

        Empty before the first step and after a failed one (see
        :class:`sim.step.hull_contacts.HullContacts`: DEM step, floe id, hull disk, force on
        the hull [N], world). A step's forces sum in row order to its load row's force.
        """
        return self._contacts

    def hull_impulses(self) -> tuple[np.ndarray, np.ndarray]:
        """Per floe that touched the hull in the last :meth:`step` call, the impulse it gave.

        Returns:
            (floe_ids (u,) int64 increasing, impulse (u, 3) [N s] on the hull, world: the
            sum of F dt over the floe's contacts, :func:`sim.step.hull_contacts.floe_impulses`).
        """
        return floe_impulses(self._contacts, self._prm.dt)

    def _fits_every_heading(self) -> bool:
        """Whether the circle the hull sweeps about its reference point fits the domain."""
        dom = self.scenario.domain
        try:
            check_hull_fits(
                self.hull_geometry, None, dom.length, dom.width, self._prm.max_outer_radius
            )
        except ValueError:
            return False
        return True

    def _check_yawed_hull(self) -> None:
        """Fail when a spread-moored ship has yawed to where it no longer fits the domain."""
        dom = self.scenario.domain
        try:
            check_hull_fits(
                self.hull_geometry,
                float(self._vessel.eta[2]),
                dom.length,
                dom.width,
                self._prm.max_outer_radius,
            )
        except ValueError as e:
            self._failed = SimulationError(
                f"the ship yawed out of what the domain holds ({e})", self.t, -1, "domain"
            )
            raise self._failed from None

    def _sort_by_cell(self) -> None:
        """Re-sort the internal floe storage by grid cell (the order of the broad phase).

        Keeps memory access local as the pack mixes: the broad phase and the contact loop
        visit a floe's neighbours, which are then close in memory. Contact histories are
        relabelled (a pair whose labels swap keeps ``i < j`` with its tangential force,
        stored for body i, negated) and re-sorted by (i, j); the hull histories move with
        their floes. Physics is unchanged; force sums run in another order (round-off).
        """
        self._ensure_cells()
        f, p, b = self._floes, self._prm, self._buf
        n = f.pos.shape[0]
        # the broad phase's counting sort: floes grouped by cell, increasing within a cell
        build_cells(f.pos, p.length, p.width, p.ncx, p.ncy, b.cell_of, b.cell_start, b.cell_floes)
        perm = b.cell_floes.copy()
        if np.array_equal(perm, np.arange(n)):
            return
        b.nl_info[0] = 0  # rows move: rebuild the neighbour list
        b.hp_info[0] = 0  # and the floe-hull list
        inv = np.empty(n, np.int64)
        inv[perm] = np.arange(n)
        self._floes = Floes(*(np.ascontiguousarray(a[perm]) for a in f))
        self._props = FloeProps(*(np.ascontiguousarray(a[perm]) for a in self._props))
        ids = np.arange(n) if self._ids is None else self._ids
        self._ids = ids[perm]
        self._uid = self._uid[perm]
        self._rank = np.empty(n, np.int64)
        self._rank[self._ids] = np.arange(n)
        k = int(b.n_prev[0])
        ci = inv[b.prev_i[:k]]
        cj = inv[b.prev_j[:k]]
        ft = b.prev_ft[:k].copy()
        warm = b.prev_warm[:k].copy()
        swap = ci > cj
        ci, cj = np.where(swap, cj, ci), np.where(swap, ci, cj)
        ft[swap] *= -1.0
        # the warm start names the circle by its place in the pair: 1 <-> 2
        warm[swap, 0] = np.where(warm[swap, 0] > 0.0, 3.0 - warm[swap, 0], 0.0)
        order = np.lexsort((cj, ci))
        b.prev_i[:k] = ci[order]
        b.prev_j[:k] = cj[order]
        b.prev_ft[:k] = ft[order]
        b.prev_warm[:k] = warm[order]
        b.hull_ft[:] = b.hull_ft[perm]
        b.wall_ft[:] = b.wall_ft[perm]
        m = int(b.n_hull_prev[0])
        b.hull_prev[:m] = np.sort(inv[b.hull_prev[:m]])

    def run(self, duration: float, progress: bool = False) -> LoadHistory:
        """Advance by ``duration`` [s] and return the hull load history of the run.

        Args:
            duration: simulated time [s], rounded to whole steps.
            progress: show a tqdm progress bar.
        """
        nonneg("duration", duration, numpy_scalars=True)
        dt = self._prm.dt
        n = int(round(duration / dt))
        t0 = self._step_count
        bar = None
        if progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=round(n * dt, 6), unit="s", desc="simulating", leave=False)
        rows = []
        per = max(1, int(round(1.0 / dt)))
        left = n
        while left > 0:
            k = min(per, left)
            rows.append(self.step(k))
            left -= k
            if bar is not None:
                bar.update(round(k * dt, 6))
        if bar is not None:
            bar.close()
        data = np.concatenate(rows) if rows else np.zeros((0, LOAD_COLUMNS))
        t = (t0 + np.arange(1, n + 1)) * dt
        cols = {name: data[:, LOAD_SLICES[name]] for name in LoadHistory._fields[1:]}
        cols["n_contacts"] = cols["n_contacts"].astype(int)
        return LoadHistory(t=t, **cols)

    # ------------------------------------------------------------------ driving
    def set_current(self, current: np.ndarray) -> None:
        """Set the uniform current (2,) [m/s]; its change enters the added-mass force.

        The change from the current of the last step acts over the next step as the
        acceleration (new - old) / dt; several changes before a step add up.
        """
        c = _as_array("current", current, (2,))
        new = np.array([c[0], c[1], 0.0])
        self._current_accel = self._current_accel + (new - self._current) / self._prm.dt
        if self._inflow is not None:
            self._inflow.rebase(self._current, self._prm.dt)
        self._current = new

    def set_hull_motion(
        self,
        position: np.ndarray | None = None,
        heading: float | None = None,
        velocity: np.ndarray | None = None,
        yaw_rate: float | None = None,
    ) -> None:
        """Prescribe the hull pose and its (constant over the next steps) velocity.

        With a free vessel ("spread" or "turret" mooring) this sets the ship's state
        instead (pose eta, body velocity nu from the world velocity), from which it then
        moves under its own dynamics; the mooring stays laid for the station. With a
        "rigid" mooring the hull follows the prescription as without a vessel and the
        reported pose eta is the last one set here.

        Args:
            position: (2,) reference point x, y [m].
            heading: yaw of the hull's bow axis from +x [rad].
            velocity: (2,) horizontal velocity [m/s].
            yaw_rate: [rad/s].

        Raises:
            ValueError: a non-finite value or a wrong shape, naming the parameter; a
                heading in which the hull no longer fits the domain.
        """
        if position is not None:
            position = _as_array("position", position, (2,))
        if velocity is not None:
            velocity = _as_array("velocity", velocity, (2,))
        if heading is not None:
            heading = real_in("heading", heading, numpy_scalars=True)
        if yaw_rate is not None:
            yaw_rate = real_in("yaw_rate", yaw_rate, numpy_scalars=True)
        h = self._hull
        if self.hull_geometry is not None and not self._free_vessel:
            # a prescribed hull that turns must fit in every heading, else in the one set
            turning = (float(h.omega[2]) if yaw_rate is None else yaw_rate) != 0.0
            if turning or heading is not None:
                dom = self.scenario.domain
                check_hull_fits(
                    self.hull_geometry,
                    None if turning else heading,
                    dom.length,
                    dom.width,
                    self._prm.max_outer_radius,
                )
        if self._free_vessel:
            ves = self._vessel
            c, s = math.cos(ves.eta[2]), math.sin(ves.eta[2])
            v = np.array([c * ves.nu[0] - s * ves.nu[1], s * ves.nu[0] + c * ves.nu[1]])
            if velocity is not None:
                v = _as_array("velocity", velocity, (2,))
            if position is not None:
                ves.eta[:2] = _as_array("position", position, (2,))
            if heading is not None:
                ves.eta[2] = float(heading)
            c, s = math.cos(ves.eta[2]), math.sin(ves.eta[2])
            ves.nu[0] = c * v[0] + s * v[1]
            ves.nu[1] = -s * v[0] + c * v[1]
            if yaw_rate is not None:
                ves.nu[2] = float(yaw_rate)
            self._sync_hull_to_vessel()
            return
        if self.has_vessel:  # rigid: report the pose set
            if position is not None:
                self._vessel.eta[:2] = _as_array("position", position, (2,))
            if heading is not None:
                self._vessel.eta[2] = float(heading)
        if position is not None:
            p = _as_array("position", position, (2,))
            h.ref[0], h.ref[1] = p
        if heading is not None:
            h.quat[:] = quat_from_yaw(float(heading))
        if velocity is not None:
            v = _as_array("velocity", velocity, (2,))
            h.vel[0], h.vel[1] = v
        if yaw_rate is not None:
            h.omega[2] = float(yaw_rate)
        place_hull(h)

    # ------------------------------------------------------------------ floes in and out
    def remove_floes(self, mask: np.ndarray) -> None:
        """Remove floes between steps; their contact histories go with them.

        The other floes keep their public order (indices shift down over the removed); the
        neighbour and floe-hull lists are rebuilt at the next step.

        Args:
            mask: (n,) bool in the public floe order, True for the floes to remove.

        Raises:
            ValueError: ``mask`` not an (n,) boolean array.
        """
        m = np.asarray(mask)
        if m.shape != (self.n_floes,) or m.dtype != np.bool_:
            raise ValueError(f"mask must be ({self.n_floes},) booleans, got {mask!r}")
        if not m.any():
            return
        internal = m if self._ids is None else m[self._ids]
        replace_floes(self, ~internal, None)

    def add_floes(
        self,
        positions: np.ndarray,
        velocities: np.ndarray | None = None,
        floe_classes: np.ndarray | None = None,
        orientations: np.ndarray | None = None,
        angular_velocities: np.ndarray | None = None,
    ) -> None:
        """Add floes between steps, after the existing ones in the public order.

        No check of overlaps: the caller places them clear of the other floes and the
        hull (a floe on another meets the contact law at once).

        Args:
            positions: (m, 3) centres [m], world frame (wrapped into the domain).
            velocities: (m, 3) [m/s]; default zero.
            floe_classes: (m,) classes (``IceParams.class_radii`` order); None: class 0,
                for floes of one size.
            orientations: (m, 4) unit quaternions (w, x, y, z), body -> world; default
                level.
            angular_velocities: (m, 3) world frame [rad/s]; default zero.

        Raises:
            ValueError: a wrong shape, non-finite values or a class out of range (named).
        """
        k = self.scenario.ice.class_radii()[0].size
        pos, vel, cls = _given_floes(positions, velocities, floe_classes, k)
        if pos.shape[0] == 0:
            return
        quat, omega = _initial_rotation(orientations, angular_velocities, pos.shape[0])
        keep = np.ones(self._floes.pos.shape[0], dtype=bool)
        replace_floes(self, keep, NewFloes(pos, quat, vel, omega, cls))

    def _update_window(self) -> None:
        """Drop the floes at the window's seam and let the tiles' fresh ice in."""
        self._inflow_done = self._step_count
        keep, new = self._inflow.update(self)
        if new is not None or not keep.all():
            replace_floes(self, keep, new)

    @property
    def ice_window(self) -> dict[str, float] | None:
        """The window on the tiled field (``ice_inflow="fresh"``), None when periodic.

        Keys: ``start`` world x of the window's lower edge a [m] (the seam at a mod L),
        ``drift_x``, ``drift_y`` the undisturbed ice's displacement since the start [m],
        ``inserted``, ``dropped``, ``skipped`` floe counts so far; with ``window=
        "follow_xy"`` also ``start_y`` world y of the window's lower edge b [m].
        """
        w = self._inflow
        if w is None:
            return None
        d = w.drift(self._current, self._prm.dt)
        return {
            "start": w.window_start(self),
            "drift_x": float(d[0]),
            "drift_y": float(d[1]),
            "inserted": w.inserted,
            "dropped": w.dropped,
            "skipped": w.skipped,
            **({"start_y": w.window_origin(self)[1]} if isinstance(w, IceInflowXY) else {}),
        }

    # ------------------------------------------------------------------ vessel
    @property
    def has_vessel(self) -> bool:
        """Whether the hull is a ship with dynamics, mooring and thrusters."""
        return self.scenario.vessel is not None

    @property
    def _free_vessel(self) -> bool:
        return self.has_vessel and self._vprm.kind != KIND_RIGID

    def _require_vessel(self) -> VesselState:
        if not self.has_vessel:
            raise RuntimeError("this simulation has no vessel (Scenario.vessel is None)")
        return self._vessel

    def _sync_hull_to_vessel(self) -> None:
        """Put the hull at the vessel's pose with its velocity (as the world step does)."""
        ves, h = self._vessel, self._hull
        eta, nu = ves.eta, ves.nu
        c, s = np.cos(eta[2]), np.sin(eta[2])
        h.ref[0], h.ref[1] = eta[0], eta[1]
        h.quat[:] = quat_from_yaw(eta[2])
        h.vel[:] = (c * nu[0] - s * nu[1], s * nu[0] + c * nu[1], 0.0)
        h.omega[:] = (0.0, 0.0, nu[2])
        place_hull(h)

    def set_thrust_command(self, command: np.ndarray) -> None:
        """Set the thrust command (3,) (surge, sway, yaw) as fractions of the capacities.

        Values outside [-1, 1] are clipped; the realised thrust follows at the rate limit.

        Raises:
            ValueError: wrong shape or non-finite values.
            RuntimeError: no vessel.
        """
        ves = self._require_vessel()
        cmd = _real_array("command", command)
        if cmd.shape != (3,):
            raise ValueError(f"command must have shape (3,), got {cmd.shape}")
        if not np.all(np.isfinite(cmd)):
            raise ValueError(f"command must be finite, got {cmd!r}")
        ves.command[:] = np.clip(cmd, -1.0, 1.0)

    def set_propulsion_command(self, command: np.ndarray) -> None:
        """Set the propulsion command (2,): propeller, rudder, each in [-1, 1].

        The propeller's is the fraction of its maximum rate (ahead positive), the rudder's
        the fraction of its maximum angle (positive: trailing edge to port, turning the ship
        to port). Values outside [-1, 1] are clipped; the propeller rate and the rudder
        follow at their rate limits (:mod:`sim.ship.propulsion`).

        Raises:
            ValueError: wrong shape or non-finite values.
            RuntimeError: no vessel, or a vessel without ``propulsion``.
        """
        ves = self._require_vessel()
        if self.scenario.vessel.propulsion is None:
            raise RuntimeError("this vessel has no propulsion (VesselParams.propulsion is None)")
        cmd = _real_array("command", command)
        if cmd.shape != (2,):
            raise ValueError(f"command must have shape (2,), got {cmd.shape}")
        if not np.all(np.isfinite(cmd)):
            raise ValueError(f"command must be finite, got {cmd!r}")
        ves.prop_command[:] = np.clip(cmd, -1.0, 1.0)

    def vessel_state(self) -> VesselSnapshot:
        """Copies of the vessel's state (:class:`sim.ship.vessel.VesselSnapshot`).

        World frame unless noted: eta (3,) [m, m, rad]; nu (3,) body [m/s, m/s, rad/s];
        thrust (3,) realised, body [N, N, N m]; command (3,) in [-1, 1]; tension and
        peak_tension (n_lines,) [N]; broken (n_lines,); station (3,); offset_vector (2,)
        [m] and offset [m] of the mooring centre (midship; the turret for "turret") from its
        station (periodic minimum image), to compare with :attr:`watch_circle`;
        mooring_centre_world (2,) [m]; anchors_world and fairleads_world (n_lines, 2) [m];
        propulsion_command (2,), propeller (n / n_max), rudder [rad], propeller_thrust [N]
        and rudder_force (3,) body [N, N, N m] (zeros without a propulsion).

        Raises:
            RuntimeError: no vessel.
        """
        ves = self._require_vessel()
        eta = ves.eta
        c, s = math.cos(eta[2]), math.sin(eta[2])
        f = ves.fairleads
        fw = np.column_stack(
            [eta[0] + c * f[:, 0] - s * f[:, 1], eta[1] + s * f[:, 0] + c * f[:, 1]]
        )
        brk = self.scenario.vessel.mooring.breaking_load
        off = self._mooring_offset_vector()
        return VesselSnapshot(
            eta=eta.copy(),
            nu=ves.nu.copy(),
            thrust=ves.thrust.copy(),
            command=ves.command.copy(),
            tension=ves.tension.copy(),
            peak_tension=ves.peak_tension.copy(),
            broken=ves.peak_tension > brk,
            station=ves.station.copy(),
            offset_vector=off,
            offset=float(math.hypot(off[0], off[1])),
            mooring_centre_world=self._mooring_centre(eta),
            anchors_world=ves.anchors.copy(),
            fairleads_world=fw,
            propulsion_command=ves.prop_command.copy(),
            propeller=float(ves.prop[0]),
            rudder=float(ves.prop[1]),
            propeller_thrust=float(ves.prop_load[0]),
            rudder_force=ves.prop_load[1:4].copy(),
        )

    def _mooring_centre_x(self) -> float:
        """Body x coordinate x' of the mooring centre [m]: 0 (midship), the turret for "turret"."""
        mo = self.scenario.vessel.mooring
        return float(self._vessel.fairleads[0, 0]) if mo.kind == "turret" else 0.0

    def _mooring_centre(self, eta: np.ndarray) -> np.ndarray:
        """World position (2,) [m] of the mooring centre of a ship at pose ``eta`` (3,)."""
        xt = self._mooring_centre_x()
        return np.array([eta[0] + xt * math.cos(eta[2]), eta[1] + xt * math.sin(eta[2])])

    def _mooring_offset_vector(self) -> np.ndarray:
        """Horizontal displacement (2,) of the mooring centre from its station [m], world.

        The centre is the reference point (midship) for "spread" and "rigid", the turret
        for "turret" (about which the ship weathervanes freely); periodic minimum image.
        """
        ves = self._vessel
        # all turret fairleads sit on the turret at (x_t, 0)
        d = self._mooring_centre(ves.eta) - self._mooring_centre(ves.station)
        dom = self.scenario.domain
        return min_image_xy(d, dom.length, dom.width)

    @property
    def watch_circle(self) -> float:
        """Radius of the allowed horizontal offset from the station [m].

        Raises:
            RuntimeError: no vessel.
        """
        self._require_vessel()
        return float(self.scenario.vessel.mooring.watch_circle)

    # ------------------------------------------------------------------ state access
    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return self._step_count * self._prm.dt

    @property
    def dt(self) -> float:
        """DEM time step [s]."""
        return self._prm.dt

    @property
    def n_floes(self) -> int:
        """Number of floes."""
        return self._floes.pos.shape[0]

    @property
    def positions(self) -> np.ndarray:
        """(n, 3) floe centres [m] (copy)."""
        return self._public(self._floes.pos)

    @property
    def velocities(self) -> np.ndarray:
        """(n, 3) floe velocities [m/s] (copy)."""
        return self._public(self._floes.vel)

    @property
    def orientations(self) -> np.ndarray:
        """(n, 4) unit quaternions (w, x, y, z), body -> world (copy)."""
        return self._public(self._floes.quat)

    @property
    def angular_velocities(self) -> np.ndarray:
        """(n, 3) world-frame angular velocities [rad/s] (copy)."""
        return self._public(self._floes.omega)

    @property
    def normals(self) -> np.ndarray:
        """(n, 3) world core normals of the floes."""
        return self._public(self._internal_normals())

    def _internal_normals(self) -> np.ndarray:
        out = np.empty((self.n_floes, 3))
        normals_into(self._floes.quat, out)
        return out

    def _public(self, a: np.ndarray) -> np.ndarray:
        """A copy of per-floe internal rows ``a`` in the caller's floe order."""
        return a.copy() if self._rank is None else a[self._rank]

    @property
    def masses(self) -> np.ndarray:
        """(n,) floe masses [kg]."""
        return self._public(self._props.mass)

    @property
    def floe_classes(self) -> np.ndarray:
        """(n,) each floe's class (``IceParams.class_radii`` order; 0 for one size)."""
        return self._public(self._class_of_kind[self._props.kind])

    @property
    def floe_diameters(self) -> np.ndarray:
        """(n,) outer floe diameters D = 2 (R + r) [m]."""
        return self._public(2.0 * self._props.outer_radius)

    @property
    def floe_thicknesses(self) -> np.ndarray:
        """(n,) floe thicknesses H = 2 r [m]."""
        return self._public(2.0 * self._props.dil_radius)

    @property
    def hull_force(self) -> np.ndarray:
        """(3,) ice force on the hull in the last step [N], world frame."""
        return self._last[LOAD_SLICES["force"]].copy()

    @property
    def hull_moment(self) -> np.ndarray:
        """(3,) ice moment on the hull about its reference point in the last step [N m]."""
        return self._last[LOAD_SLICES["moment"]].copy()

    @property
    def drag_force(self) -> np.ndarray:
        """(3,) total water drag on the floes in the last step [N]."""
        return self._last[LOAD_SLICES["drag"]].copy()

    @property
    def n_contacts(self) -> int:
        """Contacts in the last step (floe pairs + floes touching the hull)."""
        return int(self._last[LOAD_SLICES["n_contacts"]])

    def record_disk_forces(self, on: bool = True, steps: int = 0) -> None:
        """Fill :attr:`hull_disk_forces` at every step from now on (or stop: ``on=False``).

        A diagnostic: each floe's combined hull contact shared out over its hull disks in
        proportion to their overlaps; the loads and the run are the same either way. The
        sums and the sides' record start again from zero (:meth:`disk_record`).

        Args:
            on: record or not.
            steps: rows of the per-step record of the port and starboard y forces, >= 0.
        """
        steps = integer("steps", steps, 0)
        h = self._hull
        h.disk_sum[:] = 0.0
        h.disk_abs_sum[:] = 0.0
        h.side_n[0] = 0
        self._hull = h._replace(side_rec=np.zeros((steps, 2)))
        self._prm = self._prm._replace(disk_loads=bool(on))

    def disk_record(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """What :meth:`record_disk_forces` has recorded since it was switched on.

        Returns:
            (side of each disk (m,) int64: 0 centreline, 1 port (hull frame y' > 0), 2
            starboard; the sum of each disk's force over the steps (m, 3) [N s / dt]; the
            same of |F| (m, 3); per recorded step the world-y force on the port and the
            starboard disks (k, 2) [N]), copies.
        """
        h = self._hull
        k = int(h.side_n[0])
        return h.disk_side.copy(), h.disk_sum.copy(), h.disk_abs_sum.copy(), h.side_rec[:k].copy()

    @property
    def hull_disk_forces(self) -> np.ndarray:
        """(m, 3) ice force on each hull disk in the last step [N], world frame.

        Rows in the order of ``hull_geometry`` (sum: :attr:`hull_force` to round-off);
        filled only while :meth:`record_disk_forces` is on (zeros before).
        """
        return self._hull.disk_force.copy()

    @property
    def max_overlap(self) -> float:
        """Largest overlap so far, floe-floe or floe-hull [m]."""
        return float(max(self._stats[0], self._stats[2]))

    @property
    def max_floe_overlap(self) -> float:
        """Largest floe-floe overlap so far [m]."""
        return float(self._stats[0])

    @property
    def max_hull_overlap(self) -> float:
        """Largest floe-hull overlap so far [m]."""
        return float(self._stats[2])

    @property
    def current(self) -> np.ndarray:
        """(2,) current [m/s]."""
        return self._current[:2].copy()

    @property
    def hull_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Hull reference point (3,) [m] and orientation quaternion (4,)."""
        return self._hull.ref.copy(), self._hull.quat.copy()

    def hull_disks_world(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """World centres (m, 3), normals (m, 3), R (m,), r (m,) of the hull disks."""
        h = self._hull
        return h.world_c.copy(), h.world_n.copy(), h.core.copy(), h.dil.copy()

    def hull_waterline_world(self) -> np.ndarray:
        """(k, 2) hull waterline outline in world x, y [m] (counter-clockwise)."""
        g = self.hull_geometry
        poly = np.asarray(g.waterline, dtype=float)
        ref = self._hull.ref
        yaw = yaw_of_quat(self._hull.quat)
        c, s = math.cos(yaw), math.sin(yaw)
        out = np.empty_like(poly)
        out[:, 0] = ref[0] + c * poly[:, 0] - s * poly[:, 1]
        out[:, 1] = ref[1] + s * poly[:, 0] + c * poly[:, 1]
        return out

    def kinetic_energy(self) -> float:
        """Total kinetic energy of the floes [J] (rigid-body mass, no added mass)."""
        normals = self._internal_normals()
        return float(
            kinetic_energy(
                self._floes.vel, self._floes.omega, normals, self._props.mass, self._props.inertia
            )
        )

    def momentum(self, include_added_mass: bool = True) -> np.ndarray:
        """(3,) total linear momentum of the floes [kg m/s].

        Args:
            include_added_mass: count the entrained water, (m + C_m rho_w V_sub) v, with the
                immersed volume of the last step: the quantity whose rate of change is the
                sum of the external forces in the integrator.
        """
        m = self._props.mass.copy()
        if include_added_mass:
            f = self._floes
            _, _, v_sub, _ = hydro.hydro_loads_table(
                self._table, f.pos, self._internal_normals(), f.vel, f.omega, self._current,
                self._prm.rho_w, self._prm.gravity, self._prm.drag_coef, kind=self._props.kind,
            )  # fmt: skip
            m = m + self._prm.added_mass_coef * self._prm.rho_w * v_sub
        return (m[:, None] * self._floes.vel).sum(axis=0)

    # ------------------------------------------------------------------ save / restore
    def get_state(self) -> dict[str, Any]:
        """A copy of everything the next step depends on (continues bitwise on restore).

        Per-floe arrays are in the internal storage order: row k is the caller's floe
        ``floe_ids[k]`` (``floe_ids`` None: the caller's order; see
        ``SolverParams.sort_interval``). Read floes through the public properties.
        """
        k = int(self._buf.n_prev[0])
        h = self._hull
        return {
            "step_count": self._step_count,
            "pos": self._floes.pos.copy(),
            "quat": self._floes.quat.copy(),
            "vel": self._floes.vel.copy(),
            "omega": self._floes.omega.copy(),
            "contact_i": self._buf.prev_i[:k].copy(),
            "contact_j": self._buf.prev_j[:k].copy(),
            "contact_ft": self._buf.prev_ft[:k].copy(),
            # the contacts' closest rim points, the warm start of the next step's geometry
            "contact_warm": self._buf.prev_warm[:k].copy(),
            "hull_ft": self._buf.hull_ft.copy(),
            "hull_ref": h.ref.copy(),
            "hull_quat": h.quat.copy(),
            "hull_vel": h.vel.copy(),
            "hull_omega": h.omega.copy(),
            "current": self._current.copy(),
            "current_accel": self._current_accel.copy(),
            "stats": self._stats.copy(),
            "last": self._last.copy(),
            "seed": self.seed,
            "has_hull": self.hull_geometry is not None,
            "scenario_fingerprint": scenario_fingerprint(self.scenario),
            "vessel": {k: a.copy() for k, a in self._vessel._asdict().items()},
            # internal storage order (see SolverParams.sort_interval); None: the caller's
            "floe_ids": None if self._ids is None else self._ids.copy(),
            # each floe's class (internal order), for a field of several
            "floe_class": self._class_of_kind[self._props.kind].copy(),
            # the window on the tiled field (fresh inflow), None for a periodic domain
            "inflow": None if self._inflow is None else self._inflow.state(),
            "inflow_done": self._inflow_done,
            # each floe's run-unique id (internal order) and the next id to give
            "floe_uid": self._uid.copy(),
            "next_floe_uid": self._next_uid,
        }

    @classmethod
    def from_state(cls, scenario: Scenario, state: dict[str, Any]) -> Simulation:
        """Rebuild a simulation from :meth:`get_state` output.

        Raises:
            ValueError: ``state`` lacks a key, has one of the wrong type or shape, with
                non-finite values or out-of-range indices (the message names it; see
                :func:`sim.step.state_check.check_state`), or was saved from a scenario whose
                physics
                (ice, water density, hydrodynamics, contact law, domain, time step, hull or
                vessel; see :func:`scenario_fingerprint`) differs from ``scenario``; the
                message names the differing parts.
        """
        if not isinstance(state, dict):
            raise ValueError(f"state must be a dict from Simulation.get_state, got {state!r}")
        missing = [k for k in STATE_KEYS if k not in state]
        if missing:
            raise ValueError(
                f"state lacks the key(s) {missing}: it must come from Simulation.get_state"
            )
        if bool(state["has_hull"]) != (scenario.hull is not None):
            raise ValueError(
                f"state was saved {'with' if state['has_hull'] else 'without'} a hull, but "
                f"scenario.hull is {scenario.hull!r}"
            )
        mine = scenario_fingerprint(scenario)
        theirs = state["scenario_fingerprint"]
        differ = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
        if differ:
            raise ValueError(
                f"state was saved from another scenario: it differs in {', '.join(differ)} "
                "(rebuild it with the scenario it was saved from)"
            )
        check_state(state)
        s = cls(
            scenario,
            seed=state.get("seed"),
            positions=state["pos"],
            velocities=state["vel"],
            orientations=state["quat"],
            angular_velocities=state["omega"],
            floe_classes=state.get("floe_class") if scenario.ice.distribution else None,
        )
        if state.get("vessel") is not None and s.has_vessel:
            check_vessel_shapes(state["vessel"], s._vessel)
        s._restore(state)
        return s

    def _restore(self, state: dict[str, Any]) -> None:
        f = self._floes
        f.pos[:] = state["pos"]
        f.quat[:] = state["quat"]  # bitwise: no renormalisation
        f.vel[:] = state["vel"]
        f.omega[:] = state["omega"]
        k = len(state["contact_i"])
        if k > self._buf.pair_i.shape[0]:
            self._grow(k)
        self._buf.prev_i[:k] = state["contact_i"]
        self._buf.prev_j[:k] = state["contact_j"]
        self._buf.prev_ft[:k] = state["contact_ft"]
        # a state saved without warm starts: the next step's geometry searches from scratch
        self._buf.prev_warm[:k] = state.get("contact_warm", np.zeros((k, 4)))
        self._buf.n_prev[0] = k
        self._buf.nl_info[0] = 0
        self._buf.hp_info[0] = 0
        self._buf.hull_ft[:] = state["hull_ft"]
        # the floes that may hold a hull history (the kernel resets only these)
        held = np.flatnonzero(np.any(self._buf.hull_ft != 0.0, axis=1))
        self._buf.hull_prev[: held.size] = held
        self._buf.n_hull_prev[0] = held.size
        h = self._hull
        h.ref[:] = state["hull_ref"]
        h.quat[:] = state["hull_quat"]
        h.vel[:] = state["hull_vel"]
        h.omega[:] = state["hull_omega"]
        place_hull(h)
        self._current = state["current"].copy()
        self._current_accel = state["current_accel"].copy()
        self._stats = state["stats"].copy()
        self._last = state["last"].copy()
        self._step_count = int(state["step_count"])
        ids = state.get("floe_ids")
        self._ids = self._rank = None
        if ids is not None:
            self._ids = np.array(ids, dtype=np.int64)
            self._rank = np.empty(self._ids.size, np.int64)
            self._rank[self._ids] = np.arange(self._ids.size)
        uid = state.get("floe_uid")
        if uid is None:  # a state saved before floe ids: the public order's indices
            uid = np.arange(f.pos.shape[0]) if self._ids is None else self._ids
        self._uid = np.array(uid, dtype=np.int64)
        nxt = state.get("next_floe_uid")
        if nxt is None:
            nxt = int(self._uid.max()) + 1 if self._uid.size else 0
        self._next_uid = int(nxt)
        if self._inflow is not None and state.get("inflow") is not None:
            self._inflow.restore(state["inflow"])
            self._inflow_done = int(state.get("inflow_done", 0))
        ves = state.get("vessel")
        if ves is not None and self.has_vessel:
            # a state saved before the propulsion fields keeps their fresh (zero) values
            fresh = self._vessel._asdict()
            fresh.update({k: np.array(a, copy=True) for k, a in ves.items()})
            self._vessel = VesselState(**fresh)

    def __getstate__(self) -> dict[str, Any]:
        f = self._failed
        failed = None if f is None else (str(f), f.time, f.floe, f.reason)
        return {"scenario": self.scenario, "state": self.get_state(), "failed": failed}

    def __setstate__(self, d: dict[str, Any]) -> None:
        state = d["state"]
        failed = d.get("failed")
        if failed is None:
            other = Simulation.from_state(d["scenario"], state)
        else:  # a failed simulation stays failed, with its (possibly non-finite) state
            other = Simulation.from_state(d["scenario"], finite_copy(state))
            other._restore(state)
            msg, t, floe, reason = failed
            other._failed = SimulationError(msg.split(" at t = ")[0], t, floe, reason)
        self.__dict__.update(other.__dict__)
