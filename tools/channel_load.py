#!/usr/bin/env python3
"""What many channels cost on this machine: `hdrcast serve` on a library of generated channels,
each watched by stream clients in this process, in the scenarios of issue 17 (outside CI; a few
minutes). Every figure is measured in the same run as its baseline.

  many      eight 512x256 channels at 30 fps, two clients each: dropped frames, parts received
  pair      one 1080p channel alone at full speed (the baseline), then two paced at 40 % of that
            rate (no drop expected), then two at full speed (together against the baseline)
  fair      four 1080p channels at full speed: each one's share of their total
  idle      100 channels nobody watches: the server's CPU and resident memory per channel
  snapshot  the first byte of a snapshot of a stopped 1080p channel

The clients share one thread with non-blocking sockets; they count parts by the boundary."""

import argparse
import json
import os
import selectors
import socket
import subprocess
import sys
import tempfile
import time

from hdrcast_serve import Serve, cpu_seconds, proc_status, write_report
from hdrcast_serve import get_json as get_json_of

BOUNDARY = b"--hdrcastframe"


def get_json(port, path):
    return get_json_of(port, path, timeout=30)


def proc_figures(pid):
    """CPU seconds (user + system) and resident bytes of a process."""
    return cpu_seconds(pid), proc_status(pid)[0]


def make_library(folder, frames_dir, count, fps, prefix="c"):
    os.makedirs(folder, exist_ok=True)
    for i in range(count):
        with open(os.path.join(folder, f"{prefix}{i}.json"), "w") as f:
            json.dump({"name": f"{prefix}{i}", "frames": os.path.join(frames_dir, "%04d.hdr"), "fps": fps}, f)
    return folder


class Server(Serve):
    def __init__(self, exe, sources, extra):
        self.log = tempfile.TemporaryFile()
        super().__init__(exe, [*sources, "--max-clients", "400", *extra], log=self.log)

    def state(self, name):
        return get_json(self.port, f"/c/{name}/api/state")

    def close(self):
        self.p.terminate()
        self.p.wait(timeout=20)


class Clients:
    """Stream clients of the named channels, read on this thread; parts counted per client."""

    def __init__(self, port, names, per_channel):
        self.sel = selectors.DefaultSelector()
        self.parts, self.tail, self.channel = {}, {}, {}
        for name in names:
            for _ in range(per_channel):
                s = socket.create_connection(("127.0.0.1", port))
                s.sendall(f"GET /c/{name}/stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode())
                s.setblocking(False)
                self.sel.register(s, selectors.EVENT_READ)
                self.parts[s], self.tail[s], self.channel[s] = 0, b"", name
        self.buf = bytearray(1 << 20)

    def pump(self, seconds):
        until = time.monotonic() + seconds
        view = memoryview(self.buf)
        while time.monotonic() < until:
            for key, _ in self.sel.select(timeout=0.1):
                s = key.fileobj
                try:
                    n = s.recv_into(view)
                except BlockingIOError:
                    continue
                if n == 0:
                    continue
                # A boundary may straddle two reads: look at the last read's tail with this one.
                chunk = self.tail[s] + bytes(view[:n])
                self.parts[s] += chunk.count(BOUNDARY)
                self.tail[s] = chunk[-(len(BOUNDARY) - 1):]

    def snapshot(self):
        return dict(self.parts)

    def close(self):
        for s in self.parts:
            s.close()


def window(server, names, clients, seconds):
    """States and parts before and after `seconds` of pumping; per channel deltas."""
    s0 = {n: server.state(n) for n in names}
    p0, t0, (cpu0, _) = clients.snapshot(), time.monotonic(), proc_figures(server.p.pid)
    clients.pump(seconds)
    s1 = {n: server.state(n) for n in names}
    p1, t1, (cpu1, rss) = clients.snapshot(), time.monotonic(), proc_figures(server.p.pid)
    dt = t1 - t0
    out = {"seconds": dt, "server_cores": (cpu1 - cpu0) / dt, "rss_mb": rss / 2**20, "channels": {}}
    for n in names:
        got = [p1[s] - p0[s] for s in p1 if clients.channel[s] == n]
        out["channels"][n] = {
            "fps_out": (s1[n]["frames_out"] - s0[n]["frames_out"]) / dt,
            "encoded_per_s": (s1[n]["encoded"] - s0[n]["encoded"]) / dt,
            "dropped": s1[n]["dropped"] - s0[n]["dropped"],
            "parts_min": min(got) if got else 0,
            "frames_out": s1[n]["frames_out"] - s0[n]["frames_out"],
        }
    return out


def watched(exe, sources, names, per_channel, seconds, warmup, extra):
    server = Server(exe, sources, extra)
    try:
        clients = Clients(server.port, names, per_channel)
        clients.pump(warmup)
        result = window(server, names, clients, seconds)
        clients.close()
        return result
    finally:
        server.close()


def scenario_many(a, tmp):
    lib = make_library(os.path.join(tmp, "many"), a.small_frames, 8, 30)
    names = [f"c{i}" for i in range(8)]
    r = watched(a.exe, [lib], names, 2, a.seconds, a.warmup, a.serve_args)
    drops = sum(c["dropped"] for c in r["channels"].values())
    expected = 30 * r["seconds"]
    worst = min(c["parts_min"] for c in r["channels"].values())
    print(f"many: 8 x 512x256 at 30 fps, 2 clients each, {r['seconds']:.0f} s: {drops} dropped; "
          f"the slowest client got {worst} parts of {expected:.0f} due; server {r['server_cores']:.2f} cores")
    return r


def scenario_pair(a, tmp):
    solo_lib = make_library(os.path.join(tmp, "solo"), a.big_frames, 1, 1000)
    solo = watched(a.exe, [solo_lib], ["c0"], 1, a.short_seconds, a.warmup, a.serve_args)
    rate = solo["channels"]["c0"]["fps_out"]
    paced_fps = round(0.4 * rate, 2)
    paced_lib = make_library(os.path.join(tmp, "paced"), a.big_frames, 2, paced_fps)
    paced = watched(a.exe, [paced_lib], ["c0", "c1"], 1, a.seconds, a.warmup, a.serve_args)
    sat_lib = make_library(os.path.join(tmp, "sat2"), a.big_frames, 2, 1000)
    sat = watched(a.exe, [sat_lib], ["c0", "c1"], 1, a.short_seconds, a.warmup, a.serve_args)
    together = sum(c["fps_out"] for c in sat["channels"].values())
    drops = sum(c["dropped"] for c in paced["channels"].values())
    print(f"pair: 1080p alone at full speed {rate:.1f} fps; two paced at {paced_fps} fps for "
          f"{paced['seconds']:.0f} s: {drops} dropped, "
          + ", ".join(f"{n} {c['fps_out']:.2f} fps" for n, c in paced["channels"].items())
          + f"; two at full speed {together:.1f} fps together = {together / rate:.3f} of alone")
    return {"solo": solo, "paced_fps": paced_fps, "paced": paced, "saturated": sat,
            "together_vs_solo": together / rate}


def scenario_fair(a, tmp):
    lib = make_library(os.path.join(tmp, "fair"), a.big_frames, 4, 1000)
    names = [f"c{i}" for i in range(4)]
    r = watched(a.exe, [lib], names, 1, a.short_seconds, a.warmup, a.serve_args)
    total = sum(c["fps_out"] for c in r["channels"].values())
    shares = {n: c["fps_out"] / total if total else 0 for n, c in r["channels"].items()}
    worst = max(abs(s - 0.25) / 0.25 for s in shares.values())
    print(f"fair: 4 x 1080p at full speed, {total:.1f} fps together; shares "
          + ", ".join(f"{n} {s:.3f}" for n, s in shares.items())
          + f"; the farthest from a quarter is {100 * worst:.1f} % off")
    r["shares"], r["worst_off_quarter"] = shares, worst
    return r


def scenario_idle(a, tmp):
    one = make_library(os.path.join(tmp, "idle1"), a.small_frames, 1, 30)
    hundred = make_library(os.path.join(tmp, "idle100"), a.small_frames, 100, 30)
    figures = {}
    for label, lib in (("1", one), ("100", hundred)):
        server = Server(a.exe, [lib], ["--idle-stop", "1", *a.serve_args])
        try:
            # The default channel starts with the server; wait until it is idle and stopped.
            deadline = time.monotonic() + 60
            while get_json(server.port, "/api/channels")["active"] > 0 and time.monotonic() < deadline:
                time.sleep(0.2)
            time.sleep(1)
            cpu0, _ = proc_figures(server.p.pid)
            t0 = time.monotonic()
            time.sleep(a.seconds)
            cpu1, rss = proc_figures(server.p.pid)
            figures[label] = {"cpu_share_of_core": (cpu1 - cpu0) / (time.monotonic() - t0), "rss_mb": rss / 2**20}
        finally:
            server.close()
    per_channel_mb = (figures["100"]["rss_mb"] - figures["1"]["rss_mb"]) / 99
    print(f"idle: 100 channels unwatched for {a.seconds:.0f} s: server CPU "
          f"{100 * figures['100']['cpu_share_of_core']:.3f} % of a core; resident {figures['100']['rss_mb']:.1f} MB "
          f"against {figures['1']['rss_mb']:.1f} MB with one channel: {1024 * per_channel_mb:.0f} KB per channel")
    figures["rss_per_channel_mb"] = per_channel_mb
    return figures


def scenario_snapshot(a, tmp):
    lib = make_library(os.path.join(tmp, "snap"), a.big_frames, 2, 30)
    server = Server(a.exe, [lib], ["--default", "c0", "--idle-stop", "1", *a.serve_args])
    try:
        times = []
        for _ in range(a.snapshot_repeats):
            deadline = time.monotonic() + 30
            while get_json(server.port, "/api/channels")["channels"][1]["running"] and time.monotonic() < deadline:
                time.sleep(0.1)
            c = socket.create_connection(("127.0.0.1", server.port))
            t0 = time.monotonic()
            c.sendall(b"GET /c/c1/snapshot.jpg HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")
            first = c.recv(1)
            t1 = time.monotonic()
            rest = first
            while True:
                chunk = c.recv(1 << 16)
                if not chunk:
                    break
                rest += chunk
            c.close()
            if not rest.startswith(b"HTTP/1.1 200"):
                raise RuntimeError("snapshot failed: " + rest[:200].decode(errors="replace"))
            times.append(1000 * (t1 - t0))  # it stops again, idle, before the next
        times.sort()
        print(f"snapshot: stopped 1080p channel, first byte in {times[0]:.0f} / {times[len(times) // 2]:.0f} / "
              f"{times[-1]:.0f} ms (min / median / max of {len(times)})")
        return {"first_byte_ms": times}
    finally:
        server.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", default="build/hdrcast")
    ap.add_argument("--scenarios", default="many,pair,fair,idle,snapshot")
    ap.add_argument("--seconds", type=float, default=60, help="the long windows (many, pair paced, idle)")
    ap.add_argument("--short-seconds", type=float, default=15, help="the saturation windows")
    ap.add_argument("--warmup", type=float, default=3)
    ap.add_argument("--snapshot-repeats", type=int, default=5)
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("serve_args", nargs="*", help="more serve options, after --")
    a = ap.parse_args()
    results = {"cpu": open("/proc/cpuinfo").read().split("model name")[1].split(":")[1].split("\n")[0].strip(),
               "cores": os.cpu_count()}
    with tempfile.TemporaryDirectory(dir="/dev/shm" if os.path.isdir("/dev/shm") else None) as tmp:
        for name, size in (("small", "512x256"), ("big", "1920x1080")):
            subprocess.run([a.exe, "generate", "sky-day", "--size", size, "--frames", "30", "--out",
                            os.path.join(tmp, name)], check=True, stdout=subprocess.DEVNULL)
        a.small_frames, a.big_frames = os.path.join(tmp, "small", "sky-day"), os.path.join(tmp, "big", "sky-day")
        scenarios = {"many": scenario_many, "pair": scenario_pair, "fair": scenario_fair,
                     "idle": scenario_idle, "snapshot": scenario_snapshot}
        for name in a.scenarios.split(","):
            results[name] = scenarios[name](a, tmp)
            sys.stdout.flush()
    write_report(a.json, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
