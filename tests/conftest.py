from importlib import metadata
from pathlib import Path

import numpy as np
import pytest


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def fd_jacobian(f, x, h=1e-6):
    """Central finite differences of f at x (columns = directions)."""
    x = np.asarray(x, dtype=float)
    cols = []
    for j in range(x.size):
        dx = np.zeros_like(x)
        dx[j] = h
        cols.append((f(x + dx) - f(x - dx)) / (2 * h))
    return np.stack(cols, -1)


def erd_robots() -> Path:
    """The robots folder of the installed example-robot-data (the cmeel wheel ships data
    only); skips the test when the package is missing."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    return Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))


def erd_path(sub: str) -> Path:
    """A URDF of the installed example-robot-data; skips the test when the package or the
    file is missing."""
    p = erd_robots() / sub
    if not p.exists():
        pytest.skip(f"{sub} not in example-robot-data")
    return p


def rel_err(a, b) -> float:
    """Largest absolute difference relative to max(1, |b|)."""
    a, b = np.asarray(a), np.asarray(b)
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


# A link's <inertial> with the centre of mass {o} and the mass {m}, the principal axes
# turned and a full inertia tensor (URDF test robots of test_floating and
# test_planar_joint).
INERTIAL = ('<inertial><origin xyz="{o}" rpy="0.1 -0.2 0.3"/><mass value="{m}"/>'
            '<inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.02" iyz="0.002" izz="0.01"/>'
            '</inertial>')


def assert_dynamics_match_pin(pin, pm, pd, r, q, q_pin, v, a, tau, tol):
    """rnea, the mass matrix, gravity, forward dynamics and both dynamics derivatives of
    the motioncore robot ``r`` at ``q`` equal Pinocchio's (model ``pm``, data ``pd``) at
    ``q_pin``, its configuration of the same state, to ``tol`` relative."""
    assert rel_err(r.rnea(q, v, a), pin.rnea(pm, pd, q_pin, v, a)) < tol
    m_pin = pin.crba(pm, pd, q_pin)
    assert rel_err(r.mass_matrix(q), np.triu(m_pin) + np.triu(m_pin, 1).T) < tol
    assert rel_err(r.gravity(q), pin.computeGeneralizedGravity(pm, pd, q_pin)) < tol
    assert rel_err(r.forward_dynamics(q, v, tau), pin.aba(pm, pd, q_pin, v, tau)) < tol
    dq, dv, _ = r.rnea_derivatives(q, v, a)
    pq, pv, _ = pin.computeRNEADerivatives(pm, pd, q_pin, v, a)
    assert rel_err(dq, pq) < tol and rel_err(dv, pv) < tol
    fq, fv, _ = r.forward_dynamics_derivatives(q, v, tau)
    pq, pv, _ = pin.computeABADerivatives(pm, pd, q_pin, v, tau)
    assert rel_err(fq, pq) < tol and rel_err(fv, pv) < tol
