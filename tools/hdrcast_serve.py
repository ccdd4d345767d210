"""What the tools and the deploy tests share: `hdrcast serve` started and its port read from its
"listening on" line, JSON over HTTP, and a process's CPU and memory from /proc."""
import http.client
import json
import os
import re
import subprocess
import time


class Serve:
    """`exe serve ARGS...` (with `--port 0` unless ARGS give --port or --unix), once it says
    where it listens: `port` (None on a Unix socket), `url`, and the process `p`. Its stderr goes
    to `log` (a file object) or is discarded."""

    def __init__(self, exe, args, log=None, timeout=60):
        args = list(args)
        if "--port" not in args and "--unix" not in args:
            args += ["--port", "0"]
        self.p = subprocess.Popen([exe, "serve", *args], stdout=subprocess.PIPE,
                                  stderr=log if log is not None else subprocess.DEVNULL)
        self.port, self.url = None, None
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            line = self.p.stdout.readline().decode(errors="replace")
            if not line:
                break
            m = re.search(r"listening on (http://[^:/]+:(\d+)/|unix:\S+)", line)
            if m:
                self.url = m.group(1)
                self.port = int(m.group(2)) if m.group(2) else None
                break
        if self.url is None:
            self.p.kill()
            self.p.wait()
            raise RuntimeError(f"hdrcast serve {' '.join(args)} did not say where it listens")

    def get_json(self, path, timeout=10):
        return get_json(self.port, path, timeout)

    def stop(self, timeout=20):
        """SIGTERM, then the exit code (SIGKILL after `timeout`)."""
        if self.p.poll() is None:
            self.p.terminate()
            try:
                self.p.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.p.kill()
        return self.p.wait()


def get_json(port, path, timeout=10):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    try:
        c.request("GET", path)
        r = c.getresponse()
        body = r.read()
        if r.status != 200:
            raise RuntimeError(f"GET {path}: HTTP {r.status}: {body[:200]!r}")
        return json.loads(body)
    finally:
        c.close()


def post_json(port, path, body):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    try:
        c.request("POST", path, json.dumps(body), {"Content-Type": "application/json"})
        r = c.getresponse()
        return r.status, r.read()
    finally:
        c.close()


def cpu_seconds(pid):
    """User plus system CPU seconds of a process, all its threads."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def proc_status(pid):
    """Resident memory (bytes), thread count and open descriptors of a process."""
    rss = threads = 0
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1]) * 1024
            elif line.startswith("Threads:"):
                threads = int(line.split()[1])
    fds = len(os.listdir(f"/proc/{pid}/fd"))
    return rss, threads, fds


def write_report(path, results):
    """Writes `results` as indented JSON to `path`, when a path was given."""
    if path:
        with open(path, "w") as f:
            json.dump(results, f, indent=1)
