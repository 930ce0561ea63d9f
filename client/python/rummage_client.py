"""A small Python client of rummaged: JSON over Zenoh (docs/protocol.md).

Reads a PCD file (ascii, binary or binary_compressed) into the PointCloud2 layout the
daemon takes, sends it as an observation and asks for a plan, in one query.
Observations may also go as bincode (`observe(..., encoding="bincode")`), which skips the
base64 and JSON text of the cloud (docs/schema/bincode.md has the layout).
Needs eclipse-zenoh (same 1.10 line as the daemon) and numpy.
"""

from __future__ import annotations

import base64
import json
import struct
import time

import numpy as np
import zenoh

PROTOCOL_VERSION = 5
JSON = zenoh.Encoding.APPLICATION_JSON
BINCODE = zenoh.Encoding.APPLICATION_OCTET_STREAM

_PCD_TYPES = {("F", 4): (7, "<f4"), ("F", 8): (8, "<f8"), ("U", 1): (2, "u1"), ("U", 2): (4, "<u2"),
              ("U", 4): (6, "<u4"), ("I", 1): (1, "i1"), ("I", 2): (3, "<i2"), ("I", 4): (5, "<i4")}


class NoDaemon(Exception):
    """No daemon's subscription matched the scene's key within the client timeout."""


class Untrusted(Exception):
    """Only sessions that no daemon's token names answered; their replies were dropped."""


class RummageError(Exception):
    """The daemon refused a request: `code` is its error code (docs/protocol.md); or
    `planned_on_another_observation`, `Client.observe_and_plan`'s own check."""

    def __init__(self, code: str, message: str):
        super().__init__(f"{code}: {message}")
        self.code = code
        self.message = message


def _lzf_decompress(data: bytes, size: int) -> bytes:
    out = bytearray()
    i, n = 0, len(data)
    while i < n:
        ctrl = data[i]
        i += 1
        if ctrl < 32:  # a literal run of ctrl + 1 bytes
            out += data[i:i + ctrl + 1]
            i += ctrl + 1
            continue
        length = ctrl >> 5
        if length == 7:
            length += data[i]
            i += 1
        ref = len(out) - ((ctrl & 0x1F) << 8) - data[i] - 1
        i += 1
        length += 2
        if ref < 0:
            raise ValueError("corrupt LZF data")
        if ref + length <= len(out):
            out += out[ref:ref + length]
        else:  # overlapping copy
            for k in range(length):
                out.append(out[ref + k])
    if len(out) != size:
        raise ValueError(f"LZF gave {len(out)} bytes, the header says {size}")
    return bytes(out)


def read_pcd(path: str, raw_data: bool = False) -> dict:
    """A PCD file as a PointCloud2 dict (the JSON form of the daemon's cloud); with
    `raw_data`, its `data` stays bytes (for `encode_observation`), else base64 text."""
    with open(path, "rb") as f:
        raw = f.read()
    header, pos = {}, 0
    while True:
        end = raw.index(b"\n", pos)
        line = raw[pos:end].decode("ascii").strip()
        pos = end + 1
        if not line or line.startswith("#"):
            continue
        key, *values = line.split()
        header[key.upper()] = values
        if key.upper() == "DATA":
            break
    names = header["FIELDS"]
    sizes = [int(s) for s in header["SIZE"]]
    types = header["TYPE"]
    counts = [int(c) for c in header.get("COUNT", ["1"] * len(names))]
    width, height = int(header["WIDTH"][0]), int(header["HEIGHT"][0])
    points = width * height
    dtype = np.dtype([(n, _PCD_TYPES[(t, s)][1]) if c == 1 else (n, _PCD_TYPES[(t, s)][1], (c,))
                      for n, s, t, c in zip(names, sizes, types, counts)])
    kind = header["DATA"][0]
    body = raw[pos:]
    if kind == "ascii":
        values = np.loadtxt(body.decode("ascii").splitlines(), dtype=np.float64, ndmin=2)
        arr = np.zeros(points, dtype=dtype)
        col = 0
        for n, c in zip(names, counts):
            arr[n] = values[:, col:col + c].reshape(arr[n].shape)
            col += c
    elif kind == "binary":
        arr = np.frombuffer(body[:points * dtype.itemsize], dtype=dtype)
    elif kind == "binary_compressed":
        compressed, size = struct.unpack("<II", body[:8])
        flat = _lzf_decompress(body[8:8 + compressed], size)
        # Field-major: every point's first field, then every point's second, ...
        arr = np.zeros(points, dtype=dtype)
        off = 0
        for n, s, c in zip(names, sizes, counts):
            chunk = points * s * c
            arr[n] = np.frombuffer(flat[off:off + chunk], dtype=dtype[n].base).reshape(arr[n].shape)
            off += chunk
    else:
        raise ValueError(f"PCD DATA {kind} is not supported")
    fields, offset = [], 0
    for n, s, t, c in zip(names, sizes, types, counts):
        fields.append({"name": n, "offset": offset, "datatype": _PCD_TYPES[(t, s)][0], "count": c})
        offset += s * c
    data = np.ascontiguousarray(arr).tobytes()
    return {"height": height, "width": width, "fields": fields, "is_bigendian": False,
            "point_step": offset, "row_step": offset * width,
            "data": data if raw_data else base64.b64encode(data).decode("ascii"), "is_dense": False}


def _varint(n: int) -> bytes:
    """bincode 2's unsigned varint: one byte below 251, else a marker and 2, 4 or 8 bytes."""
    if n < 0:
        raise ValueError(f"{n} is negative")
    if n < 251:
        return bytes([n])
    if n < 1 << 16:
        return b"\xfb" + struct.pack("<H", n)
    if n < 1 << 32:
        return b"\xfc" + struct.pack("<I", n)
    if n < 1 << 64:
        return b"\xfd" + struct.pack("<Q", n)
    raise ValueError(f"{n} does not fit 64 bits")


def _option(value, encode) -> bytes:
    return b"\x00" if value is None else b"\x01" + encode(value)


def encode_observation(obs: dict) -> bytes:
    """An ObservationPut dict (cloud `data` as bytes or base64 text) in bincode, as the
    daemon decodes `application/octet-stream` (docs/schema/bincode.md, ObservationPut)."""
    cloud = obs["cloud"]
    data = cloud["data"]
    if isinstance(data, str):
        data = base64.b64decode(data)
    out = [_varint(obs["version"]), _varint(obs["sequence"]), _varint(obs["stamp_ns"]),
           _varint(cloud["height"]), _varint(cloud["width"]), _varint(len(cloud["fields"]))]
    for f in cloud["fields"]:
        name = f["name"].encode()
        out += [_varint(len(name)), name, _varint(f["offset"]), bytes([f["datatype"]]), _varint(f["count"])]
    out += [bytes([bool(cloud["is_bigendian"])]), _varint(cloud["point_step"]), _varint(cloud["row_step"]),
            _varint(len(data)), bytes(data), bytes([bool(cloud["is_dense"])])]
    out.append(_option(obs.get("world_from_camera"), lambda p: struct.pack(
        "<7d", *p["translation"], *p["rotation_xyzw"])))
    out.append(_option(obs.get("intrinsics"), lambda k: _varint(k["width"]) + _varint(k["height"])
                       + struct.pack("<4f", k["fx"], k["fy"], k["cx"], k["cy"])))
    out.append(_option(obs.get("workspace"), lambda w: struct.pack("<6f", *w["min"], *w["max"])))
    return b"".join(out)


def observation(cloud: dict, sequence: int) -> dict:
    """An ObservationPut: a fixed camera, intrinsics estimated, the automatic workspace."""
    return {"version": PROTOCOL_VERSION, "sequence": sequence, "stamp_ns": time.time_ns(),
            "cloud": cloud, "world_from_camera": None, "intrinsics": None, "workspace": None}


def plan_request(target_size, horizon=1, max_horizon=3, target_samples=20000,
                 placement_samples=50, seed=1, deadline_ms=10000, observe=None,
                 strategy="belief", hidden_density_per_m=None) -> dict:
    """A PlanRequest; `observe`: an observation to integrate first (one round trip);
    `strategy`: "belief" (the fewest expected actions until the target is seen, the
    default) or "adaptive" (the paper's Algorithm 1); `hidden_density_per_m`: the belief
    planner's prior of unseen objects per metre of hidden floor (0 to 1000), None to have
    the daemon learn it from what the scene has revealed."""
    if strategy not in ("adaptive", "belief"):
        raise ValueError(f"strategy {strategy!r} is not 'adaptive' or 'belief'")
    if hidden_density_per_m is not None:
        hidden_density_per_m = float(hidden_density_per_m)
        if not 0.0 <= hidden_density_per_m <= 1000.0:
            raise ValueError(f"hidden_density_per_m {hidden_density_per_m} is not in 0..=1000")
    return {"version": PROTOCOL_VERSION,
            "target": {"size": [float(v) for v in target_size], "colour": None},
            "horizon": horizon, "max_horizon": max_horizon, "target_samples": target_samples,
            "placement_samples": placement_samples, "seed": seed, "deadline_ms": deadline_ms,
            "after_sequence": observe["sequence"] if observe else None, "observation": observe,
            "strategy": strategy, "hidden_density_per_m": hidden_density_per_m}


class Client:
    """A Zenoh session talking JSON to rummaged."""

    def __init__(self, connect: list[str] | None = None, timeout: float = 30.0):
        conf = zenoh.Config()
        if connect:
            conf.insert_json5("mode", '"client"')
            conf.insert_json5("connect/endpoints", json.dumps(connect))
            conf.insert_json5("scouting/multicast/enabled", "false")
        self.session = zenoh.open(conf)
        self.timeout = timeout
        self._daemon_sessions: set[str] = set()

    def close(self):
        self.session.close()

    def _refresh_daemon_sessions(self):
        """The Zenoh sessions the daemons' tokens name (rummage/@daemons/<id>/session/<zid>)."""
        zids = set()
        for reply in self.session.liveliness().get("rummage/@daemons/*/session/*",
                                                   timeout=min(self.timeout, 2.0)):
            if reply.ok is not None:
                parts = str(reply.ok.key_expr).split("/")
                if len(parts) == 5 and parts[3] == "session":
                    zids.add(parts[4])
        self._daemon_sessions = zids

    def _query(self, key: str, message: dict | None, timeout: float) -> dict:
        """The first reply from a daemon's session: replies from any other are dropped."""
        payload = json.dumps(message).encode() if message is not None else b""
        untrusted, refreshed = 0, False
        replies = self.session.get(key, payload=payload, encoding=JSON, timeout=timeout,
                                   consolidation=zenoh.ConsolidationMode.NONE)
        for reply in replies:
            replier = reply.replier_id
            zid = str(replier.zid) if replier is not None else None
            if zid is not None and zid not in self._daemon_sessions and not refreshed:
                refreshed = True
                self._refresh_daemon_sessions()
            if zid is None or zid not in self._daemon_sessions:
                untrusted += 1
                continue
            if reply.ok is not None:
                return json.loads(reply.ok.payload.to_bytes())
            err = json.loads(reply.err.payload.to_bytes())
            raise RummageError(err.get("code", "unknown"), err.get("message", ""))
        if untrusted:
            raise Untrusted(f"{untrusted} replies on {key} came from no known daemon, and were dropped")
        raise TimeoutError(f"no daemon answered on {key} within {timeout} s")

    def _put(self, key: str, message: dict | bytes):
        """Sends a put once a daemon's subscription matches `key` (at most the timeout):
        a dict as JSON, bytes as bincode."""
        binary = isinstance(message, (bytes, bytearray))
        publisher = self.session.declare_publisher(key, encoding=BINCODE if binary else JSON)
        try:
            deadline = time.monotonic() + self.timeout
            while not publisher.matching_status.matching:
                if time.monotonic() > deadline:
                    raise NoDaemon(f"no daemon subscribes to {key} (waited {self.timeout} s)")
                time.sleep(0.01)
            publisher.put(bytes(message) if binary else json.dumps(message).encode())
        finally:
            publisher.undeclare()

    def observe(self, scene: str, obs: dict, wait: bool = False, encoding: str = "json") -> dict | None:
        """Sends an observation, as JSON or (`encoding="bincode"`) bincode. With `wait`,
        returns the daemon's `observation_integrated` event for it, or raises
        `RummageError` with the code of its `error` event."""
        key = f"rummage/{scene}/observation"
        if encoding not in ("json", "bincode"):
            raise ValueError(f"encoding {encoding!r} is neither 'json' nor 'bincode'")
        payload = encode_observation(obs) if encoding == "bincode" else obs
        if not wait:
            self._put(key, payload)
            return None
        events = self.session.declare_subscriber(f"rummage/{scene}/events")
        try:
            # A query after the subscriber is declared reaches the daemon after the
            # declaration (one session, one link, in order), so once it is answered the
            # daemon's events for this scene come here. It also tells which observation
            # the scene held before this one.
            before = self._last_sequence(scene)
            self._put(key, payload)
            deadline = time.monotonic() + self.timeout
            next_check = time.monotonic() + 1.0
            while time.monotonic() < deadline:
                sample = events.try_recv()
                if sample is None:
                    if time.monotonic() >= next_check:
                        # An event can still be missed (a router restarting, say): the
                        # world tells whether the observation was integrated meanwhile.
                        next_check = time.monotonic() + 1.0
                        now = self._last_sequence(scene)
                        if now is not None and now >= obs["sequence"] and (before is None or before < obs["sequence"]):
                            summary = self.world(scene)["summary"]
                            return {"sequence": now, "objects": len(summary["objects"]), "changed_voxels": None}
                    time.sleep(0.005)
                    continue
                event = json.loads(sample.payload.to_bytes()).get("event")
                if not isinstance(event, dict):
                    continue
                done = event.get("observation_integrated")
                if done is not None and done.get("sequence") == obs["sequence"]:
                    return done
                err = event.get("error")
                if err is not None:
                    raise RummageError(err.get("code", "unknown"), err.get("message", ""))
            raise TimeoutError(f"observation {obs['sequence']} not integrated within {self.timeout} s")
        finally:
            events.undeclare()

    def _last_sequence(self, scene: str):
        """The latest observation the scene integrated, or None (no scene yet)."""
        try:
            return self.world(scene)["summary"]["last_sequence"]
        except RummageError:
            return None

    def report(self, scene: str, executed: dict):
        """Sends an ExecutedPut: what the robot did with a plan."""
        self._put(f"rummage/{scene}/executed", executed)

    def plan(self, scene: str, request: dict) -> dict:
        return self._query(f"rummage/{scene}/plan", request, self.timeout + request["deadline_ms"] / 1e3)

    def observe_and_plan(self, scene: str, obs: dict, request: dict) -> dict:
        """Sends `obs` as bincode, then asks for the plan on it (`after_sequence`): the
        quickest way from Python, since the cloud is neither base64 nor JSON text
        (docs/benchmarks.md).

        A plan on any other observation raises `RummageError` with the code
        `planned_on_another_observation`: `obs` was refused (a sequence number not after the
        scene's latest, say, from a source that restarted within `sequence_restart_ms` of
        its last cloud). `observe(..., wait=True)` tells why. (The daemon plans after the
        puts that reached it before the plan query, so the plan does not overtake `obs`.)"""
        self.observe(scene, obs, encoding="bincode")
        request = dict(request, observation=None, after_sequence=obs["sequence"])
        reply = self.plan(scene, request)
        if reply["observation_sequence"] != obs["sequence"]:
            raise RummageError("planned_on_another_observation",
                               f"the plan is on observation {reply['observation_sequence']}, "
                               f"not on {obs['sequence']}")
        return reply

    def world(self, scene: str, snapshot: bool = False) -> dict:
        return self._query(f"rummage/{scene}/world", {"version": PROTOCOL_VERSION, "snapshot": snapshot},
                           self.timeout)
