"""The one ``main()`` shape every node uses: init, spin, clean shutdown."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from auv_dynamics.ros.executor import LeanExecutor


def run_node(factory: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Create the node with ``factory`` and spin it until Ctrl-C or shutdown.

    A construction error (bad vehicle file, bad parameter) is printed as one
    clear line and returns exit code 2 instead of a traceback.
    """
    rclpy.init(args=list(args) if args is not None else None)
    node = None
    code = 0
    try:
        node = factory()
        rclpy.spin(node, LeanExecutor())
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code
