"""A Monte Carlo rollout on a Dask cluster, bit-identical to the same rollout on one machine.

    python examples/distributed_rollout.py                      # a LocalCluster here
    python examples/distributed_rollout.py tcp://scheduler:8786  # a real cluster

Only the client address changes between the two; every worker needs motioncore installed.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import motioncore.distributed as md
import motioncore.models as mm
import numpy as np
from distributed import Client, LocalCluster
from motioncore.noise import Disturbance


def main(address: str | None = None, n: int = 400_000) -> Path:
    cluster = None
    if address is None:
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0")
        address = cluster.scheduler_address
    with Client(address) as client:
        model = mm.Unicycle()
        U = np.tile([1.0, 0.3], (100, 1))
        traj = md.rollout(client, model, [0, 0, 0], U, 0.1,
                          noise=Disturbance.diag([0.001, 0.05]), n=n, seed=2024,
                          chunk=md.chunks_for(n, len(client.scheduler_info()["workers"])))
        final = traj[:, -1, :2]
        print("mean final position", final.mean(axis=0).compute())
        out = md.store(traj, Path(tempfile.mkdtemp()) / "trajectories.npy")
        print("wrote", out)
    if cluster is not None:
        cluster.close()
    return out


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
