"""Reading and writing rosbag2 directories (MCAP storage, ``metadata.yaml`` version 9).

A bag is a directory holding ``metadata.yaml`` and one MCAP file
``<dir name>_0.mcap`` (profile ``ros2``, schemas ``ros2msg``, messages ``cdr``),
laid out as rosbag2 on ROS 2 Jazzy writes it, so ``ros2 bag info`` and
``ros2 bag play`` open it. Everything here is plain Python on top of the
``mcap`` and ``rosbags`` libraries; no ROS runtime is needed.

Crash safety: :class:`BagWriter` closes MCAP chunks small and often
(:meth:`BagWriter.flush`) and rewrites ``metadata.yaml`` atomically on each
flush, so a killed writer leaves a directory that is a valid bag up to its
last flushed chunk. :class:`BagReader` reads such a truncated file in its
default non-strict mode (it stops at the last complete record) and
:func:`recover_bag` rewrites it into a complete, indexed bag.
"""

from __future__ import annotations

import io
import os
import shutil
import struct
import tempfile
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

import yaml
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

BAG_VERSION = 9
ROS_DISTRO = "jazzy"
STORAGE_IDENTIFIER = "mcap"
MCAP_PROFILE = "ros2"
SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"
METADATA_FILE = "metadata.yaml"

#: rmw's infinite duration (``RMW_DURATION_INFINITE`` = INT64_MAX ns) as rosbag2 writes it.
INFINITE_NS = 2**63 - 1

_MAGIC = b"\x89MCAP0\r\n"
_COMPRESSIONS = {"none": CompressionType.NONE, "lz4": CompressionType.LZ4}


class BagError(Exception):
    """A bag cannot be written or read; the message names the path or topic at fault."""


def _library() -> str:
    try:
        return f"auv-stack {version('auv-stack')} (mcap {version('mcap')})"
    except PackageNotFoundError:
        return "auv-stack"


# ----------------------------------------------------------------------- QoS
@dataclass(frozen=True)
class QosRecord:
    """One offered QoS profile as ``metadata.yaml`` v9 stores it (rmw policy names).

    Durations are integer nanoseconds; :data:`INFINITE_NS` means infinite.
    """

    history: str = "keep_last"
    depth: int = 10
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline_ns: int = INFINITE_NS
    lifespan_ns: int = INFINITE_NS
    liveliness: str = "automatic"
    liveliness_lease_duration_ns: int = INFINITE_NS
    avoid_ros_namespace_conventions: bool = False

    def to_dict(self) -> dict[str, Any]:
        """The mapping written under ``offered_qos_profiles`` (``sec``/``nsec`` durations)."""

        def dur(ns: int) -> dict[str, int]:
            sec, nsec = divmod(int(ns), 1_000_000_000)
            return {"sec": sec, "nsec": nsec}

        return {
            "history": self.history,
            "depth": int(self.depth),
            "reliability": self.reliability,
            "durability": self.durability,
            "deadline": dur(self.deadline_ns),
            "lifespan": dur(self.lifespan_ns),
            "liveliness": self.liveliness,
            "liveliness_lease_duration": dur(self.liveliness_lease_duration_ns),
            "avoid_ros_namespace_conventions": bool(self.avoid_ros_namespace_conventions),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> QosRecord:
        """Parse one profile; integer policies (older bags) map to rmw names."""
        names = {
            "history": ["system_default", "keep_last", "keep_all", "unknown"],
            "reliability": ["system_default", "reliable", "best_effort", "unknown",
                            "best_available"],
            "durability": ["system_default", "transient_local", "volatile", "unknown",
                           "best_available"],
            "liveliness": ["system_default", "automatic", "manual_by_node", "manual_by_topic",
                           "unknown", "best_available"],
        }

        def policy(key: str) -> str:
            value = data.get(key, "unknown")
            if isinstance(value, int):
                table = names[key]
                return table[value] if 0 <= value < len(table) else "unknown"
            return str(value).lower()

        def dur(key: str) -> int:
            value = data.get(key) or {}
            return int(value.get("sec", 0)) * 1_000_000_000 + int(value.get("nsec", 0))

        return cls(
            history=policy("history"),
            depth=int(data.get("depth", 0)),
            reliability=policy("reliability"),
            durability=policy("durability"),
            deadline_ns=dur("deadline"),
            lifespan_ns=dur("lifespan"),
            liveliness=policy("liveliness"),
            liveliness_lease_duration_ns=dur("liveliness_lease_duration"),
            avoid_ros_namespace_conventions=bool(data.get("avoid_ros_namespace_conventions",
                                                          False)),
        )


def dump_qos_profiles(profiles: Sequence[QosRecord]) -> str:
    """The YAML text of a profile list, as stored in an MCAP channel's metadata."""
    return yaml.safe_dump([p.to_dict() for p in profiles], sort_keys=False).strip()


def load_qos_profiles(value: str | Sequence[Mapping[str, Any]] | None) -> tuple[QosRecord, ...]:
    """Profiles from ``metadata.yaml`` (a list) or from MCAP channel metadata (YAML text)."""
    if not value:
        return ()
    items = yaml.safe_load(value) if isinstance(value, str) else value
    return tuple(QosRecord.from_dict(item) for item in items or ())


# ------------------------------------------------------------------ topics
@dataclass(frozen=True)
class TopicInfo:
    """A topic of a bag: name, type, RIHS01 type hash, offered QoS, message count."""

    name: str
    msgtype: str
    type_hash: str = ""
    offered_qos_profiles: tuple[QosRecord, ...] = ()
    serialization_format: str = MESSAGE_ENCODING
    message_count: int = 0

    def metadata_entry(self) -> dict[str, Any]:
        """This topic's entry of ``topics_with_message_count`` in ``metadata.yaml``."""
        return {
            "topic_metadata": {
                "name": self.name,
                "type": self.msgtype,
                "serialization_format": self.serialization_format,
                "offered_qos_profiles": [q.to_dict() for q in self.offered_qos_profiles],
                "type_description_hash": self.type_hash,
            },
            "message_count": int(self.message_count),
        }


@dataclass(frozen=True)
class RawMessage:
    """One recorded message: topic, receive time (ns since epoch) and CDR bytes."""

    topic: str
    log_time_ns: int
    data: bytes


# ------------------------------------------------------------ type support
_TYPESTORE: Any = None


def typestore() -> Any:
    """The rosbags typestore of ROS 2 Jazzy (shared, extended with types found on disk)."""
    global _TYPESTORE
    if _TYPESTORE is None:
        from rosbags.typesys import Stores, get_typestore

        _TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
    return _TYPESTORE


def _share_dirs() -> list[Path]:
    dirs = [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)
            if p]
    import sys

    dirs.append(Path(sys.prefix) / "share")
    return dirs


_PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
               "int32", "uint32", "int64", "uint64", "string", "wstring"}


def _msg_dependencies(text: str, package: str) -> list[str]:
    """``pkg/msg/Type`` names a ``.msg`` text refers to (fields only, not constants)."""
    deps = []
    for line in text.splitlines():
        parts = line.split("#", 1)[0].split()
        if len(parts) < 2:
            continue
        base = parts[0].split("[", 1)[0].split("<=", 1)[0]
        if base in _PRIMITIVES:
            continue
        pkg, _, typ = base.rpartition("/")
        deps.append(f"{pkg or package}/msg/{typ}")
    return deps


def _register_from_share(msgtype: str) -> None:
    """Add ``pkg/msg/Type`` (and the types it uses) to the typestore from its ``.msg`` file."""
    from rosbags.typesys import get_types_from_msg

    store = typestore()
    found: dict[str, Any] = {}
    pending = [msgtype]
    while pending:
        name = pending.pop()
        if name in store.types or name in found:
            continue
        pkg, _, typ = name.split("/")
        for share in _share_dirs():
            path = share / pkg / "msg" / f"{typ}.msg"
            if path.exists():
                text = path.read_text()
                break
        else:
            raise BagError(f"message type {name} is unknown: no {pkg}/msg/{typ}.msg found")
        found.update(get_types_from_msg(text, name))
        pending.extend(_msg_dependencies(text, pkg))
    store.register(found)


def ensure_type(msgtype: str) -> None:
    """Make sure the typestore knows ``msgtype`` (``pkg/msg/Type``)."""
    if msgtype.count("/") != 2:
        raise BagError(f"message type '{msgtype}' is not of the form pkg/msg/Type")
    if msgtype not in typestore().types:
        _register_from_share(msgtype)


def message_definition(msgtype: str) -> tuple[str, str]:
    """``(ros2msg definition text, RIHS01 hash)`` of a message type."""
    ensure_type(msgtype)
    store = typestore()
    text, _ = store.generate_msgdef(msgtype, ros_version=2)
    return text, store.hash_rihs01(msgtype)


def register_schema(name: str, encoding: str, text: str) -> None:
    """Teach the typestore a type from a bag's schema record (for types not on disk)."""
    from rosbags.typesys import get_types_from_msg

    store = typestore()
    if name in store.types or encoding != SCHEMA_ENCODING:
        return
    types: dict[str, Any] = {}
    parts = text.split("=" * 80 + "\n")
    types.update(get_types_from_msg(parts[0], name))
    for part in parts[1:]:
        header, _, body = part.partition("\n")
        if header.startswith("MSG: "):
            sub = header[5:].strip()
            if sub.count("/") == 1:
                pkg, typ = sub.split("/")
                sub = f"{pkg}/msg/{typ}"
            types.update(get_types_from_msg(body, sub))
    store.register({k: v for k, v in types.items() if k not in store.types})


def deserialize(data: bytes, msgtype: str) -> Any:
    """Decode CDR bytes into a message object with the ROS field names.

    Trailing bytes after the message are accepted: rmw_fastrtps pads some
    serialized messages (e.g. a JointState with empty arrays) beyond their
    end, which the rosbags decoder alone would refuse as a size mismatch.
    """
    ensure_type(msgtype)
    store = typestore()
    if len(data) < 4 or data[0] != 0 or data[1] not in (0, 1):
        raise BagError(f"{msgtype}: payload is not CDR (header {bytes(data[:4]).hex()})")
    msgdef = store.get_msgdef(msgtype)
    decode = msgdef.deserialize_cdr_le if data[1] else msgdef.deserialize_cdr_be
    try:
        message, _ = decode(memoryview(data)[4:], 0, msgdef.cls, store)
    except (struct.error, UnicodeDecodeError, ValueError, IndexError) as exc:
        raise BagError(f"cannot decode a {msgtype} message: {exc}") from exc
    return message


def serialize(message: Any, msgtype: str) -> bytes:
    """Encode a rosbags message object as CDR bytes."""
    ensure_type(msgtype)
    return bytes(typestore().serialize_cdr(message, msgtype))


# ------------------------------------------------------------------ writer
def check_target(path: str | Path, *, min_free_bytes: int = 0) -> Path:
    """Refuse a bag path that cannot become a new bag; return it as a Path.

    Raises :class:`BagError` if ``path`` exists and is not an empty directory,
    if the nearest existing parent is not a writable directory, or if fewer
    than ``min_free_bytes`` are free on its file system.
    """
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise BagError(f"bag path {path} exists and is not a directory")
        if any(path.iterdir()):
            raise BagError(f"bag directory {path} exists and is not empty; "
                           "choose a new directory")
    parent = path if path.exists() else path.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise BagError(f"cannot write bag {path}: {parent} is not a writable directory")
    try:  # permissions alone do not show a read-only mount (or root's view of one)
        with tempfile.TemporaryFile(dir=parent):
            pass
    except OSError as exc:
        raise BagError(f"cannot write bag {path}: {parent} is not writable "
                       f"({exc.strerror or exc})") from exc
    free = shutil.disk_usage(parent).free
    if free < min_free_bytes:
        raise BagError(f"cannot write bag {path}: only {free / 1e6:.1f} MB free on its file "
                       f"system, {min_free_bytes / 1e6:.1f} MB required")
    return path


@dataclass
class _Topic:
    info: TopicInfo
    channel_id: int
    count: int = 0


@dataclass
class BagWriter:
    """Write a rosbag2 (v9, MCAP) directory message by message.

    Parameters
    ----------
    path : directory to create (it must not exist or be empty).
    chunk_size : MCAP chunk size in bytes; a chunk is closed (and readable
        after a crash) when it grows past this or on :meth:`flush`.
    compression : ``"none"`` or ``"lz4"`` chunk compression.
    min_free_bytes : refuse to start (and stop writing) below this free space.
    metadata_interval : seconds between ``metadata.yaml`` rewrites on flush.
    file_name : MCAP file name (default ``<dir name>_0.mcap``, as rosbag2 names it).
    """

    path: Path
    chunk_size: int = 64 * 1024
    compression: str = "none"
    min_free_bytes: int = 16 * 1024 * 1024
    metadata_interval: float = 1.0
    file_name: str = ""
    _topics: dict[str, _Topic] = field(default_factory=dict, init=False)
    _schemas: dict[str, int] = field(default_factory=dict, init=False)
    _mcap: McapWriter | None = field(default=None, init=False)
    _stream: Any = field(default=None, init=False)
    _start_ns: int | None = field(default=None, init=False)
    _end_ns: int = field(default=0, init=False)
    _last_metadata: float = field(default=0.0, init=False)
    _bytes: int = field(default=0, init=False)
    closed: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        self.path = Path(self.path)
        if self.compression not in _COMPRESSIONS:
            raise BagError(f"compression '{self.compression}' is not one of "
                           f"{sorted(_COMPRESSIONS)}")
        if self.chunk_size <= 0:
            raise BagError(f"chunk_size must be positive, got {self.chunk_size}")

    @property
    def mcap_path(self) -> Path:
        """The MCAP file inside the bag directory."""
        return self.path / (self.file_name or f"{self.path.name}_0.mcap")

    @property
    def message_count(self) -> int:
        """Messages written so far (all topics)."""
        return sum(t.count for t in self._topics.values())

    @property
    def bytes_written(self) -> int:
        """Payload bytes written so far."""
        return self._bytes

    def counts(self) -> dict[str, int]:
        """Messages written so far per topic."""
        return {name: t.count for name, t in self._topics.items()}

    def open(self) -> BagWriter:
        """Create the directory, the MCAP file and a first ``metadata.yaml``."""
        check_target(self.path, min_free_bytes=self.min_free_bytes)
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            self._stream = open(self.mcap_path, "xb")  # noqa: SIM115 - closed in close()
        except OSError as exc:
            raise BagError(f"cannot create bag {self.path}: {exc.strerror or exc}") from exc
        self._mcap = McapWriter(self._stream, chunk_size=self.chunk_size,
                                compression=_COMPRESSIONS[self.compression])
        self._mcap.start(profile=MCAP_PROFILE, library=_library())
        self._stream.flush()
        self.write_metadata()
        return self

    def __enter__(self) -> BagWriter:
        return self.open() if self._mcap is None else self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def add_topic(self, info: TopicInfo, *, msgdef: str | None = None) -> TopicInfo:
        """Register a topic (its schema is added once per type); returns the stored info.

        Without ``msgdef`` the definition and, if ``info.type_hash`` is empty,
        the RIHS01 hash come from the Jazzy type store.
        """
        if self._mcap is None:
            raise BagError(f"bag {self.path} is not open")
        if info.name in self._topics:
            raise BagError(f"topic {info.name} is already in bag {self.path}")
        type_hash = info.type_hash
        if msgdef is None:
            msgdef, computed = message_definition(info.msgtype)
            type_hash = type_hash or computed
        if info.msgtype not in self._schemas:
            self._schemas[info.msgtype] = self._mcap.register_schema(
                info.msgtype, SCHEMA_ENCODING, msgdef.encode())
        channel = self._mcap.register_channel(
            info.name, info.serialization_format, self._schemas[info.msgtype],
            {"offered_qos_profiles": dump_qos_profiles(info.offered_qos_profiles),
             "topic_type_hash": type_hash})
        stored = replace(info, type_hash=type_hash, message_count=0)
        self._topics[info.name] = _Topic(stored, channel)
        return stored

    def write(self, topic: str, log_time_ns: int, data: bytes) -> None:
        """Append one serialized message received at ``log_time_ns``."""
        entry = self._topics.get(topic)
        if entry is None or self._mcap is None:
            raise BagError(f"topic {topic} is not registered in bag {self.path}")
        self._mcap.add_message(entry.channel_id, log_time=log_time_ns, data=data,
                               publish_time=log_time_ns, sequence=entry.count)
        entry.count += 1
        self._bytes += len(data)
        if self._start_ns is None or log_time_ns < self._start_ns:
            self._start_ns = log_time_ns
        self._end_ns = max(self._end_ns, log_time_ns)

    def flush(self, *, metadata: bool | None = None) -> None:
        """Close the open chunk, push it to the OS and (rate-limited) rewrite metadata.yaml."""
        if self._mcap is None:
            return
        self._mcap.flush()
        now = time.monotonic()
        if metadata or (metadata is None and now - self._last_metadata >= self.metadata_interval):
            self.write_metadata()
            free = shutil.disk_usage(self.path).free
            if free < self.min_free_bytes // 4:
                raise BagError(f"bag {self.path}: file system nearly full "
                               f"({free / 1e6:.1f} MB free)")

    def _bagfile_information(self) -> dict[str, Any]:
        start = self._start_ns or 0
        duration = max(0, self._end_ns - start) if self._start_ns is not None else 0
        count = self.message_count
        name = self.mcap_path.name
        topics = [replace(t.info, message_count=t.count) for t in self._topics.values()]
        return {
            "version": BAG_VERSION,
            "storage_identifier": STORAGE_IDENTIFIER,
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [t.metadata_entry() for t in topics],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [name],
            "files": [{"path": name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": count}],
            "custom_data": None,
            "ros_distro": ROS_DISTRO,
        }

    def write_metadata(self) -> None:
        """Atomically (re)write ``metadata.yaml`` with the counts written so far."""
        text = yaml.safe_dump({"rosbag2_bagfile_information": self._bagfile_information()},
                              sort_keys=False)
        tmp = self.path / f".{METADATA_FILE}.tmp"
        tmp.write_text(text)
        os.replace(tmp, self.path / METADATA_FILE)
        self._last_metadata = time.monotonic()

    def close(self) -> None:
        """Finish the MCAP file (summary, indexes, rosbag2 metadata) and metadata.yaml."""
        if self._mcap is None or self.closed:
            return
        info = yaml.safe_dump(self._bagfile_information(), sort_keys=False)
        self._mcap.add_metadata("rosbag2", {"serialized_metadata": info,
                                            "ROS_DISTRO": ROS_DISTRO})
        self._mcap.finish()
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._stream.close()
        self.write_metadata()
        self.closed = True
        self._mcap = None


# ------------------------------------------------------------------ reader
class _Prefix(io.RawIOBase):
    """A read-only view of the first ``limit`` bytes of a binary file."""

    def __init__(self, handle: Any, limit: int) -> None:
        self._handle = handle
        self._left = limit

    def readable(self) -> bool:
        return True

    def readinto(self, buffer: Any) -> int:
        n = min(len(buffer), self._left)
        if n <= 0:
            return 0
        data = self._handle.read(n)
        buffer[: len(data)] = data
        self._left -= len(data)
        return len(data)


def _complete_prefix(handle: Any, size: int) -> tuple[int, bool]:
    """Length of the file's prefix made of whole records, and whether it ends with a footer."""
    handle.seek(0)
    if handle.read(len(_MAGIC)) != _MAGIC:
        raise BagError(f"{getattr(handle, 'name', 'file')} is not an MCAP file (bad magic)")
    pos = len(_MAGIC)
    while pos + 9 <= size:
        handle.seek(pos)
        opcode, length = struct.unpack("<BQ", handle.read(9))
        end = pos + 9 + length
        if end > size:
            break
        if opcode == Opcode.FOOTER:
            return min(end + len(_MAGIC), size), end + len(_MAGIC) <= size
        pos = end
    return pos, False


class BagReader:
    """Read a rosbag2 MCAP directory (or a single ``.mcap`` file).

    ``strict=False`` (the default) accepts a file cut short by a crash and
    yields every message of its complete chunks; ``strict=True`` raises
    :class:`BagError` unless the file has its summary and footer.
    ``complete`` tells which case was found.
    """

    def __init__(self, path: str | Path, *, strict: bool = False) -> None:
        self.path = Path(path)
        self.strict = strict
        if not self.path.exists():
            raise BagError(f"bag {self.path} does not exist")
        self.metadata: dict[str, Any] | None = None
        meta = self.path / METADATA_FILE if self.path.is_dir() else None
        if meta is not None and meta.exists():
            loaded = yaml.safe_load(meta.read_text()) or {}
            self.metadata = loaded.get("rosbag2_bagfile_information")
            if self.metadata is None:
                raise BagError(f"{meta} has no rosbag2_bagfile_information")
        self.files = self._files()
        self.header_profile = ""
        self.schemas: dict[str, tuple[str, str]] = {}
        self.mcap_metadata: dict[str, dict[str, str]] = {}
        self.complete = True
        self._topics: dict[str, TopicInfo] | None = None

    def _files(self) -> list[Path]:
        if self.path.is_file():
            return [self.path]
        if self.metadata is not None:
            if self.metadata.get("storage_identifier") != STORAGE_IDENTIFIER:
                raise BagError(f"bag {self.path} uses storage "
                               f"'{self.metadata.get('storage_identifier')}', not mcap")
            files = [self.path / p for p in self.metadata.get("relative_file_paths", [])]
            if files and all(f.exists() for f in files):
                return files
        files = sorted(self.path.glob("*.mcap"))
        if not files:
            raise BagError(f"bag {self.path} holds no .mcap file")
        return files

    def _records(self, path: Path) -> Iterator[Any]:
        size = path.stat().st_size
        with open(path, "rb") as handle:
            prefix, has_footer = _complete_prefix(handle, size)
            if not has_footer:
                self.complete = False
                if self.strict:
                    raise BagError(f"{path} is truncated at byte {prefix} of {size} "
                                   "(no summary); read it with strict=False or recover_bag()")
            handle.seek(0)
            stream = io.BufferedReader(_Prefix(handle, prefix))
            reader = StreamReader(stream, validate_crcs=True, skip_magic=not has_footer)
            if not has_footer:
                stream.read(len(_MAGIC))
            try:
                yield from reader.records
            except (McapError, struct.error, EOFError) as exc:
                if has_footer:
                    raise BagError(f"{path} is corrupt: {exc}") from exc

    def _scan(self, topics: set[str] | None) -> Iterator[RawMessage]:
        for path in self.files:
            channels: dict[int, Channel] = {}
            schemas: dict[int, Schema] = {}
            for record in self._records(path):
                if isinstance(record, Message):
                    channel = channels.get(record.channel_id)
                    if channel is None:
                        raise BagError(f"{path}: message on unknown channel {record.channel_id}")
                    if topics is None or channel.topic in topics:
                        yield RawMessage(channel.topic, record.log_time, bytes(record.data))
                elif isinstance(record, Channel):
                    channels[record.id] = record
                    self._channel_seen(record, schemas)
                elif isinstance(record, Schema):
                    schemas[record.id] = record
                    self.schemas[record.name] = (record.encoding, record.data.decode())
                elif isinstance(record, Metadata):
                    self.mcap_metadata[record.name] = dict(record.metadata)
                elif type(record).__name__ == "Header":
                    self.header_profile = record.profile

    def _channel_seen(self, channel: Channel, schemas: Mapping[int, Schema]) -> None:
        if self._topics is None:
            self._topics = {}
        if channel.topic in self._topics:
            return
        schema = schemas.get(channel.schema_id)
        self._topics[channel.topic] = TopicInfo(
            name=channel.topic,
            msgtype=schema.name if schema is not None else "",
            type_hash=channel.metadata.get("topic_type_hash", ""),
            offered_qos_profiles=load_qos_profiles(channel.metadata.get("offered_qos_profiles")),
            serialization_format=channel.message_encoding,
        )

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[RawMessage]:
        """Every message (in file order, which is receive order) of the chosen topics."""
        wanted = set(topics) if topics is not None else None
        yield from self._scan(wanted)

    def topics(self) -> dict[str, TopicInfo]:
        """Topics with their type, hash, QoS and the message count actually readable."""
        counts: dict[str, int] = {}
        for msg in self._scan(None):
            counts[msg.topic] = counts.get(msg.topic, 0) + 1
        return {name: replace(info, message_count=counts.get(name, 0))
                for name, info in (self._topics or {}).items()}

    def deserialize(self, message: RawMessage) -> Any:
        """Decode a message with the type recorded for its topic."""
        if self._topics is None or message.topic not in self._topics:
            raise BagError(f"topic {message.topic} is not in bag {self.path}")
        msgtype = self._topics[message.topic].msgtype
        if msgtype not in typestore().types and msgtype in self.schemas:
            encoding, text = self.schemas[msgtype]
            register_schema(msgtype, encoding, text)
        return deserialize(message.data, msgtype)


def read_streams(path: str | Path, topics: Iterable[str] | None = None
                 ) -> dict[str, list[tuple[int, Any]]]:
    """Per-topic lists of ``(log_time_ns, decoded message)`` of a bag."""
    reader = BagReader(path)
    out: dict[str, list[tuple[int, Any]]] = {}
    for raw in reader.messages(topics):
        out.setdefault(raw.topic, []).append((raw.log_time_ns, reader.deserialize(raw)))
    return out


def recover_bag(path: str | Path) -> dict[str, int]:
    """Rewrite a bag cut short by a crash into a complete, indexed one; return its counts.

    The readable messages (all complete chunks) are copied into a new MCAP
    file with summary and footer, which then replaces the truncated one, and
    ``metadata.yaml`` is rewritten with the true counts.
    """
    path = Path(path)
    reader = BagReader(path)
    tmp = path.parent / f".{path.name}.recover"
    if tmp.exists():
        shutil.rmtree(tmp)
    writer = BagWriter(tmp, file_name=f"{path.name}_0.mcap", min_free_bytes=0,
                       chunk_size=1024 * 1024).open()

    def add(name: str) -> None:
        info = (reader._topics or {})[name]
        _, text = reader.schemas.get(info.msgtype, (SCHEMA_ENCODING, ""))
        writer.add_topic(info, msgdef=text or None)

    for raw in reader.messages():
        if raw.topic not in writer._topics:
            add(raw.topic)
        writer.write(raw.topic, raw.log_time_ns, raw.data)
    for name in reader._topics or {}:
        if name not in writer._topics:
            add(name)
    counts = writer.counts()
    writer.close()
    for old in reader.files:
        old.unlink()
    os.replace(writer.mcap_path, path / writer.mcap_path.name)
    os.replace(tmp / METADATA_FILE, path / METADATA_FILE)
    shutil.rmtree(tmp)
    return counts


def bag_info(path: str | Path) -> dict[str, Any]:
    """A summary like ``ros2 bag info``: duration, counts and types per topic."""
    reader = BagReader(path)
    start = end = None
    counts: dict[str, int] = {}
    for raw in reader.messages():
        counts[raw.topic] = counts.get(raw.topic, 0) + 1
        start = raw.log_time_ns if start is None else min(start, raw.log_time_ns)
        end = raw.log_time_ns if end is None else max(end, raw.log_time_ns)
    topics = reader._topics or {}
    return {
        "path": str(reader.path),
        "complete": reader.complete,
        "message_count": sum(counts.values()),
        "start_ns": start or 0,
        "duration_s": ((end or 0) - (start or 0)) * 1e-9,
        "topics": {name: {"type": info.msgtype, "count": counts.get(name, 0)}
                   for name, info in topics.items()},
    }


def main(args: Sequence[str] | None = None) -> int:
    """``python -m auv_bringup_scripts.bagio info|recover DIR``: summary or repair of a bag."""
    import argparse
    import json
    import sys

    parser = argparse.ArgumentParser(prog="python -m auv_bringup_scripts.bagio",
                                     description="Inspect or repair a rosbag2 MCAP bag.")
    parser.add_argument("command", choices=("info", "recover"))
    parser.add_argument("directory", type=Path)
    opts = parser.parse_args(args)
    try:
        if opts.command == "info":
            print(json.dumps(bag_info(opts.directory), indent=2))
        else:
            counts = recover_bag(opts.directory)
            print(f"recovered {sum(counts.values())} messages on {len(counts)} topics")
    except (BagError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
