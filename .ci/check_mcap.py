#!/usr/bin/env python3
"""Independent reader of trackdyn MCAP logs, run by CI.

Usage:
    python3 .ci/check_mcap.py LOG.mcap [--summary LOG.summary.json] [--expect-status completed]
                              [--layout viewer/foxglove_layout.json] [--pymcap-cli CMD] [-v]

Reads LOG.mcap with the Python `mcap` library (not trackdyn's own reader) and checks it
against the channel contract in the project's CLI notes:

* the file is finished: it has a footer and a summary section with statistics;
* every message decodes completely: JSON channels are parsed (strict JSON: no NaN or
  Infinity) and validated against their channel's JSON Schema; protobuf channels are
  decoded with `mcap_protobuf`'s DecoderFactory from the FileDescriptorSet in the file, and
  must carry a `foxglove.*` schema and no fields unknown to that schema;
* log times are strictly increasing per channel on /tf and the JSON channels, and
  non-decreasing elsewhere (/scene, /road and /log only warn);
* log time is simulation time: publish_time == log_time, and a JSON message's "t" equals
  its log time;
* message counts and the time range match the summary statistics;
* the expected topics exist with the expected schemas;
* optionally, LOG.summary.json has the documented keys (and the expected status);
* optionally (--layout), every topic and Plot path of a Foxglove layout resolves in the log;
* optionally (--ride), the ride records: the `trackdyn.ride` metadata (ride start, steady
  start, teeth), the `road_profile.csv` attachment (x_m,z_left_m,z_right_m, x increasing),
  the `modal.json` attachment (modal instants in the `modal` JSON shape, docs/src/reference/outputs.md), a ride block in
  the summary, and /drive's target speed reached;
* finally the MCAP structure is linted with `pymcap-cli doctor`.

Prints a per-topic table, every failure and warning, and closes with a line
`N passed, M failed`. Exits 0 only if every check passed, 1 if any failed, 2 on usage
errors (missing file, missing Python packages).

Requirements: pip install -r .ci/requirements-mcap.txt
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import zlib
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional

try:
    import jsonschema
    from google.protobuf.unknown_fields import UnknownFieldSet
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory
except ImportError as exc:  # pragma: no cover - depends on the environment
    # Module names differ from the pip names (google.protobuf is `protobuf`, ...).
    PIP_NAMES = {"google": "protobuf", "mcap_protobuf": "mcap-protobuf-support"}
    top = (exc.name or "?").split(".")[0]
    print(
        f"check_mcap: cannot import {exc.name!r} (pip package {PIP_NAMES.get(top, top)!r}). "
        "Install the checker's requirements: pip install -r .ci/requirements-mcap.txt",
        file=sys.stderr,
    )
    print("0 passed, 1 failed")
    sys.exit(2)


# --------------------------------------------------------------------------------------
# The channel contract (the MCAP channel table of the CLI notes).
# --------------------------------------------------------------------------------------

# topic -> (schema name or None for "any", schema encoding, message encoding)
REQUIRED_TOPICS: dict[str, tuple[Optional[str], str, str]] = {
    "/tf": ("foxglove.FrameTransforms", "protobuf", "protobuf"),
    "/scene": ("foxglove.SceneUpdate", "protobuf", "protobuf"),
    "/vehicle/hull": (None, "jsonschema", "json"),
    "/track/spans": (None, "jsonschema", "json"),
    "/wheels": (None, "jsonschema", "json"),
    "/run": (None, "jsonschema", "json"),
    "/log": ("foxglove.Log", "protobuf", "protobuf"),
}
OPTIONAL_TOPICS: dict[str, tuple[Optional[str], str, str]] = {
    "/road": ("foxglove.SceneUpdate", "protobuf", "protobuf"),
    "/drive": (None, "jsonschema", "json"),
}

# Channels whose log times only need to be non-decreasing, and where even a decrease is
# only a warning (scene updates and log lines are event-like, not sampled).
RELAXED_ORDER_TOPICS = {"/scene", "/road", "/log"}

# Keys that `trackdyn run` writes into <name>.summary.json (CLI notes, "run").
SUMMARY_KEYS = ["scenario", "run_id", "status", "message", "t_end", "steps", "dt", "wall_s",
                "real_time_factor", "mcap"]
SUMMARY_NUMERIC_KEYS = ["t_end", "steps", "dt", "wall_s", "real_time_factor"]

# Tolerance between a JSON message's "t" (seconds) and its log time (nanoseconds).
T_FIELD_TOLERANCE_S = 1e-6

NS_PER_S = 1e9

# The magic bytes that open and close every MCAP file.
MCAP_MAGIC = b"\x89MCAP0\r\n"


# --------------------------------------------------------------------------------------
# Result bookkeeping
# --------------------------------------------------------------------------------------

class Report:
    """Collects check results and warnings, and prints them compactly."""

    def __init__(self, verbose: bool) -> None:
        self.verbose = verbose
        self.passed = 0
        self.failed = 0
        self.lines: list[str] = []  # FAIL / WARN (and PASS with --verbose), in order

    def check(self, ok: bool, name: str, why: str = "", info: str = "") -> bool:
        """Records one check: `why` explains a failure, `info` annotates a pass.

        Returns `ok` so callers can chain on it.
        """
        if ok:
            self.passed += 1
            if self.verbose:
                self.lines.append(f"PASS {name}" + (f": {info}" if info else ""))
        else:
            self.failed += 1
            self.lines.append(f"FAIL {name}" + (f": {why}" if why else ""))
        return ok

    def warn(self, text: str) -> None:
        self.lines.append(f"WARN {text}")

    def flush(self) -> None:
        for line in self.lines:
            print(line)
        self.lines.clear()


@dataclass
class ChannelStats:
    """What one pass over the messages observed on one channel."""

    topic: str
    schema_name: str
    schema_encoding: str
    message_encoding: str
    count: int = 0
    first_ns: Optional[int] = None
    last_ns: Optional[int] = None
    decode_errors: int = 0
    first_decode_error: str = ""
    validation_errors: int = 0
    first_validation_error: str = ""
    order_violations: int = 0
    first_order_violation: str = ""
    publish_mismatches: int = 0
    first_publish_mismatch: str = ""
    t_mismatches: int = 0
    first_t_mismatch: str = ""
    unknown_field_msgs: int = 0
    first_unknown_field: str = ""
    decoder: Optional[Callable[[bytes], Any]] = None
    decoder_error: str = ""
    validator: Any = None
    extra: dict[str, Any] = field(default_factory=dict)


def fmt_time(ns: Optional[int]) -> str:
    return "-" if ns is None else f"{ns / NS_PER_S:.6f}"


def at(topic: str, log_time: int, index: int) -> str:
    """Locates a message for error messages."""
    return f"{topic} message #{index} (log time {log_time / NS_PER_S:.9f} s)"


# --------------------------------------------------------------------------------------
# Decoding helpers
# --------------------------------------------------------------------------------------

def _reject_constant(name: str) -> Any:
    # Python's json accepts NaN/Infinity, which are not JSON; serde_json never writes them.
    raise ValueError(f"non-JSON constant {name}")


def decode_json(data: bytes) -> Any:
    """Strict JSON decoding of one message payload."""
    return json.loads(data.decode("utf-8"), parse_constant=_reject_constant)


def make_json_validator(schema_data: bytes) -> Any:
    """Builds a validator for a channel's JSON Schema (dialect from `$schema`, else Draft 7).

    Raises ValueError / jsonschema.SchemaError if the schema itself is not valid.
    """
    schema = decode_json(schema_data)
    if not isinstance(schema, (dict, bool)):
        raise ValueError(f"schema is a JSON {type(schema).__name__}, not an object")
    cls = jsonschema.validators.validator_for(schema, default=jsonschema.Draft7Validator)
    cls.check_schema(schema)
    return cls(schema)


def _is_repeated(fd: Any) -> bool:
    # protobuf >= 5 has FieldDescriptor.is_repeated; `label` is gone in protobuf 7.
    if hasattr(fd, "is_repeated"):
        return bool(fd.is_repeated)
    return fd.label == fd.LABEL_REPEATED


def first_unknown_field(msg: Any, path: str = "") -> Optional[str]:
    """Returns the path of the first protobuf field the schema does not know, if any.

    Unknown fields mean the bytes were encoded with a different definition than the
    FileDescriptorSet stored in the file, i.e. the schema does not describe the data.
    """
    unknown = UnknownFieldSet(msg)
    if len(unknown):
        return f"{path or '<root>'} (field number {unknown[0].field_number})"
    for fd, value in msg.ListFields():
        if fd.message_type is None:
            continue  # scalar, string, bytes or enum
        if fd.message_type.GetOptions().map_entry:
            value_fd = fd.message_type.fields_by_name["value"]
            subs = list(value.items()) if value_fd.message_type is not None else []
        elif _is_repeated(fd):
            subs = list(enumerate(value))
        else:
            subs = [(None, value)]
        for key, sub in subs:
            found = first_unknown_field(
                sub, f"{path}.{fd.name}" + ("" if key is None else f"[{key}]"))
            if found:
                return found
    return None


# --------------------------------------------------------------------------------------
# The checks
# --------------------------------------------------------------------------------------

def check_channel_contract(rep: Report, channels: dict[int, ChannelStats]) -> None:
    """Expected topics exist, carry messages, and have the documented schema/encodings."""
    by_topic: dict[str, list[ChannelStats]] = {}
    for ch in channels.values():
        by_topic.setdefault(ch.topic, []).append(ch)
    for topic, chs in by_topic.items():
        rep.check(len(chs) == 1, f"topic {topic} unique",
                  f"{len(chs)} channels share this topic")

    def expect(topic: str, spec: tuple[Optional[str], str, str], required: bool) -> None:
        chs = by_topic.get(topic)
        if not chs:
            if required:
                rep.check(False, f"topic {topic} present", "no such channel in the summary")
            else:
                rep.warn(f"optional topic {topic} is absent")
            return
        ch = chs[0]
        name, schema_enc, msg_enc = spec
        problems = []
        if ch.message_encoding != msg_enc:
            problems.append(f"message encoding {ch.message_encoding!r}, expected {msg_enc!r}")
        if ch.schema_encoding != schema_enc:
            problems.append(f"schema encoding {ch.schema_encoding or '<no schema>'!r}, "
                            f"expected {schema_enc!r}")
        if name is not None and ch.schema_name != name:
            problems.append(f"schema {ch.schema_name!r}, expected {name!r}")
        if ch.count == 0:
            problems.append("no messages")
        rep.check(not problems, f"topic {topic} present", "; ".join(problems))

    for topic, spec in REQUIRED_TOPICS.items():
        expect(topic, spec, required=True)
    for topic, spec in OPTIONAL_TOPICS.items():
        expect(topic, spec, required=False)


def prepare_channel(rep: Report, ch: ChannelStats, schema: Any) -> None:
    """Sets up the decoder (and JSON validator) for one channel, checking its schema."""
    topic = ch.topic
    if ch.message_encoding == "json":
        ch.decoder = decode_json
        if schema is None or schema.encoding != "jsonschema":
            # JSON channels of the contract must carry a schema: Foxglove uses it for
            # field completion, and it documents the shape for other readers.
            known = topic in REQUIRED_TOPICS or topic in OPTIONAL_TOPICS
            text = (f"{topic}: JSON channel without a jsonschema schema "
                    f"(schema encoding {getattr(schema, 'encoding', None)!r}); not validated")
            if known:
                rep.check(False, f"{topic} JSON Schema", text)
            else:
                rep.warn(text)
            return
        try:
            ch.validator = make_json_validator(schema.data)
            rep.check(True, f"{topic} JSON Schema", info=type(ch.validator).__name__)
        except (ValueError, jsonschema.SchemaError) as exc:
            msg = exc.message if isinstance(exc, jsonschema.SchemaError) else str(exc)
            rep.check(False, f"{topic} JSON Schema",
                      f"schema {ch.schema_name!r} is not a valid JSON Schema: {msg}")
    elif ch.message_encoding == "protobuf":
        rep.check(ch.schema_name.startswith("foxglove."), f"{topic} foxglove schema",
                  f"schema name {ch.schema_name!r} does not start with 'foxglove.'")
        try:
            ch.decoder = ProtobufDecoderFactory().decoder_for(ch.message_encoding, schema)
            if ch.decoder is None:
                ch.decoder_error = (f"no protobuf decoder (schema encoding "
                                    f"{getattr(schema, 'encoding', None)!r}, expected 'protobuf')")
        except Exception as exc:  # malformed FileDescriptorSet, missing type, ...
            ch.decoder_error = f"cannot build a decoder from the schema: {exc}"
        rep.check(not ch.decoder_error, f"{topic} protobuf schema", ch.decoder_error)
    else:
        ch.decoder_error = f"unsupported message encoding {ch.message_encoding!r}"
        rep.check(False, f"{topic} message encoding", ch.decoder_error)


def observe_message(ch: ChannelStats, message: Any) -> None:
    """Decodes, validates and order-checks one message, recording the first problems."""
    index = ch.count
    ch.count += 1
    log_time = message.log_time
    where = at(ch.topic, log_time, index)

    # Order of log times within the channel, in file order.
    if ch.last_ns is not None:
        strict = ch.topic not in RELAXED_ORDER_TOPICS
        bad = log_time <= ch.last_ns if strict else log_time < ch.last_ns
        if bad:
            ch.order_violations += 1
            if not ch.first_order_violation:
                ch.first_order_violation = (
                    f"{where} follows one at {ch.last_ns / NS_PER_S:.9f} s "
                    f"(log times must be {'strictly increasing' if strict else 'non-decreasing'})")
    ch.first_ns = log_time if ch.first_ns is None else min(ch.first_ns, log_time)
    ch.last_ns = log_time if ch.last_ns is None else max(ch.last_ns, log_time)

    # Simulation time is both log and publish time.
    if message.publish_time != log_time:
        ch.publish_mismatches += 1
        if not ch.first_publish_mismatch:
            ch.first_publish_mismatch = (f"{where}: publish_time {message.publish_time} ns "
                                         f"!= log_time {log_time} ns")

    if ch.decoder is None:
        return
    try:
        value = ch.decoder(message.data)
    except Exception as exc:
        ch.decode_errors += 1
        if not ch.first_decode_error:
            ch.first_decode_error = f"{where}: {type(exc).__name__}: {exc}"
        return

    if ch.message_encoding == "json":
        ch.extra.setdefault("sample", value)
        if ch.validator is not None and not ch.validator.is_valid(value):
            ch.validation_errors += 1
            if not ch.first_validation_error:
                err = jsonschema.exceptions.best_match(ch.validator.iter_errors(value))
                ch.first_validation_error = f"{where}: {err.message} (at {err.json_path})"
        t = value.get("t") if isinstance(value, dict) else None
        if isinstance(t, (int, float)) and not isinstance(t, bool):
            if not math.isfinite(t) or abs(t - log_time / NS_PER_S) > T_FIELD_TOLERANCE_S:
                ch.t_mismatches += 1
                if not ch.first_t_mismatch:
                    ch.first_t_mismatch = (f"{where}: \"t\" = {t!r} s but log time is "
                                           f"{log_time / NS_PER_S:.9f} s")
    else:
        unknown = first_unknown_field(value)
        if unknown:
            ch.unknown_field_msgs += 1
            if not ch.first_unknown_field:
                ch.first_unknown_field = f"{where}: field unknown to {ch.schema_name}: {unknown}"
        inspect_foxglove(ch, value)


def inspect_foxglove(ch: ChannelStats, msg: Any) -> None:
    """Gathers a few facts about Foxglove messages for warnings (never failures)."""
    name = ch.schema_name
    if name == "foxglove.FrameTransforms":
        frames = ch.extra.setdefault("frames", set())
        for tr in msg.transforms:
            frames.add(tr.child_frame_id)
            q = tr.rotation
            norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
            if not tr.child_frame_id or not tr.parent_frame_id:
                ch.extra.setdefault("bad", f"empty frame id in a transform "
                                           f"({tr.parent_frame_id!r} -> {tr.child_frame_id!r})")
            elif not math.isfinite(norm) or abs(norm - 1.0) > 1e-3:
                ch.extra.setdefault("bad", f"rotation of {tr.child_frame_id!r} has norm {norm}")
    elif name == "foxglove.SceneUpdate":
        ids = ch.extra.setdefault("entity_frames", set())
        for ent in msg.entities:
            ids.add(ent.frame_id)
    elif name == "foxglove.Log":
        ch.extra["last_log"] = (msg.level, msg.message)
        if not 1 <= msg.level <= 5:
            ch.extra.setdefault("bad", f"log level {msg.level} (expected 1..5)")


def report_channel(rep: Report, ch: ChannelStats) -> None:
    """Turns one channel's observations into checks."""
    t = ch.topic
    if ch.decoder is not None or ch.decoder_error:
        rep.check(ch.decode_errors == 0 and not ch.decoder_error, f"{t} decode",
                  f"{ch.decode_errors} of {ch.count} messages failed; first: {ch.first_decode_error}"
                  if ch.decode_errors else ch.decoder_error)
    if ch.validator is not None:
        rep.check(ch.validation_errors == 0, f"{t} schema validation",
                  f"{ch.validation_errors} of {ch.count} messages invalid; first: "
                  f"{ch.first_validation_error}")
    if ch.message_encoding == "protobuf" and ch.decoder is not None:
        rep.check(ch.unknown_field_msgs == 0, f"{t} protobuf fields",
                  f"{ch.unknown_field_msgs} messages with unknown fields; first: "
                  f"{ch.first_unknown_field}")
    if ch.topic in RELAXED_ORDER_TOPICS:
        if ch.order_violations:
            rep.warn(f"{t}: {ch.order_violations} decreasing log times; first: "
                     f"{ch.first_order_violation}")
    else:
        rep.check(ch.order_violations == 0, f"{t} log time order",
                  f"{ch.order_violations} violations; first: {ch.first_order_violation}")
    rep.check(ch.publish_mismatches == 0, f"{t} publish_time == log_time",
              f"{ch.publish_mismatches} messages differ; first: {ch.first_publish_mismatch}")
    if ch.message_encoding == "json":
        rep.check(ch.t_mismatches == 0, f"{t} \"t\" == log time",
                  f"{ch.t_mismatches} messages differ; first: {ch.first_t_mismatch}")
    if "bad" in ch.extra:
        rep.warn(f"{t}: {ch.extra['bad']}")


def check_summary_statistics(rep: Report, summary: Any, channels: dict[int, ChannelStats]) -> None:
    """Per-channel counts and the time range against the summary's Statistics record."""
    stats = summary.statistics
    if not rep.check(stats is not None, "summary statistics", "the summary has no Statistics record"):
        return
    counts = stats.channel_message_counts
    for cid, ch in sorted(channels.items()):
        expected = counts.get(cid, 0)
        rep.check(expected == ch.count, f"{ch.topic} count matches summary",
                  f"read {ch.count} messages, summary statistics say {expected}")
    stray = sorted(set(counts) - set(channels))
    rep.check(not stray, "statistics name only known channels",
              f"counts for channel ids {stray} that have no Channel record")
    total = sum(ch.count for ch in channels.values())
    rep.check(stats.message_count == total, "total message count",
              f"read {total}, statistics say {stats.message_count}")
    firsts = [c.first_ns for c in channels.values() if c.first_ns is not None]
    lasts = [c.last_ns for c in channels.values() if c.last_ns is not None]
    if firsts:
        rep.check(stats.message_start_time == min(firsts) and stats.message_end_time == max(lasts),
                  "statistics time range",
                  f"read {min(firsts)}..{max(lasts)} ns, statistics say "
                  f"{stats.message_start_time}..{stats.message_end_time} ns")


def check_frames(rep: Report, channels: dict[int, ChannelStats]) -> None:
    """Warnings about frames the viewer layout and the scene rely on."""
    frames: set[str] = set()
    for ch in channels.values():
        frames |= ch.extra.get("frames", set())
    if not frames:
        return
    if "hull" not in frames:
        rep.warn("/tf has no child frame 'hull' (viewer/foxglove_layout.json follows it)")
    for ch in channels.values():
        missing = sorted(f for f in ch.extra.get("entity_frames", set())
                         if f not in frames and f != "world")
        if missing:
            rep.warn(f"{ch.topic}: entities in frames that /tf never publishes: "
                     f"{', '.join(missing[:5])}{' ...' if len(missing) > 5 else ''}")


def check_run_summary(rep: Report, path: Path, mcap_path: Path, expect_status: Optional[str]) -> None:
    """The <name>.summary.json written by `trackdyn run`."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"), parse_constant=_reject_constant)
    except (OSError, ValueError) as exc:
        rep.check(False, "summary.json readable", f"{path}: {exc}")
        return
    if not rep.check(isinstance(data, dict), "summary.json readable", f"{path}: not a JSON object"):
        return
    missing = [k for k in SUMMARY_KEYS if k not in data]
    rep.check(not missing, "summary.json keys", f"missing {', '.join(missing)}")
    wrong = [k for k in SUMMARY_NUMERIC_KEYS
             if k in data and (not isinstance(data[k], (int, float)) or isinstance(data[k], bool))]
    rep.check(not wrong, "summary.json numbers", f"not numbers: {', '.join(wrong)}")
    if isinstance(data.get("mcap"), str) and Path(data["mcap"]).name != mcap_path.name:
        rep.warn(f"summary.json names log {data['mcap']!r}, checking {mcap_path.name!r}")
    # The summary describes this very log: its size and CRC-32, and the run id the log's
    # `trackdyn.run` metadata carries.
    raw = mcap_path.read_bytes()
    log = data.get("log") if isinstance(data.get("log"), dict) else {}
    rep.check(log.get("file_bytes") == len(raw) and log.get("crc32") == f"{zlib.crc32(raw):08x}",
              "summary.json describes the log",
              f"log.file_bytes {log.get('file_bytes')} / crc32 {log.get('crc32')!r} against "
              f"{len(raw)} bytes / {zlib.crc32(raw):08x}")
    with mcap_path.open("rb") as f:
        meta = {m.name: dict(m.metadata) for m in make_reader(f).iter_metadata()}
    rep.check(meta.get("trackdyn.run", {}).get("run_id") == data.get("run_id"),
              "summary.json run_id matches the log",
              f"summary {data.get('run_id')!r}, log metadata {meta.get('trackdyn.run')}")
    if expect_status is not None:
        rep.check(data.get("status") == expect_status, "summary.json status",
                  f"status {data.get('status')!r} (message {data.get('message')!r}), "
                  f"expected {expect_status!r}")
    print(f"summary: scenario={data.get('scenario')!r} status={data.get('status')!r} "
          f"t_end={data.get('t_end')} steps={data.get('steps')} dt={data.get('dt')} "
          f"wall_s={data.get('wall_s')} real_time_factor={data.get('real_time_factor')}")


def layout_paths(layout: Any) -> list[tuple[str, str]]:
    """The message paths a Foxglove layout reads: (panel id, path)."""
    out = []
    for panel_id, cfg in layout.get("configById", {}).items():
        kind = panel_id.split("!", 1)[0]
        if kind == "Plot":
            out += [(panel_id, p["value"]) for p in cfg.get("paths", []) if p.get("value")]
        elif kind == "RawMessages" and cfg.get("topicPath"):
            out.append((panel_id, cfg["topicPath"]))
        elif kind == "RosOut" and cfg.get("topicToRender"):
            out.append((panel_id, cfg["topicToRender"]))
        elif kind == "3D":
            out += [(panel_id, t) for t, st in cfg.get("topics", {}).items() if st.get("visible")]
    return out


def resolve_path(value: Any, fields: str) -> tuple[bool, Any]:
    """Follows a simple message path (`.a.b[0].c`) into a decoded JSON message."""
    for token in re.findall(r"\.([A-Za-z_][A-Za-z0-9_]*)|\[(-?\d+)\]", fields):
        name, index = token
        if name:
            if not isinstance(value, dict) or name not in value:
                return False, None
            value = value[name]
        else:
            i = int(index)
            if not isinstance(value, list) or not -len(value) <= i < len(value):
                return False, None
            value = value[i]
    return True, value


def check_layout(rep: Report, layout_path: Path, samples: dict[str, Any],
                 channels: dict[int, ChannelStats]) -> None:
    """Every topic a Foxglove layout uses exists, and every Plot path resolves to a number
    in the first message of its topic. Optional topics (/road, /drive) only warn."""
    try:
        layout = json.loads(layout_path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        rep.check(False, "layout readable", f"{layout_path}: {exc}")
        return
    topics = sorted({ch.topic for ch in channels.values()}, key=len, reverse=True)
    for panel_id, path in layout_paths(layout):
        topic = next((t for t in topics if path == t or path.startswith(t + ".")), None)
        name = f"layout {panel_id} {path}"
        if topic is None:
            if any(path == t or path.startswith(t + ".") for t in OPTIONAL_TOPICS):
                rep.warn(f"{name}: optional topic not in this log")
            else:
                rep.check(False, name, "no such topic in the log")
            continue
        fields = path[len(topic):]
        if not fields:
            rep.check(True, name)
            continue
        if topic not in samples:
            rep.check(False, name, f"{topic} has no decoded JSON message to resolve the path in")
            continue
        ok, value = resolve_path(samples[topic], fields)
        numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
        rep.check(ok and numeric, name,
                  f"does not resolve in the first {topic} message" if not ok
                  else f"resolves to {type(value).__name__}, not a number")


def find_pymcap_cli(override: Optional[str]) -> Optional[str]:
    """Finds the pymcap-cli console script: --pymcap-cli, next to this Python, or on PATH."""
    if override:
        return override
    beside = Path(sys.executable).parent / ("pymcap-cli.exe" if os.name == "nt" else "pymcap-cli")
    if beside.is_file() and os.access(beside, os.X_OK):
        return str(beside)
    return shutil.which("pymcap-cli")


def run_doctor(rep: Report, mcap_path: Path, override: Optional[str]) -> None:
    """Lints the container structure with `pymcap-cli doctor`."""
    exe = find_pymcap_cli(override)
    if exe is None:
        rep.check(False, "pymcap-cli doctor",
                  "pymcap-cli not found (neither beside this Python nor on PATH); "
                  "install it with pip install -r .ci/requirements-mcap.txt or pass --pymcap-cli")
        return
    cmd = [exe, "doctor", "--format", "jsonl", str(mcap_path)]
    env = dict(os.environ, NO_COLOR="1", COLUMNS="120")
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=900,
                              check=False)
    except (OSError, subprocess.TimeoutExpired) as exc:
        rep.check(False, "pymcap-cli doctor", f"could not run {exe}: {exc}")
        return

    # One JSON object per line: "finding" records, then a "summary" record.
    findings: dict[tuple[str, str], list[dict[str, Any]]] = {}
    summary: Optional[dict[str, Any]] = None
    unparsed: list[str] = []
    for line in proc.stdout.splitlines():
        try:
            rec = json.loads(line)
        except ValueError:
            if line.strip():
                unparsed.append(line)
            continue
        if rec.get("type") == "finding":
            findings.setdefault((rec.get("severity", "?"), rec.get("code", "?")), []).append(rec)
        elif rec.get("type") == "summary":
            summary = rec

    lines = []
    for (severity, code), recs in findings.items():
        if severity in ("error", "warning"):
            first = recs[0]
            lines.append(f"{severity} {code} x{len(recs)} (first at offset {first.get('offset')}): "
                         f"{first.get('message')}")
    counts = (f"{summary.get('errors')} errors, {summary.get('warnings')} warnings, "
              f"{summary.get('info')} info" if summary else "no summary line")
    for severity, code in findings:
        if severity == "warning" and proc.returncode == 0:
            rep.warn(f"pymcap-cli doctor: {code}: {findings[(severity, code)][0].get('message')}")
    why = f"exit {proc.returncode}, {counts}"
    if lines:
        why += "\n" + "\n".join("    " + x for x in lines)
    elif proc.returncode != 0:
        # Unexpected output format (or a crash): show what it printed.
        tail = (unparsed + proc.stderr.strip().splitlines())[-25:]
        why += "\n" + "\n".join("    " + x for x in tail)
    rep.check(proc.returncode == 0, "pymcap-cli doctor", why, info=counts)


# --------------------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------------------

def check_mcap(rep: Report, path: Path) -> dict[int, ChannelStats]:
    """All checks that read the MCAP file itself; returns what it saw per channel."""
    size = path.stat().st_size
    with path.open("rb") as f:
        try:
            reader = make_reader(f, validate_crcs=True)
            header = reader.get_header()
        except Exception as exc:
            rep.check(False, "MCAP header", f"{path}: not an MCAP file: {type(exc).__name__}: {exc}")
            return {}
        rep.check(True, "MCAP header")
        print(f"file: {path} ({size} bytes), profile {header.profile!r}, library {header.library!r}")

        # The footer, summary section and closing magic are written by finish(); a crashed
        # or killed writer leaves none of them, and a truncated copy loses the magic.
        f.seek(max(0, size - len(MCAP_MAGIC)))
        if not rep.check(f.read() == MCAP_MAGIC, "MCAP closing magic",
                         "the file does not end with the MCAP magic bytes: the writer did not "
                         "finish it, or it was truncated"):
            return {}
        try:
            summary = reader.get_summary()
        except Exception as exc:
            rep.check(False, "MCAP footer and summary",
                      f"cannot read the footer/summary (file not finished or truncated?): "
                      f"{type(exc).__name__}: {exc}")
            return {}
        if not rep.check(summary is not None, "MCAP footer and summary",
                         "the footer has no summary section (writer not finished?)"):
            return {}

        channels: dict[int, ChannelStats] = {}
        for cid, channel in sorted(summary.channels.items()):
            schema = summary.schemas.get(channel.schema_id) if channel.schema_id else None
            if channel.schema_id and schema is None:
                rep.check(False, f"{channel.topic} schema record",
                          f"channel refers to schema id {channel.schema_id}, which is not in the summary")
            ch = ChannelStats(channel.topic, schema.name if schema else "",
                              schema.encoding if schema else "", channel.message_encoding)
            prepare_channel(rep, ch, schema)
            channels[cid] = ch

        # One pass over every message, in file order (not log-time order), so that the
        # order checks see what the writer wrote.
        try:
            for _schema, channel, message in reader.iter_messages(log_time_order=False):
                ch = channels.get(message.channel_id)
                if ch is None:
                    rep.check(False, "message channel known",
                              f"message on channel id {message.channel_id} not in the summary")
                    continue
                observe_message(ch, message)
            rep.check(True, "read every message")
        except Exception as exc:
            rep.check(False, "read every message",
                      f"reading stopped: {type(exc).__name__}: {exc}")

    print_table(channels)
    for ch in channels.values():
        report_channel(rep, ch)
    check_channel_contract(rep, channels)
    check_summary_statistics(rep, summary, channels)
    check_frames(rep, channels)
    for ch in channels.values():
        if "last_log" in ch.extra:
            level, text = ch.extra["last_log"]
            print(f"last {ch.topic} message (level {level}): {text}")
    return channels


def print_table(channels: dict[int, ChannelStats]) -> None:
    rows = [("topic", "schema", "encoding", "count", "first_s", "last_s")]
    for ch in sorted(channels.values(), key=lambda c: c.topic):
        rows.append((ch.topic, ch.schema_name or "<none>",
                     f"{ch.message_encoding}/{ch.schema_encoding or '-'}", str(ch.count),
                     fmt_time(ch.first_ns), fmt_time(ch.last_ns)))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for r in rows:
        print("  ".join(c.rjust(w) if i >= 3 else c.ljust(w)
                        for i, (c, w) in enumerate(zip(r, widths))).rstrip())


def check_ride(rep: Report, path: Path, summary: Optional[Path]) -> None:
    """The records a ride log carries besides its channels (read from the summary section)."""
    from mcap.reader import make_reader
    with path.open("rb") as f:
        reader = make_reader(f)
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        attachments = {a.name: bytes(a.data) for a in reader.iter_attachments()}
        target = max((json.loads(m.data)["target_speed_mps"]
                      for _, _, m in reader.iter_messages(topics=["/drive"])), default=None)
    ride = meta.get("trackdyn.ride")
    if rep.check(ride is not None, "ride metadata", "no `trackdyn.ride` metadata record"):
        keys = [k for k in ("scenario", "ride_start_s", "steady_from_s", "teeth") if k not in ride]
        rep.check(not keys, "ride metadata keys", f"missing {', '.join(keys)}")
        try:
            ok = 0.0 <= float(ride["ride_start_s"]) <= float(ride["steady_from_s"])
        except (KeyError, ValueError):
            ok = False
        rep.check(ok, "ride metadata times", f"ride_start_s/steady_from_s not ordered numbers: {ride}")
    road = attachments.get("road_profile.csv")
    if rep.check(road is not None, "road profile attachment", "no road_profile.csv attachment"):
        lines = road.decode("utf-8").strip().splitlines()
        rep.check(lines[0] == "x_m,z_left_m,z_right_m", "road profile header", f"header {lines[0]!r}")
        try:
            rows = [[float(v) for v in line.split(",")] for line in lines[1:]]
            xs = [r[0] for r in rows]
            ok = len(rows) > 100 and all(len(r) == 3 for r in rows) and all(b > a for a, b in zip(xs, xs[1:]))
        except ValueError:
            ok = False
        rep.check(ok, "road profile rows", "rows are not 3 numbers with x increasing (or fewer than 100)")
    modal = attachments.get("modal.json")
    if modal is not None:
        instants = json.loads(modal, parse_constant=_reject_constant)
        ok = isinstance(instants, list) and all(
            {"t", "n_states", "modes", "spans"} <= set(i) and all(
                {"freq_hz", "damping_ratio", "class", "span", "harmonic"} <= set(m) for m in i["modes"])
            for i in instants)
        rep.check(ok, "modal attachment", "modal.json is not a list of modal instants")
    rep.check(target is not None and target > 0.0, "drive target", f"largest /drive target {target!r}")
    if summary is not None:
        data = json.loads(summary.read_text(encoding="utf-8"), parse_constant=_reject_constant)
        block = data.get("ride") or {}
        keys = [k for k in ("accel_z_rms", "accel_z_rms_weighted_wk", "mean_speed_mps") if k not in block]
        rep.check(not keys, "summary ride block", f"missing {', '.join(keys)}")


def main(argv: Optional[list[str]] = None) -> int:
    ap = argparse.ArgumentParser(description="Check a trackdyn MCAP log independently of trackdyn.")
    ap.add_argument("mcap", type=Path, help="the log, e.g. out/<name>.mcap")
    ap.add_argument("--summary", type=Path, help="the run's <name>.summary.json")
    ap.add_argument("--expect-status", metavar="S",
                    help="require summary.json status == S (needs --summary)")
    ap.add_argument("--layout", type=Path, metavar="JSON",
                    help="also check that a Foxglove layout's topics and plot paths resolve "
                         "(e.g. viewer/foxglove_layout.json)")
    ap.add_argument("--pymcap-cli", metavar="CMD",
                    help="path of the pymcap-cli executable (default: beside this Python, else PATH)")
    ap.add_argument("--ride", action="store_true",
                    help="also check the ride records (metadata, road profile, modal attachment)")
    ap.add_argument("-v", "--verbose", action="store_true", help="also list passed checks")
    args = ap.parse_args(argv)

    if args.expect_status is not None and args.summary is None:
        ap.error("--expect-status needs --summary")
    if not args.mcap.is_file():
        print(f"check_mcap: {args.mcap}: no such file", file=sys.stderr)
        print("0 passed, 1 failed")
        return 2

    rep = Report(args.verbose)
    channels = check_mcap(rep, args.mcap)
    if args.layout is not None and channels:
        samples = {ch.topic: ch.extra["sample"] for ch in channels.values() if "sample" in ch.extra}
        check_layout(rep, args.layout, samples, channels)
    if args.summary is not None:
        check_run_summary(rep, args.summary, args.mcap, args.expect_status)
    if args.ride:
        check_ride(rep, args.mcap, args.summary)
    run_doctor(rep, args.mcap, args.pymcap_cli)
    rep.flush()
    print(f"{rep.passed} passed, {rep.failed} failed")
    return 0 if rep.failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
