"""Small helper to publish ``/diagnostics`` (diagnostic_msgs/DiagnosticArray)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR
STALE = DiagnosticStatus.STALE


def make_status(
    name: str, level: int, message: str, values: Mapping[str, Any] | None = None
) -> DiagnosticStatus:
    """A DiagnosticStatus with ``values`` as key/value strings."""
    status = DiagnosticStatus()
    status.name = name
    status.level = bytes([level])
    status.message = message
    status.hardware_id = "auv"
    status.values = [KeyValue(key=str(k), value=str(v)) for k, v in (values or {}).items()]
    return status


class Diagnostics:
    """Publishes this node's statuses on ``/diagnostics`` (absolute topic)."""

    def __init__(self, node: Node) -> None:
        self._node = node
        self._publisher = node.create_publisher(DiagnosticArray, "/diagnostics", 10)

    def publish(self, *statuses: DiagnosticStatus) -> None:
        """Publish the given statuses in one array stamped with the node clock."""
        msg = DiagnosticArray()
        msg.header.stamp = self._node.get_clock().now().to_msg()
        msg.status = list(statuses)
        self._publisher.publish(msg)

    def report(
        self, level: int, message: str, values: Mapping[str, Any] | None = None, *,
        name: str | None = None,
    ) -> None:
        """Publish one status named after the node (or ``name``) and log warnings/errors."""
        status_name = name or f"{self._node.get_namespace().rstrip('/')}/{self._node.get_name()}"
        self.publish(make_status(status_name, level, message, values))
        if level == WARN:
            self._node.get_logger().warning(message)
        elif level == ERROR:
            self._node.get_logger().error(message)
