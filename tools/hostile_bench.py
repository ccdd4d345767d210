#!/usr/bin/env python3
"""The attacks of issue 35 against one hdrcast executable, each with its figure: the resident
memory an attack leaves, how long a well-behaved client waits, how long a stop takes, what a
cross-origin request does. Loopback only, every loop bounded in count and time.

    python3 tools/hostile_bench.py --exe build/hdrcast [--only NAME,...] [--json F]

Run it against two builds (before and after a change) to fill a table. A figure given as
"> N s" is a cap: the attack was still holding when the tool gave up."""
import argparse, json, os, shutil, signal, socket, subprocess, tempfile, threading, time
import urllib.request

from hdrcast_serve import Serve, cpu_seconds, proc_status

WORK = tempfile.mkdtemp(prefix="hdrcast-hostile-")


def rss_mb(pid):
    try:
        return proc_status(pid)[0] / 2**20
    except OSError:
        return float("nan")


cpu_s = cpu_seconds


class Server(Serve):
    def __init__(self, exe, args, unix=None):
        super().__init__(exe, args, log=open(os.path.join(WORK, "serve.log"), "ab"), timeout=30)

    def get(self, path, timeout=5, headers=None):
        """(status, seconds); status None when no answer came within timeout."""
        t0 = time.time()
        try:
            req = urllib.request.Request(f"http://127.0.0.1:{self.port}{path}", headers=headers or {})
            with urllib.request.urlopen(req, timeout=timeout) as r:
                r.read()
                return r.status, time.time() - t0
        except urllib.error.HTTPError as e:
            return e.code, time.time() - t0
        except Exception:
            return None, time.time() - t0

    def stop(self, sig=signal.SIGTERM, cap=10):
        t0 = time.time()
        self.p.send_signal(sig)
        try:
            code = self.p.wait(cap)
        except subprocess.TimeoutExpired:
            self.p.kill()
            self.p.wait()
            return None, cap
        return code, time.time() - t0


def connect(port):
    s = socket.create_connection(("127.0.0.1", port), timeout=5)
    return s


def fmt_wait(status, seconds, cap):
    return f"> {cap:g} s (no answer)" if status is None else f"{seconds:.2f} s ({status})"


def fmt_stop(code, seconds, cap):
    return f"> {cap:g} s (killed)" if code is None else f"{seconds:.2f} s (exit {code})"


def tiny_sequence(exe):
    out = os.path.join(WORK, "seq")
    if not os.path.isdir(os.path.join(out, "sky-day")):
        subprocess.run([exe, "generate", "sky-day", "--out", out, "--size", "256x144", "--frames", "12"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return os.path.join(out, "sky-day")


def flat_rle_file(path, w, h):
    """A picture of one colour in new-style RLE: about 1 KB a scanline whatever its width."""
    line = b""
    for v in (128, 128, 128, 129):
        left = w
        while left:
            n = min(127, left)
            line += bytes([128 + n, v])
            left -= n
    with open(path, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + f"-Y {h} +X {w}\n".encode())
        head = bytes([2, 2, w >> 8, w & 255])
        for _ in range(h):
            f.write(head + line)


def attack_bad_channel(exe):
    bad = os.path.join(WORK, "bad.hdr")
    open(bad, "wb").write(os.urandom(4000))
    s = Server(exe, [bad, "--idle-stop", "2"])
    thumb = s.get("/thumbnail.jpg", timeout=10)
    time.sleep(3)
    state = s.get("/api/state", timeout=5)
    stop = s.stop()
    return {"thumbnail": fmt_wait(*thumb, 10), "api/state after the idle stop": fmt_wait(*state, 5),
            "SIGTERM": fmt_stop(*stop, 10)}


def flood(port, conns, megabytes, seconds=20):
    line = b"X-Flood: " + b"f" * 4000 + b"\r\n"
    def one():
        try:
            c = connect(port)
            c.sendall(b"GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\n")
            t0 = time.time()
            sent = 0
            while sent < megabytes << 20 and time.time() - t0 < seconds:
                c.sendall(line)
                sent += len(line)
        except OSError:
            pass
    threads = [threading.Thread(target=one) for _ in range(conns)]
    for t in threads: t.start()
    for t in threads: t.join()


def attack_header_flood(exe):
    out = {}
    for label, args, conns in (("8 x 100 MB", [], 8), ("4 x 100 MB, --auth", ["--auth", "u:p"], 4)):
        s = Server(exe, [tiny_sequence(exe), *args])
        before = rss_mb(s.p.pid)
        flood(s.port, conns, 100)
        time.sleep(0.5)
        out[f"resident MB, {label} of header lines"] = f"{before:.0f} -> {rss_mb(s.p.pid):.0f}"
        s.stop()
    return out


def attack_slow_and_idle(exe):
    s = Server(exe, [tiny_sequence(exe)])
    idle = [connect(s.port) for _ in range(1000)]
    slow = []
    for _ in range(250):
        c = connect(s.port)
        c.sendall(b"GET / HTTP/1.1\r\n")
        slow.append(c)
    done = threading.Event()
    def drip():
        while not done.wait(2):
            for c in slow:
                try: c.send(b"X")
                except OSError: pass
    t = threading.Thread(target=drip); t.start()
    time.sleep(1)
    state = s.get("/api/state", timeout=15)
    t0 = time.time()
    first = None
    try:
        c = connect(s.port); c.settimeout(15)
        c.sendall(b"GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
        got = b""
        while b"image/jpeg" not in got and time.time() - t0 < 15:
            got += c.recv(65536)
        if b"image/jpeg" in got: first = time.time() - t0
        c.close()
    except OSError:
        pass
    done.set(); t.join()
    for c in idle + slow: c.close()
    stop = s.stop()
    return {"api/state beside 1000 idle + 250 slowloris": fmt_wait(*state, 15),
            "a stream's first part": "> 15 s" if first is None else f"{first:.2f} s",
            "SIGTERM": fmt_stop(*stop, 10)}


def attack_nonreading_streams(exe):
    s = Server(exe, [tiny_sequence(exe), "--max-clients", "8"])
    stuck = []
    for _ in range(8):
        c = socket.socket(); c.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        c.connect(("127.0.0.1", s.port))
        c.sendall(b"GET /stream.mjpg HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
        stuck.append(c)
    time.sleep(0.5)
    t0 = time.time()
    back = None
    while time.time() - t0 < 40:
        try:
            st = json.load(urllib.request.urlopen(f"http://127.0.0.1:{s.port}/api/state", timeout=5))
            if st["clients"] == 0:
                back = time.time() - t0
                break
        except Exception:
            pass
        time.sleep(0.25)
    for c in stuck: c.close()
    s.stop()
    return {"slots of 8 streams that never read, back after": "> 40 s" if back is None else f"{back:.1f} s"}


def attack_sigterm(exe):
    out = {}
    for label in ("a half-sent request", "a client dripping a byte a second"):
        s = Server(exe, [tiny_sequence(exe)])
        c = connect(s.port)
        done = threading.Event()
        if label.startswith("a half"):
            c.sendall(b"POST /api/params HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                      b"Content-Length: 1000\r\n\r\n{\"middle")
        else:
            c.sendall(b"GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Drip: ")
            def drip():
                while not done.wait(1):
                    try: c.send(b"x")
                    except OSError: return
            threading.Thread(target=drip, daemon=True).start()
        time.sleep(1.5)
        out[f"SIGTERM with {label}"] = fmt_stop(*s.stop(cap=25), 25)
        done.set(); c.close()
    sock = os.path.join(WORK, "hup.sock")
    s = Server(exe, [tiny_sequence(exe), "--unix", sock], unix=True)
    time.sleep(0.5)
    code, secs = s.stop(signal.SIGHUP)
    logged = "SIGHUP" in open(os.path.join(WORK, "serve.log"), errors="replace").read()
    out["SIGHUP"] = (fmt_stop(code, secs, 10) + (", logged" if logged else ", no log line") +
                     (", socket file left" if os.path.exists(sock) else ", socket file removed"))
    return out


def follow_folder(exe):
    d = os.path.join(WORK, f"follow-{time.time_ns()}")
    os.makedirs(d)
    seq = tiny_sequence(exe)
    for i, name in enumerate(sorted(f for f in os.listdir(seq) if f.endswith(".hdr"))):
        shutil.copy(os.path.join(seq, name), os.path.join(d, f"{i:04d}.hdr"))
    return d


def followed_server(exe):
    """A server on a followed copy of the tiny sequence (%04d.hdr), its first frame shown."""
    d = follow_folder(exe)
    s = Server(exe, [os.path.join(d, "%04d.hdr"), "--follow"])
    s.get("/snapshot.jpg")
    time.sleep(1)
    return d, s


def state_of(s):
    return json.load(urllib.request.urlopen(f"http://127.0.0.1:{s.port}/api/state", timeout=5))


def attack_live_folder(exe):
    out = {}
    d, s = followed_server(exe)
    r0, c0 = rss_mb(s.p.pid), cpu_s(s.p.pid)
    shutil.copy(os.path.join(d, "0000.hdr"), os.path.join(d, "9999999.hdr"))
    time.sleep(4)
    st = state_of(s)
    out["9999999.hdr in a followed folder: source_frames, resident MB, CPU"] = (
        f"{st['source_frames']}, {r0:.0f} -> {rss_mb(s.p.pid):.0f}, {100 * (cpu_s(s.p.pid) - c0) / 4:.0f} % of a core")
    s.stop()
    d, s = followed_server(exe)
    r0 = rss_mb(s.p.pid)
    flat_rle_file(os.path.join(d, "0012.hdr"), 16384, 16384)
    time.sleep(6)
    out["a 16384x16384 frame among 256x144: resident MB, failed"] = (
        f"{r0:.0f} -> {rss_mb(s.p.pid):.0f}, {state_of(s)['failed']['reasons']}")
    s.stop()
    d, s = followed_server(exe)
    whole = open(os.path.join(d, "0003.hdr"), "rb").read()
    with open(os.path.join(d, "0012.hdr"), "wb") as f: f.write(whole[:len(whole) // 2])
    time.sleep(1)
    with open(os.path.join(d, "0012.hdr"), "ab") as f: f.write(whole[len(whole) // 2:])
    shown = False
    t0 = time.time()
    while time.time() - t0 < 5 and not shown:
        shown = state_of(s)["src_frame"] == 12
        time.sleep(0.1)
    out["a frame written in two closes"] = "shown" if shown else "lost"
    s.stop()
    return out


def attack_origins(exe):
    s = Server(exe, [tiny_sequence(exe)])
    before = urllib.request.urlopen(f"http://127.0.0.1:{s.port}/api/params").read()
    req = urllib.request.Request(f"http://127.0.0.1:{s.port}/api/params", data=b'{"middle_grey": 0.42}',
                                 headers={"Content-Type": "text/plain", "Origin": "http://evil.example"})
    try: status = urllib.request.urlopen(req, timeout=5).status
    except urllib.error.HTTPError as e: status = e.code
    after = urllib.request.urlopen(f"http://127.0.0.1:{s.port}/api/params").read()
    host, _ = s.get("/api/state", headers={"Host": "attacker.example"})
    s.stop()
    return {"a no-cors text/plain POST from another origin": f"{status}, {'applied' if after != before else 'not applied'}",
            "Host: attacker.example": str(host)}


def attack_unix(exe):
    sock = os.path.join(WORK, "live.sock")
    first = Server(exe, [tiny_sequence(exe), "--unix", sock], unix=True)
    time.sleep(0.5)
    p = subprocess.Popen([exe, "serve", tiny_sequence(exe), "--unix", sock], stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    try:
        code = p.wait(3)
    except subprocess.TimeoutExpired:
        code = "running"
    c = socket.socket(socket.AF_UNIX)
    try:
        c.settimeout(3); c.connect(sock); c.sendall(b"GET /api/state HTTP/1.0\r\n\r\n")
        reached = c.recv(64).startswith(b"HTTP/1.1 200")
    except OSError:
        reached = False
    c.close()
    if code == "running":
        p.send_signal(signal.SIGTERM); p.wait(5)
    first.stop()
    second = "refused (exit 1)" if code == 1 else ("took the path" if code == "running" else f"exit {code}")
    return {"a second server on a live --unix path": f"{second}; a server {'answers' if reached else 'does not answer'} there"}


def attack_render(exe):
    d = os.path.join(WORK, "garbage")
    os.makedirs(d, exist_ok=True)
    for i in range(3):
        open(os.path.join(d, f"{i:04d}.hdr"), "wb").write(os.urandom(3000))
    t0 = time.time()
    try:
        code = subprocess.run([exe, "render", d, "--out", os.path.join(WORK, "out")], capture_output=True,
                              timeout=30).returncode
    except subprocess.TimeoutExpired:
        return {"render of three unreadable frames": "> 30 s (killed)"}
    return {"render of three unreadable frames": f"{time.time() - t0:.2f} s (exit {code})"}


def request_rate(exe):
    """Not an attack: what the path a request takes costs, /api/state answered a second on one
    kept connection and on a new connection each (one client, 4 s each)."""
    import http.client
    s = Server(exe, [tiny_sequence(exe)])
    def rate(keep):
        n, t0 = 0, time.time()
        c = http.client.HTTPConnection("127.0.0.1", s.port, timeout=5)
        while time.time() - t0 < 4:
            if not keep:
                c = http.client.HTTPConnection("127.0.0.1", s.port, timeout=5)
            c.request("GET", "/api/state")
            c.getresponse().read()
            n += 1
            if not keep:
                c.close()
        return n / (time.time() - t0)
    out = {"answers a second, one kept connection": f"{rate(True):.0f}",
           "answers a second, a new connection each": f"{rate(False):.0f}"}
    s.stop()
    return out


ATTACKS = {"bad_channel": attack_bad_channel, "header_flood": attack_header_flood,
           "slow_and_idle": attack_slow_and_idle, "nonreading_streams": attack_nonreading_streams,
           "signals": attack_sigterm, "live_folder": attack_live_folder, "origins": attack_origins,
           "unix": attack_unix, "render": attack_render, "request_rate": request_rate}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--exe", required=True)
    ap.add_argument("--only", default="")
    ap.add_argument("--json", help="write the figures here")
    a = ap.parse_args()
    import resource
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (hard, hard))
    names = a.only.split(",") if a.only else list(ATTACKS)
    figures = {}
    try:
        for n in names:
            for k, v in ATTACKS[n](a.exe).items():
                figures[k] = v
                print(f"{k}: {v}", flush=True)
    finally:
        shutil.rmtree(WORK, ignore_errors=True)
    if a.json:
        json.dump(figures, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
