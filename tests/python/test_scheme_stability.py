"""The paper's implicit scheme (integrator "implicit_scalar", eqs. 8-13) and its stability:
the amplification matrix of one step of a free undamped chain, linearised at rest, found by
finite differences of the library's own step, against explicit (symplectic) Euler and the
default implicit integrator (docs/MODEL.md, "The paper's scheme").

The paper's step is x' = x + dt v + dt^2 f'/m with f' = a (x'_j - x'_i) and a = k_s (1 - L/l)
frozen at t (eqs. 8-11), v' = (x' - x)/dt. At rest l = L, so a = 0 and the "implicit" part of
the spring vanishes to first order: linearised, the step is x' = x + dt v + dt^2 f(x)/m,
v' = v + dt f(x)/m, which is symplectic Euler. Its eigenvalues lie on the unit circle up to
dt = 2 / omega_max and leave it past that: the scheme is exactly as stable as the explicit one
for small oscillations, whatever its implementation; its instability is the paper's."""

from __future__ import annotations

import numpy as np
import pytest

import millipede as mp

N = 12
K = 400.0  # N/m (issue 28's chain)


def _amplification(integrator: str, dt: float) -> np.ndarray:
    """The 2N x 2N matrix of one step's map of (axial positions, axial velocities) deviations."""
    p = mp.MillipedeParams(segments=N, legs=False, spring_stiffness=K, spring_damping=0.0, bending_stiffness=0.0)
    w = mp.World(mp.WorldParams(dt=dt, gravity=0.0, ground=False, integrator=integrator))
    m = w.add_millipede(p, brain=False)
    x0 = np.array(m.positions)
    blob = w.get_state()
    eps = 1e-9
    cols = []
    for j in range(2 * N):
        w.set_state(blob)
        x, v = x0.copy(), np.zeros_like(x0)
        (x if j < N else v)[j % N, 0] += eps
        m.set_positions(x)
        m.set_velocities(v)
        w.step(1)
        dx = np.array(m.positions)[:, 0] - x0[:, 0]
        dv = np.array(m.velocities)[:, 0]
        cols.append(np.concatenate([dx, dv]) / eps)
    return np.array(cols).T


def _omega_max() -> float:
    m = mp.MillipedeParams().segment_mass
    return 2.0 * np.sqrt(K / m) * np.sin((N - 1) * np.pi / (2 * N))


def _radius(A: np.ndarray) -> float:
    """The largest modulus of the elastic modes' eigenvalues: the free chain's rigid modes (a
    translation and a uniform velocity: lambda = 1 exactly, a Jordan block) left out."""
    lam = np.linalg.eigvals(A)
    elastic = lam[np.abs(lam - 1.0) > 1e-4]
    assert len(elastic) == 2 * N - 2
    return float(np.max(np.abs(elastic)))


@pytest.mark.parametrize("factor", [0.5, 0.9])
def test_below_the_explicit_limit_the_papers_scheme_is_symplectic_euler_and_stable(factor):
    dt = factor * 2.0 / _omega_max()
    scalar, explicit = _amplification("implicit_scalar", dt), _amplification("explicit", dt)
    # the same map, to the finite differences' precision
    assert np.allclose(scalar, explicit, atol=1e-5 * np.abs(explicit).max())
    assert _radius(scalar) == pytest.approx(1.0, abs=1e-5)
    assert _radius(_amplification("implicit", dt)) < 1.0  # backward Euler damps every mode


def test_past_the_explicit_limit_the_papers_scheme_grows_as_explicit_does():
    dt = 1.1 * 2.0 / _omega_max()
    r_scalar, r_explicit = _radius(_amplification("implicit_scalar", dt)), _radius(_amplification("explicit", dt))
    assert r_scalar > 1.5 and r_explicit > 1.5
    assert r_scalar == pytest.approx(r_explicit, rel=1e-4)
    assert _radius(_amplification("implicit", dt)) < 1.0
