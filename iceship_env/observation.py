"""Observation vector of :class:`iceship_env.env.PackIceShipEnv`: layout, scaling and radar.

Every entry is a physical value divided by its scale and clipped to the entry's bounds
(``obs = clip(value / scale, low, high)``), as float32. The layout (index, meaning, unit,
scale, and the quantity of the env's step record each entry reads) is :data:`OBS_FIELDS`;
:func:`assemble` builds the vector from it by name, :func:`observation_table` renders it as
Markdown and :func:`text_table` as the plain text of the env's docstring.

Ship frame: x forward (towards the bow), y to port, z up; a world vector ``w`` is ``R(psi)^T w``
in the ship frame, with ``psi`` the heading (yaw of the bow axis from world +x) [rad].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sim.contact.broadphase import min_image_inplace

OBS_CLIP = 10.0  # bound of the signed entries (in scales)
#: Default values of the env's configurable observation scales (its keyword defaults).
DEFAULT_SCALES = {
    "ice_force_scale": 1.0e5,  # [N]
    "ice_moment_scale": 1.0e6,  # [N m]
    "velocity_scale": 0.5,  # [m/s]
    "yaw_rate_scale": 0.05,  # [rad/s]
    "drift_scale": 1.0,  # [m/s]
}


@dataclass(frozen=True)
class ObsField:
    """One observation entry.

    Attributes:
        name: short identifier.
        meaning: what it is.
        unit: SI unit of the physical value.
        scale: the config key or value the physical value is divided by.
        low: lower bound of the scaled entry.
        high: upper bound of the scaled entry.
        quantity: the attribute of the step record (``iceship_env.record.StepRecord``)
            that holds the physical value.
        index: the component of that attribute (None: a scalar).
    """

    name: str
    meaning: str
    unit: str
    scale: str
    low: float = -OBS_CLIP
    high: float = OBS_CLIP
    quantity: str = field(default="", kw_only=True)
    index: int | None = field(default=None, kw_only=True)

    def __post_init__(self) -> None:
        if not self.quantity:
            raise ValueError(f"ObsField {self.name!r}: quantity (the record attribute) is required")

    def value(self, record: Any) -> float:
        """The physical value of this entry in ``record`` (unscaled, unclipped)."""
        q = getattr(record, self.quantity)
        return q if self.index is None else q[self.index]


def _fixed_fields() -> tuple[ObsField, ...]:
    c = OBS_CLIP
    return (
        ObsField("pos_err_x", "mooring-centre error (ship - station), ship-frame x (surge)", "m",
                 "watch_circle", quantity="pos_err", index=0),
        ObsField("pos_err_y", "mooring-centre error (ship - station), ship-frame y (sway)", "m",
                 "watch_circle", quantity="pos_err", index=1),
        ObsField("heading_err", "heading error psi - psi_station, wrapped to [-pi, pi]", "rad",
                 "pi", -1.0, 1.0, quantity="heading_error"),
        ObsField("u", "surge velocity (body)", "m/s", "velocity_scale", quantity="nu", index=0),
        ObsField("v", "sway velocity (body)", "m/s", "velocity_scale", quantity="nu", index=1),
        ObsField("r", "yaw rate", "rad/s", "yaw_rate_scale", quantity="nu", index=2),
        ObsField("ice_fx_mean", "hull ice force, ship x, mean over the control step", "N",
                 "ice_force_scale", quantity="ice_force", index=0),
        ObsField("ice_fy_mean", "hull ice force, ship y, mean over the control step", "N",
                 "ice_force_scale", quantity="ice_force", index=1),
        ObsField("ice_fz_mean", "hull ice force, z, mean over the control step", "N",
                 "ice_force_scale", quantity="ice_force", index=2),
        ObsField("ice_mz_mean", "hull ice yaw moment about the reference point, mean", "N m",
                 "ice_moment_scale", quantity="ice_moment", index=2),
        ObsField("ice_fx_peak", "peak |ice force, ship x| over the control step", "N",
                 "ice_force_scale", 0.0, c, quantity="ice_force_peak", index=0),
        ObsField("ice_fy_peak", "peak |ice force, ship y| over the control step", "N",
                 "ice_force_scale", 0.0, c, quantity="ice_force_peak", index=1),
        ObsField("ice_fz_peak", "peak |ice force, z| over the control step", "N",
                 "ice_force_scale", 0.0, c, quantity="ice_force_peak", index=2),
        ObsField("ice_mz_peak", "peak |ice yaw moment| over the control step", "N m",
                 "ice_moment_scale", 0.0, c, quantity="ice_moment_peak", index=2),
        ObsField("thrust_surge", "realised surge thrust (body), end of step", "N", "max_surge",
                 -1.5, 1.5, quantity="thrust", index=0),
        ObsField("thrust_sway", "realised sway thrust (body), end of step", "N", "max_sway",
                 -1.5, 1.5, quantity="thrust", index=1),
        ObsField("thrust_yaw", "realised yaw thrust moment, end of step", "N m", "max_yaw",
                 -1.5, 1.5, quantity="thrust", index=2),
        ObsField("tension_max", "largest mooring line tension over the control step", "N",
                 "breaking_load", 0.0, c, quantity="tension_max"),
        ObsField("drift_rel_x", "measured ice drift relative to the ship, ship x", "m/s",
                 "drift_scale", quantity="drift_rel", index=0),
        ObsField("drift_rel_y", "measured ice drift relative to the ship, ship y", "m/s",
                 "drift_scale", quantity="drift_rel", index=1),
    )  # fmt: skip


def radar_fields(n_sectors: int) -> tuple[ObsField, ...]:
    """The ``n_sectors`` entries ``radar_k`` of the ice radar (record quantity ``radar``)."""
    width = 360.0 / n_sectors
    out = []
    for k in range(n_sectors):
        lo = (k - 0.5) * width
        out.append(
            ObsField(
                f"radar_{k}",
                f"ice concentration, sector {k} ({lo:g} to {lo + width:g} deg from the bow, "
                "counter-clockwise) within radar_radius",
                "-",
                "1",
                0.0,
                1.0,
                quantity="radar",
                index=k,
            )
        )
    return tuple(out)


OBS_FIELDS: tuple[ObsField, ...] = _fixed_fields() + radar_fields(8)
"""Layout of the default observation (8 radar sectors)."""


def with_radar_sectors(fields: tuple[ObsField, ...], n_sectors: int) -> tuple[ObsField, ...]:
    """A layout with its radar entries (one block, quantity ``radar``) for ``n_sectors``.

    A layout without radar entries is returned as it is.
    """
    at = [i for i, f in enumerate(fields) if f.quantity == "radar"]
    if not at or len(at) == n_sectors:
        return fields
    return fields[: at[0]] + radar_fields(n_sectors) + fields[at[-1] + 1 :]


def obs_fields(n_sectors: int = 8) -> tuple[ObsField, ...]:
    """The default observation layout for ``n_sectors`` radar sectors."""
    return with_radar_sectors(OBS_FIELDS, n_sectors)


def assemble(
    fields: tuple[ObsField, ...],
    record: Any,
    scale: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
) -> np.ndarray:
    """The observation of ``record``: every field's value, by name, divided and clipped.

    Args:
        fields: the layout (n entries).
        record: the step record the fields' quantities are read from.
        scale: (n,) the value of each field's scale key.
        low, high: (n,) float32 bounds of the scaled entries.

    Returns:
        (n,) float32 ``clip(value / scale, low, high)``.
    """
    raw = np.array([f.value(record) for f in fields], dtype=np.float64)
    return np.clip(raw / scale, low, high).astype(np.float32)


def scale_table(
    capacity: np.ndarray, watch_circle: float, breaking_load: float, **scales: float
) -> dict[str, float]:
    """The value of every scale key of :class:`ObsField` (``obs = value / scale``).

    Args:
        capacity: (3,) thruster capacity: max surge [N], sway [N], yaw [N m].
        watch_circle: [m]; breaking_load: [N].
        scales: the configurable scales (:data:`DEFAULT_SCALES` for those not given).
    """
    unknown = set(scales) - set(DEFAULT_SCALES)
    if unknown:
        raise ValueError(f"unknown scale(s) {sorted(unknown)}; known: {sorted(DEFAULT_SCALES)}")
    table = {k: float(scales.get(k, v)) for k, v in DEFAULT_SCALES.items()}
    table.update(
        watch_circle=float(watch_circle),
        pi=math.pi,
        max_surge=float(capacity[0]),
        max_sway=float(capacity[1]),
        max_yaw=float(capacity[2]),
        breaking_load=float(breaking_load),
    )
    table["1"] = 1.0
    return table


def index_of(name: str, fields: tuple[ObsField, ...] = OBS_FIELDS) -> int:
    """The index of the observation entry ``name`` (e.g. ``"pos_err_x"``)."""
    for i, f in enumerate(fields):
        if f.name == name:
            return i
    raise ValueError(f"no observation entry {name!r}; known: {[f.name for f in fields]}")


def _scale_text(f: ObsField, scales: dict[str, float] | None) -> str:
    if scales and f.scale in scales and f.scale != f"{scales[f.scale]:g}":
        return f"{f.scale} ({scales[f.scale]:g})"
    return f.scale


def observation_table(
    n_sectors: int = 8,
    scales: dict[str, float] | None = None,
    fields: tuple[ObsField, ...] | None = None,
) -> str:
    """The observation layout as a Markdown table (index, name, meaning, unit, scale, bounds).

    Args:
        n_sectors: radar sectors (of the default layout).
        scales: optional values of the scale keys, printed next to them.
        fields: the layout (default: :func:`obs_fields` of ``n_sectors``).
    """
    rows = ["| index | name | meaning | unit | scale | bounds |", "|---|---|---|---|---|---|"]
    for i, f in enumerate(obs_fields(n_sectors) if fields is None else fields):
        rows.append(
            f"| {i} | `{f.name}` | {f.meaning} | {f.unit} | {_scale_text(f, scales)} | "
            f"[{f.low:g}, {f.high:g}] |"
        )
    return "\n".join(rows)


def text_table(fields: tuple[ObsField, ...], scales: dict[str, float] | None = None) -> str:
    """The layout as an aligned plain-text table (idx, name, unit, scale, bounds, meaning).

    Args:
        fields: the layout.
        scales: optional values of the scale keys, printed next to them.
    """
    cells = [("idx", "name", "unit", "scale", "bounds", "meaning")]
    for i, f in enumerate(fields):
        bounds = f"[{f.low:g}, {f.high:g}]"
        cells.append((str(i), f.name, f.unit, _scale_text(f, scales), bounds, f.meaning))
    widths = [max(len(row[k]) for row in cells) for k in range(5)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row[:5], widths, strict=True)) + "  " + row[5]
             for row in cells]  # fmt: skip
    return "\n".join(line.rstrip() for line in lines)


def bounds(fields: int | tuple[ObsField, ...]) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 arrays of the scaled observation of a layout (or of n sectors)."""
    fs = obs_fields(fields) if isinstance(fields, int) else fields
    low = np.array([f.low for f in fs], dtype=np.float32)
    high = np.array([f.high for f in fs], dtype=np.float32)
    return low, high


def world_to_ship(vec_xy: np.ndarray, psi: float | np.ndarray) -> np.ndarray:
    """Rotate horizontal world vectors into the ship frame.

    Args:
        vec_xy: (..., 2) world x, y components.
        psi: heading [rad], a scalar or broadcastable to ``vec_xy[..., 0]``.

    Returns:
        (..., 2) ship-frame x (forward), y (port) components.
    """
    c, s = np.cos(psi), np.sin(psi)
    return np.stack(rotate_to_ship(vec_xy[..., 0], vec_xy[..., 1], c, s), axis=-1)


def rotate_to_ship(
    x: np.ndarray, y: np.ndarray, c: np.ndarray | float, s: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray]:
    """Ship-frame x (forward), y (port) of world components x, y, given cos and sin of psi.

    The rotation of :func:`world_to_ship` for callers that hold the columns and the heading's
    cos and sin already (one cos and sin for several vectors).
    """
    return c * x + s * y, -s * x + c * y


def wrap_angle(a: float) -> float:
    """Wrap an angle to [-pi, pi) [rad]."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class IceRadar:
    """Ice concentration in sectors of a disk around the hull, in the ship frame.

    The open area of each sector (its share of the disk minus the hull's waterline area) is
    fixed in the ship frame and computed once on a 0.5 m grid. The concentration of a sector
    is the plan area of the floes whose centres lie in it (each floe's own pi (R + r)^2)
    divided by its open area, clipped to [0, 1].

    Args:
        radius: radar radius [m]; clipped to just under half the smaller domain side so that
            the periodic minimum image counts every floe once.
        n_sectors: number of equal sectors; sector 0 is centred on the bow, the others follow
            counter-clockwise.
        waterline_ship: (k, 2) hull waterline polygon in the ship frame [m] (or None).
        floe_area: plan area of every floe [m^2], or (n,) each floe's (a field of several
            sizes, in the order of the positions given to :meth:`scan`).
        domain: (length, width) of the periodic domain [m].
    """

    def __init__(
        self,
        radius: float,
        n_sectors: int,
        waterline_ship: np.ndarray | None,
        floe_area: float | np.ndarray,
        domain: tuple[float, float],
    ) -> None:
        self.length, self.width = float(domain[0]), float(domain[1])
        self.radius = float(min(radius, 0.5 * min(self.length, self.width) * (1.0 - 1e-9)))
        self.n_sectors = int(n_sectors)
        self.floe_area = (
            float(floe_area) if np.ndim(floe_area) == 0 else np.asarray(floe_area, dtype=float)
        )
        h = 0.5
        g = np.arange(-self.radius + 0.5 * h, self.radius, h)
        gx, gy = np.meshgrid(g, g, indexing="ij")
        pts = np.column_stack([gx.ravel(), gy.ravel()])
        pts = pts[np.hypot(pts[:, 0], pts[:, 1]) <= self.radius]
        if waterline_ship is not None:
            from matplotlib.path import Path

            inside = Path(np.asarray(waterline_ship, dtype=float)).contains_points(pts)
            pts = pts[~inside]
        sec = self.sector_of(pts)
        counts = np.bincount(sec, minlength=self.n_sectors).astype(float)
        self.open_area = np.maximum(counts * h * h, 1e-9)

    def sector_of(self, pts_ship: np.ndarray) -> np.ndarray:
        """(n,) sector index of ship-frame points (n, 2)."""
        return self._sector_of_xy(pts_ship[:, 0], pts_ship[:, 1])

    def _sector_of_xy(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """(n,) sector index of ship-frame points given as x (n,) and y (n,) [m]."""
        ang = np.arctan2(y, x)
        w = 2.0 * math.pi / self.n_sectors
        return (np.floor((ang + 0.5 * w) / w).astype(np.int64)) % self.n_sectors

    def scan(
        self, floe_xy: np.ndarray, floe_vel: np.ndarray, ref_xy: np.ndarray, psi: float
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """The concentrations and the floes' mean velocity (the offsets found once).

        Args:
            floe_xy: (n, 2) floe centres, world [m].
            floe_vel: (n, >= 2) floe velocities, world [m/s].
            ref_xy: (2,) hull reference point, world [m].
            psi: heading [rad].

        Returns:
            (concentrations (n_sectors,) in [0, 1], mean world velocity (2,) [m/s] or None).
        """
        dx, dy, near = self._near(floe_xy, ref_xy)
        return self._concentrations(dx, dy, near, psi), self._mean_velocity(floe_vel, near)

    def _near(
        self, floe_xy: np.ndarray, ref_xy: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Offsets x (n,), y (n,) [m] (periodic minimum image) of floes from ``ref_xy``; near.

        ``near`` (n,) marks the floes within the radius. On columns: no (n, 2) temporaries.
        """
        dx = floe_xy[:, 0] - ref_xy[0]
        dy = floe_xy[:, 1] - ref_xy[1]
        min_image_inplace(dx, self.length)
        min_image_inplace(dy, self.width)
        return dx, dy, dx * dx + dy * dy <= self.radius**2

    def _concentrations(
        self, dx: np.ndarray, dy: np.ndarray, near: np.ndarray, psi: float
    ) -> np.ndarray:
        """(n_sectors,) concentrations from the offsets ``dx``, ``dy`` (n,) [m] of :meth:`_near`."""
        x, y = dx[near], dy[near]
        sec = self._sector_of_xy(*rotate_to_ship(x, y, np.cos(psi), np.sin(psi)))
        if isinstance(self.floe_area, float):  # one size: count times the area
            area = np.bincount(sec, minlength=self.n_sectors) * self.floe_area
        else:
            area = np.bincount(sec, weights=self.floe_area[near], minlength=self.n_sectors)
        return np.clip(area / self.open_area, 0.0, 1.0)

    @staticmethod
    def _mean_velocity(floe_vel: np.ndarray, near: np.ndarray) -> np.ndarray | None:
        """(2,) mean world velocity [m/s] of the ``near`` floes (n,) bool, or None."""
        if not np.any(near):
            return None
        return floe_vel[near, :2].mean(axis=0)
