"""auv-record: record ROS 2 topics as raw CDR into a rosbag2 (MCAP, v9) directory.

``auv-record DIR [--topics T ...] [--all] [--duration S] [--domain-id N]``

Topics are discovered continuously (a topic that appears later is recorded
from its first message). Each subscription matches its publishers' QoS:
reliable only if every publisher is reliable, transient local only if every
publisher is (so the latched ``reference`` is received), with a deep history
so bursts are buffered. Subscription callbacks only stamp and enqueue the
serialized bytes; one writer thread appends them to the bag, closes small
MCAP chunks and rewrites ``metadata.yaml`` every ``--flush-interval`` seconds,
so nothing is lost to slow disk writes and a killed recorder leaves a bag
readable up to its last flushed chunk. SIGINT / SIGTERM stop the recorder:
it takes what DDS still holds, writes everything queued and closes the bag
(MCAP summary and final ``metadata.yaml``).
"""

from __future__ import annotations

import argparse
import collections
import importlib
import os
import queue
import signal
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from auv_bringup_scripts.bagio import BagError, BagWriter, QosRecord, TopicInfo, check_target

#: Topics recorded only when named explicitly (as ``ros2 bag record --all`` leaves hidden ones).
DEFAULT_EXCLUDED = ("/rosout", "/parameter_events")
_STOP = object()


def positive_float(text: str) -> float:
    """argparse type: a float > 0."""
    value = float(text)
    if not value > 0.0:
        raise argparse.ArgumentTypeError(f"{text} is not a positive number")
    return value


def domain_id(text: str) -> int:
    """argparse type: a ROS domain id 0..232."""
    value = int(text)
    if not 0 <= value <= 232:
        raise argparse.ArgumentTypeError(f"domain id {text} is not in 0..232")
    return value


def qos_to_record(qos: Any) -> QosRecord:
    """The bag's description of an rclpy ``QoSProfile`` (as a publisher offers it)."""
    return QosRecord(
        history=qos.history.name.lower(),
        depth=int(qos.depth),
        reliability=qos.reliability.name.lower(),
        durability=qos.durability.name.lower(),
        deadline_ns=int(qos.deadline.nanoseconds),
        lifespan_ns=int(qos.lifespan.nanoseconds),
        liveliness=qos.liveliness.name.lower(),
        liveliness_lease_duration_ns=int(qos.liveliness_lease_duration.nanoseconds),
        avoid_ros_namespace_conventions=bool(qos.avoid_ros_namespace_conventions),
    )


def subscription_qos(offers: Sequence[QosRecord], depth: int) -> Any:
    """A subscription QoS that matches every offered profile and buffers ``depth`` messages.

    Reliable only if all publishers are reliable, transient local only if all
    are transient local (rosbag2's adaptation rule).
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    reliable = bool(offers) and all(o.reliability == "reliable" for o in offers)
    latched = bool(offers) and all(o.durability == "transient_local" for o in offers)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def message_class(msgtype: str) -> type:
    """The Python class of ``pkg/msg/Type``; ``BagError`` naming the type if missing."""
    try:
        pkg, kind, name = msgtype.split("/")
        return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
    except (ValueError, ImportError, AttributeError) as exc:
        raise BagError(f"message type {msgtype} is not installed ({exc})") from exc


def command(directory: str | Path, *, topics: Sequence[str] | None = None,
            duration: float | None = None, domain: int | None = None,
            extra: Sequence[str] = ()) -> list[str]:
    """The argv that starts a recorder process (for orchestration scripts)."""
    argv = [sys.executable, "-m", "auv_bringup_scripts.record", str(directory)]
    if topics:
        argv += ["--topics", *topics]
    if duration is not None:
        argv += ["--duration", str(duration)]
    if domain is not None:
        argv += ["--domain-id", str(domain)]
    return argv + list(extra)


class Recorder:
    """Subscribes raw to the selected topics and feeds a writer queue (node in ``self.node``).

    A topic is subscribed as soon as it is seen: with the QoS its publishers
    offer, or, while it has subscribers but no publisher yet, early as reliable /
    volatile (what the graph's publishers offer), so the first messages of a
    publisher that starts later are not missed. When the publishers of an
    early topic turn out to need another QoS (best effort, or transient local
    for a latched topic), the subscription is replaced and messages the old one
    already delivered are not recorded twice.
    """

    def __init__(self, node: Any, out: queue.SimpleQueue, *, topics: Sequence[str] | None,
                 exclude: Sequence[str], depth: int, stamp_with_node_clock: bool) -> None:
        self.node = node
        self.out = out
        self.wanted = {t if t.startswith("/") else f"/{t}" for t in topics} if topics else None
        self.exclude = set(exclude)
        self.depth = depth
        self.stamp_with_node_clock = stamp_with_node_clock
        self.subscriptions: dict[str, Any] = {}
        self.final: set[str] = set()
        self.recent: dict[str, collections.deque] = {}
        self.received = 0
        self._warned: set[str] = set()
        from rclpy.clock import Clock, ClockType

        # discovery runs on the steady clock: with --use-sim-time there is no /clock
        # before the plant's first step, and a ROS-time timer would not fire until then
        self._timer = node.create_timer(0.1, self.discover,
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.discover()

    def _selected(self, name: str) -> bool:
        if self.wanted is not None:
            return name in self.wanted
        return name not in self.exclude and "/_" not in name

    def _warn_once(self, key: str, text: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            print(f"auv-record: {text}", file=sys.stderr, flush=True)

    def _others(self, endpoints: Sequence[Any]) -> list[Any]:
        own = (self.node.get_name(), self.node.get_namespace())
        return [e for e in endpoints if (e.node_name, e.node_namespace) != own]

    def discover(self) -> None:
        """Subscribe to (or adapt the subscription of) every selected topic seen so far."""
        for name, types in self.node.get_topic_names_and_types():
            if name in self.final or not self._selected(name):
                continue
            if len(types) != 1:
                self._warn_once(name, f"skipping {name}: several types {types}")
                continue
            try:
                cls = message_class(types[0])
            except BagError as exc:
                self._warn_once(name, f"skipping {name}: {exc}")
                continue
            publishers = self._others(self.node.get_publishers_info_by_topic(name))
            if not publishers:
                if name not in self.subscriptions:
                    readers = self._others(self.node.get_subscriptions_info_by_topic(name))
                    if readers:
                        self.out.put(("expect", TopicInfo(
                            name=name, msgtype=types[0],
                            type_hash=str(readers[0].topic_type_hash))))
                        self._subscribe(name, cls, subscription_qos((QosRecord(),), self.depth),
                                        early=True)
                continue
            offers = tuple(qos_to_record(p.qos_profile) for p in publishers)
            qos = subscription_qos(offers, self.depth)
            old = self.subscriptions.get(name)
            if old is not None and (old.qos_profile.reliability != qos.reliability
                                    or old.qos_profile.durability != qos.durability):
                self.node.destroy_subscription(old)
                del self.subscriptions[name]
            if name not in self.subscriptions:
                self._subscribe(name, cls, qos, early=False)
            self.out.put(("topic", TopicInfo(name=name, msgtype=types[0],
                                             type_hash=str(publishers[0].topic_type_hash),
                                             offered_qos_profiles=offers)))
            self.final.add(name)

    def _subscribe(self, name: str, cls: type, qos: Any, *, early: bool) -> None:
        self.subscriptions[name] = self.node.create_subscription(
            cls, name, self._callback(name, early=early), qos, raw=True)
        print(f"auv-record: recording {name} [{cls.__module__.split('.')[0]}/msg/"
              f"{cls.__name__}] {qos.reliability.name.lower()}/{qos.durability.name.lower()}"
              f"{' (before its publisher)' if early else ''}", flush=True)

    def _callback(self, name: str, *, early: bool) -> Any:
        put = self.out.put
        clock = self.node.get_clock()
        now = (lambda: clock.now().nanoseconds) if self.stamp_with_node_clock else time.time_ns
        seen = self.recent.setdefault(name, collections.deque(maxlen=32))
        if early:
            def on_message(data: bytes) -> None:
                self.received += 1
                seen.append(data)
                put((name, now(), data))
            return on_message
        duplicates = list(seen)
        seen.clear()

        def on_new(data: bytes) -> None:
            if duplicates and data in duplicates:  # re-delivered by a latched publisher
                duplicates.remove(data)
                return
            self.received += 1
            put((name, now(), data))
        return on_new


def _writer_loop(writer: BagWriter, items: queue.SimpleQueue, flush_interval: float,
                 errors: list[BaseException], failed: threading.Event) -> None:
    """Append queued items to the bag until the stop marker; flush every ``flush_interval``.

    Messages of a topic whose publishers are not known yet (early subscription)
    wait in memory until the topic is registered with its offered QoS, or until
    the end, when it is registered without offers.
    """
    last_flush = time.monotonic()
    expected: dict[str, TopicInfo] = {}
    pending: dict[str, list[tuple[int, bytes]]] = {}
    registered: set[str] = set()

    def handle(item: Any) -> None:
        kind = item[0]
        if kind == "expect":
            expected[item[1].name] = item[1]
        elif kind == "topic":
            info = item[1]
            writer.add_topic(info)
            registered.add(info.name)
            for stamp, data in pending.pop(info.name, []):
                writer.write(info.name, stamp, data)
        elif kind in registered:
            writer.write(*item)
        else:
            pending.setdefault(kind, []).append((item[1], item[2]))

    try:
        while True:
            try:
                item = items.get(timeout=0.05)
            except queue.Empty:
                item = None
            while item is not None:
                if item is _STOP:
                    for name in list(pending):
                        handle(("topic", expected[name]))
                    return
                handle(item)
                if time.monotonic() - last_flush >= flush_interval:
                    break
                try:
                    item = items.get_nowait()
                except queue.Empty:
                    item = None
            if time.monotonic() - last_flush >= flush_interval:
                writer.flush()
                last_flush = time.monotonic()
    except (OSError, BagError) as exc:
        errors.append(exc)
        failed.set()


def build_parser() -> argparse.ArgumentParser:
    """Command-line interface of ``auv-record``."""
    parser = argparse.ArgumentParser(
        prog="auv-record", description="Record ROS 2 topics into a rosbag2 MCAP directory.")
    parser.add_argument("directory", type=Path, help="bag directory to create (new or empty)")
    parser.add_argument("--topics", nargs="+", metavar="TOPIC",
                        help="record only these topics (default: all)")
    parser.add_argument("--all", action="store_true",
                        help="record every topic except hidden ones, /rosout, /parameter_events")
    parser.add_argument("--exclude", nargs="+", default=[], metavar="TOPIC",
                        help="topics not to record with --all")
    parser.add_argument("--duration", type=positive_float, metavar="S",
                        help="stop after S seconds (wall time)")
    parser.add_argument("--domain-id", type=domain_id, metavar="N",
                        help="ROS_DOMAIN_ID to record on (default: the environment's)")
    parser.add_argument("--use-sim-time", action="store_true",
                        help="stamp messages with /clock time instead of wall time")
    parser.add_argument("--queue-depth", type=int, default=1000, metavar="N",
                        help="subscription history depth per topic (default 1000)")
    parser.add_argument("--chunk-size", type=int, default=64 * 1024, metavar="BYTES",
                        help="MCAP chunk size (default 65536)")
    parser.add_argument("--flush-interval", type=positive_float, default=0.2, metavar="S",
                        help="seconds between chunk flushes / metadata.yaml updates (0.2)")
    parser.add_argument("--compression", choices=("none", "lz4"), default="none",
                        help="MCAP chunk compression (default none)")
    parser.add_argument("--min-free-mb", type=float, default=64.0, metavar="MB",
                        help="refuse to start with less free disk space (default 64)")
    return parser


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of ``auv-record``; returns the process exit code."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from rclpy.signals import SignalHandlerOptions

    argv = list(sys.argv[1:] if args is None else args)
    opts, ros_args = build_parser().parse_known_args(argv)
    if opts.topics and opts.all:
        print("error: use either --topics or --all", file=sys.stderr)
        return 2
    if opts.queue_depth < 1 or opts.chunk_size < 1024:
        print("error: --queue-depth must be >= 1 and --chunk-size >= 1024", file=sys.stderr)
        return 2
    if opts.domain_id is not None:
        os.environ["ROS_DOMAIN_ID"] = str(opts.domain_id)
    writer = BagWriter(opts.directory, chunk_size=opts.chunk_size,
                       compression=opts.compression,
                       min_free_bytes=int(opts.min_free_mb * 1e6),
                       metadata_interval=max(opts.flush_interval, 0.5))
    try:
        check_target(opts.directory, min_free_bytes=writer.min_free_bytes)
        writer.open()
    except (BagError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2

    stop = threading.Event()
    failed = threading.Event()

    def on_signal(signum: int, _frame: object) -> None:
        stop.set()

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)

    items: queue.SimpleQueue = queue.SimpleQueue()
    errors: list[BaseException] = []
    thread = threading.Thread(target=_writer_loop, name="bag-writer",
                              args=(writer, items, opts.flush_interval, errors, failed),
                              daemon=True)
    thread.start()
    context = rclpy.Context()
    rclpy.init(args=["auv-record", *ros_args], context=context,
               signal_handler_options=SignalHandlerOptions.NO)
    node = Node(f"auv_recorder_{os.getpid()}", context=context,
                parameter_overrides=[Parameter("use_sim_time", Parameter.Type.BOOL,
                                               bool(opts.use_sim_time))])
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    recorder = Recorder(node, items, topics=opts.topics, exclude=[*DEFAULT_EXCLUDED,
                                                                  *opts.exclude],
                        depth=opts.queue_depth, stamp_with_node_clock=opts.use_sim_time)
    print(f"auv-record: writing {writer.path}", flush=True)
    deadline = time.monotonic() + opts.duration if opts.duration else None
    try:
        while not stop.is_set() and not failed.is_set():
            executor.spin_once(timeout_sec=0.05)
            if deadline is not None and time.monotonic() >= deadline:
                break
        # take what DDS still holds: spin until 0.2 s pass without a message (at most 2 s)
        quiet_since, seen, end = time.monotonic(), recorder.received, time.monotonic() + 2.0
        while not failed.is_set() and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.02)
            if recorder.received != seen:
                seen, quiet_since = recorder.received, time.monotonic()
            elif time.monotonic() - quiet_since > 0.2:
                break
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
        items.put(_STOP)
        thread.join()
        code = 0
        try:
            writer.close()
        except (OSError, BagError) as exc:
            errors.append(exc)
        if errors:
            print(f"error: recording stopped: {errors[0]}", file=sys.stderr)
            code = 1
        counts = writer.counts()
        print(f"auv-record: closed {writer.path}: {sum(counts.values())} messages on "
              f"{len(counts)} topics", flush=True)
    return code


if __name__ == "__main__":
    sys.exit(main())
