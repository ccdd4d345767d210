#!/usr/bin/env python3
"""What many stream clients cost: `hdrcast serve` on 1080p frames at a fixed rate, once with one
client and once with many (default 1 and 100), all reading /stream.mjpg as fast as they can.
Reports frames out, dropped, encoded and the bytes each client received per second, the
throughput of the many-client run as a share of the one-client run, and the CPU the server and
the clients used: the server's extra CPU as a share of the machine is what the extra clients
would cost it if they ran elsewhere (outside CI; a minute).

The clients run in this process on one thread with non-blocking sockets and a reused buffer,
so they cost the machine about what the kernel's loopback copies cost, not Python's."""

import argparse
import os
import selectors
import socket
import subprocess
import sys
import tempfile
import time

from hdrcast_serve import Serve, cpu_seconds, get_json, write_report


def start_server(exe, scene, fps, extra):
    serve = Serve(exe, [scene, "--fps", str(fps), "--max-clients", "200", *extra], timeout=30)
    return serve.p, serve.port


def get_state(port):
    return get_json(port, "/api/state")


def run(exe, scene, fps, clients, seconds, warmup, extra):
    server, port = start_server(exe, scene, fps, extra)
    try:
        sel = selectors.DefaultSelector()
        received = {}
        for _ in range(clients):
            s = socket.create_connection(("127.0.0.1", port))
            s.sendall(b"GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
            s.setblocking(False)
            sel.register(s, selectors.EVENT_READ)
            received[s] = 0
        buf = bytearray(1 << 20)
        view = memoryview(buf)

        def pump(until):
            while time.monotonic() < until:
                for key, _ in sel.select(timeout=0.1):
                    try:
                        n = key.fileobj.recv_into(view)
                    except BlockingIOError:
                        continue
                    received[key.fileobj] += n

        pump(time.monotonic() + warmup)
        s0, b0, t0 = get_state(port), dict(received), time.monotonic()
        cpu0, own0 = cpu_seconds(server.pid), os.times()
        pump(t0 + seconds)
        s1, t1 = get_state(port), time.monotonic()
        cpu1, own1 = cpu_seconds(server.pid), os.times()
        dt = t1 - t0
        per_client = sorted((received[s] - b0[s]) / dt for s in received)
        for s in received:
            s.close()
        return {
            "clients": clients,
            "watchers": s1.get("clients"),
            "fps_out": (s1["frames_out"] - s0["frames_out"]) / dt,
            "encoded_per_s": (s1["encoded"] - s0["encoded"]) / dt,
            "dropped": s1["dropped"] - s0["dropped"],
            "client_mb_per_s_min": per_client[0] / 1e6,
            "client_mb_per_s_median": per_client[len(per_client) // 2] / 1e6,
            # CPU time per second of wall time (1.0 is one core busy): the server, and this
            # process reading as the clients.
            "server_cores": (cpu1 - cpu0) / dt,
            "client_cores": ((own1.user + own1.system) - (own0.user + own0.system)) / dt,
            "stage_ms": {k: {"p50": v["p50"], "p99": v["p99"]} for k, v in s1["stage_ms"].items()},
        }
    finally:
        server.terminate()
        server.wait(timeout=10)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--exe", default="build/hdrcast")
    ap.add_argument("--scene", help="scene to serve (default: 30 generated 1920x1080 sky-day frames)")
    ap.add_argument("--fps", type=float, default=60)
    ap.add_argument("--clients", default="1,100", help="comma-separated client counts; the first is the baseline")
    ap.add_argument("--seconds", type=float, default=20)
    ap.add_argument("--warmup", type=float, default=3)
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("serve_args", nargs="*", help="more serve options, after --")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(dir="/dev/shm" if os.path.isdir("/dev/shm") else None) as tmp:
        scene = a.scene
        if not scene:
            subprocess.run([a.exe, "generate", "sky-day", "--size", "1920x1080", "--frames", "30", "--out", tmp],
                           check=True, stdout=subprocess.DEVNULL)
            scene = os.path.join(tmp, "sky-day")
        results = [run(a.exe, scene, a.fps, int(n), a.seconds, a.warmup, a.serve_args) for n in a.clients.split(",")]
    base = results[0]["fps_out"]
    cores = os.cpu_count() or 1
    for r in results:
        r["x_baseline_fps"] = r["fps_out"] / base if base else 0
        # What the extra clients cost the server, as a share of the machine: with the clients
        # on other machines, the throughput it would lose once it is bound by CPU.
        r["server_extra_share"] = (r["server_cores"] - results[0]["server_cores"]) / cores
        print(f"{r['clients']:4d} clients: {r['fps_out']:.1f} fps out ({r['x_baseline_fps']:.3f} of the first), "
              f"{r['encoded_per_s']:.1f} encoded/s, {r['dropped']} dropped, "
              f"each client {r['client_mb_per_s_min']:.1f} to {r['client_mb_per_s_median']:.1f} MB/s (min, median), "
              f"latency p50 {r['stage_ms']['latency']['p50']:.1f} / p99 {r['stage_ms']['latency']['p99']:.1f} ms, "
              f"server {r['server_cores']:.2f} cores (+{100 * r['server_extra_share']:.1f} % of the machine), "
              f"clients {r['client_cores']:.2f} cores")
    write_report(a.json, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
