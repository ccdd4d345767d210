#!/usr/bin/env python3
"""Long-running `hdrcast serve` with stream clients attached: samples the server's state, memory,
threads and descriptors, and writes a JSON and Markdown report (outside CI; hours)."""

import argparse
import http.client
import json
import math
import os
import re
import subprocess
import sys
import threading
import time

from hdrcast_serve import Serve, get_json, post_json, proc_status


class StreamClient(threading.Thread):
    """Reads /stream.mjpg part by part; counts frames and checks each is a whole JPEG.
    With reconnect_every > 0 it drops the connection and connects again that often."""

    def __init__(self, port, reconnect_every=0.0):
        super().__init__(daemon=True)
        self.port, self.reconnect_every = port, reconnect_every
        self.frames = self.bad_parts = self.connects = self.errors = 0
        self.last_frame_at = time.monotonic()
        self.stop = threading.Event()

    def run(self):
        while not self.stop.is_set():
            try:
                self.read_stream()
            except Exception as e:  # counted; the soak judges whether frames kept coming
                self.errors += 1
                self.last_error = repr(e)
                time.sleep(0.5)

    def read_stream(self):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=10)
        c.request("GET", "/stream.mjpg")
        r = c.getresponse()
        if r.status != 200:
            raise RuntimeError(f"stream: HTTP {r.status}")
        self.connects += 1
        began = time.monotonic()
        try:
            while not self.stop.is_set():
                if self.reconnect_every > 0 and time.monotonic() - began > self.reconnect_every:
                    return
                line = r.fp.readline()
                if not line:
                    raise RuntimeError("stream ended")
                if not line.startswith(b"Content-Type"):
                    continue
                length = None
                while True:
                    h = r.fp.readline()
                    if h in (b"\r\n", b""):
                        break
                    m = re.match(rb"Content-Length:\s*(\d+)", h)
                    if m:
                        length = int(m.group(1))
                if length is None:
                    self.bad_parts += 1
                    continue
                jpeg = r.fp.read(length)
                if len(jpeg) != length or jpeg[:2] != b"\xff\xd8" or jpeg[-2:] != b"\xff\xd9":
                    self.bad_parts += 1
                else:
                    self.frames += 1
                    self.last_frame_at = time.monotonic()
        finally:
            c.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--exe", default="build/hdrcast")
    ap.add_argument("--scene", default="sample_sequences/sky-day.json")
    ap.add_argument("--seconds", type=float, default=3600)
    ap.add_argument("--interval", type=float, default=30, help="seconds between samples")
    ap.add_argument("--out", default="build/serve-soak", help="folder for report.json and report.md")
    ap.add_argument("serve_args", nargs="*", help="more arguments for hdrcast serve (after --)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)

    serve = Serve(a.exe, [a.scene, *a.serve_args], log=open(os.path.join(a.out, "server.log"), "w"))
    server, port = serve.p, serve.port
    threading.Thread(target=lambda: server.stdout.read(), daemon=True).start()

    steady = StreamClient(port)                      # attached the whole time
    churn = StreamClient(port, reconnect_every=20)   # connects again every 20 s
    steady.start()
    churn.start()

    samples, began = [], time.monotonic()
    params_posted = params_refused = 0
    while time.monotonic() - began < a.seconds and server.poll() is None:
        time.sleep(a.interval)
        st = get_json(port, "/api/state")
        rss, threads, fds = proc_status(server.pid)
        # A live change now and then, as a user at the page would make.
        bias = [0.0, 0.5, -0.5][len(samples) % 3]
        if post_json(port, "/api/params", {"exposure_bias": bias})[0] == 200:
            params_posted += 1
        else:
            params_refused += 1
        samples.append({"t": round(time.monotonic() - began, 1), "rss": rss, "threads": threads, "fds": fds,
                        "frames_out": st["frames_out"], "encoded": st["encoded"], "dropped": st["dropped"],
                        "failed": st["failed"]["total"], "nonfinite": st["nonfinite"], "key": st["key"],
                        "adapted": st["adapted"], "exposure": st["exposure"], "fps_out": st["fps_out"],
                        "latency_p99": st["stage_ms"].get("latency", {}).get("p99"),
                        "client_frames": steady.frames, "clients": st["clients"]})
        s = samples[-1]
        print(f"[{s['t']:7.0f} s] frames {s['frames_out']} client {s['client_frames']} rss {rss / 1e6:.1f} MB "
              f"threads {threads} fds {fds} adapted {s['adapted']:.4g} nonfinite {s['nonfinite']}", flush=True)

    alive = server.poll() is None
    steady.stop.set()
    churn.stop.set()
    stalled_for = time.monotonic() - steady.last_frame_at
    steady_errors, churn_errors = steady.errors, churn.errors  # before the server stops
    if alive:
        server.terminate()
        try:
            server.wait(timeout=5)
        except subprocess.TimeoutExpired:
            server.kill()
    if len(samples) < 2:
        sys.exit("too short: fewer than two samples")

    half = samples[len(samples) // 2]
    last = samples[-1]
    adapted = [s["adapted"] for s in samples]
    finite = all(math.isfinite(v) for s in samples for v in (s["key"], s["adapted"], s["exposure"]))
    report = {
        "scene": a.scene, "seconds": last["t"], "samples": len(samples),
        "frames_out": last["frames_out"], "encoded": last["encoded"], "dropped": last["dropped"],
        "failed": last["failed"], "nonfinite": last["nonfinite"], "finite_state": finite,
        "steady_client_frames": steady.frames, "steady_client_bad_parts": steady.bad_parts,
        "steady_client_reconnects": steady.connects - 1, "steady_client_errors": steady_errors,
        "churn_client_frames": churn.frames, "churn_client_connects": churn.connects,
        "churn_client_bad_parts": churn.bad_parts, "churn_client_errors": churn_errors, "stream_stalled_s_at_end": round(stalled_for, 1),
        "params_posted": params_posted, "params_refused": params_refused,
        "rss_first": samples[0]["rss"], "rss_half": half["rss"], "rss_end": last["rss"],
        "rss_growth_second_half_bytes": last["rss"] - half["rss"],
        "rss_max": max(s["rss"] for s in samples),
        "threads_first": samples[0]["threads"], "threads_max": max(s["threads"] for s in samples),
        "threads_end": last["threads"], "fds_first": samples[0]["fds"],
        "fds_max": max(s["fds"] for s in samples), "fds_end": last["fds"],
        "adapted_min": min(adapted), "adapted_max": max(adapted),
        "fps_out_min": min(s["fps_out"] for s in samples[1:]), "latency_p99_ms_end": last["latency_p99"],
        "server_alive_at_end": alive,
    }
    checks = {
        "server stayed up": alive,
        "no nonfinite values": report["nonfinite"] == 0 and finite,
        "rss growth over the second half under 1 MB": report["rss_growth_second_half_bytes"] < 1 << 20,
        "threads did not grow": report["threads_end"] <= report["threads_first"] + 2,
        "descriptors did not grow": report["fds_end"] <= report["fds_first"] + 4,
        "the steady client kept receiving": stalled_for < 5 and steady.bad_parts == 0 and steady.frames > 0,
        "every params update taken": params_refused == 0,
    }
    report["checks"] = checks
    with open(os.path.join(a.out, "report.json"), "w") as f:
        json.dump({"report": report, "samples": samples}, f, indent=1)
    with open(os.path.join(a.out, "report.md"), "w") as f:
        f.write(f"# serve soak: {a.scene}, {last['t'] / 60:.1f} minutes\n\n| figure | value |\n|---|---|\n")
        for k, v in report.items():
            if k != "checks":
                f.write(f"| {k} | {v} |\n")
        f.write("\n| check | passed |\n|---|---|\n")
        for k, v in checks.items():
            f.write(f"| {k} | {'yes' if v else '**no**'} |\n")
    print(open(os.path.join(a.out, "report.md")).read())
    sys.exit(0 if all(checks.values()) else 1)


if __name__ == "__main__":
    main()
