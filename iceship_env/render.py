"""Top-down rendering of :class:`iceship_env.env.PackIceShipEnv` with matplotlib (Agg).

matplotlib is imported lazily, on the first frame; a missing install raises an ImportError
that names the package.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def _import_matplotlib() -> Any:
    try:
        import matplotlib
    except ImportError as e:  # pragma: no cover - matplotlib is a dependency
        raise ImportError("rendering PackIceShip needs matplotlib: pip install matplotlib") from e
    return matplotlib


class Renderer:
    """Draws frames of an environment.

    Args:
        size: (width, height) of the frame [px].
        human: show the frames in a matplotlib window (pyplot) instead of off-screen.
    """

    def __init__(self, size: tuple[int, int], human: bool = False) -> None:
        _import_matplotlib()
        from matplotlib.figure import Figure

        self.size = (int(size[0]), int(size[1]))
        self.human = human
        dpi = 100
        if human:
            import matplotlib.pyplot as plt

            plt.ion()
            self.fig = plt.figure(figsize=(self.size[0] / dpi, self.size[1] / dpi), dpi=dpi)
        else:
            from matplotlib.backends.backend_agg import FigureCanvasAgg

            self.fig = Figure(figsize=(self.size[0] / dpi, self.size[1] / dpi), dpi=dpi)
            FigureCanvasAgg(self.fig)

    def draw(self, env: Any) -> np.ndarray:
        """Render the env's current state.

        Args:
            env: the (unwrapped) environment after ``reset``: its public ``sim``,
                ``last_step`` (the record of the last reset or step), ``watch_circle`` and
                ``scales``.

        Returns:
            (H, W, 3) uint8 frame.
        """
        from matplotlib.collections import EllipseCollection, LineCollection
        from matplotlib.patches import Circle, Polygon

        s = env.sim
        dom = s.scenario.domain
        L, W = float(dom.length), float(dom.width)
        pos = s.positions
        xy = pos[:, :2]
        x0, y0 = 0.0, 0.0
        if dom.window == "follow":  # the window about the ship: the floes' images about it
            c = s.hull_pose[0][:2]
            off = xy - c
            off -= np.round(off / (L, W)) * (L, W)
            xy = c + off
            x0, y0 = c[0] - 0.5 * L, c[1] - 0.5 * W
        fig = self.fig
        fig.clear()
        ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
        ax.set_xlim(x0, x0 + L)
        ax.set_ylim(y0, y0 + W)
        ax.set_aspect("equal", adjustable="box")
        ax.set_facecolor((0.12, 0.25, 0.45))
        ax.set_xticks([])
        ax.set_yticks([])
        d = s.floe_diameters
        if pos.shape[0]:
            z = pos[:, 2]
            zr = max(float(np.ptp(z)), 1e-6)
            shade = 0.65 + 0.35 * (z - z.min()) / zr
            colors = np.column_stack([shade, shade, np.minimum(1.0, shade + 0.05)])
            ec = EllipseCollection(
                d, d, np.zeros(pos.shape[0]),
                units="xy", offsets=xy, offset_transform=ax.transData,
                facecolors=colors, edgecolors="none",
            )  # fmt: skip
            ax.add_collection(ec)
        wl = s.hull_waterline_world()
        ax.add_patch(Polygon(wl, closed=True, facecolor=(0.8, 0.2, 0.15), edgecolor="k", lw=1))
        rec = env.last_step
        if rec.anchors.shape[0] and rec.fairleads.shape[0] == rec.anchors.shape[0]:
            segs = np.stack([rec.fairleads, rec.anchors], axis=1)
            ax.add_collection(LineCollection(segs, colors="yellow", linewidths=1.0))
        # the watch circle around the mooring centre's station (the turret's, for "turret")
        vp = s.scenario.vessel
        if vp is None or vp.mooring.kind != "none":  # a ship under way has no station
            st = rec.mooring_centre - rec.offset_vector
            ax.add_patch(
                Circle((st[0], st[1]), env.watch_circle, fill=False, ec="w", ls="--", lw=0.8)
            )
        f = rec.ice_force_world
        fmag = math.hypot(f[0], f[1])
        if fmag > 0:
            scale = 30.0 / max(fmag, env.scales["ice_force_scale"])
            ax.arrow(
                rec.eta[0], rec.eta[1], f[0] * scale, f[1] * scale, width=0.8,
                color="orange", length_includes_head=True,
            )  # fmt: skip
        ax.text(
            x0 + 2.0, y0 + W - 2.0, f"t = {s.t:6.1f} s   |F| = {fmag / 1e3:6.1f} kN",
            color="w", va="top", fontsize=9,
        )  # fmt: skip
        fig.canvas.draw()
        buf = np.asarray(fig.canvas.buffer_rgba())
        frame = np.ascontiguousarray(buf[:, :, :3], dtype=np.uint8)
        if self.human:
            import matplotlib.pyplot as plt

            plt.pause(1e-3)
        return frame

    def close(self) -> None:
        """Close the figure."""
        if self.human:
            import matplotlib.pyplot as plt

            plt.close(self.fig)
        self.fig = None
