"""The ice floes: mass properties, field generation, size distribution, hydrodynamics.

The ice: a floe's mass properties (`floe`), field generation (`icefield`), the floe-size
distribution and packing (`floe_distribution`), buoyancy, drag and added mass (`hydro`).
"""
