"""What the deploy tests share: a check that prints and counts its failures, polling for a
condition (times HDRCAST_TEST_TIME_SCALE), a free loopback port; and tools/hdrcast_serve.py
(starting serve, JSON, /proc figures) on the import path."""
import os
import socket
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "tools"))

SCALE = max(1.0, float(os.environ.get("HDRCAST_TEST_TIME_SCALE", "1")))
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)
    return ok


def poll(probe, seconds, every=0.1):
    """`probe()` once it is true, or None after `seconds` (times SCALE)."""
    end = time.monotonic() + seconds * SCALE
    while time.monotonic() < end:
        value = probe()
        if value:
            return value
        time.sleep(every)
    return None


def wait_for(probe, seconds, what):
    """The same, raising when the time runs out."""
    value = poll(probe, seconds)
    if not value:
        raise RuntimeError("timed out waiting for " + what)
    return value


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]
