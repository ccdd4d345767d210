#!/usr/bin/python3
"""The stream clients people point at MJPEG servers, from Debian: OpenCV's Python module (its
FFmpeg backend, as camera scripts use it) and GStreamer (souphttpsrc ! multipartdemux ! jpegdec,
as pipelines and Frigate-like tools use it). Each reads mjpg-streamer's and ustreamer's aliases,
a capped and a narrow stream of a channel, and a playlist whose items differ in size: one size on
one connection, and no black frame where OpenCV's scaler used to give up.

    real_clients_test.py HDRCAST_EXE LIBRARY PLAYLIST_ITEMS   (e.g. sky-day,tunnel-exit)

Runs with Debian's /usr/bin/python3 (the one python3-opencv installs into).
"""
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.request

import cv2
from checks import SCALE, check, failures
from hdrcast_serve import Serve

def get_json(url):
    with urllib.request.urlopen(url, timeout=10) as r:
        return json.load(r)


def opencv_frames(url, count, seconds=20):
    """`count` frames of `url` through OpenCV (fewer if it stops), with when each came."""
    cap = cv2.VideoCapture(url, cv2.CAP_FFMPEG)
    frames, times = [], []
    end = time.monotonic() + seconds * SCALE
    while cap.isOpened() and len(frames) < count and time.monotonic() < end:
        ok, frame = cap.read()
        if not ok:
            break
        frames.append(frame)
        times.append(time.monotonic())
    cap.release()
    return frames, times


def gstreamer_frames(url, count, tmp):
    """Decodes `count` frames of `url` with GStreamer; the exit code and what it said."""
    out = os.path.join(tmp, "gst-%05d.png")
    p = subprocess.run(["gst-launch-1.0", "-q", "souphttpsrc", f"location={url}", "!",
                        "multipartdemux", "!", "jpegdec", "!", "identity", f"eos-after={count + 1}",  # the buffer after the last one is the EOS
                        "!", "videoconvert", "!", "pngenc", "!", "multifilesink",
                        f"location={out}"],
                       capture_output=True, text=True, timeout=60 * SCALE)
    files = sorted(f for f in os.listdir(tmp) if f.startswith("gst-"))
    sizes = set()
    for f in files:
        img = cv2.imread(os.path.join(tmp, f))
        sizes.add(None if img is None else img.shape[1::-1])
        os.remove(os.path.join(tmp, f))
    return p.returncode, len(files), sizes, (p.stdout + p.stderr).strip()


def main():
    exe, library, items = sys.argv[1], sys.argv[2], sys.argv[3]
    tmp = tempfile.mkdtemp(prefix="hdrcast-clients-")
    log = open(os.path.join(tmp, "hdrcast.log"), "w+")
    server = Serve(exe, [library, "--playlist", items, "--dwell", "1"], log=log)
    try:
        base = server.url.rstrip("/")
        first = items.split(",")[0]
        channel = f"{base}/c/{first}"
        info = {c["name"]: c for c in get_json(base + "/api/channels")["channels"]}
        width, height = info[first]["width"], info[first]["height"]
        sizes = {n: (info[n]["width"], info[n]["height"]) for n in items.split(",")}
        check(len(set(sizes.values())) > 1, f"the playlist's items differ in size: {sizes}")

        aliases = ["/stream.mjpg", "/stream", "/?action=stream"]
        for path in aliases:
            frames, _ = opencv_frames(channel + path, 3)
            shapes = {f.shape[1::-1] for f in frames}
            check(len(frames) == 3 and shapes == {(width, height)},
                  f"OpenCV reads {first}{path}: {len(frames)} frames of {shapes}")
            code, n, got, said = gstreamer_frames(channel + path, 3, tmp)
            check(code == 0 and n == 3 and got == {(width, height)},
                  f"GStreamer reads {first}{path}: exit {code}, {n} frames of {got} {said[-300:]}")
        narrow = width // 2
        frames, _ = opencv_frames(f"{channel}/stream.mjpg?width={narrow}", 3)
        check(len(frames) == 3 and all(f.shape[1] == narrow for f in frames),
              f"OpenCV reads ?width={narrow}: {[f.shape[1::-1] for f in frames]}")
        code, n, got, said = gstreamer_frames(f"{channel}/stream?width={narrow}", 3, tmp)
        check(code == 0 and n == 3 and all(s and s[0] == narrow for s in got),
              f"GStreamer reads ?width={narrow}: exit {code}, {n} frames of {got}")
        frames, times = opencv_frames(f"{channel}/stream.mjpg?fps=4", 6)
        rate = (len(times) - 2) / (times[-1] - times[1]) if len(times) > 2 else 0
        check(len(frames) == 6 and 0 < rate <= 5.5,
              f"OpenCV reads ?fps=4 at {rate:.1f} frames a second")
        code, n, got, said = gstreamer_frames(f"{channel}/stream.mjpg?fps=4", 3, tmp)
        check(code == 0 and n == 3, f"GStreamer reads ?fps=4: exit {code}, {n} frames")

        # The playlist, one connection across several switches: one size, every frame a picture.
        before = get_json(base + "/api/state")["playlist"]["switches"]
        frames, _ = opencv_frames(base + "/?action=stream", int(120), seconds=40)
        after = get_json(base + "/api/state")["playlist"]["switches"]
        shapes = {f.shape[1::-1] for f in frames}
        black = sum(1 for f in frames if int(f.max()) < 10)
        # The other item's frames are letterboxed: black columns at both sides.
        boxed = sum(1 for f in frames if int(f[:, :2].max()) < 10 and int(f[:, -2:].max()) < 10
                    and int(f.max()) >= 10)
        check(boxed > 0, f"OpenCV reads the playlist: {boxed} letterboxed frames of the smaller item")
        check(after - before >= 2, f"the playlist switched {after - before} times while OpenCV read")
        check(len(frames) == 120 and shapes == {(width, height)},
              f"OpenCV reads the playlist: {len(frames)} frames of {shapes}")
        check(black == 0, f"OpenCV reads the playlist: {black} black frames")
        code, n, got, said = gstreamer_frames(base + "/stream.mjpg", 90, tmp)
        check(code == 0 and n == 90 and got == {(width, height)},
              f"GStreamer reads the playlist: exit {code}, {n} frames of {got} {said[-300:]}")
    except Exception as e:  # noqa: BLE001 - the run's failure, with what the server said
        check(False, f"{type(e).__name__}: {e}")
        log.seek(0)
        print(log.read()[-3000:])
    finally:
        server.stop(timeout=10)
    if failures:
        print(f"{len(failures)} client check(s) failed", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
