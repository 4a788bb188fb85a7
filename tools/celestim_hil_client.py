#!/usr/bin/env python3
# Copyright 2026 celestim authors
# SPDX-License-Identifier: MIT
"""Client of `celestim hil serve` (protocol version 1, docs/hil.md), Python standard library only.

    python3 tools/celestim_hil_client.py ping --port 5555
    python3 tools/celestim_hil_client.py approach --port 5555 --steps 100 --out approach.jsonl

`approach` is a small closed loop: the camera starts far from the body, looking beside it; after
each image it turns towards the centroid of the bright pixels of that image and moves closer,
as a GNC simulation would. The images are read with the camera the server says produces them
(`ping`: size, intrinsics, the frame marker's region, which is masked). It prints one JSON line
per step (centroid, range, timings) and exits 1 unless every step succeeded and the body ends
centred within --tolerance-px of the principal point at a range within 1 % of --end-range-m;
exit 2 when the server cannot be reached.

Poses are metres and scalar-first unit quaternions (w, x, y, z) rotating camera (or body) axes
into the inertial frame; the camera looks along its +Z, +X right, +Y down.
"""

import argparse
import json
import math
import socket
import struct
import sys
import time

PROTOCOL_VERSION = 1
REQUEST_MAGIC = b"CELQ"
REPLY_MAGIC = b"CELR"
TYPE_RENDER = 1
TYPE_PING = 2
RATE_LIMITED = 4
REQUEST_HEADER = struct.Struct("<4sHHII")  # magic, version, type, request id, JSON bytes
REPLY_HEADER = struct.Struct("<4sHHIIQ")  # magic, version, status, request id, JSON, image bytes


class ServerError(Exception):
    """An error reply: `status` is the numeric code, `name` its name (docs/hil.md)."""

    def __init__(self, status, name, message):
        super().__init__(f"{name} ({status}): {message}")
        self.status, self.name, self.message = status, name, message


class Image:
    """A reply image: width, height, bit depth, and row-major samples (a list of ints)."""

    def __init__(self, width, height, bit_depth, samples):
        self.width, self.height, self.bit_depth, self.samples = width, height, bit_depth, samples

    def at(self, col, row):
        return self.samples[row * self.width + col]


class Client:
    def __init__(self, host="127.0.0.1", port=5555, timeout_s=60.0):
        self.sock = socket.create_connection((host, port), timeout=timeout_s)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.next_id = 1

    def close(self):
        self.sock.close()

    def _read_exact(self, n):
        chunks, got = [], 0
        while got < n:
            chunk = self.sock.recv(min(n - got, 1 << 20))
            if not chunk:
                raise ConnectionError(f"connection closed after {got} of {n} bytes")
            chunks.append(chunk)
            got += len(chunk)
        return b"".join(chunks)

    def _exchange(self, request_type, payload):
        body = json.dumps(payload).encode("utf-8")
        request_id = self.next_id
        self.next_id += 1
        header = REQUEST_HEADER.pack(REQUEST_MAGIC, PROTOCOL_VERSION, request_type, request_id,
                                     len(body))
        self.sock.sendall(header + body)
        return self.read_reply()

    def read_reply(self):
        magic, version, status, request_id, json_bytes, image_bytes = REPLY_HEADER.unpack(
            self._read_exact(REPLY_HEADER.size))
        if magic != REPLY_MAGIC or version != PROTOCOL_VERSION:
            raise ConnectionError(f"not a celestim v1 reply (magic {magic!r}, version {version})")
        meta = json.loads(self._read_exact(json_bytes))
        data = self._read_exact(image_bytes)
        if status != 0:
            error = meta.get("error", {})
            raise ServerError(status, error.get("name", "?"), error.get("message", ""))
        image = None
        if image_bytes:
            if meta.get("encoding") != "raw":
                image = data  # PNG bytes, for the caller to decode
            else:
                fmt = "<%dH" % (image_bytes // 2) if meta["bit_depth"] == 16 else None
                samples = list(struct.unpack(fmt, data)) if fmt else list(data)
                image = Image(meta["width"], meta["height"], meta["bit_depth"], samples)
        return request_id, meta, image

    def ping(self):
        return self._exchange(TYPE_PING, {})[1]

    def render(self, camera_position_m, camera_q_wxyz, bodies, sun_direction, bit_depth=8,
               encoding="raw", labels=True):
        """bodies: list of (position_m, q_wxyz). Returns (metadata dict, Image or PNG bytes)."""
        payload = {
            "camera": {"position_m": list(camera_position_m),
                       "orientation": list(camera_q_wxyz)},
            "bodies": [{"position_m": list(p), "orientation": list(q)} for p, q in bodies],
            "sun": {"direction": list(sun_direction)},
            "options": {"bit_depth": bit_depth, "encoding": encoding, "labels": labels},
        }
        for attempt in range(50):
            try:
                _, meta, image = self._exchange(TYPE_RENDER, payload)
                return meta, image
            except ServerError as e:
                if e.status != RATE_LIMITED or attempt == 49:
                    raise
                time.sleep(0.02)  # the server's rate limit: wait for a token


# ---- small quaternion and vector functions (scalar first) ------------------------------------

def q_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def q_normalise(q):
    n = math.sqrt(sum(c * c for c in q))
    return tuple(c / n for c in q)


def q_rotate(q, v):
    w, x, y, z = q
    p = q_mul(q_mul(q, (0.0, *v)), (w, -x, -y, -z))
    return p[1:]


def q_axis_angle(axis, angle_rad):
    s = math.sin(angle_rad / 2)
    return (math.cos(angle_rad / 2), axis[0] * s, axis[1] * s, axis[2] * s)


def look_at(eye, target, up):
    """Camera orientation (camera → inertial) with +Z towards target and −Y close to `up`."""
    z = _unit(tuple(t - e for t, e in zip(target, eye)))
    x = _unit(_cross(z, up))
    y = _cross(z, x)
    m = ((x[0], y[0], z[0]), (x[1], y[1], z[1]), (x[2], y[2], z[2]))  # columns x, y, z
    trace = m[0][0] + m[1][1] + m[2][2]
    if trace > 0:
        s = 0.5 / math.sqrt(trace + 1.0)
        q = (0.25 / s, (m[2][1] - m[1][2]) * s, (m[0][2] - m[2][0]) * s, (m[1][0] - m[0][1]) * s)
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2])
        q = ((m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s)
    elif m[1][1] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2])
        q = ((m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1])
        q = ((m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s)
    return q_normalise(q)


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _unit(v):
    n = math.sqrt(sum(c * c for c in v))
    return tuple(c / n for c in v)


def centroid(image, threshold, mask=None):
    """Mean column and row (pixel centres at +0.5) of pixels above `threshold`, or None.
    `mask` (x, y, width, height) is left out: the frame marker's patch."""
    total = sx = sy = 0
    w = image.width
    mx, my, mw, mh = mask if mask else (0, 0, 0, 0)
    for i, v in enumerate(image.samples):
        if v > threshold and not (mx <= i % w < mx + mw and my <= i // w < my + mh):
            total += 1
            sx += i % w
            sy += i // w
    if total == 0:
        return None
    return sx / total + 0.5, sy / total + 0.5, total


# ---- commands --------------------------------------------------------------------------------

def reply_camera(info, fov_rad):
    """(width, height, fx, cx, cy, marker region) of the images the server returns."""
    camera = info.get("camera") or {}
    width = camera.get("width", info["width"])
    height = camera.get("height", info["height"])
    intrinsics = camera.get("intrinsics") or {}
    fx = intrinsics.get("fx_px") or info.get("fx_px") or (width / 2) / math.tan(fov_rad / 2)
    cx = intrinsics.get("cx_px", width / 2)
    cy = intrinsics.get("cy_px", height / 2)
    return width, height, fx, cx, cy, camera.get("marker_region_px")


def run_approach(client, steps, start_range_m, end_range_m, offset_rad, fov_rad, out):
    """Closed loop: each step points the camera at the previous image's centroid and closes in.
    Returns the records of the steps."""
    info = client.ping()["server"]
    width, height, focal_px, cx, cy, marker = reply_camera(info, fov_rad)
    eye = (-start_range_m, 0.0, 0.0)
    # Start looking beside the body, so the first image is off-centre.
    aim = (0.0, start_range_m * math.tan(offset_rad), -0.5 * start_range_m * math.tan(offset_rad))
    q = look_at(eye, aim, (0.0, 0.0, 1.0))
    sun = _unit((-0.5, 0.8, 0.3))
    body = ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))
    shrink = (end_range_m / start_range_m) ** (1.0 / max(steps - 1, 1))
    records = []
    for step in range(steps):
        try:
            meta, image = client.render(eye, q, [body], sun)
        except ServerError as e:
            records.append({"step": step, "error": str(e)})
            print(json.dumps(records[-1]), file=out, flush=True)
            continue
        found = centroid(image, 8, meta.get("marker_region_px") or marker)
        record = {"step": step, "range_m": math.sqrt(sum(c * c for c in eye)),
                  "centroid_px": found[:2] if found else None,
                  "offset_px": math.hypot(found[0] - cx, found[1] - cy) if found else None,
                  "timings_s": meta.get("timings_s")}
        records.append(record)
        print(json.dumps(record), file=out, flush=True)
        if found is None:
            continue
        # Turn the camera by the centroid's angular offset (about its own axes), then move closer
        # along the new boresight, as a guidance law would.
        du, dv = found[0] - cx, found[1] - cy
        yaw = math.atan2(du, focal_px)     # about camera +Y: positive turns the boresight right
        pitch = -math.atan2(dv, focal_px)  # about camera +X: positive turns the boresight up
        q = q_normalise(q_mul(q, q_mul(q_axis_angle((0, 1, 0), yaw), q_axis_angle((1, 0, 0), pitch))))
        boresight = q_rotate(q, (0.0, 0.0, 1.0))
        rng = math.sqrt(sum(c * c for c in eye))
        advance = rng * (1.0 - shrink)
        eye = tuple(e + advance * b for e, b in zip(eye, boresight))
    return records


def approach_problems(records, end_range_m, tolerance_px):
    """Why the approach did not converge (empty when it did)."""
    problems = []
    failed = [r["step"] for r in records if "error" in r]
    lost = [r["step"] for r in records if "error" not in r and r["centroid_px"] is None]
    if failed:
        problems.append(f"{len(failed)} steps failed on the server (first: step {failed[0]})")
    if lost:
        problems.append(f"the body was not seen in {len(lost)} images (first: step {lost[0]})")
    last = next((r for r in reversed(records) if r.get("centroid_px")), None)
    if last is None:
        problems.append("no image showed the body")
        return problems
    if last["offset_px"] > tolerance_px:
        problems.append(f"the body ends {last['offset_px']:.2f} px from the principal point "
                        f"(tolerance {tolerance_px} px)")
    if abs(last["range_m"] - end_range_m) > 0.01 * end_range_m:
        problems.append(f"the range ends at {last['range_m']:.1f} m, not within 1 % of "
                        f"{end_range_m} m")
    return problems


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("command", choices=["ping", "approach"])
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=5555)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--start-range-m", type=float, default=9000.0)
    parser.add_argument("--end-range-m", type=float, default=3000.0)
    parser.add_argument("--offset-deg", type=float, default=4.0, help="initial pointing error")
    parser.add_argument("--fov-deg", type=float, default=20.0,
                        help="camera field of view, when the server does not say its fx_px")
    parser.add_argument("--out", default="-", help="JSON lines (default: standard output)")
    parser.add_argument("--tolerance-px", type=float, default=2.0,
                        help="how close to the principal point the body must end, px")
    args = parser.parse_args(argv)
    try:
        client = Client(args.host, args.port)
    except OSError as e:
        print(f"celestim_hil_client: cannot reach a server at {args.host}:{args.port}: "
              f"{e.strerror or e} (is `celestim hil serve` running there?)", file=sys.stderr)
        return 2
    try:
        if args.command == "ping":
            print(json.dumps(client.ping()))
            return 0
        out = sys.stdout if args.out == "-" else open(args.out, "w", encoding="utf-8")
        try:
            records = run_approach(client, args.steps, args.start_range_m, args.end_range_m,
                                   math.radians(args.offset_deg), math.radians(args.fov_deg), out)
        finally:
            if out is not sys.stdout:
                out.close()
        problems = approach_problems(records, args.end_range_m, args.tolerance_px)
        for problem in problems:
            print(f"celestim_hil_client: approach did not converge: {problem}", file=sys.stderr)
        return 1 if problems else 0
    except (ConnectionError, OSError) as e:
        print(f"celestim_hil_client: the connection to {args.host}:{args.port} failed: {e}",
              file=sys.stderr)
        return 2
    finally:
        client.close()


if __name__ == "__main__":
    sys.exit(main())
