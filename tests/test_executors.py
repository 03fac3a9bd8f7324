import time

import numpy as np
import pytest

from equiroad.errors import InputError
from equiroad.executors import open_executor
from equiroad.tuning import default_training_case, grid_tune

distributed = pytest.importorskip("distributed", reason="needs the dask extra (equiroad[dask])")


def test_dask_cluster_gives_the_local_result():
    case = default_training_case(duration_s=3.0, seed=9)
    ranges = {"kp_range": "10:50:3", "ki_range": "0:40:2", "kd_range": "0:0.2:2"}
    with open_executor(max_workers=2) as pool:
        local = grid_tune(case, executor=pool, **ranges)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        with open_executor(cluster.scheduler_address) as executor:
            remote = grid_tune(case, executor=executor, **ranges)
    assert np.array_equal(local.errors, remote.errors)


def test_unreachable_scheduler_fails_fast():
    start = time.perf_counter()
    with pytest.raises(InputError, match="cannot connect within 2 s"):
        with open_executor("tcp://127.0.0.1:9", timeout_s=2.0):
            pass
    assert time.perf_counter() - start < 15.0
