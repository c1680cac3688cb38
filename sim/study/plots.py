"""The study's pictures: the run's ice force and snapshots, the parameter study, the hull.

The ice force record and the plan and side snapshots (like the paper's Figs. 7 and 6), the
parameter study's loads (Fig. 8) and the hull's top, side and section views. Each function
draws on a :class:`matplotlib.figure.Figure` of its own and saves it: no pyplot state, no
backend switch (the caller's backend stays as it is). matplotlib is imported inside the
functions, so that ``sim`` itself needs only numpy and numba.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ..ship.hull import (
    GROUP_NAMES,
    SEA_WATER_DENSITY,
    HullGeometry,
    hull_layout,
    hull_signed_distance,
    waterline_entrance,
)
from ..step.driver import LoadHistory, Simulation
from .hull_report import designed_signed_distance
from .loads import AXES, PAPER_REFERENCE_CASE, PAPER_X_LOADS_KN, sample_sd
from .outputs import save_figure


def plot_force_history(path: str | Path, hist: LoadHistory, title: str = "") -> None:
    """Ice force on the hull, x, y, z against time (like the paper's Fig. 7)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 7))
    axs = fig.subplots(3, 1, sharex=True)
    for k, ax in enumerate(axs):
        ax.plot(hist.t, hist.force[:, k] / 1e3, lw=0.5)
        ax.set_ylabel(f"F{AXES[k]} [kN]")
        ax.grid(alpha=0.3)
    axs[-1].set_xlabel("t [s]")
    if title:
        axs[0].set_title(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def plot_snapshot(path: str | Path, sim: Simulation) -> None:
    """Plan and side view of floes and hull at the current time (like the paper's Fig. 6)."""
    from matplotlib.collections import PatchCollection
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    sc = sim.scenario
    L, W = sc.domain.length, sc.domain.width
    pos = sim.positions
    outer = sc.ice.core_radius + sc.ice.dilation_radius
    fig = Figure(figsize=(10, 6.5))
    ax1, ax2 = fig.subplots(2, 1, gridspec_kw={"height_ratios": [W, 30]})
    patches = [Circle((p[0], p[1]), outer) for p in pos]
    coll = PatchCollection(patches, cmap="coolwarm", edgecolor="k", linewidth=0.2)
    coll.set_array(pos[:, 2])
    coll.set_clim(-1.0, 1.0)
    ax1.add_collection(coll)
    if sim.hull_geometry is not None:
        wl = sim.hull_waterline_world()
        ax1.fill(wl[:, 0], wl[:, 1], color="0.4", zorder=3)
        hc, _, hr, hd = sim.hull_disks_world()
        ax2.scatter(hc[:, 0], hc[:, 2], s=4, color="0.3", label="hull disk centres")
    ax1.set_xlim(0, L)
    ax1.set_ylim(0, W)
    ax1.set_aspect("equal")
    ax1.set_title(f"t = {sim.t:.0f} s, {sim.n_floes} floes")
    ax1.set_xlabel("x [m]")
    ax1.set_ylabel("y [m]")
    fig.colorbar(coll, ax=ax1, label="floe centre z [m]", shrink=0.8)
    ax2.scatter(pos[:, 0], pos[:, 2], s=3, c="tab:blue")
    ax2.axhline(0.0, color="tab:cyan", lw=0.8)
    ax2.set_xlim(0, L)
    ax2.set_ylim(-12, 6)
    ax2.set_xlabel("x [m]")
    ax2.set_ylabel("z [m]")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)


def plot_sweep(path: str | Path, param: str, results: list[dict]) -> None:
    """Fig. 8: F_max and F'_max (x) against the parameter, mean ± sd over the seeds [kN]."""
    from matplotlib.figure import Figure

    vals = sorted({r["value"] for r in results})
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    for key, label in (("F_max_x_kN", "F_max"), ("F_window_peak_mean_x_kN", "F'_max")):
        m = [np.mean([r[key] for r in results if r["value"] == v]) for v in vals]
        sd = [sample_sd([r[key] for r in results if r["value"] == v]) for v in vals]
        ax.errorbar(vals, m, yerr=sd, marker="o", capsize=3, label=label)
    ref = PAPER_REFERENCE_CASE.get(param)
    if ref is not None and abs(results[0].get("bow_angle_deg", 52.0) - 52.0) < 1e-6:
        # the paper's point (its hull friction is not given; either reading of its 52 deg bow)
        ax.plot([ref, ref], PAPER_X_LOADS_KN, "k*", ms=10, label="paper, reference case")
    ax.set_xlabel(param)
    ax.set_ylabel("x ice force [kN]")
    ax.set_title(f"bow: {results[0].get('bow_form', '')}")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def plot_hull(geometry: HullGeometry, path: str | os.PathLike) -> None:
    """Top view, side view and midship section of the hull, to a PNG.

    Disk outlines (cores solid, dilated outlines thin), the union's waterline (top view),
    its profiles at y' = 0 and y' = w (side view) and the waterline z' = 0.

    Args:
        geometry: the hull.
        path: output file.
    """
    from matplotlib.figure import Figure

    lay = hull_layout(geometry.params)
    c, n, R, r = geometry.centres, geometry.normals, geometry.core_radius, geometry.dilation_radius
    colours = ["tab:blue", "tab:green", "tab:purple", "tab:red", "tab:orange"]
    half_l = 0.5 * geometry.length + 2.0
    half_b = 0.5 * geometry.beam + 2.0
    fig = Figure(figsize=(12, 9.5))
    gs = fig.add_gridspec(3, 3, height_ratios=[half_b * 2, 15, 15])
    ax_top = fig.add_subplot(gs[0, :])
    ax_side = fig.add_subplot(gs[1, :])
    ax_sec = fig.add_subplot(gs[2, 0])
    ax_txt = fig.add_subplot(gs[2, 1:])
    th = np.linspace(0, 2 * np.pi, 121)
    for k in range(geometry.n_disks):
        col = colours[int(geometry.group[k])]
        # in-plane axes of the core
        nk = n[k]
        a = np.cross(nk, [0.0, 1.0, 0.0] if abs(nk[1]) < 0.9 else [1.0, 0.0, 0.0])
        a /= np.linalg.norm(a)
        b = np.cross(nk, a)
        rim = c[k] + R[k] * (np.outer(np.cos(th), a) + np.outer(np.sin(th), b))
        ax_top.plot(rim[:, 0], rim[:, 1], color=col, lw=0.6)
        if abs(nk[2]) > 0.999:
            ax_top.plot(
                c[k, 0] + (R[k] + r[k]) * np.cos(th),
                c[k, 1] + (R[k] + r[k]) * np.sin(th),
                color=col,
                lw=0.3,
                alpha=0.5,
            )
        # side view: the core seen edge-on (normals in the x'-z' plane)
        e = np.cross(nk, [0.0, 1.0, 0.0])
        e /= np.linalg.norm(e)
        seg = c[k] + np.outer([-R[k], R[k]], e)
        ax_side.plot(seg[:, 0], seg[:, 2], color=col, lw=1.2)
    wl = geometry.waterline
    ax_top.fill(wl[:, 0], wl[:, 1], color="0.75", alpha=0.5, zorder=0, label="waterline z'=0")
    ax_top.plot(*np.vstack([wl, wl[:1]]).T, color="k", lw=1.0)
    ax_top.set_aspect("equal")
    ax_top.set_xlim(-half_l, half_l)
    ax_top.set_ylim(-half_b, half_b)
    ax_top.set_xlabel("x' [m] (bow to the right)")
    ax_top.set_ylabel("y' [m]")
    ax_top.set_title(
        f"{geometry.n_disks} disks, R = {R[0]:g} m, r = {r[0]:g} m: top view "
        "(cores; dilated outlines of the horizontal disks; union's waterline)"
    )
    for k, name in enumerate(GROUP_NAMES):
        ax_top.plot([], [], color=colours[k], label=name)
    ax_top.legend(loc="upper left", fontsize=7, ncol=6)
    # side view: union profile at y' = 0 and y' = w, from the SDF on a grid
    gx = np.linspace(-half_l, half_l, 560)
    gz = np.linspace(-7.0, geometry.height_overall - geometry.draft + 1.0, 150)
    X, Z = np.meshgrid(gx, gz)
    for yv, ls in ((0.0, "-"), (lay.w, "--")):
        P = np.stack([X, np.full_like(X, yv), Z], axis=-1)
        S = hull_signed_distance(P, geometry)
        ax_side.contour(X, Z, S, levels=[0.0], colors="k", linewidths=1.0, linestyles=ls)
    P = np.stack([X, np.zeros_like(X), Z], axis=-1).reshape(-1, 3)
    S = designed_signed_distance(P, geometry.params)[0].reshape(X.shape)
    ax_side.contour(X, Z, S, levels=[0.0], colors="tab:gray", linewidths=0.8, linestyles=":")
    ax_side.axhline(0.0, color="tab:cyan", lw=1.0)
    ax_side.axhspan(-3.0, 2.0, color="tab:cyan", alpha=0.08)
    ax_side.set_aspect("equal")
    ax_side.set_xlim(-half_l, half_l)
    ax_side.set_xlabel("x' [m]")
    ax_side.set_ylabel("z' [m]")
    ax_side.set_title(
        f"side view: cores edge-on; union at y'=0 (solid), y'={lay.w:g} m (dashed); "
        f"design (dotted); bow {math.degrees(geometry.bow_slope):.1f} deg; ice band -3..2 m"
    )
    gy = np.linspace(-half_b, half_b, 260)
    Y, Z2 = np.meshgrid(gy, gz)
    P = np.stack([np.zeros_like(Y), Y, Z2], axis=-1)
    ax_sec.contourf(Y, Z2, hull_signed_distance(P, geometry), levels=[-100, 0], colors=["0.7"])
    ax_sec.axhline(0.0, color="tab:cyan", lw=1.0)
    ax_sec.set_aspect("equal")
    ax_sec.set_xlabel("y' [m]")
    ax_sec.set_ylabel("z' [m]")
    ax_sec.set_title("midship section x' = 0", fontsize=9)
    ax_txt.axis("off")
    ax_txt.text(
        0.0,
        1.0,
        "\n".join(
            [
                f"length {geometry.length:.2f} m, beam {geometry.beam:.2f} m, "
                f"moulded depth {geometry.depth:.2f} m",
                f"height overall {geometry.height_overall:.2f} m, draft {geometry.draft:.2f} m",
                f"waterplane area {geometry.waterplane_area:.1f} m^2",
                f"displacement {geometry.displacement_volume:.0f} m^3 "
                f"= {geometry.displacement_volume * SEA_WATER_DENSITY / 1e3:.0f} t (1025 kg/m^3)",
                f"bow slope {math.degrees(geometry.bow_slope):.2f} deg, "
                f"stern slope {math.degrees(geometry.stern_slope):.2f} deg",
                f"bounding radius {geometry.bounding_radius:.2f} m",
            ]
            + [
                f"bow form {lay.form}: waterline entrance "
                f"{math.degrees(waterline_entrance(geometry, 'bow')):.2f} deg (bow), "
                f"{math.degrees(waterline_entrance(geometry, 'stern')):.2f} deg (stern)"
            ]
        ),
        va="top",
        family="monospace",
        fontsize=9,
    )
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
