"""Frozen parameter dataclasses of a simulation, SI units, with validation.

Frame: world x, y horizontal, z up; the calm water surface is z = 0. Every length is in
metres, every time in seconds, every angle in radians.

Derived values (floe mass, inertia, draft, time-step limit) are computed from these, never
stored twice: see :mod:`sim.ice.floe` and :func:`sim.params.time_step_limit`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np

from .checks import integer, is_real, nonneg, positive, real_in

GRAVITY = 9.81  # [m/s^2]
MAX_CHECK_EVERY = 1000  # largest SolverParams.check_every [steps] (5 s at the 5 ms step)
HEX_PACKING_LIMIT = math.pi / (2.0 * math.sqrt(3.0))  # densest packing of equal circles, 0.9069
# the conditions of the paper's moored-ship reference case (Ji et al. 2013, section 3): ice
# thickness H [m], drift speed along +x [m/s], concentration [-], floe diameter D [m]
PAPER_CONDITIONS = MappingProxyType(
    {"thickness": 0.6, "speed": 0.4, "concentration": 0.70, "floe_diameter": 5.0}
)


@dataclass(frozen=True)
class FloeDistribution:
    """A heterogeneous ice field's floes: sizes, thicknesses and concentration bands.

    Attributes:
        d_min: smallest floe diameter D [m], > 0.
        d_max: largest floe diameter [m], >= d_min.
        alpha: exponent of the cumulative number distribution, ``N(>D) ∝ D^-alpha``, > 0
            (observed 1.5-2.5 for floes of tens of metres; Toyota et al. 2006).
        size_classes: number of diameter classes between ``d_min`` and ``d_max``, >= 1.
        thicknesses: the thickness classes H [m], each > 0 and < d_min.
        thickness_weights: fraction of the floes in each thickness class (normalised;
            None: equal).
        band_spacing: distance between the centres of two dense bands [m] (0: no bands).
        band_contrast: relative amplitude ``b`` of the concentration across the bands, in
            [0, 1): the local concentration is ``C (1 + b sin(2 pi s / band_spacing))``
            with ``s`` the distance along ``band_direction``.
        band_direction: direction of the band normal from world +x [rad] (0: bands run
            along y, crossed by an ice drift along x).

    The size law after Rothrock & Thorndike (1984) and Toyota et al. (2006); the field is
    drawn by :mod:`sim.ice.floe_distribution`.
    """

    d_min: float = 5.0
    d_max: float = 25.0
    alpha: float = 2.0
    size_classes: int = 5
    thicknesses: tuple[float, ...] = (0.8, 1.0, 1.2)
    thickness_weights: tuple[float, ...] | None = None
    band_spacing: float = 0.0
    band_contrast: float = 0.0
    band_direction: float = 0.0

    def __post_init__(self) -> None:
        positive("distribution.d_min", self.d_min)
        real_in("distribution.d_max", self.d_max, self.d_min)
        positive("distribution.alpha", self.alpha)
        integer("distribution.size_classes", self.size_classes, 1)
        if not isinstance(self.thicknesses, tuple) or not self.thicknesses:
            raise ValueError(
                f"distribution.thicknesses must be a non-empty tuple of thicknesses [m], "
                f"got {self.thicknesses!r}"
            )
        for h in self.thicknesses:
            real_in("distribution.thicknesses", h, 0.0, self.d_min, lo_open=True, hi_open=True)
        if self.thickness_weights is not None:
            w = self.thickness_weights
            if not isinstance(w, tuple) or len(w) != len(self.thicknesses):
                raise ValueError(
                    f"distribution.thickness_weights must be a tuple of "
                    f"{len(self.thicknesses)} weights, got {w!r}"
                )
            for x in w:
                real_in("distribution.thickness_weights", x, 0.0)
            if sum(w) <= 0.0:
                raise ValueError("distribution.thickness_weights must not all be 0")
        real_in("distribution.band_spacing", self.band_spacing, 0.0)
        real_in("distribution.band_contrast", self.band_contrast, 0.0, 1.0, hi_open=True)
        real_in("distribution.band_direction", self.band_direction, -math.pi, math.pi)

    def cdf(self, d: np.ndarray | float) -> np.ndarray:
        """Fraction of the floes with diameter <= d under the truncated power law [-].

        ``F(D) = (d_min^-a - D^-a) / (d_min^-a - d_max^-a)`` on [d_min, d_max], the
        normalised complement of ``N(>D) ∝ D^-a`` (a = alpha).
        """
        a, lo, hi = self.alpha, self.d_min, self.d_max
        x = np.clip(np.asarray(d, dtype=float), lo, hi)
        if hi == lo:
            return np.where(x >= hi, 1.0, 0.0)
        return (lo**-a - x**-a) / (lo**-a - hi**-a)

    @property
    def class_edges(self) -> np.ndarray:
        """(size_classes + 1,) bin edges, equal ratios from d_min to d_max [m]."""
        return np.geomspace(self.d_min, self.d_max, self.size_classes + 1)

    @property
    def class_probabilities(self) -> np.ndarray:
        """(size_classes,) probability of a floe to fall in each diameter class [-]."""
        return np.diff(self.cdf(self.class_edges))

    @property
    def class_diameters(self) -> np.ndarray:
        """(size_classes,) representative diameters ``sqrt(E[D^2 | bin])`` [m].

        With the density ``p(D) ∝ D^-(a+1)``: ``E[D^2 | bin] = int D^(1-a) / int D^-(a+1)``
        over the bin (``ln`` for a = 2).
        """
        a = self.alpha
        e = self.class_edges
        lo, hi = e[:-1], e[1:]
        if self.d_max == self.d_min:
            return np.full(self.size_classes, self.d_min)
        den = (lo**-a - hi**-a) / a
        num = np.log(hi / lo) if abs(a - 2.0) < 1e-12 else (hi ** (2 - a) - lo ** (2 - a)) / (2 - a)
        return np.sqrt(num / den)

    @property
    def weights(self) -> np.ndarray:
        """(n_thicknesses,) normalised thickness-class fractions [-]."""
        w = (
            np.ones(len(self.thicknesses))
            if self.thickness_weights is None
            else np.array(self.thickness_weights, dtype=float)
        )
        return w / w.sum()

    def mean_floe_area(self) -> float:
        """Expected plan area of one floe, ``pi/4 E[D^2]`` over the classes [m^2]."""
        return float(np.dot(self.class_probabilities, math.pi / 4.0 * self.class_diameters**2))


@dataclass(frozen=True)
class IceParams:
    """Ice floes: dilated disks of one size, or of the classes of a floe distribution.

    Attributes:
        thickness: floe thickness H = 2 r [m] (paper: 0.6 m); unused with a distribution.
        floe_diameter: outer diameter D = 2 (R + r) [m] (paper: 5 m); unused with a
            distribution.
        concentration: areal fraction of the open water covered by floes, in (0, 0.9069]
            (paper text: 0.70); a distribution's field packs to about 0.8
            (:func:`sim.ice.floe_distribution.pack_floes`).
        density: ice density rho_i [kg/m^3] (paper Table 1: 970).
        distribution: a heterogeneous field (:class:`FloeDistribution`: sizes, thickness
            classes, bands), or None for floes of one size.
    """

    thickness: float = 0.6
    floe_diameter: float = 5.0
    concentration: float = 0.70
    density: float = 970.0
    distribution: FloeDistribution | None = None

    def __post_init__(self) -> None:
        positive("ice.thickness", self.thickness)
        positive("ice.floe_diameter", self.floe_diameter)
        positive("ice.density", self.density)
        if self.floe_diameter <= self.thickness:
            raise ValueError(
                f"ice.floe_diameter must exceed ice.thickness (a disk core needs R > 0), got "
                f"D = {self.floe_diameter} m, H = {self.thickness} m"
            )
        # up to the packing limit of equal disks
        real_in("ice.concentration", self.concentration, 0.0, HEX_PACKING_LIMIT, lo_open=True)
        if self.distribution is not None and not isinstance(self.distribution, FloeDistribution):
            raise ValueError(
                f"ice.distribution must be a sim.FloeDistribution or None, got "
                f"{self.distribution!r}"
            )

    def _single(self, what: str) -> None:
        if self.distribution is not None:
            raise ValueError(
                f"ice.{what} is one floe's; with ice.distribution the floes differ: use "
                "ice.class_radii() (or a Simulation's per-floe properties)"
            )

    @property
    def core_radius(self) -> float:
        """Core disk radius R = D/2 - H/2 [m] (floes of one size)."""
        self._single("core_radius")
        return 0.5 * (self.floe_diameter - self.thickness)

    @property
    def dilation_radius(self) -> float:
        """Dilation radius r = H/2 [m] (floes of one size)."""
        self._single("dilation_radius")
        return 0.5 * self.thickness

    def class_radii(self) -> tuple[np.ndarray, np.ndarray]:
        """Core radii R and dilation radii r (k,) [m] of the field's floe classes.

        One class for floes of one size; for a distribution the (size, thickness) pairs,
        class ``size * n_thicknesses + thickness``: ``D_size / 2 - H / 2`` and ``H / 2``.
        """
        d = self.distribution
        if d is None:
            return (
                np.array([0.5 * (self.floe_diameter - self.thickness)]),
                np.array([0.5 * self.thickness]),
            )
        dk = np.repeat(d.class_diameters, len(d.thicknesses))
        hk = np.tile(np.array(d.thicknesses, dtype=float), d.size_classes)
        return 0.5 * (dk - hk), 0.5 * hk


@dataclass(frozen=True)
class WaterParams:
    """Sea water.

    Attributes:
        density: rho_w [kg/m^3]; the paper gives none, 1025 is standard sea water.
        current: (2,) uniform current (ice drift forcing) [m/s], x and y.
    """

    density: float = 1025.0
    current: tuple[float, float] = (0.4, 0.0)

    def __post_init__(self) -> None:
        positive("water.density", self.density)
        c = self.current
        ok = not isinstance(c, (str, bytes)) and np.shape(c) == (2,)
        if not ok or not all(is_real(v, numpy_scalars=True) and math.isfinite(v) for v in c):
            raise ValueError(f"water.current must be 2 finite numbers [m/s], got {c!r}")
        object.__setattr__(self, "current", (float(c[0]), float(c[1])))


@dataclass(frozen=True)
class HydroParams:
    """Hydrodynamic coefficients (paper eqs. 4-6).

    Attributes:
        drag_coefficient: C_d of eqs. 4 and 5 (Table 1: 0.6).
        added_mass_coefficient: C_m of eq. 6 (Table 1: 0.15).
        gravity: g [m/s^2].
    """

    drag_coefficient: float = 0.6
    added_mass_coefficient: float = 0.15
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        nonneg("hydro.drag_coefficient", self.drag_coefficient)
        nonneg("hydro.added_mass_coefficient", self.added_mass_coefficient)
        positive("hydro.gravity", self.gravity)


@dataclass(frozen=True)
class ContactParams:
    """Contact law (paper eqs. 1-3).

    Attributes:
        normal_stiffness: K_n [N/m] (Table 1: 587 kN/m); the same for floe-floe and floe-hull.
        tangential_ratio: K_t / K_n (Table 1: 0.6).
        friction: floe-floe Coulomb coefficient mu (Table 1: 0.35).
        damping_ratio: zeta of C_n = 2 zeta sqrt(m_eff K_n) (Table 1: 0.01); m_eff is the
            reduced rigid-body mass, without added mass.
        hull_friction: floe-hull mu; None means the same as ``friction``.
    """

    normal_stiffness: float = 587.0e3
    tangential_ratio: float = 0.6
    friction: float = 0.35
    damping_ratio: float = 0.01
    hull_friction: float | None = None

    def __post_init__(self) -> None:
        positive("contact.normal_stiffness", self.normal_stiffness)
        nonneg("contact.tangential_ratio", self.tangential_ratio)
        nonneg("contact.friction", self.friction)
        nonneg("contact.damping_ratio", self.damping_ratio)
        if self.damping_ratio >= 1.0:
            raise ValueError(f"contact.damping_ratio must be in [0, 1), got {self.damping_ratio!r}")
        if self.hull_friction is not None:
            nonneg("contact.hull_friction", self.hull_friction)

    @property
    def tangential_stiffness(self) -> float:
        """K_t = tangential_ratio * K_n [N/m]."""
        return self.tangential_ratio * self.normal_stiffness

    @property
    def hull_mu(self) -> float:
        """Floe-hull friction coefficient."""
        return self.friction if self.hull_friction is None else self.hull_friction


@dataclass(frozen=True)
class TileParams:
    """The tiles of an endless ice field (:mod:`sim.ice.tiles`): strips across the domain.

    The ocean is cut along x into tiles ``[i L_t, (i + 1) L_t)`` as wide as the domain
    (periodic in y); tile i's floes come from the ice parameters' generators with a seed
    derived from (seed, i), none closer than ``edge_gap / 2`` to a tile edge. With
    ``DomainParams(window="follow_xy")`` the plane is cut into squares of side ``L_t``
    indexed (i, j) instead (:func:`sim.ice.tiles.tile_floes_xy`).

    Attributes:
        length: tile length L_t along x [m], >= 2 largest floe diameters (checked when
            drawn).
        edge_gap: open water between floes on either side of a tile edge [m], > 0.
        lead_probability: chance a tile opens with a lead, an open-water channel across
            the full width (along y) at its lower-x edge, in [0, 1].
        lead_width: (min, max) width of a lead along x [m], drawn uniformly, 0 < min <=
            max <= L_t / 2 (the bound checked when ``lead_probability > 0``).
        band_probability: chance a tile is a dense band, in [0, 1].
        band_concentration: concentration of a dense band's tile [-], in (0, 0.9069].
        seam_band: open water kept at the window's seam [m], > 0: a floe whose disk comes
            within ``seam_band / 2`` of the seam is dropped, a fresh one enters with its
            disk at least that far inside.
        update_interval: simulated time between two updates of the window (drop, insert)
            [s], > 0; updates fall on whole multiples of ``round(update_interval / dt)``
            steps (at least 1), however a run is split into calls.
    """

    length: float = 50.0
    edge_gap: float = 0.02
    lead_probability: float = 0.0
    lead_width: tuple[float, float] = (5.0, 15.0)
    band_probability: float = 0.0
    band_concentration: float = 0.85
    seam_band: float = 1.0
    update_interval: float = 0.1

    def __post_init__(self) -> None:
        positive("tiles.length", self.length)
        positive("tiles.edge_gap", self.edge_gap)
        real_in("tiles.lead_probability", self.lead_probability, 0.0, 1.0)
        w = self.lead_width
        if not isinstance(w, tuple) or len(w) != 2:
            raise ValueError(f"tiles.lead_width must be a (min, max) tuple [m], got {w!r}")
        positive("tiles.lead_width[0]", w[0])
        # a lead leaves at least half its tile to the ice (checked only when leads occur)
        hi = 0.5 * self.length if self.lead_probability > 0.0 else math.inf
        real_in("tiles.lead_width[1]", w[1], w[0], hi)
        real_in("tiles.band_probability", self.band_probability, 0.0, 1.0)
        real_in(
            "tiles.band_concentration", self.band_concentration, 0.0, HEX_PACKING_LIMIT,
            lo_open=True,
        )  # fmt: skip
        positive("tiles.seam_band", self.seam_band)
        positive("tiles.update_interval", self.update_interval)


ICE_INFLOWS = ("periodic", "fresh")
WINDOWS = ("fixed", "follow", "follow_xy")


@dataclass(frozen=True)
class DomainParams:
    """Horizontal domain [0, length) x [0, width): periodic, or a window on endless ice.

    Attributes:
        length: L_x [m] (paper text: 200 m).
        width: L_y [m] (paper text: 70 m); with ``lateral_walls`` the channel between them.
        lateral_walls: rigid walls at y = 0 and y = width (an ice tank's sides), met by the
            floes with the floe-hull contact law (:mod:`sim.contact.walls`); the domain
            stays periodic in x. False (default): periodic in y as well. Left out of the
            repr when False, so that the periodic domain's fingerprint is unchanged. Not
            with ``ice_inflow="fresh"`` (the tiles span a periodic width).
        ice_inflow: "periodic" (the paper's: floes leaving at one x edge come back at the
            other) or "fresh": the DEM's periodic box is a window on an endless ice field
            (:mod:`sim.ice.tiles`); floes whose disk reaches the window's seam are dropped
            and undisturbed floes of the tiles enter on the seam's other side (the window
            stays periodic in y).
        window: where the window lies in the world, with "fresh": "fixed" (world [0, L),
            the seam at x = 0) or "follow" (centred on the hull's reference point, the seam
            L/2 ahead of and behind it: a ship under way always meets undisturbed ice; the
            window stays periodic in y), or "follow_xy": centred on the hull in x and y, on
            the square tiles of the plane (:mod:`sim.step.inflow_xy`; seams on all 4
            sides, so a ship may turn or sail any course).
        tiles: the endless field's tiles (:class:`TileParams`; None: the defaults).
    """

    length: float = 200.0
    width: float = 70.0
    lateral_walls: bool = field(default=False, repr=False)
    ice_inflow: str = "periodic"
    window: str = "fixed"
    tiles: TileParams | None = None

    def __post_init__(self) -> None:
        positive("domain.length", self.length)
        positive("domain.width", self.width)
        if not isinstance(self.lateral_walls, (bool, np.bool_)):
            raise ValueError(f"domain.lateral_walls must be a bool, got {self.lateral_walls!r}")
        if self.ice_inflow not in ICE_INFLOWS:
            raise ValueError(
                f"domain.ice_inflow must be one of {ICE_INFLOWS}, got {self.ice_inflow!r}"
            )
        if self.window not in WINDOWS:
            raise ValueError(f"domain.window must be one of {WINDOWS}, got {self.window!r}")
        if self.window != "fixed" and self.ice_inflow != "fresh":
            raise ValueError(
                f'domain.window="{self.window}" needs domain.ice_inflow="fresh" (a periodic '
                "field has no world position to follow)"
            )
        if self.tiles is not None and not isinstance(self.tiles, TileParams):
            raise ValueError(f"domain.tiles must be a sim.TileParams or None, got {self.tiles!r}")
        if self.lateral_walls and self.ice_inflow == "fresh":
            raise ValueError(
                'domain.lateral_walls needs domain.ice_inflow="periodic" (the tiles of a fresh '
                "field span a periodic width)"
            )

    @property
    def tile_params(self) -> TileParams:
        """The tiles (:attr:`tiles`, or the defaults)."""
        return TileParams() if self.tiles is None else self.tiles

    def fingerprint_repr(self) -> str:
        """The repr a saved state's fingerprint takes (a periodic domain's as before)."""
        if self.ice_inflow == "periodic":
            return f"DomainParams(length={self.length!r}, width={self.width!r})"
        return repr(self)


@dataclass(frozen=True)
class SolverParams:
    """Time integration and buffers.

    Attributes:
        dt: DEM time step [s]; default 5 ms (an integer divisor of 1 s). Refused above
            T_c,min / 10, see :func:`time_step_limit`.
        contact_capacity: initial capacity of the contact buffer (grown on overflow).
        check_every: steps between physical sanity checks (NaN, interpenetration, energy),
            at most MAX_CHECK_EVERY (a blow-up must not run on unseen for long).
        max_kinetic_energy_per_floe: kinetic energy per floe [J] above which the run is
            declared blown up (a floe of 11 t at 10 m/s has 0.5 MJ).
        sort_interval: simulated time between re-sorts of the floes' internal storage by
            grid cell [s] (0: never), so that neighbours stay close in memory as the pack
            mixes; the public arrays keep the caller's floe order. At the first step and
            then every whole number of steps in this interval, fixed in the step count,
            so results do not depend on how the run is split into calls.
        sort_min_floes: fields with fewer floes are never re-sorted (they fit the cache:
            sorting would only reorder the force sums; the reference case has 454 floes).
        neighbour_skin: skin of the floe-pair neighbour list [m] (0: rebuilt every step);
            the list is rebuilt when some floe has moved half of it relative to the
            common drift. Results do not depend on it (the list holds a superset of the
            overlapping pairs, visited in the same order); only the cost does.
        parallel: run the step's per-floe and per-pair kernels on numba's threads
            (``NUMBA_NUM_THREADS``, :mod:`sim.step.parallel`) for large fields; results are
            bitwise those of the serial step for any thread count. Off by default (the
            env and sweep workers run one simulation per core).
    """

    dt: float = 0.005
    contact_capacity: int = 0
    check_every: int = 20
    max_kinetic_energy_per_floe: float = 5.0e6
    sort_interval: float = 10.0
    sort_min_floes: int = 10_000
    neighbour_skin: float = 0.5
    parallel: bool = False

    def __post_init__(self) -> None:
        positive("solver.dt", self.dt)
        integer("solver.check_every", self.check_every, 1)
        if self.check_every > MAX_CHECK_EVERY:
            raise ValueError(
                f"solver.check_every must be an integer in [1, {MAX_CHECK_EVERY}], "
                f"got {self.check_every!r}"
            )
        integer("solver.contact_capacity", self.contact_capacity, 0)
        positive("solver.max_kinetic_energy_per_floe", self.max_kinetic_energy_per_floe)
        nonneg("solver.sort_interval", self.sort_interval)
        integer("solver.sort_min_floes", self.sort_min_floes, 0)
        nonneg("solver.neighbour_skin", self.neighbour_skin)
        if not isinstance(self.parallel, bool):
            raise ValueError(f"solver.parallel must be a bool, got {self.parallel!r}")


@dataclass(frozen=True)
class Scenario:
    """A complete simulation set-up.

    Attributes:
        ice: floe size, thickness, concentration, density.
        water: density and current.
        hydro: drag and added-mass coefficients.
        contact: contact law.
        domain: periodic domain size.
        solver: time step and buffers.
        duration: default run length [s] (paper: 600 s).
        hull: the hull (``sim.ship.hull.HullParams``) or None for ice only.
        hull_position: (2,) hull reference point x, y [m]; None = the domain's centre.
        hull_heading: yaw of the hull's bow axis from +x [rad]; pi = bow facing -x, into the
            ice that drifts along +x (the paper's moored case).
        variant: "text" (the paper's text case) or "table" (Table 1's domain and count).
        n_floes: explicit floe count (overrides the concentration), or None.
        vessel: the ship's dynamics, mooring and thrusters (``sim.ship.vessel.VesselParams``),
            or None for a hull without dynamics (prescribed motion, the paper's case);
            needs a hull.
    """

    ice: IceParams = field(default_factory=IceParams)
    water: WaterParams = field(default_factory=WaterParams)
    hydro: HydroParams = field(default_factory=HydroParams)
    contact: ContactParams = field(default_factory=ContactParams)
    domain: DomainParams = field(default_factory=DomainParams)
    solver: SolverParams = field(default_factory=SolverParams)
    duration: float = 600.0
    hull: object | None = None
    hull_position: tuple[float, float] | None = None
    hull_heading: float = math.pi
    variant: str = "text"
    n_floes: int | None = None
    vessel: object | None = None

    def __post_init__(self) -> None:
        positive("duration", self.duration)
        for name, kind in (
            ("ice", IceParams),
            ("water", WaterParams),
            ("hydro", HydroParams),
            ("contact", ContactParams),
            ("domain", DomainParams),
            ("solver", SolverParams),
        ):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(
                    f"{name} must be a sim.{kind.__name__}, got {getattr(self, name)!r}"
                )
        if self.hull is not None:
            from .ship.hull import HullParams

            if not isinstance(self.hull, HullParams):
                raise ValueError(
                    f"hull must be a sim.ship.hull.HullParams or None, got {self.hull!r}"
                )
        real_in("hull_heading", self.hull_heading, numpy_scalars=True)
        object.__setattr__(self, "hull_heading", float(self.hull_heading))
        if self.hull_position is not None:
            p = self.hull_position
            ok = isinstance(p, (tuple, list, np.ndarray)) and np.shape(p) == (2,)
            if not ok or not all(is_real(v, numpy_scalars=True) and math.isfinite(v) for v in p):
                raise ValueError(
                    f"hull_position must be None or 2 finite numbers x, y [m], got {p!r}"
                )
            object.__setattr__(self, "hull_position", (float(p[0]), float(p[1])))
        if self.vessel is not None:
            from .ship.vessel import VesselParams

            if not isinstance(self.vessel, VesselParams):
                raise ValueError(
                    f"vessel must be a sim.ship.vessel.VesselParams or None, got {self.vessel!r}"
                )
            if self.hull is None:
                raise ValueError("vessel needs a hull (hull must not be None)")
        if self.variant not in ("text", "table", "custom"):
            raise ValueError(f"variant must be 'text', 'table' or 'custom', got {self.variant!r}")
        if self.n_floes is not None:
            object.__setattr__(self, "n_floes", integer("n_floes", self.n_floes, 0))
        dt_max = time_step_limit(self)
        if self.solver.dt > dt_max:
            raise ValueError(
                f"solver.dt = {self.solver.dt} s is above the stability limit T_c,min / 10 = "
                f"{dt_max:.4g} s (valid range: 0 < dt <= {dt_max:.4g} s)"
            )

    def replace(self, **changes: object) -> Scenario:
        """Return a copy with top-level fields replaced (``dataclasses.replace``)."""
        return replace(self, **changes)

    def class_floe_heights(self) -> np.ndarray:
        """(k,) resting centre height z of a level floe of each class [m] (``class_radii``).

        World frame (water surface z = 0): r minus the draft from Archimedes on the
        tabulated immersed volume (:func:`sim.ice.hydro.level_draft`).
        """
        from .ice.hydro import level_draft

        core, dil = self.ice.class_radii()
        rho_i, rho_w = self.ice.density, self.water.density
        return np.array(
            [
                r - level_draft(float(R), float(r), rho_i, rho_w)
                for R, r in zip(core, dil, strict=True)
            ]
        )

    @property
    def level_floe_height(self) -> float:
        """Height z of a level floe's centre floating at rest [m]: r minus its draft.

        World frame (water surface z = 0); the draft from Archimedes on the tabulated
        immersed volume (:func:`sim.ice.hydro.level_draft`).
        """
        from .ice.hydro import level_draft

        ice = self.ice
        return ice.dilation_radius - level_draft(
            ice.core_radius, ice.dilation_radius, ice.density, self.water.density
        )

    @classmethod
    def paper_reference(
        cls,
        thickness: float = PAPER_CONDITIONS["thickness"],
        speed: float = PAPER_CONDITIONS["speed"],
        concentration: float = PAPER_CONDITIONS["concentration"],
        floe_diameter: float = PAPER_CONDITIONS["floe_diameter"],
        variant: str = "text",
        hull: bool = True,
        dt: float = 0.005,
    ) -> Scenario:
        """The moored-ship reference case of Ji et al. (2013), section 3.

        Text case: domain 200 m x 70 m, C = 0.70, D = 5 m, H = 0.6 m, drift 0.4 m/s along +x,
        Table 1 material values, 600 s. ``variant="table"``: Table 1's 600 m x 250 m domain
        with 1600 floes (which cover only ~21 % of it: the paper contradicts itself).
        K_n, K_t and zeta stay fixed when the study parameters change.

        Args:
            thickness: ice thickness H [m].
            speed: current (ice drift) speed along +x [m/s].
            concentration: areal fraction of the open water.
            floe_diameter: floe outer diameter D [m].
            variant: "text" or "table".
            hull: include the disk-built hull at the domain's centre.
            dt: DEM time step [s].
        """
        if variant not in ("text", "table"):
            raise ValueError(f"variant must be 'text' or 'table', got {variant!r}")
        nonneg("speed", speed)
        hull_params = None
        if hull:
            from .ship.hull import HullParams

            hull_params = HullParams()
        if variant == "table":
            domain = DomainParams(length=600.0, width=250.0)
            n_floes: int | None = 1600
        else:
            domain = DomainParams()
            n_floes = None
        return cls(
            ice=IceParams(
                thickness=thickness, floe_diameter=floe_diameter, concentration=concentration
            ),
            water=WaterParams(current=(float(speed), 0.0)),
            domain=domain,
            solver=SolverParams(dt=dt),
            hull=hull_params,
            variant=variant,
            n_floes=n_floes,
        )


def time_step_limit(scenario: Scenario) -> float:
    """Largest admitted DEM time step [s] of a scenario: T_c,min / 10.

    See :func:`ice_time_step_limit`, of the scenario's ice and contact parameters.

    Args:
        scenario: the scenario.

    Returns:
        dt_max [s].
    """
    return ice_time_step_limit(scenario.ice, scenario.contact)


def ice_time_step_limit(ice: IceParams, contact: ContactParams) -> float:
    """Largest admitted DEM time step [s] for these floes and contacts: T_c,min / 10.

    The contact time of a linear spring is T_c = pi sqrt(m_eff / K_n) (half a period of the
    undamped oscillator), with m_eff the reduced rigid-body mass: m/2 for two equal floes,
    m_i m_j / (m_i + m_j) >= min(m_i, m_j) / 2 for unequal ones (so two floes of the lightest
    class give the minimum), m for a floe against the (infinitely heavy) hull. The floe-floe
    pair gives the minimum (0.30 s for the reference floe, 0.43 s against the hull). The
    heave and roll periods of a floating floe (several seconds) are far longer and do not
    bind.

    Args:
        ice: the floes (one size, or the classes of a distribution).
        contact: the contact law (its normal stiffness K_n [N/m]).

    Returns:
        dt_max [s].
    """
    from .ice.floe import floe_mass

    core, dil = ice.class_radii()
    # the lightest pair binds: two floes of the lightest class (unequal pairs are heavier)
    m = min(floe_mass(float(R), float(r), ice.density) for R, r in zip(core, dil, strict=True))
    t_c = math.pi * math.sqrt(0.5 * m / contact.normal_stiffness)
    return t_c / 10.0
