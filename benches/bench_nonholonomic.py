"""Chained-form maps and G(q) on 1,000,000 configurations: motioncore vs numpy (vectorized).

    python benches/bench_nonholonomic.py [N]

Prints the best of 5 runs of each, and the ratio (numpy time / motioncore time).

The numpy references are written for speed: one pass per ufunc, results written in place
where that helps (``out=``), and the same algebra as motioncore where it saves transcendental
calls (the inverse input map forms no angle). Both sides allocate their output.
"""

import sys
import time

import numpy as np
from motioncore import nonholonomic as nh

N = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
L = 2.5
rng = np.random.default_rng(0)
q4 = np.column_stack([rng.uniform(-5, 5, N), rng.uniform(-5, 5, N), rng.uniform(-1.4, 1.4, N),
                      rng.uniform(-1.2, 1.2, N)])
q3 = np.ascontiguousarray(q4[:, :3])
u = rng.normal(size=(N, 2))


def np_uni_to(q):
    s, c = np.sin(q[:, 2]), np.cos(q[:, 2])
    return np.column_stack([q[:, 2], q[:, 0] * c + q[:, 1] * s, q[:, 0] * s - q[:, 1] * c])


def np_bike_to(q):
    c = np.cos(q[:, 2])
    if np.any(np.abs(c) < 1e-9) or np.any(np.abs(np.cos(q[:, 3])) < 1e-9):
        raise ValueError("singular")
    return np.column_stack([q[:, 0], np.tan(q[:, 3]) / (L * c**3), np.tan(q[:, 2]), q[:, 1]])


def np_bike_from(z):
    # ufuncs write straight into the output columns (about 1.5x faster than column_stack).
    out = np.empty_like(z)
    out[:, 0] = z[:, 0]
    out[:, 1] = z[:, 3]
    np.arctan(z[:, 2], out=out[:, 2])
    c = 1 / np.sqrt(1 + z[:, 2] * z[:, 2])
    np.arctan(z[:, 1] * L * (c * c * c), out=out[:, 3])
    return out


def np_bike_inputs_from(z, v):
    # No angle is formed: cos th = 1/r, r = sqrt(1 + z3^2), sin th = z3 / r, and with
    # t = tan phi = l z2 cos^3 th, cos^2 phi = 1/(1 + t^2), sin^2 phi = t^2/(1 + t^2).
    # (The same algebra as motioncore's kernel; the older reference formed th and phi with
    # arctan and took sin/cos of them, about 2x slower.)
    z2, z3, v1, v2 = z[:, 1], z[:, 2], v[:, 0], v[:, 1]
    r = np.sqrt(1 + z3 * z3)
    c = 1 / r
    c3 = c * c * c
    t = z2 * (L * c3)
    t2 = t * t
    out = np.empty((len(z), 2))
    u1 = v1 * r
    out[:, 0] = u1
    out[:, 1] = ((-3 / L) * u1 * z3 * t2 + L * v2 * c3) / (1 + t2)
    return out


def np_bike_inputs_from_angles(z, v):
    th = np.arctan(z[:, 2])
    c = 1 / np.sqrt(1 + z[:, 2] ** 2)
    phi = np.arctan(z[:, 1] * L * c**3)
    s, sf, cf = np.sin(th), np.sin(phi), np.cos(phi)
    return np.column_stack([v[:, 0] / c, -3 / L * v[:, 0] * s / c**2 * sf**2
                            + L * v[:, 1] * c**3 * cf**2])


def np_bike_g(q):
    # ufuncs write straight into the strided output (about 1.4x faster than assigning
    # temporaries).
    out = np.zeros((len(q), 4, 2))
    np.cos(q[:, 2], out=out[:, 0, 0])
    np.sin(q[:, 2], out=out[:, 1, 0])
    np.tan(q[:, 3], out=out[:, 2, 0])
    out[:, 2, 0] /= L
    out[:, 3, 1] = 1.0
    return out


def best(f, *a):
    t = []
    for _ in range(5):
        t0 = time.perf_counter()
        r = f(*a)
        t.append(time.perf_counter() - t0)
    return min(t), r


uc, bc, bike = nh.UnicycleChained(), nh.BicycleChained(wheelbase=L), nh.Bicycle(L, "rear")
z4 = np_bike_to(q4)
cases = [
    ("unicycle to_chained", uc.to_chained, np_uni_to, (q3,)),
    ("bicycle to_chained", bc.to_chained, np_bike_to, (q4,)),
    ("bicycle from_chained", bc.from_chained, np_bike_from, (z4,)),
    ("bicycle inputs_from_chained", bc.inputs_from_chained, np_bike_inputs_from, (z4, u)),
    ("bicycle (rear) G(q)", bike.G, np_bike_g, (q4,)),
]
print(f"N = {N:,}")
print(f"{'operation':30s} {'motioncore (ms)':>16s} {'numpy (ms)':>11s} {'ratio':>7s}")
for name, mc, ref, args in cases:
    tm, rm = best(mc, *args)
    tn, rn = best(ref, *args)
    np.testing.assert_allclose(rm, rn, rtol=1e-12, atol=1e-12)
    print(f"{name:30s} {tm * 1e3:16.2f} {tn * 1e3:11.2f} {tn / tm:7.1f}x")
