"""AUV 6-DOF: physical properties of M, C, D; energy; currents; kernel vs matrix form."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from plants import quaternion as Q
from plants.auv import (
    AUVParams,
    GaussMarkovCurrent,
    auv_propagate,
    auv_rhs,
    coriolis_matrix,
    coriolis_vector,
    damping_matrix,
    kinetic_energy,
    potential_energy,
    restoring,
    rotmat_fast,
)
from plants.errors import ParameterError
from plants.integrate import integrate

PAPER = AUVParams.paper()
OFFSET = AUVParams(r_g=[0.01, -0.005, 0.02], r_b=[0.0, 0.0, -0.01], volume=0.00251)
FULL_DAMP = AUVParams(lin_drag=[1, 2, 3], rot_lin_drag=[0.1, 0.2, 0.3],
                      rot_quad_drag=[0.01, 0.02, 0.03])
nu6 = arrays(np.float64, 6, elements=st.floats(-3, 3, allow_nan=False))


def test_paper_table_defaults() -> None:
    p = PAPER
    assert p.mass == pytest.approx(p.rho * p.volume)  # neutrally buoyant, as tabulated
    np.testing.assert_allclose(p.M_tot_trans, [2.9225, 3.5625, 4.0625])
    np.testing.assert_allclose(np.diag(p.J_tot), [0.008428, 0.046, 0.00693])


@pytest.mark.parametrize("p", [PAPER, OFFSET])
def test_mass_matrix_spd(p) -> None:
    M = p.mass_matrix()
    np.testing.assert_allclose(M, M.T, atol=0)
    assert np.all(np.linalg.eigvalsh(M) > 0)


@settings(max_examples=60, deadline=None)
@given(nu6)
def test_coriolis_skew_and_workless(nu) -> None:
    for p in (PAPER, OFFSET):
        C = coriolis_matrix(p, nu)[0]
        np.testing.assert_allclose(C, -C.T, atol=1e-12)
        assert abs(nu @ C @ nu) < 1e-9 * (1 + nu @ nu) ** 1.5
        np.testing.assert_allclose(coriolis_vector(p, nu[None])[0], C @ nu, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(nu6.filter(lambda a: np.linalg.norm(a) > 1e-3))
def test_damping_dissipative(nu) -> None:
    D = damping_matrix(FULL_DAMP, nu)[0]
    assert nu @ D @ nu > 0
    Dp = damping_matrix(PAPER, nu)[0]
    val = nu @ Dp @ nu
    assert val >= 0
    # the paper's table has K_p = M_q = 0: only pure roll/pitch motion is undamped
    if np.linalg.norm(nu[[0, 1, 2, 5]]) > 1e-3:
        assert val > 0


def _free_rhs(p, vc=None):
    vc = np.zeros(3) if vc is None else vc
    return lambda t, x: auv_rhs(t, x, np.zeros((x.shape[0], 6)), vc, p)


def _undamped(p: AUVParams) -> AUVParams:
    return AUVParams(rho=p.rho, volume=p.volume, mass=p.mass, added_mass=p.added_mass,
                     lin_drag=0, quad_drag=0, rot_lin_drag=0, rot_quad_drag=0,
                     inertia=p.inertia, added_inertia=p.added_inertia, r_g=p.r_g, r_b=p.r_b)


def _x0(rng):
    x = np.zeros((1, 13))
    x[0, 0:3] = rng.normal(size=3)
    x[0, 3:7] = Q.normalize(rng.normal(size=4))
    x[0, 7:10] = 0.3 * rng.normal(size=3)
    x[0, 10:13] = 0.3 * rng.normal(size=3)
    return x


@pytest.mark.parametrize("p", [PAPER, OFFSET])
def test_energy_conserved_without_damping_and_input(p, rng) -> None:
    q = _undamped(p)
    x0 = _x0(rng)
    _, X = integrate(_free_rhs(q), x0, 0.0, 1e-3, 3000)
    H = kinetic_energy(q, X[:, 0, 7:13]) + potential_energy(q, X[:, 0])
    assert np.ptp(H) < 1e-8 * (abs(H[0]) + 1)
    assert Q.norm_drift(X[:, 0, 3:7]) < 1e-9


def test_inertial_impulse_conserved(rng) -> None:
    """Kirchhoff: with no external force the NED impulse R (M11 v + M12 ω) is constant."""
    q = _undamped(AUVParams(r_g=[0.01, -0.005, 0.02], r_b=[0.01, -0.005, 0.02]))
    _, X = integrate(_free_rhs(q), _x0(rng), 0.0, 1e-3, 2000)
    M = q.mass_matrix()
    P = np.einsum("nij,nj->ni", rotmat_fast(X[:, 0, 3:7]),
                  X[:, 0, 7:10] @ M[:3, :3].T + X[:, 0, 10:13] @ M[:3, 3:].T)
    assert np.max(np.linalg.norm(P - P[0], axis=1)) < 1e-8


def test_relative_energy_conserved_in_constant_current(rng) -> None:
    q = _undamped(PAPER)
    vc = np.array([0.3, -0.2, 0.1])
    _, X = integrate(_free_rhs(q, vc), _x0(rng), 0.0, 1e-3, 2000)
    vcb = np.einsum("nji,j->ni", rotmat_fast(X[:, 0, 3:7]), vc)
    nur = np.concatenate([X[:, 0, 7:10] - vcb, X[:, 0, 10:13]], axis=1)
    H = kinetic_energy(q, nur)
    assert np.ptp(H) < 1e-9 * H[0]


def test_drag_drifts_vehicle_with_current() -> None:
    x = np.zeros((1, 13))
    x[0, 3] = 1.0
    vc = np.array([0.2, 0.0, 0.0])
    for _ in range(600):
        x = auv_propagate(x, np.zeros((1, 6)), vc, PAPER, 0.1, 1)
    assert x[0, 7] == pytest.approx(0.2, abs=0.01)  # carried along by the current
    assert abs(x[0, 8]) < 1e-12 and abs(x[0, 9]) < 1e-12


def test_restoring_neutral_and_righting() -> None:
    R = rotmat_fast(Q.from_axis_angle([1, 0, 0], 0.2)[None])
    np.testing.assert_allclose(restoring(PAPER, R), 0.0, atol=1e-12)
    # CB above CG (NED z up is negative): a roll produces a restoring (negative) roll moment
    p = AUVParams(r_b=[0.0, 0.0, -0.02])
    gv = restoring(p, R)[0]
    assert -gv[3] < 0


@pytest.mark.parametrize("backend", ["numpy", "auto"])
def test_component_kernel_matches_matrix_form(backend, rng) -> None:
    from plants.integrate import propagate

    x = np.concatenate([_x0(rng), _x0(rng)])
    tau = 0.1 * rng.normal(size=(2, 6))
    vc = np.array([0.1, 0.05, 0.0])
    a = propagate(auv_rhs, 0.0, x, 1e-3, tau, vc, OFFSET, substeps=2)
    b = auv_propagate(x, tau, vc, OFFSET, 1e-3, 2, backend=backend)
    np.testing.assert_allclose(a, b, atol=1e-13)


def test_gauss_markov_statistics_and_exact_discretisation() -> None:
    sigma, tau = np.array([0.05, 0.02, 0.01]), 5.0
    for dt in (0.1, 2.0):
        c = GaussMarkovCurrent([0.1, 0.0, 0.0], sigma, tau, rng=3)
        v = c.sample(40000, dt)
        tol = 4 * sigma * np.sqrt(2 * tau / (dt * 40000)) + 1e-4
        assert np.all(np.abs(v.mean(axis=0) - [0.1, 0, 0]) < tol)
        np.testing.assert_allclose(v.std(axis=0), sigma, rtol=0.06)
        x = v[:, 0] - 0.1
        lag1 = np.corrcoef(x[:-1], x[1:])[0, 1]
        assert lag1 == pytest.approx(np.exp(-dt / tau), abs=0.02)
    a = GaussMarkovCurrent([0, 0, 0], sigma, tau, rng=9).sample(5, 0.5)
    b = GaussMarkovCurrent([0, 0, 0], sigma, tau, rng=9).sample(5, 0.5)
    np.testing.assert_array_equal(a, b)


def test_parameter_validation() -> None:
    with pytest.raises(ParameterError):
        AUVParams(quad_drag=[1.0, -1.0, 1.0])
    with pytest.raises(ParameterError):
        AUVParams(inertia=[0.0, 1.0, 1.0])
    with pytest.raises(ValueError):
        AUVParams(mass=-1.0)
    with pytest.raises(ParameterError):
        GaussMarkovCurrent([0, 0, 0], [0.1, 0.1, 0.1], 0.0, rng=0)
