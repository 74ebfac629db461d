"""Shared fixtures: a private ROS domain, child processes, a test-side rclpy node."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rosgraph import Processes, private_domain, ros_env  # noqa: E402


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> Iterator[int]:
    """A private ROS_DOMAIN_ID, also set in this process's environment for rclpy."""
    with private_domain() as domain:
        for key, value in ros_env(domain).items():
            monkeypatch.setenv(key, value)
        yield domain


@pytest.fixture
def processes(ros_domain: int, tmp_path: Path) -> Iterator[Processes]:
    """Start child processes on the private domain; all are stopped afterwards."""
    procs = Processes(ros_env(ros_domain), tmp_path)
    try:
        yield procs
    finally:
        procs.stop_all()


@pytest.fixture
def ros_node(ros_domain: int) -> Iterator:
    """A test-side rclpy node in its own context on the private domain."""
    import rclpy
    from rclpy.node import Node

    context = rclpy.Context()
    rclpy.init(context=context)
    node = Node("test_probe", context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    node.spin = lambda: executor.spin_once(timeout_sec=0.02)  # type: ignore[attr-defined]
    try:
        yield node
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
