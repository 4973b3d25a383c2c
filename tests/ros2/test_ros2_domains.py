"""The ROS 2 tests' graphs: each pytest-xdist worker of a run on domains no other worker
takes (``tests/ros2/conftest.py``), whatever the workers' process ids."""

from __future__ import annotations

import itertools

import pytest

from tests.ros2.conftest import DOMAINS, domain_id


@pytest.mark.parametrize("workers", [1, 2, 3, 4, 8])
def test_no_two_workers_of_a_run_share_a_domain(workers):
    for pids in itertools.islice(itertools.product(range(2000, 2130), repeat=2), 0, None, 7):
        for a, b in itertools.combinations(range(workers), 2):
            da, db = domain_id(a, workers, pids[0]), domain_id(b, workers, pids[1])
            assert da != db, (workers, a, b, pids)
            assert da in DOMAINS and db in DOMAINS


def test_the_worker_is_read_from_pytest_xdist(monkeypatch):
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw1")
    monkeypatch.setenv("PYTEST_XDIST_WORKER_COUNT", "2")
    assert domain_id() % 2 == DOMAINS[1] % 2
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw0")
    assert domain_id() % 2 == DOMAINS[0] % 2
