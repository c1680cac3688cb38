"""How each load mechanism scales with ice thickness H (D = 5 m, K_n fixed): a diagnostic.

The paper explains its roughly exponential growth of the x load with H by the floes' larger
mass and hence impact momentum. This script prints, for H = 0.4, 0.6, 0.8, 1.0 m and the
reference drift of 0.4 m/s, the figures of each mechanism our model contains:

* impact: peak |F_x| on the fixed reference hull when one floe, and a row of ten, drift
  into the bow (30 s); a linear spring predicts F_peak = V sqrt(m_eff K_n), i.e. sqrt(m);
* jam: the water drag on one stopped level floe, 1/2 C_d rho_w A V^2 (A its wetted area):
  what each floe held at the bow adds to the quasi-static load;
* submerged floes: the net buoyancy (rho_w - rho_i) g V of a fully submerged floe, which
  presses a floe pushed under the bow against the hull (the z load);
* floe mass and floe count at C = 0.70 (the count does not depend on H at fixed D).

Run: python benchmarks/thickness_mechanisms.py
"""

from __future__ import annotations

import math

import sim
from sim.ice.floe import floe_mass
from sim.ice.hydro import hydro_point, level_draft
from sim.study.experiments import bow_impact


def main() -> None:
    print(
        f"{'H [m]':>6} {'m [t]':>7} {'sqrt(m/m06)':>11} {'1 floe [kN]':>12} "
        f"{'10 floes [kN]':>14} {'drag stopped [kN]':>18} {'net buoy. sub. [kN]':>20}"
    )
    ref = sim.Scenario.paper_reference().ice
    m06 = floe_mass(ref.core_radius, ref.dilation_radius, ref.density)
    for h in (0.4, 0.6, 0.8, 1.0):
        sc = sim.Scenario.paper_reference(thickness=h)
        ice, w = sc.ice, sc.water
        R, r = ice.core_radius, ice.dilation_radius
        m = floe_mass(R, r, ice.density)
        draft = level_draft(R, r, ice.density, w.density)
        _, _, area = hydro_point(R, r, r - draft, 0.0)
        v_full, _, _ = hydro_point(R, r, -10.0, 0.0)
        drag = 0.5 * sc.hydro.drag_coefficient * w.density * area * 0.4**2
        buoy = (w.density - ice.density) * 9.81 * v_full
        p1, p10 = bow_impact(sc, 1)[0][0], bow_impact(sc, 10)[0][0]
        print(
            f"{h:6.2f} {m / 1e3:7.2f} {math.sqrt(m / m06):11.3f} {p1 / 1e3:12.1f} "
            f"{p10 / 1e3:14.1f} {drag / 1e3:18.2f} {buoy / 1e3:20.2f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
