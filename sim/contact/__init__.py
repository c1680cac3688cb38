"""Contact between floes and with the hull: geometry, broad phase, forces.

Contact: closest points of the disk cores (`geometry`), the broad phase (`broadphase`),
the spring-dashpot / Coulomb contact forces and their per-pair history (`forces`).
"""
