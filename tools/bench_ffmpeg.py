#!/usr/bin/env python3
"""hdrcast's whole pipeline against FFmpeg's on the same frames: the procedural sky and the real
pictures (blender-data's city, forest and night, fitted by `hdrcast generate --size`), at 1080p
and 4K, in each of --forms. Form rgbe: hdrcast runs `soak` on RLE .hdr files (decode, key,
adaptation, tone map, JPEG q85) and FFmpeg

    ffmpeg -i %04d.pfm -vf tonemap=reinhard,format=yuvj420p -c:v mjpeg -q:v Q -f mjpeg

on PFM copies of them. Forms exr-half-zip, exr-half-piz, exr-half-dwaa, exr-float-zip: both read
the same OpenEXR files (`hdrcast decode --out F.exr --half --compression zip` makes them), FFmpeg
by its own EXR decoder (`-i %04d.exr`). -qmin 1 so that Q may be 1; -stream_loop so both play
each frame --loops times; Q chosen so its JPEG bytes come closest to
hdrcast's; its fixed Reinhard curve (no adaptation) makes some pictures darker than ours, which
no Q makes up for (the table shows both sizes). Both get the
same two cores; the rate is frames over the process's wall clock (start-up included, for both)
and the CPU time per frame is the child's user + system time. The two run in turn --rounds
times, so a change in the host's load between them moves every round's ratio alike; the table
gives each input's median round and the range of the ratios. Prints a Markdown table (and
--json FILE)."""

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time


def run_timed(cmd):
    """Runs cmd; returns (wall seconds, CPU seconds of the child)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def ffmpeg_cmd(pattern, q, out, frames=None, loops=1):
    cmd = ["ffmpeg", "-v", "error", "-y", "-stream_loop", str(loops - 1), "-i", pattern]
    if frames:
        cmd += ["-frames:v", str(frames)]
    return cmd + ["-vf", "tonemap=reinhard,format=yuvj420p", "-c:v", "mjpeg", "-qmin", "1",
                  "-q:v", str(q), "-f", "mjpeg", out]


def mean_jpeg_bytes_of_mjpeg(path, frames):
    return os.path.getsize(path) / frames


def make_form(exe, seq, form, work):
    """The .hdr sequence `seq` in `form`: (the folder hdrcast plays, FFmpeg's input pattern, the
    folders to remove after)."""
    out = os.path.join(work, form)
    os.makedirs(out, exist_ok=True)
    if form == "rgbe":
        ext, extra = "pfm", []
    else:
        _, kind, compression = form.split("-")
        ext, extra = "exr", ["--compression", compression] + (["--half"] if kind == "half" else [])
    for f in sorted(f for f in os.listdir(seq) if f.endswith(".hdr")):
        subprocess.run([exe, "decode", os.path.join(seq, f), "--out",
                        os.path.join(out, f[:-4] + "." + ext)] + extra, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return (seq if form == "rgbe" else out), os.path.join(out, "%04d." + ext), [out]


def bench_input(exe, name, seq, frames, loops, rounds, kernel, work, form="rgbe"):
    """One sequence folder: FFmpeg's byte-matched quality, then hdrcast soak and FFmpeg in turn."""
    seq, pattern, made = make_form(exe, seq, form, work)
    # hdrcast's bytes at q85, as it maps them (render writes every frame once).
    out = os.path.join(work, "render")
    subprocess.run([exe, "render", seq, "--no-loop", "--out", out, "--kernel", kernel], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    jpegs = [os.path.join(out, f) for f in os.listdir(out)]
    ours_bytes = sum(os.path.getsize(f) for f in jpegs) / len(jpegs)
    # FFmpeg's quality: the -q:v whose bytes on the first frames come closest to ours.
    trial = min(8, frames)
    best = None
    for q in range(1, 10):
        mj = os.path.join(work, f"trial{q}.mjpg")
        subprocess.run(ffmpeg_cmd(pattern, q, mj, trial), check=True)
        b = mean_jpeg_bytes_of_mjpeg(mj, trial)
        if best is None or abs(b - ours_bytes) < abs(best[1] - ours_bytes):
            best = (q, b)
    q = best[0]
    mj = os.path.join(work, "ffmpeg.mjpg")
    report = os.path.join(work, "report.json")
    played = frames * loops  # both play every frame `loops` times
    runs = []
    for _ in range(rounds):
        wall, cpu = run_timed([exe, "soak", seq, "--frames", str(played), "--kernel", kernel,
                               "--no-measures", "--report", report])
        with open(report) as fh:
            r = json.load(fh)
        if r["frames"] != played:
            raise SystemExit(f"bench_ffmpeg: hdrcast soak played {r['frames']} of {played} frames")
        f_wall, f_cpu = run_timed(ffmpeg_cmd(pattern, q, mj, loops=loops))
        runs.append({"fps": played / wall, "cpu_ms": 1000 * cpu / played,
                     "ffmpeg_fps": played / f_wall, "ffmpeg_cpu_ms": 1000 * f_cpu / played,
                     "kernel": r.get("kernel", kernel)})
    f_bytes = os.path.getsize(mj) / played
    for d in made:
        shutil.rmtree(d)
    shutil.rmtree(out)
    ratios = [x["fps"] / x["ffmpeg_fps"] for x in runs]
    mid = sorted(range(len(runs)), key=lambda i: ratios[i])[(len(runs) - 1) // 2]
    m = runs[mid]  # the round with the median rate ratio (the lower middle one when even)
    return {
        "input": name,
        "form": form,
        "kernel": m["kernel"],
        "rounds": runs,
        "hdrcast_fps": m["fps"],
        "hdrcast_frames": played,
        "hdrcast_cpu_ms_per_frame": m["cpu_ms"],
        "hdrcast_jpeg_bytes": ours_bytes,
        "ffmpeg_q": q,
        "ffmpeg_fps": m["ffmpeg_fps"],
        "ffmpeg_cpu_ms_per_frame": m["ffmpeg_cpu_ms"],
        "ffmpeg_jpeg_bytes": f_bytes,
        "fps_ratio": ratios[mid],
        "fps_ratio_min": min(ratios),
        "fps_ratio_max": max(ratios),
        "cpu_ratio": m["ffmpeg_cpu_ms"] / m["cpu_ms"],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", default="build/hdrcast")
    ap.add_argument("--frames", type=int, default=60, help="1080p frames (4K: a quarter)")
    ap.add_argument("--loops", type=int, default=4,
                    help="both play the frames this often (FFmpeg by -stream_loop)")
    ap.add_argument("--rounds", type=int, default=3,
                    help="hdrcast and FFmpeg run in turn this often per input (the median is shown)")
    ap.add_argument("--kernel", default="auto")
    ap.add_argument("--pictures", default="third_party_data/blender-studiolights")
    ap.add_argument("--inputs", default="sky,city,forest,night")
    ap.add_argument("--sizes", default="1920x1080,3840x2160")
    ap.add_argument("--forms", default="rgbe,exr-half-zip,exr-half-piz,exr-half-dwaa,exr-float-zip",
                    help="the frame files both read: rgbe (.hdr for hdrcast, PFM for FFmpeg) or "
                         "exr-{half,float}-COMPRESSION (the same .exr for both)")
    ap.add_argument("--json", help="also write the rows here")
    a = ap.parse_args()
    if a.rounds < 1:
        ap.error("--rounds must be at least 1")
    base = "/dev/shm" if os.path.isdir("/dev/shm") else None
    rows = []
    for size in a.sizes.split(","):
        w, h = (int(v) for v in size.split("x"))
        frames = a.frames if w * h <= 1920 * 1080 else max(8, a.frames // 4)
        for name in a.inputs.split(","):
            work = tempfile.mkdtemp(prefix="hdrcast-ffmpeg-", dir=base)
            try:
                gen = [a.exe, "generate", "sweep", "--as", name, "--size", size, "--frames",
                       str(frames), "--stops", "1", "--out", work]
                if name != "sky":
                    src = os.path.join(a.pictures, name + ".exr")
                    if not os.path.exists(src):
                        print(f"bench_ffmpeg: {src} is missing: {name} left out", file=sys.stderr)
                        continue
                    gen += ["--from", src]
                subprocess.run(gen, check=True, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
                for form in a.forms.split(","):
                    row = bench_input(a.exe, name, os.path.join(work, name), frames, a.loops,
                                      a.rounds, a.kernel, work, form)
                    row["size"] = size
                    rows.append(row)
                    each = ", ".join(f"{x['fps'] / x['ffmpeg_fps']:.2f}x" for x in row["rounds"])
                    print(f"bench_ffmpeg: {name} {size} {form}: {row['fps_ratio']:.2f}x the rate "
                          f"(rounds {each}), {row['cpu_ratio']:.2f}x less CPU a frame",
                          file=sys.stderr)
            finally:
                shutil.rmtree(work, ignore_errors=True)
    print("| input | size | form | kernel | hdrcast fps | hdrcast CPU ms/frame | hdrcast KB | FFmpeg "
          "-q:v | FFmpeg fps | FFmpeg CPU ms/frame | FFmpeg KB | rate ratio | ratio range | "
          "CPU ratio |")
    print("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|")
    for r in rows:
        print(f"| {r['input']} | {r['size']} | {r['form']} | {r['kernel']} | {r['hdrcast_fps']:.1f} | "
              f"{r['hdrcast_cpu_ms_per_frame']:.2f} | {r['hdrcast_jpeg_bytes'] / 1000:.0f} | "
              f"{r['ffmpeg_q']} | {r['ffmpeg_fps']:.1f} | {r['ffmpeg_cpu_ms_per_frame']:.2f} | "
              f"{r['ffmpeg_jpeg_bytes'] / 1000:.0f} | {r['fps_ratio']:.2f}x | "
              f"{r['fps_ratio_min']:.2f}-{r['fps_ratio_max']:.2f}x ({len(r['rounds'])}) | "
              f"{r['cpu_ratio']:.2f}x |")
    print(f"\nThe round with the median rate ratio of {a.rounds} (hdrcast, then FFmpeg, in turn); "
          "the range over all rounds.")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=2)


if __name__ == "__main__":
    main()
