#!/usr/bin/env python3
"""deploy/kiosk/hdrcast-kiosk against Debian's Chromium (headless here) and a real hdrcast.

Started while nothing listens, it must not start the browser; once hdrcast listens, the browser
must come up and its page stream (the server counts a client); a browser killed with SIGKILL must
be started again and stream again; SIGTERM must end the script and its browser.

    kiosk_script_test.py HDRCAST_EXE SCENE
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import urllib.request

from checks import SCALE, check, failures, free_port, poll

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
def children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(c) for c in f.read().split()]
    except OSError:
        return []


def browser_of(script):
    """The browser the script runs (its child named chromium or chrome, not its curl or sleep),
    or None."""
    for c in children(script.pid):
        try:
            with open(f"/proc/{c}/comm") as f:
                if f.read().strip().startswith("chrom"):
                    return c
        except OSError:
            pass
    return None


def clients(port):
    try:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/state", timeout=2) as r:
            return json.load(r).get("clients", 0)
    except OSError:
        return -1


def alive(pid):
    try:
        os.kill(pid, 0)
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[1][0] != "Z"
    except OSError:
        return False


def main():
    exe, scene = sys.argv[1], sys.argv[2]
    port = free_port()
    tmp = tempfile.mkdtemp(prefix="hdrcast-kiosk-")
    env = dict(os.environ,
               HDRCAST_KIOSK_URL=f"http://127.0.0.1:{port}/?kiosk=1",
               HDRCAST_KIOSK_BROWSER=os.environ.get("CHROMIUM", "/usr/bin/chromium"),
               HDRCAST_KIOSK_FLAGS="--headless=new --no-sandbox --disable-gpu --disable-dev-shm-usage",
               HDRCAST_KIOSK_PROFILE=os.path.join(tmp, "profile"))
    log = open(os.path.join(tmp, "kiosk.log"), "w+")
    script = subprocess.Popen([os.path.join(ROOT, "deploy/kiosk/hdrcast-kiosk")], env=env,
                              stdout=log, stderr=subprocess.STDOUT)
    server = None
    try:
        # Nothing listens: the script waits, and says so, with no browser.
        said = poll(lambda: "waiting for" in open(log.name).read(), 10)
        check(bool(said), "the kiosk says it waits for the server")
        early = poll(lambda: browser_of(script), 2)
        check(early is None, "no browser while the server does not answer")
        server = subprocess.Popen([exe, "serve", scene, "--port", str(port)],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        first = poll(lambda: browser_of(script), 20)
        check(first is not None, "the browser starts once the server answers")
        check(bool(poll(lambda: clients(port) >= 1, 30)), "the kiosk's page streams")
        # The browser dies: the script starts another, which streams too.
        if first:
            try:
                os.kill(first, signal.SIGKILL)
            except ProcessLookupError:
                check(False, "the first browser ended by itself")
            second = poll(lambda: (lambda b: b if b and b != first else None)(browser_of(script)), 20)
            check(second is not None, "a killed browser is started again")
            check(bool(poll(lambda: clients(port) >= 1, 30)), "the new browser's page streams")
        else:
            second = None
        # SIGTERM: the browser and then the script end.
        script.send_signal(signal.SIGTERM)
        try:
            code = script.wait(timeout=15 * SCALE)
        except subprocess.TimeoutExpired:
            code = None
        check(code == 0, f"SIGTERM ends the kiosk script (exit {code})")
        if second:
            check(bool(poll(lambda: not alive(second), 10)), "and its browser")
        check(bool(poll(lambda: clients(port) == 0, 20)), "the server sees the kiosk go")
    finally:
        if script.poll() is None:
            script.kill()
        if server:
            server.terminate()
            server.wait(timeout=10)
        log.seek(0)
        said = log.read()
        # The script's own lines; the browser's too (it is noisy: no D-Bus here) on a failure.
        lines = [l for l in said.splitlines() if failures or l.startswith("hdrcast-kiosk:")]
        print("\n".join("  kiosk: " + l for l in lines[-80:]), flush=True)
    if failures:
        print(f"{len(failures)} kiosk check(s) failed", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
