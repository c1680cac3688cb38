"""Writers of run outputs: load CSV, summary JSON, floe states (VTK, CSV).

The run's pictures (the paper's Figs. 6-7) are drawn by :mod:`sim.study.plots`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..step.driver import LoadHistory, Simulation
from .loads import AXES, peak_statistics
from .outputs import atomic_path, write_atomic


def write_ice_force_csv(path: str | Path, hist: LoadHistory) -> None:
    """Write ``t_s, Fx_N, Fy_N, Fz_N, Mx_Nm, My_Nm, Mz_Nm`` per DEM step."""
    data = np.column_stack([hist.t, hist.force, hist.moment])
    with atomic_path(path) as tmp:
        np.savetxt(
            tmp,
            data,
            delimiter=",",
            header="t_s,Fx_N,Fy_N,Fz_N,Mx_Nm,My_Nm,Mz_Nm",
            comments="",
            fmt=["%.6f"] + ["%.9e"] * 6,
        )


def summary(
    hist: LoadHistory, sim: Simulation, wall_s: float, seed: int | None, window: float = 30.0
) -> dict[str, Any]:
    """The run's summary: load statistics in kN and run facts (keys of ``summary.json``)."""
    st = peak_statistics(hist.t, hist.force, window=window)

    def kn(v: np.ndarray) -> dict[str, float]:
        return {a: float(x) / 1e3 for a, x in zip(AXES, v, strict=True)}

    duration = float(hist.t[-1] - hist.t[0] + sim.dt) if len(hist.t) else 0.0
    return {
        "F_max_kN": kn(st.F_max),
        "F_window_peak_mean_kN": kn(st.F_window_peak_mean),
        "F_mean_kN": kn(st.F_mean),
        "F_std_kN": kn(st.F_std),
        "n_windows": st.n_windows,
        "window_s": window,
        "n_floes": sim.n_floes,
        "duration_s": duration,
        "dt_s": sim.dt,
        "seed": seed,
        "wall_s": float(wall_s),
        "realtime_factor": duration / wall_s if wall_s > 0 else math.inf,
        "max_overlap_m": sim.max_overlap,
        "max_floe_overlap_m": sim.max_floe_overlap,
        "max_hull_overlap_m": sim.max_hull_overlap,
        "mean_contacts": float(np.mean(hist.n_contacts)) if len(hist.t) else 0.0,
    }


def write_summary_json(path: str | Path, data: dict[str, Any]) -> None:
    """Write a summary dict as indented JSON."""
    write_atomic(path, json.dumps(data, indent=2) + "\n")


def write_states(directory: str | Path, sim: Simulation) -> tuple[Path, Path]:
    """Write the floe states at the current time as legacy VTK (ParaView) and CSV.

    The VTK file holds the floe centres as points with point data: normal (unit core
    normal), velocity [m/s], angular_velocity [rad/s], and the scalars core_radius and
    dilation_radius [m]; a ParaView glyph of a cylinder oriented by ``normal`` shows the floes.

    Returns:
        (vtk path, csv path).
    """
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    tag = f"{sim.t:09.3f}".replace(".", "_")
    pos, vel, om, nrm = sim.positions, sim.velocities, sim.angular_velocities, sim.normals
    n = len(pos)
    sc = sim.scenario
    vtk = d / f"floes_{tag}.vtk"
    lines = [
        "# vtk DataFile Version 3.0",
        f"PackIceShip floes t={sim.t:.3f} s",
        "ASCII",
        "DATASET POLYDATA",
        f"POINTS {n} double",
    ]
    lines += [f"{p[0]:.6f} {p[1]:.6f} {p[2]:.6f}" for p in pos]
    lines += [f"VERTICES {n} {2 * n}"] + [f"1 {i}" for i in range(n)]
    lines += [f"POINT_DATA {n}"]
    for name, arr in (("normal", nrm), ("velocity", vel), ("angular_velocity", om)):
        lines += [f"VECTORS {name} double"] + [f"{a[0]:.6e} {a[1]:.6e} {a[2]:.6e}" for a in arr]
    for name, val in (
        ("core_radius", sc.ice.core_radius),
        ("dilation_radius", sc.ice.dilation_radius),
    ):
        lines += [f"SCALARS {name} double 1", "LOOKUP_TABLE default"] + [f"{val:.6f}"] * n
    write_atomic(vtk, "\n".join(lines) + "\n")
    csv = d / f"floes_{tag}.csv"
    q = sim.orientations
    with atomic_path(csv) as tmp:
        np.savetxt(
            tmp,
            np.column_stack([np.arange(n), pos, q, vel, om]),
            delimiter=",",
            header="id,x_m,y_m,z_m,qw,qx,qy,qz,vx_mps,vy_mps,vz_mps,wx_radps,wy_radps,wz_radps",
            comments="",
            fmt=["%d"] + ["%.9e"] * 13,
        )
    return vtk, csv
