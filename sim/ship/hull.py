"""The ship hull of Ji et al. (2013): a rigid body built of overlapping dilated disks.

A hull disk, like a floe, is the set of points within distance ``r`` of a flat core disk of
radius ``R`` (centre ``c``, unit normal ``n``). The paper gives 103 disks with ``R = 3 m`` and
``r = 4 m``, a hull of 55 m x 25 m x 10 m and a bow inclined at 52 degrees, and shows the
arrangement only in a figure; the arrangement below is this project's design (docs/hull.md).

Body frame (the hull's reference point): origin at midship (the middle of the overall length),
on the centreline, at the waterline; x' towards the bow, y' to port, z' up. In the paper's
moored case the ice drifts along +x, so the scenario places the hull with heading pi (bow
facing -x, into the drift; ``Scenario.hull_heading``).

Two bow forms share the parallel body. The default, ``bow_form="wedge"``, reads the paper's
52 degrees in plan; ``bow_form="stem"`` reads them in profile (docs/paper.md compares the two).

Stem design (defaults in brackets; ``w = beam/2 - R - r`` [5.5 m], ``z_bot = r - draft`` [-1 m],
``z_top = depth - draft - r`` [+1 m]):

* parallel body: two layers of horizontal disks (normals +z') with core planes ``z_bot`` and
  ``z_top``, each of two rows at ``y' = +-w`` (so the beam is ``2 (w + R + r)``). The keel is
  at ``z_bot - r = -draft`` and the deck at ``z_top + r = depth - draft``; the sides are
  vertical between the core planes, the bilge and deck edge are rounded with radius ``r``.
  The top layer is ``(z_top - z_bot) / tan(angle)`` longer at each end, so that its end disks
  just reach the bow (stern) core plane;
* keel row: a centre row (``y' = 0``) in the bottom layer closes the gap between the two
  bottom rows, so the bottom is flat;
* bow: one row of disks across the beam (``y' in [-w, w]``), all inclined at ``bow_angle``
  (normal ``(sin a, 0, -cos a)``: forward and down), their lowest points on the keel. Their
  outer faces form the bow plane, which rises forward at ``bow_angle`` from the horizontal:
  a floe meeting it is pushed down and under the hull. A disk inclined at 52 degrees is
  12.7 m tall, so the bow rises 2.7 m above the deck (a forecastle). This is unavoidable:
  a surface whose outward normal points ``a`` below the horizontal lies at least
  ``r cos a`` below the core it belongs to, so a 52 degree band up to z' = +2 m needs cores
  up to z' = 4.5 m and disks reaching z' = 8.5 m or more;
* stern: the same as the bow, mirrored, at ``stern_angle`` (a double-ended hull).

Wedge design (``bow_form="wedge"``, the default; the paper's "52 degrees" read in plan): only
horizontal disks in the same two layers; each layer's side rows run from the stern tip
``(-x_t, 0)`` through the shoulders ``(x_s', +-w)`` to the bow tip ``(x_t, 0)``, with
``x_t = length/2 - R - r`` and the flanks at ``bow_angle`` (``stern_angle``) from the
centreline, so the waterline is a wedge with a rounded nose and the stem is vertical: floes
meeting the bow are turned aside instead of pushed under. The keel row closes the bottom
where the rows are more than R off the centreline. The designed hull is the centre hexagon
grown by R, extruded between the core planes and dilated by r.

``depth`` is the moulded depth (keel to deck at midship); ``height_overall`` includes the bow
and stern rising above the deck. The designed (ideal) hull that the disks approximate is the
dilation by ``r`` of four ideal cores: the midbody prism (the bottom layer's rounded
rectangle extruded from ``z_bot`` to ``z_top``), the longer deck plate, and the bow and stern
plates (stadiums); see :func:`sim.study.hull_report.designed_signed_distance`. Every disk core
lies inside its ideal core, so the union of the disks lies inside the designed hull and their
difference is the scalloping between disks, measured by
:func:`sim.study.hull_report.surface_deviation`.

This module builds the hull; :mod:`sim.study.hull_report` measures it against the designed
surface and reports the numbers.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from ..checks import integer, positive
from ..polygon import polygon_area

SEA_WATER_DENSITY = 1025.0  # [kg/m^3]
GROUP_NAMES = ("bottom", "top", "keel", "bow", "stern")
PIECE_NAMES = ("midbody", "deck", "bow", "stern")
BOW_FORMS = ("wedge", "stem")
_CHUNK = 4096


@dataclass(frozen=True)
class HullParams:
    """The disk-built hull (paper defaults; SI units, angles in radians).

    Attributes:
        length: overall length, the x' extent of the union of the disks [m] (paper: 55).
        beam: overall beam, the y' extent [m] (paper: 25); must exceed 2 (R + r).
        depth: moulded depth, keel to deck at midship [m] (paper: 10); must be >= 2 r (wedge:
            also < 4 r, so that the two layers overlap).
        draft: depth of the keel below the waterline [m], in (0, depth) (5: keel at
            z' = -5 m, deck at +5 m).
        bow_angle: the paper's "inclination of the bow" (52 degrees) [rad], in (0, pi/2). With
            ``bow_form="stem"`` the inclination of the bow plane from the horizontal; with
            ``"wedge"`` the waterline's half-angle of entrance, from the centreline.
        stern_angle: the same at the stern [rad], in (0, pi/2) (default: as the bow).
        bow_form: how the bow (and, mirrored, the stern) is built: ``"wedge"`` (default, the
            plan reading of the paper's 52 degree bow, see docs/hull.md) horizontal disks only,
            the side rows converging to the centreline at ``bow_angle`` in plan, so the stem is
            vertical and floes are turned aside; no bow or stern disks across the beam
            (``bow_disks`` and ``stern_disks`` are not used); ``"stem"`` (the profile reading)
            a plane of inclined disks rising forward at ``bow_angle``, which pushes floes down
            and under the hull.
        n_disks: total number of disks (paper: 103); the side rows take what the bow, stern
            and keel rows leave, which must be an even number >= 4 (wedge: what the keel row
            leaves, an even number >= 12, shared by the two layers' loops). Fewer disks give
            deeper scallops between them; :func:`sim.study.hull_report.hull_report`
            measures the gaps.
        disk_core_radius: core radius R of every hull disk [m] (paper: 3).
        disk_dilation_radius: dilation radius r of every hull disk [m] (paper: 4).
        bow_disks: disks across the bow, >= 2 (5); stem form only.
        stern_disks: disks across the stern, >= 2 (5); stem form only.
        keel_disks: disks in the bottom layer's centre row, >= 0 (9); needed when the two
            bottom rows' cores leave a gap (w > R).
    """

    length: float = 55.0
    beam: float = 25.0
    depth: float = 10.0
    draft: float = 5.0
    bow_angle: float = math.radians(52.0)
    stern_angle: float = math.radians(52.0)
    bow_form: str = "wedge"
    n_disks: int = 103
    disk_core_radius: float = 3.0
    disk_dilation_radius: float = 4.0
    bow_disks: int = 5
    stern_disks: int = 5
    keel_disks: int = 9

    def __post_init__(self) -> None:
        for name in ("length", "beam", "depth", "draft", "disk_core_radius"):
            positive(f"hull.{name}", getattr(self, name))
        positive("hull.disk_dilation_radius", self.disk_dilation_radius)
        R, r = self.disk_core_radius, self.disk_dilation_radius
        for name in ("bow_angle", "stern_angle"):
            a = getattr(self, name)
            positive(f"hull.{name}", a)
            if a >= 0.5 * math.pi:
                raise ValueError(f"hull.{name} must be in (0, pi/2) rad, got {a!r}")
        if self.depth < 2.0 * r:
            raise ValueError(
                f"hull.depth must be >= 2 * disk_dilation_radius = {2 * r} m (two layers of "
                f"horizontal disks), got {self.depth}"
            )
        if self.draft >= self.depth:
            raise ValueError(f"hull.draft must be in (0, depth = {self.depth}) m, got {self.draft}")
        if self.beam <= 2.0 * (R + r):
            raise ValueError(
                f"hull.beam must be > 2 (R + r) = {2 * (R + r)} m (two rows of disks), "
                f"got {self.beam}"
            )
        if self.bow_form not in BOW_FORMS:
            raise ValueError(f"hull.bow_form must be one of {BOW_FORMS}, got {self.bow_form!r}")
        rise = self.depth - 2.0 * r
        for name in ("bow_angle", "stern_angle") if self.bow_form == "stem" else ():
            a = getattr(self, name)
            if rise > 2.0 * R * math.sin(a) + 1e-12:
                raise ValueError(
                    f"hull.{name} too shallow: the inclined end disks must span the two layers "
                    f"(2 R sin(angle) >= depth - 2 r = {rise} m), i.e. angle >= "
                    f"{math.degrees(math.asin(min(1.0, rise / (2 * R)))):.3f} deg, "
                    f"got {math.degrees(a):.3f} deg"
                )
        if self.bow_form == "wedge" and rise >= 2.0 * r:
            raise ValueError(
                f"hull.depth must be < 4 * disk_dilation_radius = {4 * r} m with "
                f"bow_form='wedge' (the two layers of horizontal disks must overlap), "
                f"got {self.depth}"
            )
        integer("hull.n_disks", self.n_disks, 8)
        if self.bow_form == "stem":
            integer("hull.bow_disks", self.bow_disks, 2)
            integer("hull.stern_disks", self.stern_disks, 2)
        integer("hull.keel_disks", self.keel_disks, 0)
        # the layout checks the rest (spacings, length budget)
        hull_layout(self)

    @classmethod
    def ship_shaped(cls) -> HullParams:
        """A ship-shaped hull by the same builder: L 100 m, B 20 m, draft 6 m, depth 10 m.

        A finer entrance than the paper's 55 m x 25 m hull: the wedge bow's waterline
        half-angle 22 deg, the stern's 40 deg; 181 disks of the paper's radii (R 3 m, r 4
        m), so that the largest gap of the union below the designed surface in the
        ice-contact band is the paper hull's (0.20 m; the depth of 10 m keeps the two
        layers' waist as shallow), 9 keel disks. Its hull report is in docs/transit.md.
        """
        return cls(
            length=100.0,
            beam=20.0,
            depth=10.0,
            draft=6.0,
            bow_angle=math.radians(22.0),
            stern_angle=math.radians(40.0),
            bow_form="wedge",
            n_disks=181,
            keel_disks=9,
        )

    @property
    def row_offset(self) -> float:
        """Lateral position w of the side rows, beam/2 - R - r [m]."""
        return 0.5 * self.beam - self.disk_core_radius - self.disk_dilation_radius

    @property
    def core_planes(self) -> tuple[float, float]:
        """Heights z' of the two layers' core planes, (r - draft, depth - draft - r) [m]."""
        r = self.disk_dilation_radius
        return r - self.draft, self.depth - self.draft - r


class HullLayout(NamedTuple):
    """Where a design puts its disks (:func:`hull_layout`): body frame, metres, radians."""

    centres: np.ndarray
    normals: np.ndarray
    group: np.ndarray
    R: float
    r: float
    w: float
    z_bot: float
    z_top: float
    form: str  # bow_form
    x_bow: float  # stem: x' of the bow plate's lower core edge; wedge: of the bow shoulder
    x_stern: float  # the same at the stern
    ext_bow: float  # extra length of the top layer at the bow end [m]
    ext_stern: float
    bow_angle: float
    stern_angle: float
    n_side_bottom: int  # disks per side row (wedge: in the bottom layer's loop)
    n_side_top: int  # the same in the top layer
    x_bow_tip: float  # wedge: x' of the bow tip's core centre (stem: = x_bow)
    # (wedge: x_bow, x_stern are the shoulders, where the side rows start to converge)
    x_stern_tip: float


def _spaced(a: float, b: float, n: int) -> np.ndarray:
    if n == 1:
        return np.array([0.5 * (a + b)])
    return np.linspace(a, b, n)


def hull_layout(p: HullParams) -> HullLayout:
    """The disk positions and the planes, rows and ends of a design.

    Raises:
        ValueError: the parameters cannot be met.
    """
    return _layout_wedge(p) if p.bow_form == "wedge" else _layout_stem(p)


def _frame(p: HullParams) -> dict[str, float]:
    """The layout fields every design shares: R, r, w and the core planes z_bot, z_top [m]."""
    z_bot, z_top = p.core_planes
    return {
        "R": p.disk_core_radius,
        "r": p.disk_dilation_radius,
        "w": p.row_offset,
        "z_bot": z_bot,
        "z_top": z_top,
    }


def _check_spacing(checks: list[tuple[str, float]], two_r: float) -> None:
    for name, spacing in checks:
        if spacing > two_r + 1e-9:
            raise ValueError(
                f"{name} too small: neighbouring cores {spacing:.3f} m apart do not overlap "
                f"(spacing must be <= 2 R = {two_r} m)"
            )


def _layout_stem(p: HullParams) -> HullLayout:
    frame = _frame(p)
    R, r, w, z_bot, z_top = (frame[k] for k in ("R", "r", "w", "z_bot", "z_top"))
    ab, ast = p.bow_angle, p.stern_angle
    reach_bow = 2.0 * R * math.cos(ab) + r  # union's x' extent beyond x_bow
    reach_stern = 2.0 * R * math.cos(ast) + r
    x_bow = 0.5 * p.length - reach_bow
    x_stern = -0.5 * p.length + reach_stern
    span = (x_bow - R) - (x_stern + R)  # of the bottom rows' centres
    if span < 0.0:
        raise ValueError(
            f"hull.length must be >= {reach_bow + reach_stern + 2 * R:.3f} m for these bow and "
            f"stern angles (one disk of parallel body), got {p.length}"
        )
    n_side = p.n_disks - p.bow_disks - p.stern_disks - p.keel_disks
    if n_side < 4 or n_side % 2:
        raise ValueError(
            f"hull.n_disks = {p.n_disks} leaves {n_side} disks for the four side rows after "
            f"{p.bow_disks} bow, {p.stern_disks} stern and {p.keel_disks} keel disks: it must be "
            f"an even number >= 4 (change n_disks, bow_disks, stern_disks or keel_disks)"
        )
    n_bot = n_side // 4
    n_top = (n_side - 2 * n_bot) // 2
    ext_b = (z_top - z_bot) / math.tan(ab)
    ext_s = (z_top - z_bot) / math.tan(ast)
    two_r = 2.0 * R
    checks = [
        ("hull.n_disks (bottom side rows)", span / max(n_bot - 1, 1) if n_bot > 1 else span),
        ("hull.n_disks (top side rows)", (span + ext_b + ext_s) / max(n_top - 1, 1)),
        ("hull.bow_disks", 2.0 * w / (p.bow_disks - 1)),
        ("hull.stern_disks", 2.0 * w / (p.stern_disks - 1)),
    ]
    if w > R:  # the bottom rows' cores leave a gap on the centreline: a keel row is needed
        if p.keel_disks == 0:
            raise _keel_gap_error(w, R, span)
        checks.append(("hull.keel_disks", span / (p.keel_disks - 1) if p.keel_disks > 1 else span))
    _check_spacing(checks, two_r)

    cs, ns, gs = [], [], []
    up = np.array([0.0, 0.0, 1.0])
    for y in (-w, w):
        for x in _spaced(x_stern + R, x_bow - R, n_bot):
            cs.append((x, y, z_bot))
            ns.append(up)
            gs.append(0)
    for y in (-w, w):
        for x in _spaced(x_stern + R - ext_s, x_bow - R + ext_b, n_top):
            cs.append((x, y, z_top))
            ns.append(up)
            gs.append(1)
    for x in _spaced(x_stern + R, x_bow - R, p.keel_disks) if p.keel_disks else []:
        cs.append((x, 0.0, z_bot))
        ns.append(up)
        gs.append(2)
    for v in _spaced(-w, w, p.bow_disks):
        cs.append((x_bow + R * math.cos(ab), v, z_bot + R * math.sin(ab)))
        ns.append(np.array([math.sin(ab), 0.0, -math.cos(ab)]))
        gs.append(3)
    for v in _spaced(-w, w, p.stern_disks):
        cs.append((x_stern - R * math.cos(ast), v, z_bot + R * math.sin(ast)))
        ns.append(np.array([-math.sin(ast), 0.0, -math.cos(ast)]))
        gs.append(4)
    return HullLayout(
        centres=np.array(cs, dtype=np.float64),
        normals=np.array(ns, dtype=np.float64),
        group=np.array(gs, dtype=np.int64),
        **frame,
        form="stem",
        x_bow=x_bow,
        x_stern=x_stern,
        ext_bow=ext_b,
        ext_stern=ext_s,
        bow_angle=ab,
        stern_angle=ast,
        n_side_bottom=n_bot,
        n_side_top=n_top,
        x_bow_tip=x_bow,
        x_stern_tip=x_stern,
    )


def _wedge_half_loop(vertices: list[tuple[float, float]], k: int) -> tuple[np.ndarray, float]:
    """Core centres along the polyline bow tip -> shoulders -> stern tip, k intervals.

    The intervals go to the three segments (bow flank, parallel body, stern flank; a parallel
    body of zero length gets none) so that the largest spacing is as small as it can be:
    one at a time to the widest (ties to the bow), except that flanks of equal length get
    equal counts, so that equal bow and stern angles give a fore-aft symmetric layout.

    Returns:
        (k + 1, 2) centres x', y' from the bow tip to the stern tip [m], largest spacing [m].
    """
    lengths = [math.dist(vertices[i], vertices[i + 1]) for i in range(3)]
    live = [j for j in range(3) if lengths[j] > 1e-9]
    if len(live) > k:  # pragma: no cover - n_disks >= 12 leaves k >= 3
        raise ValueError(f"a half loop needs >= {len(live)} intervals, got {k}")
    symmetric = abs(lengths[0] - lengths[2]) <= 1e-9 * max(lengths)
    if symmetric and 1 in live:  # m on each flank, k - 2 m on the parallel body
        m_f = min(
            range(1, (k - 1) // 2 + 1), key=lambda f: max(lengths[0] / f, lengths[1] / (k - 2 * f))
        )
        m = [m_f, k - 2 * m_f, m_f]
    elif symmetric and k % 2 == 0:  # no parallel body
        m = [k // 2, 0, k // 2]
    else:
        m = [1 if j in live else 0 for j in range(3)]
        for _ in range(k - sum(m)):
            i = max(live, key=lambda j: lengths[j] / m[j])
            m[i] += 1
    pts = [vertices[0]]
    for i in live:
        (xa, ya), (xb, yb) = vertices[i], vertices[i + 1]
        for t in np.arange(1, m[i] + 1) / m[i]:
            pts.append((xa + t * (xb - xa), ya + t * (yb - ya)))
    return np.array(pts, dtype=np.float64), max(lengths[j] / m[j] for j in live)


def _keel_gap_error(w: float, R: float, span: float) -> ValueError:
    return ValueError(
        f"hull.keel_disks must be >= 1: the bottom rows at y' = +-{w} m leave a "
        f"{2 * (w - R):.3f} m gap under the keel (needs >= {math.ceil(span / (2 * R)) + 1} "
        f"keel disks)"
    )


def _layout_wedge(p: HullParams) -> HullLayout:
    frame = _frame(p)
    R, r, w, z_bot, z_top = (frame[k] for k in ("R", "r", "w", "z_bot", "z_top"))
    ab, ast = p.bow_angle, p.stern_angle
    x_bt = 0.5 * p.length - R - r  # tip cores: the union reaches R + r beyond them
    x_st = -x_bt
    x_bs = x_bt - w / math.tan(ab)  # shoulders: where the side rows start to converge
    x_ss = x_st + w / math.tan(ast)
    if x_bs < x_ss:
        raise ValueError(
            f"hull.length must be >= {2 * (R + r) + w / math.tan(ab) + w / math.tan(ast):.3f} m "
            f"for these entrance angles (bow_form='wedge'), got {p.length}"
        )
    if w > 2.0 * R:
        raise ValueError(
            f"hull.beam must be <= 2 (3 R + r) = {2 * (3 * R + r)} m with bow_form='wedge': "
            f"the side rows at y' = +-{w} m and a keel row cannot close the bottom"
        )
    n_side = p.n_disks - p.keel_disks
    if n_side < 12 or n_side % 2:
        raise ValueError(
            f"hull.n_disks = {p.n_disks} leaves {n_side} disks for the two layers' loops after "
            f"{p.keel_disks} keel disks: with bow_form='wedge' it must be an even number >= 12 "
            f"(change n_disks or keel_disks)"
        )
    k_bot = n_side // 4  # intervals per half loop; the top loop takes one more if needed
    k_top = n_side // 2 - k_bot
    verts = [(x_bt, 0.0), (x_bs, w), (x_ss, w), (x_st, 0.0)]
    loops, checks = [], []
    for k, name in ((k_bot, "bottom"), (k_top, "top")):
        half, spacing = _wedge_half_loop(verts, k)
        loops.append(np.vstack([half, half[-2:0:-1] * np.array([1.0, -1.0])]))
        checks.append((f"hull.n_disks ({name} loop)", spacing))
    keel = np.zeros(0)
    if w > R:  # the bottom rows' cores leave a gap on the centreline
        x0 = x_ss - (w - R) / math.tan(ast)  # where the converging rows close it themselves
        x1 = x_bs + (w - R) / math.tan(ab)
        if p.keel_disks == 0:
            raise _keel_gap_error(w, R, x1 - x0)
        keel = _spaced(x0, x1, p.keel_disks)
        checks.append(
            ("hull.keel_disks", (x1 - x0) / (p.keel_disks - 1) if p.keel_disks > 1 else x1 - x0)
        )
    elif p.keel_disks:
        keel = _spaced(x_ss, x_bs, p.keel_disks)
    _check_spacing(checks, 2.0 * R)
    cs, gs = [], []
    for z, g, loop in ((z_bot, 0, loops[0]), (z_top, 1, loops[1])):
        for x, y in loop:
            cs.append((x, y, z))
            gs.append(3 if x > x_bs + 1e-9 else (4 if x < x_ss - 1e-9 else g))
    for x in keel:
        cs.append((x, 0.0, z_bot))
        gs.append(2)
    c = np.array(cs, dtype=np.float64)
    return HullLayout(
        centres=c,
        normals=np.tile(np.array([0.0, 0.0, 1.0]), (c.shape[0], 1)),
        group=np.array(gs, dtype=np.int64),
        **frame,
        form="wedge",
        x_bow=x_bs,
        x_stern=x_ss,
        ext_bow=0.0,
        ext_stern=0.0,
        bow_angle=ab,
        stern_angle=ast,
        n_side_bottom=2 * k_bot,
        n_side_top=2 * k_top,
        x_bow_tip=x_bt,
        x_stern_tip=x_st,
    )


class HullGeometry(NamedTuple):
    """A built hull, body frame (midship, centreline, waterline; x' bow, y' port, z' up).

    Attributes:
        centres: (m, 3) disk centres [m].
        normals: (m, 3) unit disk normals (stem form's bow and stern disks: pointing
            outwards; every wedge disk: +z').
        core_radius: (m,) core radii R [m].
        dilation_radius: (m,) dilation radii r [m].
        group: (m,) design group index into ``GROUP_NAMES`` (bottom, top, keel, bow, stern;
            wedge: "bow" and "stern" are the flank and tip disks of both layers, beyond the
            shoulders).
        length: x' extent of the union [m].
        beam: y' extent of the union [m].
        depth: moulded depth: keel to deck at midship (x' = 0) [m].
        height_overall: z' extent of the union (the bow and stern rise above the deck) [m].
        draft: depth of the lowest point of the union below the waterline [m].
        waterline: (k, 2) counter-clockwise polygon of the union's section at z' = 0 [m].
        waterplane_area: area of that section [m^2].
        bow_slope: bow inclination from the horizontal measured on the union's profile at
            y' = 0, least squares over z' in [-2, 1] m [rad].
        stern_slope: the same at the stern [rad].
        bow_entrance: half-angle of entrance of the waterline at the bow, from the
            centreline, measured on its convex hull (:func:`waterline_entrance`) [rad].
        stern_entrance: the same at the stern [rad].
        displacement_volume: volume of the union below z' = 0 [m^3].
        bounding_radius: radius of the sphere about the origin enclosing the union [m].
        params: the parameters it was built from.
    """

    centres: np.ndarray
    normals: np.ndarray
    core_radius: np.ndarray
    dilation_radius: np.ndarray
    group: np.ndarray
    length: float
    beam: float
    depth: float
    height_overall: float
    draft: float
    waterline: np.ndarray
    waterplane_area: float
    bow_slope: float
    stern_slope: float
    bow_entrance: float
    stern_entrance: float
    displacement_volume: float
    bounding_radius: float
    params: HullParams

    @property
    def n_disks(self) -> int:
        """Number of disks."""
        return int(self.centres.shape[0])


# ---------------------------------------------------------------------------- union of disks
def _core_closest(
    points: np.ndarray, c: np.ndarray, n: np.ndarray, R: np.ndarray, paired: bool = False
) -> np.ndarray:
    """Closest core points: (N, 3) for paired rows (point i, disk i), else (N, m, 3)."""
    if paired:
        d = points - c
        h = np.einsum("pk,pk->p", d, n)
        wv = d - h[:, None] * n
        rho = np.linalg.norm(wv, axis=1)
        scale = np.where(rho > R, R / np.maximum(rho, 1e-300), 1.0)
        return c + wv * scale[:, None]
    d = points[:, None, :] - c[None, :, :]
    h = np.einsum("pmk,mk->pm", d, n)
    wv = d - h[..., None] * n[None, :, :]
    rho = np.sqrt(np.einsum("pmk,pmk->pm", wv, wv))
    scale = np.where(rho > R[None, :], R[None, :] / np.maximum(rho, 1e-300), 1.0)
    return c[None, :, :] + wv * scale[..., None]


def hull_signed_distance(
    points: np.ndarray, geometry: HullGeometry, return_normal: bool = False
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Signed distance from points to the union of the hull disks (negative inside).

    ``min_k (|p - core_k(p)| - r_k)`` with the exact closest point of each core disk: the exact
    Euclidean distance outside the union; inside, minus the deepest penetration into a single
    disk (a lower bound of the distance to the surface, with the exact zero set).

    Args:
        points: (..., 3) points in the body frame [m].
        geometry: the hull.
        return_normal: also return the unit outward direction (p - core point of the
            nearest disk), shape (..., 3).

    Returns:
        (...) signed distances [m] (and the normals).
    """
    p = np.asarray(points, dtype=np.float64)
    shape = p.shape[:-1]
    p = np.ascontiguousarray(p.reshape(-1, 3))
    c, n = geometry.centres, geometry.normals
    R, r = geometry.core_radius, geometry.dilation_radius
    out, j = _sdf_kernel(p, c, n, R, r)
    if not return_normal:
        return out.reshape(shape)
    k = _core_closest(p, c[j], n[j], R[j], paired=True)
    v = p - k
    nrm = v / np.maximum(np.linalg.norm(v, axis=1), 1e-300)[:, None]
    return out.reshape(shape), nrm.reshape(*shape, 3)


@njit(cache=True)
def _sdf_kernel(P, c, n, R, r):  # noqa: ANN001, ANN202 - numba kernel
    """min_k (dist(p, core_k) - r_k) and its argmin for each row of P (N, 3)."""
    N = P.shape[0]
    m = c.shape[0]
    out = np.empty(N)
    arg = np.empty(N, np.int64)
    for i in range(N):
        best = np.inf
        jb = 0
        for k in range(m):
            dx = P[i, 0] - c[k, 0]
            dy = P[i, 1] - c[k, 1]
            dz = P[i, 2] - c[k, 2]
            h = dx * n[k, 0] + dy * n[k, 1] + dz * n[k, 2]
            wx = dx - h * n[k, 0]
            wy = dy - h * n[k, 1]
            wz = dz - h * n[k, 2]
            e = math.sqrt(wx * wx + wy * wy + wz * wz) - R[k]
            if e < 0.0:
                e = 0.0
            d = math.sqrt(h * h + e * e) - r[k]
            if d < best:
                best = d
                jb = k
        out[i] = best
        arg[i] = jb
    return out, arg


@njit(cache=True)
def _column_interval(x, y, c, n, R, r):  # noqa: ANN001, ANN202 - numba kernel
    """The interval [lo, hi] of the vertical line (x, y) inside one dilated disk."""
    if abs(n[2]) > 1.0 - 1e-14:  # horizontal disk: closed form
        rho = math.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2)
        if rho <= R:
            half = r
        elif rho < R + r:
            half = math.sqrt(r * r - (rho - R) ** 2)
        else:
            return False, 0.0, 0.0
        return True, c[2] - half, c[2] + half
    # general: f(z) = dist(core) - r is convex along the line; Newton from either end
    # converges monotonically to the crossings (no crossing: the slope changes sign first)
    a = c[2] - (R + r) - 1.0
    b = c[2] + (R + r) + 1.0
    ok_lo, lo = _newton_root(x, y, a, c, n, R, r)
    if not ok_lo:
        return False, 0.0, 0.0
    ok_hi, hi = _newton_root(x, y, b, c, n, R, r)
    if not ok_hi or hi < lo:
        return False, 0.0, 0.0
    return True, lo, hi


@njit(cache=True)
def _newton_root(x, y, z, c, n, R, r):  # noqa: ANN001, ANN202 - numba kernel
    """Crossing of dist(core) = r along the vertical line, from an outside start z."""
    up = z < c[2]  # start below: the crossing is above
    for _ in range(100):
        dx = x - c[0]
        dy = y - c[1]
        dz = z - c[2]
        h = dx * n[0] + dy * n[1] + dz * n[2]
        wx = dx - h * n[0]
        wy = dy - h * n[1]
        wz = dz - h * n[2]
        rho = math.sqrt(wx * wx + wy * wy + wz * wz)
        if rho > R:
            s = R / rho
            kx = c[0] + wx * s
            ky = c[1] + wy * s
            kz = c[2] + wz * s
        else:
            kx = c[0] + wx
            ky = c[1] + wy
            kz = c[2] + wz
        ex = x - kx
        ey = y - ky
        ez = z - kz
        dist = math.sqrt(ex * ex + ey * ey + ez * ez)
        f = dist - r
        if f <= 1e-13:
            return True, z
        g = ez / dist  # df/dz
        if (up and g >= -1e-15) or ((not up) and g <= 1e-15):
            return False, z  # passed the minimum with f > 0: no crossing
        step = f / g
        z -= step
        if abs(step) < 1e-13:
            return True, z
    return False, z


@njit(cache=True)
def _column_scan(xs, ys, centres, normals, Rs, rs, zcut):  # noqa: ANN001, ANN202 - numba
    """Per column (xs[i], ys[i]): union of the disks' intervals.

    Returns (length of the union below zcut, lowest z, highest z, number of disjoint
    intervals, zcut inside the union), each shape (N,).
    """
    m = centres.shape[0]
    N = xs.shape[0]
    below = np.zeros(N)
    zlo = np.full(N, np.nan)
    zhi = np.full(N, np.nan)
    nint = np.zeros(N, np.int64)
    wet = np.zeros(N, np.bool_)
    lo = np.empty(m)
    hi = np.empty(m)
    ext = np.empty(m)
    for d in range(m):
        ext[d] = Rs[d] + rs[d]
    for i in range(N):
        x = xs[i]
        y = ys[i]
        k = 0
        for d in range(m):
            if abs(x - centres[d, 0]) > ext[d] or abs(y - centres[d, 1]) > ext[d]:
                continue
            ok, a, b = _column_interval(x, y, centres[d], normals[d], Rs[d], rs[d])
            if ok:
                # insertion sort by lower end
                j = k
                while j > 0 and lo[j - 1] > a:
                    lo[j] = lo[j - 1]
                    hi[j] = hi[j - 1]
                    j -= 1
                lo[j] = a
                hi[j] = b
                k += 1
        if k == 0:
            continue
        zlo[i] = lo[0]
        cur_lo = lo[0]
        cur_hi = hi[0]
        cnt = 1
        acc = 0.0
        w = False
        for j in range(1, k + 1):
            if j < k and lo[j] <= cur_hi:
                if hi[j] > cur_hi:
                    cur_hi = hi[j]
                continue
            top = min(cur_hi, zcut)
            if top > cur_lo:
                acc += top - cur_lo
            if cur_lo <= zcut <= cur_hi:
                w = True
            if j < k:
                cnt += 1
                cur_lo = lo[j]
                cur_hi = hi[j]
        below[i] = acc
        zhi[i] = cur_hi
        nint[i] = cnt
        wet[i] = w
    return below, zlo, zhi, nint, wet


def union_vertical_extent(
    xy: np.ndarray, geometry: HullGeometry, z_cut: float = 0.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Intersection of vertical lines with the union of the disks (exact per disk).

    Each dilated disk cuts a vertical line in one interval (closed form for horizontal disks,
    golden-section plus bisection to ~1e-15 m otherwise); the intervals are merged.

    Args:
        xy: (N, 2) column positions x', y' [m].
        geometry: the hull.
        z_cut: reference level [m] (the waterline: 0).

    Returns:
        (length of the union below z_cut [m], lowest z' [m] (nan: empty column), highest z',
        number of disjoint intervals, whether z_cut lies inside the union), each (N,).
    """
    q = np.ascontiguousarray(np.asarray(xy, dtype=np.float64).reshape(-1, 2))
    return _column_scan(
        np.ascontiguousarray(q[:, 0]),
        np.ascontiguousarray(q[:, 1]),
        geometry.centres,
        geometry.normals,
        geometry.core_radius,
        geometry.dilation_radius,
        float(z_cut),
    )


def _disk_extents(c: np.ndarray, n: np.ndarray, R: np.ndarray, r: np.ndarray) -> np.ndarray:
    """(m, 3) half-extents of each dilated disk along x, y, z (exact)."""
    return R[:, None] * np.sqrt(np.clip(1.0 - n * n, 0.0, None)) + r[:, None]


def trace_inward(
    sdf: Callable[[np.ndarray], np.ndarray], origins: np.ndarray, dirs: np.ndarray, t0: float
) -> np.ndarray:
    """Outermost crossing along rays origin + t dir, t from t0 down (sphere tracing).

    Args:
        sdf: signed distance (k,) [m] of points (k, 3), exact outside the surface.
        origins: (n, 3) ray origins [m].
        dirs: (n, 3) unit ray directions.
        t0: the start, the largest t [m].

    Returns:
        (n,) t of the crossing [m], nan where there is none with t >= 0.
    """
    t = np.full(origins.shape[0], float(t0))
    active = np.ones(origins.shape[0], dtype=bool)
    for _ in range(400):
        idx = np.nonzero(active)[0]
        if idx.size == 0:
            break
        s = sdf(origins[idx] + t[idx, None] * dirs[idx])
        t[idx] -= s
        done = s < 1e-10
        active[idx[done]] = False
        gone = t[idx] < 0.0
        t[idx[gone]] = np.nan
        active[idx[gone]] = False
    return t


def section_outline(
    sdf: Callable[[np.ndarray], np.ndarray], z: float, radius: float, n_rays: int
) -> np.ndarray:
    """Counter-clockwise outline (k, 2) [m] of the horizontal section at height ``z`` [m].

    Traced by ``n_rays`` rays from the z' axis inwards from ``radius`` + 1 m (``sdf`` as in
    :func:`trace_inward`); rays that find no surface are left out.
    """
    phi = np.linspace(0.0, 2.0 * np.pi, n_rays, endpoint=False)
    dirs = np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], axis=1)
    origins = np.zeros((n_rays, 3))
    origins[:, 2] = z
    t = trace_inward(sdf, origins, dirs, radius + 1.0)
    ok = np.isfinite(t)
    return (origins + t[:, None] * dirs)[ok, :2]


def end_slope(
    geometry: HullGeometry,
    end: str = "bow",
    y: float = 0.0,
    z_range: tuple[float, float] = (-2.0, 1.0),
) -> float:
    """Measured inclination of the bow or stern from the horizontal [rad].

    The union's profile x'(z') (its foremost, or aftmost, point at height z' on the line
    y' = y) is traced at 13 heights in ``z_range``; the slope is fitted by least squares.

    Args:
        geometry: the hull.
        end: "bow" or "stern".
        y: lateral position y' of the profile [m].
        z_range: heights of the fit [m] (default: the waterline band between the bow disks'
            flat faces, -2 to 1 m).

    Returns:
        The angle between the profile and the horizontal [rad] (pi/2: vertical).
    """
    if end not in ("bow", "stern"):
        raise ValueError(f"end must be 'bow' or 'stern', got {end!r}")
    sign = 1.0 if end == "bow" else -1.0
    zs = np.linspace(float(z_range[0]), float(z_range[1]), 13)
    origins = np.zeros((zs.size, 3))
    origins[:, 1] = y
    origins[:, 2] = zs
    dirs = np.zeros((zs.size, 3))
    dirs[:, 0] = sign
    t = trace_inward(
        lambda q: hull_signed_distance(q, geometry), origins, dirs, geometry.bounding_radius + 1
    )
    if not np.all(np.isfinite(t)):
        raise ValueError(f"the hull has no {end} profile at y' = {y} m in z' = {z_range} m")
    slope = np.polyfit(zs, t, 1)[0]  # d(reach)/dz: > 0 where the end overhangs upwards
    return float(math.atan2(1.0, slope))


def waterline_entrance(geometry: HullGeometry, end: str = "bow") -> float:
    """Measured half-angle of entrance of the waterline at one end, from the centreline [rad].

    Measured once, by :func:`build_hull` on the 8192-ray outline of the union's section at
    z' = 0 (see :func:`_outline_entrances`): a wedge's flank gives ``bow_angle``; the stem
    form's bow, flat across the beam in plan, gives pi/2.

    Args:
        geometry: the hull.
        end: "bow" or "stern".

    Returns:
        The angle between the waterline's flank and the centreline [rad], in (0, pi/2].

    Raises:
        ValueError: for an unknown ``end``.
    """
    if end not in ("bow", "stern"):
        raise ValueError(f"end must be 'bow' or 'stern', got {end!r}")
    return geometry.bow_entrance if end == "bow" else geometry.stern_entrance


def convex_hull(poly: np.ndarray) -> np.ndarray:
    """Vertex indices of the convex hull of points (k, 2), counter-clockwise (Andrew)."""
    order = np.lexsort((poly[:, 1], poly[:, 0]))

    def chain(idx: np.ndarray) -> list[int]:
        h: list[int] = []
        for i in idx:
            while len(h) >= 2:
                a, b = poly[h[-2]], poly[h[-1]]
                q = poly[i]
                if (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]) <= 0:
                    h.pop()
                else:
                    break
            h.append(int(i))
        return h

    return np.array(chain(order)[:-1] + chain(order[::-1])[:-1], dtype=np.int64)


def _outline_entrances(outline: np.ndarray) -> tuple[float, float]:
    """Half-angles of entrance [rad] of a waterline polygon (k, 2) [m]: (bow, stern).

    The outline is wrapped in its convex hull; each angle is that of the longest hull edge on
    the end's port quarter (the edges running to port from the bow tip, or from port towards
    the stern tip), leaving out edges within 0.5 deg of the centreline (the parallel body).
    Over the scallops between disks the hull runs from crest to crest, i.e. along the
    flank's common tangent, so the angle does not depend on the number of disks.
    """
    hull = outline[convex_hull(outline)]
    e = np.roll(hull, -1, axis=0) - hull  # counter-clockwise edges
    length = np.hypot(e[:, 0], e[:, 1])
    angle = np.arctan2(np.abs(e[:, 1]), np.abs(e[:, 0]))
    # running to port from the bow tip (or towards the stern tip) means dx' <= 0
    usable = (e[:, 0] <= 0.01 * length) & (angle > math.radians(0.5))
    out = []
    for end, side in (("bow", e[:, 1] > 0.0), ("stern", e[:, 1] < 0.0)):
        pick = usable & side
        if not np.any(pick):  # pragma: no cover - a closed waterline has both quarters
            raise ValueError(f"the {end} waterline has no straight flank")
        out.append(float(angle[np.flatnonzero(pick)[np.argmax(length[pick])]]))
    return out[0], out[1]


def build_hull(
    params: HullParams | None = None,
    grid_spacing: float = 0.05,
    waterline_spacing: float = 0.5,
) -> HullGeometry:
    """Build the disk hull and measure it.

    Args:
        params: the design (default: the paper's hull).
        grid_spacing: column spacing of the displacement quadrature [m] (midpoint rule over
            x', y'; each column's wet length is exact).
        waterline_spacing: vertex spacing of the returned waterline polygon [m] (its vertices
            lie on the union's surface; the waterplane area comes from the 8192-ray outline).

    Returns:
        The geometry in the body frame, with its measured dimensions.

    Raises:
        ValueError: when the parameters cannot be met (see :class:`HullParams`).
    """
    p = HullParams() if params is None else params
    positive("grid_spacing", grid_spacing)
    positive("waterline_spacing", waterline_spacing)
    lay = hull_layout(p)
    m = lay.centres.shape[0]
    if m != p.n_disks:  # pragma: no cover - the layout allocates exactly n_disks
        raise ValueError(f"hull.n_disks = {p.n_disks} could not be met: built {m} disks")
    c, n = lay.centres, lay.normals
    R = np.full(m, lay.R)
    r = np.full(m, lay.r)
    ext = _disk_extents(c, n, R, r)
    lo_b, hi_b = (c - ext).min(axis=0), (c + ext).max(axis=0)
    # bounding sphere: max over each core of |q| is attained on the rim, towards c_perp
    h = np.einsum("mk,mk->m", c, n)
    cperp = np.sqrt(np.maximum(np.einsum("mk,mk->m", c, c) - h * h, 0.0))
    bounding = float(np.max(np.sqrt((cperp + R) ** 2 + h * h) + r))
    geo = HullGeometry(
        centres=c,
        normals=n,
        core_radius=R,
        dilation_radius=r,
        group=lay.group,
        length=float(hi_b[0] - lo_b[0]),
        beam=float(hi_b[1] - lo_b[1]),
        depth=float("nan"),
        height_overall=float(hi_b[2] - lo_b[2]),
        draft=float(-lo_b[2]),
        waterline=np.zeros((0, 2)),
        waterplane_area=float("nan"),
        bow_slope=float("nan"),
        stern_slope=float("nan"),
        bow_entrance=float("nan"),
        stern_entrance=float("nan"),
        displacement_volume=float("nan"),
        bounding_radius=bounding,
        params=p,
    )
    # moulded depth at midship
    ys = np.linspace(lo_b[1], hi_b[1], 501)
    _, zl, zh, _, _ = union_vertical_extent(np.stack([np.zeros_like(ys), ys], axis=1), geo)
    depth = float(np.nanmax(zh) - np.nanmin(zl))
    # displacement: midpoint rule over columns
    hs = float(grid_spacing)
    nx = int(math.ceil((hi_b[0] - lo_b[0]) / hs)) + 2
    ny = int(math.ceil((hi_b[1] - lo_b[1]) / hs)) + 2
    gx = lo_b[0] - hs + (np.arange(nx) + 0.5) * hs
    gy = lo_b[1] - hs + (np.arange(ny) + 0.5) * hs
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    below, _, _, _, _ = union_vertical_extent(np.stack([X.ravel(), Y.ravel()], axis=1), geo)
    volume = float(below.sum() * hs * hs)
    dense = section_outline(lambda q: hull_signed_distance(q, geo), 0.0, bounding, 8192)
    seg = np.linalg.norm(np.diff(np.vstack([dense, dense[:1]]), axis=0), axis=1)
    s_arc = np.concatenate([[0.0], np.cumsum(seg)[:-1]])
    n_wl = max(8, int(round(s_arc[-1] / waterline_spacing)))
    pick = np.unique(np.searchsorted(s_arc, np.linspace(0.0, s_arc[-1], n_wl, endpoint=False)))
    geo = geo._replace(
        depth=depth,
        waterline=np.ascontiguousarray(dense[pick]),
        waterplane_area=abs(polygon_area(dense)),
        displacement_volume=volume,
    )
    bow_entrance, stern_entrance = _outline_entrances(dense)
    geo = geo._replace(bow_entrance=bow_entrance, stern_entrance=stern_entrance)
    return geo._replace(bow_slope=end_slope(geo, "bow"), stern_slope=end_slope(geo, "stern"))


def hull_to_world(
    geometry: HullGeometry, position: tuple[float, float] = (0.0, 0.0), heading: float = math.pi
) -> tuple[np.ndarray, np.ndarray]:
    """Disk centres and normals in the world frame.

    Args:
        geometry: the hull.
        position: (2,) world x, y of the reference point [m] (z = 0: the waterline).
        heading: yaw of the bow axis x' from world +x [rad]; pi faces ice drifting along +x.

    Returns:
        centres (m, 3) [m], normals (m, 3).
    """
    cs, sn = math.cos(heading), math.sin(heading)
    rot = np.array([[cs, -sn, 0.0], [sn, cs, 0.0], [0.0, 0.0, 1.0]])
    centres = geometry.centres @ rot.T
    centres[:, 0] += position[0]
    centres[:, 1] += position[1]
    return centres, geometry.normals @ rot.T
