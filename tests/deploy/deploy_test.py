#!/usr/bin/env python3
"""hdrcast behind Debian's nginx and as HLS, on loopback, as deploy/ describes them.

Starts `hdrcast serve` and checks the clients people point at MJPEG servers (ffmpeg, ffprobe
and VLC on mjpg-streamer's and ustreamer's URLs); then nginx with deploy/nginx/hdrcast.conf
(TLS with a certificate made here), and checks through nginx: the page in Chromium, 200 stream clients at the scene's rate
beside a few direct ones, and the latency nginx adds (each part's X-Timestamp against its
arrival, p50/p99, through nginx against direct in the same seconds). Then deploy/hls/hdrcast-hls
turns the stream into HLS: ffprobe reads the playlist through nginx, Chromium plays it with
hls.js, and the bandwidth is set against the MJPEG stream's at the same size and rate.

    deploy_test.py HDRCAST_EXE SCENE [--clients N] [--seconds S] [--json OUT]

Exit 0 when every check holds; the figures are printed (and written to OUT).
"""
import argparse
import asyncio
import json
import os
import re
import shutil
import signal
import ssl
import subprocess
import sys
import tempfile
import time
import urllib.request

from checks import SCALE, check, failures, free_port, wait_for
from hdrcast_serve import Serve

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def start_hdrcast(exe, scene, tmp):
    serve = Serve(exe, [scene, "--max-clients", "400"], log=open(os.path.join(tmp, "hdrcast.log"), "w"))
    return serve.p, serve.port


def start_nginx(tmp, hdrcast_port):
    """deploy/nginx/hdrcast.conf on loopback: its ports, certificate and folders moved to tmp."""
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2",
                    "-subj", "/CN=127.0.0.1", "-addext", "subjectAltName=IP:127.0.0.1",
                    "-keyout", os.path.join(tmp, "key.pem"), "-out", os.path.join(tmp, "cert.pem")],
                   check=True, capture_output=True)
    port = free_port()
    site = open(os.path.join(ROOT, "deploy/nginx/hdrcast.conf")).read()
    for old, new in [("listen 443 ssl", f"listen 127.0.0.1:{port} ssl"),
                     ("server 127.0.0.1:8080;", f"server 127.0.0.1:{hdrcast_port};"),
                     ("/etc/ssl/hdrcast/", tmp + "/"),
                     ("/var/lib/hdrcast", tmp)]:
        if old not in site:
            raise RuntimeError(f"deploy/nginx/hdrcast.conf no longer has '{old}'")
        site = site.replace(old, new)
    open(os.path.join(tmp, "site.conf"), "w").write(site)
    user = "user root;" if os.geteuid() == 0 else ""
    temp = "".join(f"{k}_temp_path {tmp}/{k};\n" for k in
                   ["client_body", "proxy", "fastcgi", "uwsgi", "scgi"])
    open(os.path.join(tmp, "nginx.conf"), "w").write(f"""
{user}
worker_processes 2;
daemon off;
pid {tmp}/nginx.pid;
error_log {tmp}/nginx-error.log warn;
events {{ worker_connections 4096; }}
http {{
  access_log off;
  {temp}
  include {tmp}/site.conf;
}}
""")
    nginx = shutil.which("nginx") or "/usr/sbin/nginx"
    p = subprocess.Popen([nginx, "-p", tmp, "-c", os.path.join(tmp, "nginx.conf")],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    ctx = insecure_tls()

    def up():
        try:
            return urllib.request.urlopen(f"https://127.0.0.1:{port}/api/state", context=ctx,
                                          timeout=2).status == 200
        except Exception:
            if p.poll() is not None:
                raise RuntimeError("nginx exited: " + p.stderr.read())
            return False
    wait_for(up, 20, "nginx")
    return p, port


_tls = None


def insecure_tls():
    """One client context for every connection (making one reads the system's CA store)."""
    global _tls
    if _tls is None:
        _tls = ssl.create_default_context()
        _tls.check_hostname = False
        _tls.verify_mode = ssl.CERT_NONE  # the certificate this test made
    return _tls


class StreamClient:
    """One MJPEG stream: parts counted, each part's lag (arrival minus X-Timestamp) kept."""

    def __init__(self, port, tls, path="/stream.mjpg"):
        self.port, self.tls, self.path = port, tls, path
        self.parts, self.bytes, self.lags, self.error = 0, 0, [], None
        self.first = self.last = None

    async def connect(self):
        """Connects and reads the response's head; True when it is a 200."""
        try:
            self.reader, self.writer = await asyncio.open_connection(
                "127.0.0.1", self.port, ssl=insecure_tls() if self.tls else None)
            # HTTP/1.0: the body comes as it is, not in chunks (nginx chunks a 1.1 response).
            self.writer.write(f"GET {self.path} HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n".encode())
            await self.writer.drain()
            head = await asyncio.wait_for(self.reader.readuntil(b"\r\n\r\n"), 20 * SCALE)
            if b" 200 " not in head.split(b"\r\n")[0]:
                raise RuntimeError(head.split(b"\r\n")[0].decode())
            return True
        except Exception as e:  # noqa: BLE001 - reported as the client's failure
            self.error = f"{type(e).__name__}: {e}"
            return False

    async def run(self, until):
        """Reads parts until `until` (time.monotonic())."""
        try:
            buffer = b""
            while time.monotonic() < until:
                data = await asyncio.wait_for(self.reader.read(65536), timeout=5 * SCALE)
                if not data:
                    raise RuntimeError("the stream ended")
                buffer = self.take_parts(buffer + data)
            self.writer.close()
        except Exception as e:  # noqa: BLE001 - reported as the client's failure
            self.error = f"{type(e).__name__}: {e}"

    def take_parts(self, buffer):
        """Counts the whole parts in `buffer`; returns what is left of it."""
        while True:
            head_end = buffer.find(b"\r\n\r\n")
            if head_end < 0:
                return buffer
            head = buffer[:head_end]
            length = re.search(rb"Content-Length: (\d+)", head)
            if not length:  # not a part's headers (cannot happen in a well-formed stream)
                buffer = buffer[head_end + 4:]
                continue
            size = int(length.group(1))
            if len(buffer) < head_end + 4 + size:
                return buffer
            stamp = re.search(rb"X-Timestamp: ([0-9.]+)", head)
            if stamp:
                self.lags.append(time.time() - float(stamp.group(1)))
            self.bytes += size
            self.parts += 1
            self.first = self.first or time.monotonic()
            self.last = time.monotonic()
            buffer = buffer[head_end + 4 + size:]


def percentile(values, p):
    if not values:
        return float("nan")
    v = sorted(values)
    return v[min(len(v) - 1, int(p * len(v)))]


def state(port):
    return json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/api/state", timeout=5))


def node_check(mode, url):
    out = subprocess.run(["node", os.path.join(ROOT, "tests/deploy/browser_check.mjs"), mode, url],
                         capture_output=True, text=True, timeout=180)
    try:
        return json.loads(out.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        return {"ok": False, "error": out.stdout + out.stderr}


def run_load(hdrcast_port, nginx_port, clients, seconds):
    """`clients` streams through nginx and 8 direct ones, over the same seconds."""
    proxied = [StreamClient(nginx_port, True) for _ in range(clients)]
    direct = [StreamClient(hdrcast_port, False) for _ in range(8)]

    async def all_of():
        everyone = proxied + direct
        connected = await asyncio.gather(*(c.connect() for c in everyone))
        # The window starts once every client is in (the handshakes take a while).
        until = time.monotonic() + seconds * SCALE
        await asyncio.gather(*(c.run(until) for c, ok in zip(everyone, connected) if ok))
    asyncio.run(all_of())
    return proxied, direct


def hls_chain(tmp, hdrcast_port, nginx_port, fps, width, height):
    out = os.path.join(tmp, "hls")
    os.makedirs(out, exist_ok=True)
    shutil.copy(os.path.join(ROOT, "deploy/hls/player.html"), out)
    shutil.copy(os.path.join(ROOT, "tests/browser/node_modules/hls.js/dist/hls.min.js"), out)
    log = open(os.path.join(tmp, "ffmpeg.log"), "w")
    ff = subprocess.Popen([os.path.join(ROOT, "deploy/hls/hdrcast-hls"),
                           f"http://127.0.0.1:{hdrcast_port}/stream.mjpg", out, str(int(round(fps)))],
                          stdout=log, stderr=subprocess.STDOUT)
    figures = {}
    try:
        playlist = os.path.join(out, "stream.m3u8")

        def segments():
            try:
                text = open(playlist).read()
            except OSError:
                return None
            return text if text.count("#EXTINF") >= 3 else None
        wait_for(segments, 40, "three HLS segments")
        probe = subprocess.run(
            ["ffprobe", "-v", "error", "-tls_verify", "0", "-show_entries",
             "stream=codec_name,width,height", "-of", "json",
             f"https://127.0.0.1:{nginx_port}/hls/stream.m3u8"],
            capture_output=True, text=True, timeout=60)
        streams = json.loads(probe.stdout or "{}").get("streams", [])
        check(bool(streams) and streams[0].get("codec_name") == "h264" and
              streams[0].get("width") == width and streams[0].get("height") == height,
              f"ffprobe reads the playlist through nginx: {streams or probe.stderr.strip()}")
        played = node_check("hls", f"https://127.0.0.1:{nginx_port}/hls/player.html")
        check(played.get("ok", False), f"Chromium plays the HLS stream with hls.js: {played}")
        figures["hls_lag_p50_s"] = played.get("lag_p50")
        # Bandwidth: the segments' bytes over their durations (EXTINF), the latest few.
        text = open(playlist).read()
        durations = [float(x) for x in re.findall(r"#EXTINF:([0-9.]+)", text)]
        names = re.findall(r"^(segment-\d+\.ts)$", text, re.M)
        sizes = [os.path.getsize(os.path.join(out, n)) for n in names if os.path.exists(os.path.join(out, n))]
        if durations and sizes:
            figures["hls_bytes_per_s"] = sum(sizes) / sum(durations[-len(sizes):])
    finally:
        ff.send_signal(signal.SIGINT)
        try:
            ff.wait(10)
        except subprocess.TimeoutExpired:
            ff.kill()
    return figures


def real_clients(tmp, port, width):
    """ffmpeg, ffprobe and VLC as Home Assistant, OctoPrint and friends set them up."""
    base = f"http://127.0.0.1:{port}"
    ff = subprocess.run(["ffmpeg", "-hide_banner", "-loglevel", "error", "-nostdin",
                         "-i", base + "/?action=stream", "-frames:v", "5", "-f", "null", "-"],
                        capture_output=True, text=True, timeout=60)
    check(ff.returncode == 0, f"ffmpeg decodes 5 frames of /?action=stream {ff.stderr.strip()[:300]}")
    probe = subprocess.run(["ffprobe", "-v", "error", "-show_entries", "stream=codec_name,width",
                            "-of", "json", base + "/?action=snapshot"],
                           capture_output=True, text=True, timeout=60)
    streams = json.loads(probe.stdout or "{}").get("streams", [])
    check(bool(streams) and streams[0].get("codec_name") == "mjpeg" and
          streams[0].get("width") == width, f"ffprobe reads /?action=snapshot: {streams}")
    small = os.path.join(tmp, "small-%d.jpg")
    ff = subprocess.run(["ffmpeg", "-hide_banner", "-loglevel", "error", "-nostdin", "-i",
                         base + "/stream?width=64&fps=4", "-frames:v", "3", small],
                        capture_output=True, text=True, timeout=60)
    sizes = []
    for i in (1, 2, 3):
        p = subprocess.run(["ffprobe", "-v", "error", "-show_entries", "stream=width", "-of",
                            "csv=p=0", small % i], capture_output=True, text=True)
        sizes.append(p.stdout.strip())
    check(ff.returncode == 0 and sizes == ["64"] * 3,
          f"ffmpeg reads /stream?width=64&fps=4: frames {sizes} wide")
    cvlc = shutil.which("cvlc")
    if not cvlc:
        check(False, "cvlc is not installed (scripts/test-deploy installs vlc-bin)")
        return
    # VLC refuses to run as root: as nobody then.
    vlc_dir = os.path.join(tmp, "vlc")
    os.makedirs(vlc_dir, exist_ok=True)
    os.chmod(vlc_dir, 0o777)  # nobody writes here
    out = os.path.join(vlc_dir, "vlc.mjpg")
    as_user = ["setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups"] \
        if os.geteuid() == 0 else []
    # It plays a live stream until stopped: stopped once it has written three frames.
    vlc = subprocess.Popen(as_user + ["env", "HOME=" + vlc_dir, cvlc, "-I", "dummy",
                                      base + "/?action=stream", "--sout",
                                      "#std{access=file,mux=mpjpeg,dst=" + out + "}"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)

    def written():
        if not os.path.exists(out):
            return 0
        return open(out, "rb").read().count(b"Content-Type: image/jpeg")
    try:
        wait_for(lambda: written() >= 3 or vlc.poll() is not None, 60, "VLC's frames")
    except RuntimeError:
        pass
    parts = written()
    vlc.terminate()
    try:
        _, err = vlc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        vlc.kill()
        _, err = vlc.communicate()
    said = err or ""
    check(parts >= 3, f"VLC (cvlc) reads /?action=stream and writes its frames again ({parts} parts)"
          + ("" if parts >= 3 else said[-500:]))
    # VLC asks with `Range: bytes=0-` first: a 206 without Content-Range made it log this and
    # retry over HTTP/1.0.
    http_failed = "HTTP connection failure" in said
    check(not http_failed, "VLC's first connection does not fail"
          + (": " + said[-500:] if http_failed else ""))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("exe")
    ap.add_argument("scene")
    ap.add_argument("--clients", type=int, default=200)
    ap.add_argument("--seconds", type=float, default=8)
    ap.add_argument("--json")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="hdrcast-deploy-")
    os.chmod(tmp, 0o755)
    hdrcast = nginx = None
    figures = {}
    try:
        hdrcast, hport = start_hdrcast(args.exe, args.scene, tmp)
        nginx, nport = start_nginx(tmp, hport)
        s = state(hport)
        fps, width, height = s["fps"], s["width"], s["height"]
        figures.update(scene_fps=fps, width=width, height=height)
        page = urllib.request.urlopen(f"https://127.0.0.1:{nport}/", context=insecure_tls(), timeout=10)
        check(page.status == 200 and b"<img id=\"stream\"" in page.read(), "the page over TLS")
        real_clients(tmp, hport, width)
        seen = node_check("page", f"https://127.0.0.1:{nport}/")
        check(seen.get("ok", False), f"Chromium shows the stream through nginx: {seen}")

        proxied, direct = run_load(hport, nport, args.clients, args.seconds)
        errors = [c.error for c in proxied + direct if c.error]
        check(not errors, f"every client streamed to the end ({len(errors)} did not: {errors[:3]})")
        window = args.seconds * SCALE

        def rate(c):
            return (c.parts - 1) / (c.last - c.first) if c.parts > 2 and c.last > c.first else 0
        rates = sorted(rate(c) for c in proxied)
        served = state(hport)["fps_out"]
        figures.update(clients=args.clients, seconds=window, served_fps=served,
                       proxied_fps_min=rates[0] if rates else 0,
                       proxied_fps_p50=percentile(rates, 0.5),
                       direct_fps_p50=percentile([rate(c) for c in direct], 0.5))
        check(rates and rates[0] >= 0.8 * served,
              f"each of {args.clients} clients through nginx got at least 80 % of the served "
              f"{served:.1f} fps (slowest {rates[0] if rates else 0:.1f})")
        lag_proxied = [x for c in proxied for x in c.lags[1:]]  # the first part may be an old frame
        lag_direct = [x for c in direct for x in c.lags[1:]]
        for name, lags in [("proxied", lag_proxied), ("direct", lag_direct)]:
            figures[f"{name}_lag_p50_ms"] = 1000 * percentile(lags, 0.5)
            figures[f"{name}_lag_p99_ms"] = 1000 * percentile(lags, 0.99)
        figures["nginx_adds_p50_ms"] = figures["proxied_lag_p50_ms"] - figures["direct_lag_p50_ms"]
        figures["nginx_adds_p99_ms"] = figures["proxied_lag_p99_ms"] - figures["direct_lag_p99_ms"]
        check(figures["proxied_lag_p50_ms"] < 500 * SCALE,
              f"a frame reaches a client through nginx in {figures['proxied_lag_p50_ms']:.1f} ms "
              f"(p50; direct {figures['direct_lag_p50_ms']:.1f} ms)")
        mjpeg = [c.bytes / (c.last - c.first) for c in direct if c.parts > 2 and c.last > c.first]
        figures["mjpeg_bytes_per_s"] = percentile(mjpeg, 0.5)

        figures.update(hls_chain(tmp, hport, nport, fps, width, height))
    except Exception as e:  # noqa: BLE001 - the run's failure, with what the servers said
        check(False, f"{type(e).__name__}: {e}")
        for name in ["hdrcast.log", "nginx-error.log", "ffmpeg.log"]:
            path = os.path.join(tmp, name)
            if os.path.exists(path):
                print(f"--- {name}\n" + open(path).read()[-3000:])
    finally:
        for p in [nginx, hdrcast]:
            if p and p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
    if "hls_bytes_per_s" in figures and figures.get("mjpeg_bytes_per_s"):
        figures["hls_over_mjpeg"] = figures["hls_bytes_per_s"] / figures["mjpeg_bytes_per_s"]
    print(json.dumps({k: round(v, 3) if isinstance(v, float) else v for k, v in figures.items()},
                     indent=1))
    if args.json:
        json.dump(figures, open(args.json, "w"), indent=1)
    shutil.rmtree(tmp, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
