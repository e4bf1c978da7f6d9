"""Run-time SIMD dispatch: the level is reported, capped by MOTIONCORE_SIMD, and the
batched kernels agree across levels (each level in its own process, since the level is
chosen once per process): avx2 and avx512 give the same bits (both fuse the multiply-adds
of `sin_cos`, `ln`, `atan`); the portable level (unfused, the bits of the single rows)
differs from them by rounding only, within the relative tolerance stated per kernel in
FUSED_TOL, and does differ where a kernel evaluates them."""

import os
import subprocess
import sys

import motioncore as mc
import numpy as np
import pytest

LEVELS = ["scalar", "avx2", "avx512"]
FUSED = {"avx2", "avx512"}

# Per kernel: the largest relative difference max|fused - portable| / max|portable|
# allowed (relative to the array's largest magnitude: trajectories pass through zero,
# where an element's own relative difference says nothing about rounding; measured at
# most 3e-16, 2.5e-15 for the log-density). Kernels left out give the same bits at every
# level: the multibody batches (unfused at every level), the quadrotor and the
# single-track car (no fused functions on their path).
FUSED_TOL = {
    "uni_add": 1e-12,
    "uni_dist": 1e-12,
    "chained_to": 1e-12,
    "chained_from": 1e-12,
    "g": 1e-12,
    "vm_sample": 1e-12,
    "vm_density": 1e-12,
}

# Every kernel that runs on lanes, on inputs with a remainder group (not a multiple of 8).
KERNELS = r"""
import sys
import numpy as np
import motioncore as mc
import motioncore.models as mm
from motioncore import nonholonomic as nh
from motioncore import probabilistic
from motioncore.noise import Additive, Disturbance

rng = np.random.default_rng(11)
res = {"level": np.array(mc.simd_level())}
uni = mm.Unicycle(integrator="rk4")
U = np.tile([1.0, 0.3], (30, 1))
res["uni_add"] = uni.rollout([0, 0, 0], U, 0.1, noise=Additive.diag([0.05, 0.05, 0.1]),
                             n=1003, seed=3)
res["uni_dist"] = uni.rollout([0, 0, 0], U, 0.1, noise=Disturbance.diag([0.001, 0.0005]),
                              n=1003, seed=3)
quad = mm.Quadrotor.preset("crazyflie")
x0 = np.tile(quad.hover_state(), (37, 1))
x0[:, 10:13] = rng.normal(scale=0.5, size=(37, 3))
res["quad"] = quad.rollout(x0, np.tile(quad.hover_input(), (40, 1)), 0.002)
car = mm.SingleTrack.preset("bmw_320i")
xc = np.zeros((45, 7))
xc[:, 3] = rng.uniform(5.0, 30.0, 45)
res["car"] = car.rollout(xc, np.tile([0.02, 0.5], (30, 1)), 0.01, seed=0)
arm = mc.Robot.from_urdf(sys.argv[1])
q, qd, qdd = rng.uniform(-1, 1, (3, 203, arm.nv))
res["rnea"] = arm.rnea(q, qd, qdd)
res["aba"] = arm.forward_dynamics(q, qd, res["rnea"])
body = mc.Robot.from_urdf_string(
    '<robot name="b"><link name="torso"><inertial><mass value="5"/>'
    '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>'
    '<link name="arm"><inertial><origin xyz="0 0 0.2"/><mass value="1"/>'
    '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/></inertial></link>'
    '<joint name="j" type="revolute"><parent link="torso"/><child link="arm"/>'
    '<axis xyz="0 1 0"/></joint></robot>', floating_base=True)
qf = np.tile(body.neutral(), (29, 1))
qf[:, 7:] = rng.uniform(-1, 1, (29, body.nq - 7))
vf = rng.uniform(-1, 1, (29, body.nv))
res["f_rnea"] = body.rnea(qf, vf, vf)
res["f_aba"] = body.forward_dynamics(qf, vf, res["f_rnea"])
qs = np.column_stack([rng.uniform(-5, 5, (1001, 2)), rng.uniform(-1, 1, (1001, 2))])
bc = nh.BicycleChained(wheelbase=2.5)
res["chained_to"] = bc.to_chained(qs)
res["chained_from"] = bc.from_chained(res["chained_to"])
res["g"] = nh.Bicycle(wheelbase=2.5).G(qs)
vm = probabilistic.VelocityModel([0.1, 0.01, 0.01, 0.1, 0.01, 0.01])
res["vm_sample"] = vm.sample([0, 0, 0.2], [1.0, 0.5], 0.1, n=1001, seed=1)
res["vm_density"] = vm.density(res["vm_sample"], [0, 0, 0.2], [1.0, 0.5], 0.1)
np.savez(sys.argv[2], **res)
"""


def _run(env_level, path, tmp_path):
    env = dict(os.environ)
    env.pop("MOTIONCORE_SIMD", None)
    if env_level is not None:
        env["MOTIONCORE_SIMD"] = env_level
    out = tmp_path / f"{env_level}.npz"
    subprocess.run([sys.executable, "-c", KERNELS, str(path), str(out)], env=env, check=True)
    return np.load(out)


def _max_rel(a, b):
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


def test_levels_agree(tmp_path):
    from pathlib import Path

    urdf = Path(__file__).parent / "data" / "two_link.urdf"
    auto = _run(None, urdf, tmp_path)
    assert str(auto["level"]) == mc.simd_level() or "MOTIONCORE_SIMD" in os.environ
    runs = {}
    for level in LEVELS:
        got = _run(level, urdf, tmp_path)
        # A cap above the CPU's level runs at the CPU's level.
        assert LEVELS.index(str(got["level"])) <= LEVELS.index(level)
        runs[str(got["level"])] = got
        # Automatic dispatch is the CPU's level: the same bits as that level capped.
        if str(got["level"]) == str(auto["level"]):
            for k in auto.files:
                assert np.array_equal(auto[k], got[k]), k
    assert "scalar" in runs
    scalar = runs["scalar"]
    fused = [runs[lv] for lv in ("avx2", "avx512") if lv in runs]
    for k in scalar.files:
        if k == "level":
            continue
        assert np.isfinite(scalar[k]).all(), k
        for f in fused:
            a, b = f[k], scalar[k]
            assert a.shape == b.shape, k
            same = np.array_equal(a.view(np.uint64), b.view(np.uint64))
            if k not in FUSED_TOL:
                assert same, f"{k} at {f['level']} differs from scalar by {np.abs(a - b).max():e}"
                continue
            # The fused clones really differ from the unfused kernel...
            assert not same, f"{k}: the {f['level']} clone gives the portable bits (unfused?)"
            # ... by rounding only.
            rel = _max_rel(a, b)
            assert rel <= FUSED_TOL[k], f"{k} at {f['level']}: {rel:e} relative to scalar"
    # avx2 and avx512 give the same bits.
    if len(fused) == 2:
        for k in fused[0].files:
            if k != "level":
                a, b = fused[0][k], fused[1][k]
                assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), k


def test_level_is_reported_and_capped():
    assert mc.simd_level() in LEVELS
    code = "import motioncore as mc; print(mc.simd_level())"
    env = dict(os.environ, MOTIONCORE_SIMD="scalar")
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       check=True)
    assert r.stdout.strip() == "scalar"


def test_invalid_level_is_a_clear_error():
    code = (
        "import motioncore as mc\n"
        "try:\n    mc.simd_level()\nexcept ValueError as e:\n    print(e)\n"
    )
    env = dict(os.environ, MOTIONCORE_SIMD="sse9")
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       check=True)
    assert "MOTIONCORE_SIMD" in r.stdout and "'sse9'" not in r.stdout
    assert '"sse9"' in r.stdout and "avx2" in r.stdout


@pytest.mark.skipif(sys.platform != "linux", reason="reads /proc/cpuinfo")
def test_detected_level_matches_the_cpu():
    if "MOTIONCORE_SIMD" in os.environ:
        pytest.skip("capped by MOTIONCORE_SIMD")
    flags = set()
    for line in open("/proc/cpuinfo"):
        if line.startswith("flags"):
            flags = set(line.split(":", 1)[1].split())
            break
    v3 = {"avx", "avx2", "fma", "bmi1", "bmi2", "f16c", "abm", "movbe"} <= flags
    v4 = v3 and {"avx512f", "avx512cd", "avx512bw", "avx512dq", "avx512vl"} <= flags
    want = "avx512" if v4 else "avx2" if v3 else "scalar"
    assert mc.simd_level() == want
