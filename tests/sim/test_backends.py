"""Backends: results in order, callbacks per result, and the same metrics on Ray as locally."""

import math

import pytest

from hexocp.exceptions import InvalidInputError
from hexocp.sim.backends import LocalBackend, make_backend


def test_local_map_keeps_the_order_and_reports_each_result():
    seen = []
    out = LocalBackend(2).map(math.sqrt, [16.0, 1.0, 9.0, 4.0], on_result=lambda i, r: seen.append((i, r)))
    assert out == [4.0, 1.0, 3.0, 2.0]
    assert sorted(seen) == [(0, 4.0), (1, 1.0), (2, 3.0), (3, 2.0)]
    assert LocalBackend(1).map(math.sqrt, [4.0]) == [2.0]


def test_backend_names_and_arguments_are_checked():
    with pytest.raises(InvalidInputError, match="'spark'"):
        make_backend("spark")
    with pytest.raises(InvalidInputError, match="needs the ray backend"):
        make_backend("local", address="auto")
    with pytest.raises(InvalidInputError, match=">= 1"):
        LocalBackend(0)


#: Metrics that measure the machine, not the run.
WALL_CLOCK = {"real_time_factor", "wall_time_s"}


@pytest.mark.slow
def test_ray_and_local_give_the_same_metrics():
    """Two short closed-loop runs on a 2-worker local Ray instance and on the local pool: every
    metric but the wall-clock ones equal to 1e-12."""
    pytest.importorskip("ray")
    from hexocp.sim.backends import RayBackend
    from hexocp.sim.closed_loop import RunSpec, run_many

    specs = [RunSpec("WO", "soft", duration=3.0, seed=7), RunSpec("WT", "soft", duration=3.0, seed=8)]
    local = run_many(specs, progress=False, backend=LocalBackend(2))
    ray = RayBackend(num_cpus=2)
    try:
        assert ray.describe()["cpus"] == 2
        remote = run_many(specs, progress=False, backend=ray)
    finally:
        ray.close()
    for a, b in zip(local, remote, strict=True):
        assert a.spec == b.spec and a.implementation == b.implementation
        assert set(a.metrics) == set(b.metrics)
        for key in set(a.metrics) - WALL_CLOCK:
            x, y = a.metrics[key], b.metrics[key]
            if isinstance(x, float):
                assert y == pytest.approx(x, abs=1e-12, rel=1e-12), key
            else:
                assert x == y, key
