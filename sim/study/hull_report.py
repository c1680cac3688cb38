"""The hull's measurement and report: the designed surface it is built to, and how close.

The designed (continuous) hull surface of :mod:`sim.ship.hull`'s parameters and the union of its
disks compared: signed distances and samples of the designed surface, the deviation of the
union from it, and the report of the built hull's dimensions and measured angles
(``hull.json``; written with its picture by :func:`sim.study.paper.main_hull_report`). Body
frame as in :mod:`sim.ship.hull` (midship, centreline, waterline; x' bow, y' port, z' up),
metres.
"""

from __future__ import annotations

import math
from dataclasses import asdict

import numpy as np

from ..checks import positive
from ..ship.hull import (
    GROUP_NAMES,
    PIECE_NAMES,
    SEA_WATER_DENSITY,
    HullGeometry,
    HullLayout,
    HullParams,
    convex_hull,
    hull_layout,
    hull_signed_distance,
    section_outline,
    trace_inward,
    union_vertical_extent,
    waterline_entrance,
)


# ---------------------------------------------------------------------------- designed hull
def _rounded_rect_closest(x, y, xa, xb, w, R):  # noqa: ANN001, ANN202
    rx = np.clip(x, xa, xb)
    ry = np.clip(y, -w, w)
    ex, ey = x - rx, y - ry
    rho = np.hypot(ex, ey)
    s = np.where(rho > R, R / np.maximum(rho, 1e-300), 1.0)
    return rx + ex * s, ry + ey * s


def _segment_closest(x, y, a, b):  # noqa: ANN001, ANN202
    ex, ey = b[0] - a[0], b[1] - a[1]
    t = np.clip(((x - a[0]) * ex + (y - a[1]) * ey) / max(ex * ex + ey * ey, 1e-300), 0.0, 1.0)
    return a[0] + t * ex, a[1] + t * ey


def _wedge_closest(points: np.ndarray, lay: HullLayout) -> np.ndarray:
    """Closest points (N, 4, 3) of the wedge design's ideal core, in the slot of its piece.

    The ideal core is the centre hexagon (tips and shoulders of the side rows) grown by R in
    plan and extruded from ``z_bot`` to ``z_top``; the slot is the bow (x' beyond the bow
    shoulder), the stern, or the midbody; other slots are far away.
    """
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    w = lay.w
    hexagon = [
        (lay.x_bow_tip, 0.0),
        (lay.x_bow, w),
        (lay.x_stern, w),
        (lay.x_stern_tip, 0.0),
        (lay.x_stern, -w),
        (lay.x_bow, -w),
    ]
    best = np.full(x.shape, np.inf)
    cx, cy = np.empty_like(x), np.empty_like(y)
    inside = np.ones(x.shape, dtype=bool)
    for i in range(6):
        a, b = hexagon[i], hexagon[(i + 1) % 6]
        sx, sy = _segment_closest(x, y, a, b)
        d2 = (x - sx) ** 2 + (y - sy) ** 2
        take = d2 < best
        best = np.where(take, d2, best)
        cx, cy = np.where(take, sx, cx), np.where(take, sy, cy)
        inside &= (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]) >= 0.0  # CCW
    cx, cy = np.where(inside, x, cx), np.where(inside, y, cy)
    ex, ey = x - cx, y - cy
    rho = np.hypot(ex, ey)
    s = np.where(rho > lay.R, lay.R / np.maximum(rho, 1e-300), 1.0)
    px, py = cx + ex * s, cy + ey * s
    piece = np.where(cx > lay.x_bow + 1e-9, 2, np.where(cx < lay.x_stern - 1e-9, 3, 0))
    out = np.full((points.shape[0], 4, 3), 1e30)
    rows = np.arange(points.shape[0])
    out[rows, piece, 0] = px
    out[rows, piece, 1] = py
    out[rows, piece, 2] = np.clip(z, lay.z_bot, lay.z_top)
    return out


def _designed_closest(points: np.ndarray, lay: HullLayout) -> np.ndarray:
    """Closest points (N, 4, 3) of the four ideal cores (midbody, deck, bow, stern)."""
    if lay.form == "wedge":
        return _wedge_closest(points, lay)
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    R, w = lay.R, lay.w
    xa, xb = lay.x_stern + R, lay.x_bow - R
    out = np.empty((points.shape[0], 4, 3))
    out[:, 0, 0], out[:, 0, 1] = _rounded_rect_closest(x, y, xa, xb, w, R)
    out[:, 0, 2] = np.clip(z, lay.z_bot, lay.z_top)
    out[:, 1, 0], out[:, 1, 1] = _rounded_rect_closest(
        x, y, xa - lay.ext_stern, xb + lay.ext_bow, w, R
    )
    out[:, 1, 2] = lay.z_top
    for k, (a, sgn, x0) in enumerate(
        ((lay.bow_angle, 1.0, lay.x_bow), (lay.stern_angle, -1.0, lay.x_stern))
    ):
        c0 = np.array([x0 + sgn * R * math.cos(a), 0.0, lay.z_bot + R * math.sin(a)])
        t = np.array([sgn * math.cos(a), 0.0, math.sin(a)])  # up the plate
        d = points - c0
        u = d @ t
        v = d[:, 1]
        vc = np.clip(v, -w, w)
        ev = v - vc
        rho = np.hypot(u, ev)
        s = np.where(rho > R, R / np.maximum(rho, 1e-300), 1.0)
        out[:, 2 + k] = c0 + (u * s)[:, None] * t
        out[:, 2 + k, 1] = vc + ev * s
    return out


def designed_signed_distance(
    points: np.ndarray, params: HullParams | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Signed distance to the designed (ideal) hull, with its outward normal.

    The designed hull is the dilation by r of the union of four ideal cores: the midbody prism
    (the bottom rows' rounded rectangle ``[x_stern + R, x_bow - R] x [-w, w]`` grown by R,
    extruded from ``z_bot`` to ``z_top``), the deck plate (the top rows' longer rounded
    rectangle at ``z_top``), and the bow and stern plates (the stadium swept by the end disks'
    cores). Exact outside (the distance to a union of convex sets). With
    ``bow_form="wedge"`` it is one convex prism: the hexagon of the side rows' tips and
    shoulders grown by R, extruded from ``z_bot`` to ``z_top``, dilated by r (its piece is the
    bow, stern or midbody by where its closest core point lies; no deck piece).

    Args:
        points: (N, 3) body-frame points [m].
        params: the design.

    Returns:
        signed distance (N,) [m], outward unit normal (N, 3) of the nearest piece, index (N,)
        of that piece in ``PIECE_NAMES``.
    """
    lay = hull_layout(HullParams() if params is None else params)
    return _designed_sdf(points, lay)


def _designed_sdf(points: np.ndarray, lay: HullLayout) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    k = _designed_closest(p, lay)
    dv = p[:, None, :] - k
    dist = np.linalg.norm(dv, axis=2)
    j = np.argmin(dist, axis=1)
    rows = np.arange(p.shape[0])
    dj = dist[rows, j]
    normal = dv[rows, j] / np.maximum(dj, 1e-300)[:, None]
    return dj - lay.r, normal, j


def designed_surface_samples(
    params: HullParams | None = None,
    z_range: tuple[float, float] = (-3.0, 2.0),
    spacing: float = 0.25,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points of the designed hull surface in a band of heights, with outward normals.

    Horizontal sections every ``spacing`` in z' (both ends included); each section's outline
    is traced with 8192 rays from the z' axis and resampled every ``spacing`` along its arc
    length, then projected onto the surface.

    Args:
        params: the design.
        z_range: (z_min, z_max) of the band [m] (the ice band: -3 to 2 m).
        spacing: sample spacing along the outline and between sections [m].

    Returns:
        points (k, 3) [m], outward unit normals (k, 3), piece index (k,) into ``PIECE_NAMES``
        (midbody, deck, bow, stern).
    """
    p = HullParams() if params is None else params
    positive("spacing", spacing)
    z0, z1 = float(z_range[0]), float(z_range[1])
    if not z1 >= z0:
        raise ValueError(f"z_range must be (z_min, z_max) with z_max >= z_min, got {z_range!r}")
    nz = max(1, int(round((z1 - z0) / spacing))) + 1
    radius = 0.5 * math.hypot(p.length, p.beam) + p.depth
    pts = []
    lay = hull_layout(p)

    def sdf(q: np.ndarray) -> np.ndarray:
        return _designed_sdf(q, lay)[0]

    for z in np.linspace(z0, z1, nz):
        poly = section_outline(sdf, float(z), radius, 8192)
        if poly.shape[0] < 3:
            continue
        closed = np.vstack([poly, poly[:1]])
        seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
        s = np.concatenate([[0.0], np.cumsum(seg)])
        n_s = max(3, int(round(s[-1] / spacing)))
        si = np.linspace(0.0, s[-1], n_s, endpoint=False)
        q = np.empty((n_s, 3))
        q[:, 0] = np.interp(si, s, closed[:, 0])
        q[:, 1] = np.interp(si, s, closed[:, 1])
        q[:, 2] = z
        pts.append(q)
    q = np.concatenate(pts, axis=0)
    for _ in range(3):  # project onto the surface
        d, nrm, _ = _designed_sdf(q, lay)
        q = q - d[:, None] * nrm
    d, nrm, piece = _designed_sdf(q, lay)
    return q, nrm, piece


def surface_deviation(
    points: np.ndarray, normals: np.ndarray, geometry: HullGeometry, reach: float = 2.0
) -> np.ndarray:
    """Distance along the normal from designed-surface points to the union's surface.

    Marches from ``point + reach * normal`` inwards along ``-normal`` to the union's outermost
    surface (sphere tracing on the exact outside distance).

    Args:
        points: (k, 3) designed-surface points [m].
        normals: (k, 3) their outward unit normals.
        geometry: the hull.
        reach: search distance on either side [m].

    Returns:
        (k,) signed deviation [m]: negative where the union lies inside the design (a dent or
        gap between disks), positive where it bulges out; +reach if it bulges by more than
        ``reach``, -inf when no surface is found within ``reach`` inside.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    nrm = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    inside = hull_signed_distance(pts + reach * nrm, geometry) <= 0.0
    origin = pts - reach * nrm  # the march starts at origin + 2 reach * normal
    t = trace_inward(lambda q: hull_signed_distance(q, geometry), origin, nrm, 2.0 * reach)
    dev = t - reach
    dev[~np.isfinite(dev)] = -np.inf
    dev[inside] = reach
    return dev


# ---------------------------------------------------------------------------- report
def _concavity(poly: np.ndarray) -> float:
    """Deepest pocket of a simple polygon: max distance of a vertex to its convex hull [m]."""
    n = poly.shape[0]
    hull_idx = np.sort(convex_hull(poly))
    worst = 0.0
    for i0, i1 in zip(hull_idx, np.roll(hull_idx, -1), strict=True):
        j = np.arange(i0, i1 if i1 > i0 else i1 + n) % n
        a, b = poly[i0], poly[i1]
        e = b - a
        le = math.hypot(e[0], e[1])
        if j.size < 2 or le == 0.0:
            continue
        d = np.abs(e[0] * (poly[j, 1] - a[1]) - e[1] * (poly[j, 0] - a[0])) / le
        worst = max(worst, float(d.max()))
    return worst


def hull_report(
    geometry: HullGeometry,
    water_density: float = SEA_WATER_DENSITY,
    band: tuple[float, float] = (-3.0, 2.0),
    spacing: float = 0.25,
) -> dict:
    """Numbers of a built hull (JSON-ready).

    Args:
        geometry: the hull.
        water_density: rho_w for the displacement mass [kg/m^3].
        band: z' band of the ice-contact surface checked for gaps [m].
        spacing: sample spacing of that check [m].

    Returns:
        A dict: disk counts (``side_row_disks``: per side row; wedge: per layer loop),
        realised dimensions, displacement, waterplane, bow and stern slopes in profile and
        the heights of their flat faces (stem form; None for the wedge), ``bow_form`` and
        the measured waterline entrance angles (:func:`waterline_entrance`), bounding
        radius, the deviation of the union from the designed surface in the band (overall
        and per designed piece) and on the flat bottom (the whole footprint), the bilge's
        setback from a vertical side at the band's bottom and the depth of the (harmless)
        groove along the deck's centreline.
    """
    p = geometry.params
    lay = hull_layout(p)
    pts, nrm, piece = designed_surface_samples(p, band, spacing)
    dev = surface_deviation(pts, nrm, geometry)
    per_piece = {
        PIECE_NAMES[k]: float(dev[piece == k].min()) for k in range(4) if np.any(piece == k)
    }
    # flat bottom of the midbody core footprint
    if lay.form == "wedge":  # the footprint runs to the tips
        xb = np.arange(lay.x_stern_tip - lay.R, lay.x_bow_tip + lay.R, spacing)
    else:
        xb = np.arange(lay.x_stern + lay.R, lay.x_bow - lay.R, spacing)
    yb = np.arange(-lay.w - lay.R, lay.w + lay.R + 1e-9, spacing)
    X, Y = np.meshgrid(xb, yb, indexing="ij")
    xy = np.stack([X.ravel(), Y.ravel()], axis=1)
    foot = designed_signed_distance(
        np.column_stack([xy, np.full(len(xy), lay.z_bot - 0.5 * lay.r)]), p
    )[0]
    xy = xy[foot < -0.5 * lay.r + 1e-9]  # below the core footprint: the bottom is flat
    _, zl, _, nint, _ = union_vertical_extent(xy, geometry, 0.0)
    keel = lay.z_bot - lay.r
    _, _, zc, _, _ = union_vertical_extent(np.zeros((1, 2)), geometry)
    faces: dict = {"bow": None, "stern": None}
    for end, a in (("bow", lay.bow_angle), ("stern", lay.stern_angle)):
        if lay.form == "stem":
            z_lo = lay.z_bot - lay.r * math.cos(a)
            faces[end] = [z_lo, z_lo + 2.0 * lay.R * math.sin(a)]
    dz_bilge = max(lay.z_bot - band[0], 0.0)
    setback = lay.r - math.sqrt(max(lay.r**2 - dz_bilge**2, 0.0)) if dz_bilge < lay.r else lay.r
    groups = {name: int(np.sum(geometry.group == k)) for k, name in enumerate(GROUP_NAMES)}
    return {
        "params": {
            k: (math.degrees(v) if k.endswith("angle") else v) for k, v in asdict(p).items()
        },
        "angles_in": "degrees",
        "n_disks": geometry.n_disks,
        "disks_per_group": groups,
        "side_row_disks": {"bottom": lay.n_side_bottom, "top": lay.n_side_top},
        "core_planes_z": [lay.z_bot, lay.z_top],
        "side_row_y": lay.w,
        "length": geometry.length,
        "beam": geometry.beam,
        "depth_moulded": geometry.depth,
        "height_overall": geometry.height_overall,
        "rise_above_deck": float(geometry.height_overall - geometry.depth),
        "draft": geometry.draft,
        "keel_z": keel,
        "deck_z": lay.z_top + lay.r,
        "waterplane_area": geometry.waterplane_area,
        "waterline_length": float(np.ptp(geometry.waterline[:, 0])),
        "waterline_beam": float(np.ptp(geometry.waterline[:, 1])),
        "waterline_concavity": _concavity(geometry.waterline),
        "displacement_volume": geometry.displacement_volume,
        "water_density": water_density,
        "displacement_t": geometry.displacement_volume * water_density / 1000.0,
        "bow_slope_deg": math.degrees(geometry.bow_slope),
        "stern_slope_deg": math.degrees(geometry.stern_slope),
        "bounding_radius": geometry.bounding_radius,
        "bow_face_z": faces["bow"],
        "stern_face_z": faces["stern"],
        "bow_form": lay.form,
        "waterline_entrance_deg": {
            end: math.degrees(waterline_entrance(geometry, end)) for end in ("bow", "stern")
        },
        "bilge_setback_at_band_bottom": setback,
        "deck_groove_on_centreline": float(lay.z_top + lay.r - zc[0]),
        "band_z": list(band),
        "band_samples": int(dev.size),
        "band_max_gap": float(-dev.min()),
        "band_max_bulge": float(max(dev.max(), 0.0)),
        "band_max_gap_per_piece": {k: -v for k, v in per_piece.items()},
        "bottom_samples": int(len(xy)),
        "bottom_max_gap": float(np.nanmax(zl) - keel),
        "bottom_columns_split": int(np.sum(nint != 1)),
    }
