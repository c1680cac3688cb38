"""Contact law, integrator and broad phase against analytic results and brute force."""

import numpy as np
import pytest

from sim.contact.broadphase import (
    brute_force_pairs,
    build_cells,
    displacement_bound,
    floe_pairs,
    grid_shape,
    min_image,
)
from sim.contact.forces import contact_force
from sim.ice.floe import floe_inertia, floe_mass, floe_volume
from sim.rotation import normal_of, quat_rotate, quat_rotate_xyz
from sim.step.integrate import angular_momentum, free_rotation, integrate_span, kinetic_energy


def test_floe_volume_and_inertia_against_quadrature():
    # independent: numerical integration over the (rho, z) profile of the solid of revolution
    from scipy import integrate

    R, r, rho = 2.2, 0.3, 970.0

    def half_height(p):
        if p <= R:
            return r
        return np.sqrt(max(r * r - (p - R) ** 2, 0.0))

    pts = [R]
    vol = integrate.quad(lambda p: 2 * np.pi * p * 2 * half_height(p), 0, R + r, points=pts)[0]
    izz = integrate.quad(
        lambda p: rho * p * p * 2 * np.pi * p * 2 * half_height(p), 0, R + r, points=pts
    )[0]
    iz2 = integrate.quad(
        lambda p: rho * 2 * np.pi * p * (2.0 / 3.0) * half_height(p) ** 3, 0, R + r, points=pts
    )[0]
    i1, i3 = floe_inertia(R, r, rho)
    assert floe_volume(R, r) == pytest.approx(vol, rel=1e-9)
    assert i3 == pytest.approx(izz, rel=1e-9)
    assert i1 == pytest.approx(0.5 * izz + iz2, rel=1e-9)
    assert floe_mass(R, r, rho) == pytest.approx(rho * vol, rel=1e-9)
    # sphere limit R -> 0
    i1s, i3s = floe_inertia(0.0, 1.0, 1.0)
    assert i1s == pytest.approx(2 / 5 * (4 / 3 * np.pi), rel=1e-12)
    assert i3s == pytest.approx(i1s, rel=1e-12)


def test_contact_force_normal_and_no_tension():
    n = np.array([1.0, 0.0, 0.0])
    f, ft = contact_force(0.01, n, np.zeros(3), np.zeros(3), 1e5, 6e4, 0.3, 0.0, 1e-3)
    assert np.allclose(f, [1e3, 0, 0])
    assert np.allclose(ft, 0)
    # separating fast: damping would pull, but there is no tension
    f, _ = contact_force(0.01, n, np.array([10.0, 0, 0]), np.zeros(3), 1e5, 6e4, 0.3, 1e3, 1e-3)
    assert np.allclose(f, 0)


def test_tangential_spring_saturates_at_coulomb():
    n = np.array([0.0, 0.0, 1.0])
    kn, kt, mu, dt = 1e5, 6e4, 0.35, 1e-3
    v = np.array([0.2, 0.0, 0.0])  # body 1 slides along +x
    ft = np.zeros(3)
    hist = []
    for _ in range(400):
        f, ft = contact_force(0.01, n, v, ft, kn, kt, mu, 0.0, dt)
        hist.append(f.copy())
    hist = np.array(hist)
    fn = kn * 0.01
    # elastic phase: linear growth -kt v t
    assert hist[9, 0] == pytest.approx(-kt * 0.2 * dt * 10, rel=1e-12)
    # saturates at mu F_n opposing the slip, normal force unaffected
    assert hist[-1, 0] == pytest.approx(-mu * fn, rel=1e-12)
    assert np.allclose(hist[:, 2], fn)
    assert np.all(np.abs(hist[:, 0]) <= mu * fn * (1 + 1e-12))


def test_tangential_history_rotates_into_new_tangent_plane():
    ft_old = np.array([3.0, 0.0, 0.0])
    a = 0.1
    n = np.array([np.sin(a), 0.0, np.cos(a)])
    _, ft = contact_force(1.0, n, np.zeros(3), ft_old, 1e5, 0.0, 10.0, 0.0, 1e-3)
    assert abs(ft @ n) < 1e-12
    assert np.linalg.norm(ft) == pytest.approx(3.0, rel=1e-12)


def _random_quat(rng):
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def test_free_rotation_conserves_L_energy_and_norm(rng):
    R, r, rho = 2.2, 0.3, 970.0
    i1, i3 = floe_inertia(R, r, rho)
    q = _random_quat(rng)
    w = rng.normal(size=3)
    L0 = angular_momentum(w, np.array(normal_of(*q)), i1, i3)
    e0 = 0.5 * w @ L0
    pos = np.zeros((1, 3))
    quat = q[None].copy()
    vel = np.zeros((1, 3))
    omega = w[None].copy()
    mass = np.array([floe_mass(R, r, rho)])
    inertia = np.array([[i1, i3]])
    z = np.zeros((1, 3))
    for _ in range(2000):
        nrm = np.array(normal_of(*quat[0]))[None]
        integrate_span(
            0,
            len(pos),
            pos,
            quat,
            vel,
            omega,
            nrm,
            mass,
            inertia,
            z,
            z,
            np.zeros(1),
            0.0,
            1025.0,
            np.zeros(3),
            0.0,
            0.01,
        )
    nrm = np.array(normal_of(*quat[0]))
    L1 = angular_momentum(omega[0], nrm, i1, i3)
    assert np.allclose(L1, L0, rtol=0, atol=1e-10 * np.linalg.norm(L0))
    assert 0.5 * omega[0] @ L1 == pytest.approx(e0, rel=1e-11)
    assert np.linalg.norm(quat[0]) == pytest.approx(1.0, abs=1e-14)
    ke = kinetic_energy(vel, omega, nrm[None], mass, inertia)
    assert ke == pytest.approx(e0, rel=1e-11)


def test_free_rotation_matches_euler_equations(rng):
    # brute-force twin: integrate Euler's body-frame equations with an accurate RK45
    from scipy.integrate import solve_ivp

    from sim.rotation import quat_to_matrix

    i1, i3 = 2.0, 3.5
    q = _random_quat(rng)
    w_world = rng.normal(size=3)
    Rm = quat_to_matrix(q)
    wb = Rm.T @ w_world
    I = np.array([i1, i1, i3])

    def rhs(t, y):
        w = y[:3]
        Rflat = y[3:].reshape(3, 3)
        dw = np.cross(I * w, w) / I
        W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        return np.concatenate([dw, (Rflat @ W).ravel()])

    T = 3.0
    sol = solve_ivp(rhs, (0, T), np.concatenate([wb, Rm.ravel()]), rtol=1e-12, atol=1e-12)
    R_ref = sol.y[3:, -1].reshape(3, 3)
    L = angular_momentum(w_world, np.array(normal_of(*q)), i1, i3)
    q1 = q.copy()
    n = 300
    for _ in range(n):
        q1 = free_rotation(q1, L, i1, i3, T / n)
    assert np.allclose(quat_to_matrix(q1), R_ref, atol=1e-8)


def test_translation_semi_implicit_with_added_mass():
    pos = np.zeros((1, 3))
    quat = np.array([[1.0, 0, 0, 0]])
    vel = np.zeros((1, 3))
    omega = np.zeros((1, 3))
    nrm = np.array([[0.0, 0, 1]])
    mass = np.array([1000.0])
    inertia = np.array([[1.0, 2.0]])
    force = np.array([[100.0, 0.0, 9810.0]])  # buoyancy balances gravity
    v_sub = np.array([1.0])
    integrate_span(
        0,
        len(pos),
        pos,
        quat,
        vel,
        omega,
        nrm,
        mass,
        inertia,
        force,
        np.zeros((1, 3)),
        v_sub,
        0.5,
        1000.0,
        np.zeros(3),
        9.81,
        0.1,
    )
    # (m + m_a) dv = F dt with m_a = 0.5 * 1000 * 1 = 500
    assert vel[0, 0] == pytest.approx(100.0 * 0.1 / 1500.0, rel=1e-14)
    assert vel[0, 2] == pytest.approx(0.0, abs=1e-14)
    assert pos[0, 0] == pytest.approx(0.1 * vel[0, 0], rel=1e-14)


@pytest.mark.parametrize(
    "n,length,width", [(300, 60.0, 40.0), (40, 12.0, 11.0), (200, 30.0, 100.0)]
)
def test_broad_phase_equals_brute_force(rng, n, length, width):
    pos = np.column_stack(
        [rng.uniform(0, length, n), rng.uniform(0, width, n), rng.normal(0, 0.3, n)]
    )
    outer = rng.uniform(1.0, 2.5, n)
    ncx, ncy = grid_shape(length, width, 2 * outer.max())
    cell_of = np.zeros(n, np.int64)
    cell_start = np.zeros(ncx * ncy + 1, np.int64)
    cell_floes = np.zeros(n, np.int64)
    build_cells(pos, length, width, ncx, ncy, cell_of, cell_start, cell_floes)
    cap = 8
    while True:
        pi = np.zeros(cap, np.int64)
        pj = np.zeros(cap, np.int64)
        k = floe_pairs(
            pos, outer, 0.0, outer.max(), length, width, ncx, ncy, 0, 0, cell_of, cell_start,
            cell_floes, pi, pj, np.zeros(2, np.int64),
        )  # fmt: skip
        if k >= 0:
            break
        cap = -k  # overflow reports the size needed
    got = np.stack([pi[:k], pj[:k]], axis=1)
    ref = brute_force_pairs(pos, outer, length, width)
    assert got.shape == ref.shape
    assert np.array_equal(got, ref)


@pytest.mark.parametrize("margin", [0.3, 1.0])
def test_broad_phase_margin_equals_brute_force(rng, margin):
    """With a skin, the pairs within R_o,i + R_o,j + margin (brute force on R_o + margin/2)."""
    n, length, width = 300, 60.0, 40.0
    pos = np.column_stack(
        [rng.uniform(0, length, n), rng.uniform(0, width, n), rng.normal(0, 0.3, n)]
    )
    outer = rng.uniform(1.0, 2.5, n)
    ncx, ncy = grid_shape(length, width, 2 * outer.max() + margin)
    cell_of, cell_floes = np.zeros(n, np.int64), np.zeros(n, np.int64)
    cell_start = np.zeros(ncx * ncy + 1, np.int64)
    build_cells(pos, length, width, ncx, ncy, cell_of, cell_start, cell_floes)
    pi, pj = np.zeros(20000, np.int64), np.zeros(20000, np.int64)
    k = floe_pairs(
        pos, outer, margin, outer.max(), length, width, ncx, ncy, 0, 0, cell_of, cell_start,
        cell_floes, pi, pj, np.zeros(2, np.int64),
    )  # fmt: skip
    got = np.stack([pi[:k], pj[:k]], axis=1)
    ref = brute_force_pairs(pos, outer + 0.5 * margin, length, width)
    assert k > len(brute_force_pairs(pos, outer, length, width))
    assert np.array_equal(got, ref)


def test_displacement_bound_bounds_every_pair_change(rng):
    """2 b >= |d_i - d_j| for all pairs; a common drift (even across the period) is free."""
    n, length, width = 200, 50.0, 30.0
    ref = np.column_stack(
        [rng.uniform(0, length, n), rng.uniform(0, width, n), rng.normal(0, 0.3, n)]
    )
    d = rng.normal(0, 0.2, (n, 3))
    drift = np.array([49.0, -7.0, 0.0])  # wraps most floes
    pos = ref + d + drift
    pos[:, 0] %= length
    pos[:, 1] %= width
    b = displacement_bound(pos, ref, length, width, np.empty(3))
    dd = np.linalg.norm(d[:, None, :] - d[None, :, :], axis=2)
    assert 2 * b >= dd.max()
    assert 2 * b <= 2 * np.sqrt(3) * np.abs(d - d.mean(0)).max() + 1e-12
    same = displacement_bound(ref + [3.0, 0.0, 0.0], ref, length, width, np.empty(3))
    assert same < 1e-12


def test_min_image():
    assert min_image(9.0, 10.0) == pytest.approx(-1.0)
    assert min_image(-6.0, 10.0) == pytest.approx(4.0)
    assert min_image(4.0, 10.0) == pytest.approx(4.0)


def test_jitted_equal_py_func():
    n = np.array([0.6, 0.0, 0.8])
    args = (
        0.02,
        n,
        np.array([0.1, -0.2, 0.05]),
        np.array([1.0, 2.0, 0.5]),
        1e5,
        6e4,
        0.35,
        50.0,
        5e-3,
    )
    f1, t1 = contact_force(*args)
    f2, t2 = contact_force.py_func(*args)
    assert np.array_equal(f1, f2) and np.array_equal(t1, t2)


def test_core_distance_lower_bound_is_a_bound(rng):
    from sim.contact.geometry import core_closest_points, core_distance_lower_bound

    for k in range(3000):
        c1 = rng.normal(0, 4, 3)
        c2 = rng.normal(0, 4, 3)
        tilt = [1e-6, 0.05, 1.0][k % 3]
        n1 = np.array([0, 0, 1.0]) + rng.normal(0, tilt, 3)
        n2 = np.array([0, 0, 1.0]) + rng.normal(0, tilt, 3)
        n1 /= np.linalg.norm(n1)
        n2 /= np.linalg.norm(n2)
        R1, R2 = rng.uniform(0.5, 3.0, 2)
        d = core_closest_points(c1, n1, R1, c2, n2, R2)[0]
        lb = core_distance_lower_bound(c1, n1, R1, c2, n2, R2)
        assert lb <= d + 1e-12
    # exact for parallel disks side by side
    z = np.array([0, 0, 1.0])
    lb = core_distance_lower_bound(np.zeros(3), z, 2.2, np.array([6.0, 0, 0.5]), z, 3.0)
    assert lb == pytest.approx(np.hypot(0.8, 0.5), rel=1e-12)


def test_quat_rotate_is_the_rotation_matrix_and_its_scalar_twin_bitwise(rng):
    q = rng.normal(size=(200, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    v = rng.normal(size=(200, 3)) * 30.0
    for qk, vk in zip(q, v, strict=True):
        w, x, y, z = qk
        rot = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
        out = quat_rotate(qk, vk)
        assert np.allclose(out, rot @ vk, rtol=0, atol=1e-12 * 30)
        assert tuple(out) == quat_rotate_xyz(qk, *vk)  # the same arithmetic, bit for bit


def test_quat_product_composes_the_rotations(rng):
    """matrix(a * b) = matrix(a) matrix(b): b applied first, then a (the hull's turn)."""
    from sim.rotation import quat_mul_wxyz, quat_to_matrix

    q = rng.normal(size=(100, 2, 4))
    q /= np.linalg.norm(q, axis=2)[:, :, None]
    for a, b in q:
        ab = np.array(quat_mul_wxyz(a[0], a[1], a[2], a[3], b))
        assert np.linalg.norm(ab) == pytest.approx(1.0, abs=1e-14)
        want = quat_to_matrix(a) @ quat_to_matrix(b)
        assert np.allclose(quat_to_matrix(ab), want, rtol=0, atol=1e-13)
    # the identity and a half turn about z twice: a full turn (-1, the same rotation)
    e = np.array([1.0, 0.0, 0.0, 0.0])
    assert quat_mul_wxyz(1.0, 0.0, 0.0, 0.0, e) == (1.0, 0.0, 0.0, 0.0)
    z = np.array([0.0, 0.0, 0.0, 1.0])
    assert quat_mul_wxyz(0.0, 0.0, 0.0, 1.0, z) == (-1.0, 0.0, 0.0, 0.0)
