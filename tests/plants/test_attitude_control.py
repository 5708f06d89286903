"""Attitude laws (Lyapunov, SMC, PD) and the batch closed-loop kernel."""

from __future__ import annotations

import numpy as np
import pytest

from plants import quaternion as Q
from plants._jit import HAVE_NUMBA
from plants.attitude_loop import simulate_attitude
from plants.controllers import LyapunovAttitude, PDAttitude, SMCAttitude, sat
from plants.errors import GainError, ParameterError, QuaternionNormError, ShapeError
from plants.integrate import rk4_step
from plants.spacecraft import (
    J_NOMINAL,
    AttitudeDisturbance,
    AttitudeSensors,
    attitude_rhs,
    sample_inertia,
)

SMC = SMCAttitude(2.9947, 0.0193, 0.2601)


def test_sat_boundary_layer() -> None:
    np.testing.assert_allclose(sat([-1.0, -0.01, 0.0, 0.02, 0.5], 0.04), [-1, -0.25, 0, 0.5, 1])
    np.testing.assert_allclose(sat([-1e-9, 0.0, 3.0], 0.0), [-1, 0, 1])


def test_smc_enforces_paper_sliding_dynamics(rng) -> None:
    """For the nominal model the paper's torque gives ṡ = −Z sat(s, ε) exactly."""
    ctrl = SMCAttitude(k=1.3, Z=[0.02, 0.03, 0.05], eps=[0.01, 0.2, 0.05])
    qf = Q.from_axis_angle([1, 2, 3], 0.4)
    wf = np.array([0.01, -0.02, 0.015])
    for _ in range(5):
        q = Q.normalize(rng.normal(size=4))
        w = 0.1 * rng.normal(size=3)
        tau = ctrl.torque(q, w, qf, wf)
        x = np.concatenate([q, w])[None]
        h = 1e-6
        # target moves with q̇_f = ½ q_f ⊗ ω_f; the plant with the same torque
        x1 = rk4_step(lambda t, x, tau=tau: attitude_rhs(x, tau[None], J_NOMINAL), 0.0, x, h)
        qf1 = Q.normalize(qf + h * Q.qdot(qf, wf))
        sdot = (ctrl.surface(x1[0, :4], x1[0, 4:], qf1, wf) - ctrl.surface(q, w, qf, wf)) / h
        s = ctrl.surface(q, w, qf, wf)
        np.testing.assert_allclose(sdot, -ctrl.Z * sat(s, ctrl.eps), atol=2e-5)


@pytest.mark.parametrize("ctrl", [PDAttitude(0.12, 0.38), LyapunovAttitude(0.2, 0.5), SMC])
def test_shortest_rotation_sign_invariance(ctrl) -> None:
    q = Q.from_axis_angle([0.3, -1, 0.2], 2.0)
    w = np.array([0.01, 0.02, -0.01])
    np.testing.assert_allclose(ctrl.torque(q, w, Q.identity()), ctrl.torque(-q, w, Q.identity()),
                               atol=1e-15)


def test_lyapunov_large_angle_converges_short_way() -> None:
    """Transient law from 170 deg converges and never turns the long way round."""
    ctrl = LyapunovAttitude(0.5, 1.0)
    q0 = Q.from_axis_angle([1, 1, 0], np.radians(170.0))
    run = simulate_attitude(ctrl, q0, [0.0, 0.01, 0.0], duration=120.0, dt=0.05, record_every=1,
                            backend="numpy")
    assert run.err_final_deg[0] < 0.5
    assert np.max(run.rec[0, :, 10]) <= np.radians(170.0) + 1e-9


def test_V2_is_a_lyapunov_function_and_the_papers_V_is_not() -> None:
    """Along 200 random noise-free runs (k = (0.5, 1)), V₂ = ½ωᵀJω + 2k₁(1 − |δq₀|) never
    rises (V̇₂ = −k₂ δq₀² |ω|² ≤ 0), while the paper's V = ¼ωᵀJω + ½k₁|δq_v|² + ½k₂(1 − δq₀)²
    rises in a large share of them (its derivative has indefinite cross terms)."""
    k1, k2 = 0.5, 1.0
    rng = np.random.default_rng(2026)
    B = 200
    q0 = Q.normalize(rng.normal(size=(B, 4)))
    w0 = rng.normal(size=(B, 3)) * 0.05
    run = simulate_attitude(LyapunovAttitude(k1, k2), q0, w0, duration=30.0, dt=0.02,
                            record_every=1, backend="numpy")
    q, w = run.rec[:, :, :4], run.rec[:, :, 4:7]
    ke = 0.5 * np.einsum("bni,ij,bnj->bn", w, J_NOMINAL, w)
    V2 = ke + 2.0 * k1 * (1.0 - np.abs(q[:, :, 0]))
    V = 0.5 * ke + 0.5 * k1 * np.sum(q[:, :, 1:] ** 2, axis=2) + 0.5 * k2 * (1 - q[:, :, 0]) ** 2
    assert np.max(np.diff(V2, axis=1) / V2[:, :1]) < 1e-9
    assert np.all(V2[:, -1] < 0.05 * V2[:, 0])
    rises = int(np.sum(np.max(np.diff(V, axis=1), axis=1) > 1e-9 * V[:, 0]))
    assert rises >= 20, rises


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("ctrl", [PDAttitude(0.12, 0.38), LyapunovAttitude(0.2, 0.5), SMC])
def test_numba_and_numpy_backends_agree(ctrl) -> None:
    rng = np.random.default_rng(0)
    B = 5
    q0 = Q.from_rotvec(rng.normal(size=(B, 3)) * 0.1)
    kw = dict(duration=50.0, dt=0.1, J=sample_inertia(rng, B),
              disturbance=AttitudeDisturbance(1e-4, 1e-5), sensors=AttitudeSensors(1e-5, 1e-5),
              seed=7, record_every=5)
    a = simulate_attitude(ctrl, q0, np.zeros(3), backend="numpy", **kw)
    b = simulate_attitude(ctrl, q0, np.zeros(3), backend="numba", **kw)
    assert (a.backend, b.backend) == ("numpy", "numba")
    np.testing.assert_allclose(a.x_final, b.x_final, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.energy, b.energy, rtol=1e-9)
    np.testing.assert_allclose(a.rec, b.rec, rtol=0, atol=1e-12)


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("method", ["rk4", "euler"])
def test_numba_bit_identical_across_threads_block_width_and_batch(method) -> None:
    """Same seed -> same bytes: independent of thread count, SIMD block width and B."""
    import numba

    from plants import attitude_loop as AL

    rng = np.random.default_rng(4)
    B = 21  # one full 16-lane block plus a padded one
    q0 = Q.from_rotvec(rng.normal(size=(B, 3)) * 0.2)
    kw = dict(duration=15.0, dt=0.1, J=sample_inertia(rng, B), method=method,
              disturbance=AttitudeDisturbance(1e-4, 1e-5), sensors=AttitudeSensors(1e-5, 1e-5),
              seed=11, record_every=4, backend="numba")

    def fingerprint(run) -> bytes:
        return b"".join(np.ascontiguousarray(a).tobytes() for a in (
            run.x_final, run.energy, run.chattering, run.err_final_deg, run.err_tail_mean_deg,
            run.err_tail_max_deg, run.settling_time, np.float64(run.qnorm_drift), run.rec))

    threads, block = numba.get_num_threads(), AL.BLOCK
    try:
        ref = fingerprint(simulate_attitude(SMC, q0, np.zeros(3), **kw))
        numba.set_num_threads(1)
        assert fingerprint(simulate_attitude(SMC, q0, np.zeros(3), **kw)) == ref
        numba.set_num_threads(threads)
        AL.BLOCK = 4  # another compiled block width
        assert fingerprint(simulate_attitude(SMC, q0, np.zeros(3), **kw)) == ref
    finally:
        numba.set_num_threads(threads)
        AL.BLOCK = block
    # single trials (one-lane blocks) reproduce their rows of the batch
    kw1 = dict(kw, J=kw["J"][3])
    one = simulate_attitude(SMC, q0[3], np.zeros(3), **kw1)
    full = simulate_attitude(SMC, q0[3:4].repeat(B, axis=0), np.zeros(3), **kw1)
    np.testing.assert_array_equal(one.x_final[0], full.x_final[0])
    np.testing.assert_array_equal(one.rec[0], full.rec[0])
    np.testing.assert_array_equal(one.energy[0], full.energy[0])


def test_trials_independent_of_batch_size() -> None:
    q0 = Q.from_rotvec(np.random.default_rng(1).normal(size=(5, 3)) * 0.05)
    kw = dict(duration=20.0, disturbance=AttitudeDisturbance(1e-4, 1e-5),
              sensors=AttitudeSensors(1e-5, 1e-5), seed=3)
    big = simulate_attitude(SMC, q0, np.zeros(3), **kw)
    small = simulate_attitude(SMC, q0[:2], np.zeros(3), **kw)
    np.testing.assert_array_equal(big.x_final[:2], small.x_final)
    again = simulate_attitude(SMC, q0, np.zeros(3), **kw)
    np.testing.assert_array_equal(big.x_final, again.x_final)  # deterministic


def test_rk4_preserves_norm_better_than_euler() -> None:
    q0 = Q.from_axis_angle([0, 1, 0], 1.0)
    kw = dict(duration=100.0, dt=0.1, backend="numpy")
    rk = simulate_attitude(PDAttitude(0.5, 1.0), q0, [0.2, 0.1, -0.1], method="rk4", **kw)
    eu = simulate_attitude(PDAttitude(0.5, 1.0), q0, [0.2, 0.1, -0.1], method="euler", **kw)
    assert rk.qnorm_drift < 1e-8
    assert eu.qnorm_drift > 100 * rk.qnorm_drift


def test_pd_bias_offset_matches_linear_theory() -> None:
    """PD steady error under a constant bias b: δq_v = b/k_p, angle ≈ 2|b|/k_p."""
    b = np.array([1e-4, 0.0, 0.0])
    run = simulate_attitude(PDAttitude(0.1208, 0.3786), Q.identity(), np.zeros(3),
                            duration=600.0, disturbance=AttitudeDisturbance(bias_max=b), seed=0)
    expected = np.degrees(2 * np.abs(run.bias[0, 0]) / 0.1208)
    assert run.err_final_deg[0] == pytest.approx(expected, rel=1e-3)


def test_gain_validation() -> None:
    for bad in (0.0, -1.0, np.nan, np.inf, "a"):
        with pytest.raises(GainError):
            PDAttitude(bad, 1.0)
    with pytest.raises(GainError):
        SMCAttitude(1.0, Z=[1.0, -1.0, 1.0])
    with pytest.raises(GainError):
        SMCAttitude(1.0, Z=1.0, eps=[0.1, 0.1])
    with pytest.raises(GainError):
        LyapunovAttitude(1.0, 0.0)
    SMCAttitude(1.0, 1.0, eps=0.0)  # ε = 0 (sign) is allowed


def test_input_validation() -> None:
    with pytest.raises(QuaternionNormError):
        SMC.torque([1.0, 0.1, 0, 0], np.zeros(3), Q.identity())
    with pytest.raises(QuaternionNormError):
        simulate_attitude(SMC, [0.9, 0, 0, 0], np.zeros(3), duration=1.0)
    with pytest.raises(ShapeError):
        SMC.torque(Q.identity(), np.zeros(2), Q.identity())
    with pytest.raises(ValueError, match="NaN"):
        simulate_attitude(SMC, Q.identity(), [np.nan, 0, 0], duration=1.0)
    with pytest.raises(ParameterError):
        simulate_attitude(SMC, Q.identity(), np.zeros(3), duration=1.0, method="midpoint")
    with pytest.raises(ParameterError):
        simulate_attitude(SMC, Q.identity(), np.zeros(3), duration=-1.0)
