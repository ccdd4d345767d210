#!/usr/bin/env python3
"""Writes tests/data/regressions/*.hdr: one small file per known RGBE decoder bug (docs/design/reader.md).

Each file reproduces the input that broke a peer decoder; rgbe_regression_test.cpp says what
hdrcast must answer for each. Run from the repository root; the output is committed.
"""
import os

OUT = os.path.join("tests", "data", "regressions")
HEAD = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n"


def rle_line(width, channels):
    """An RLE scanline: header 2,2,hi,lo then the four channels' codes as given."""
    return bytes([2, 2, width >> 8, width & 0xFF]) + b"".join(channels)


def literal(values):
    return bytes([len(values)]) + bytes(values)


def run(n, value):
    return bytes([128 + n, value])


def files():
    ok_channel = literal(list(range(10, 18)))  # 8 literal bytes
    exp_channel = run(8, 130)
    yield "stb317_run_past_end.hdr", HEAD + b"-Y 1 +X 8\n" + rle_line(
        8, [run(100, 7), ok_channel, ok_channel, exp_channel])
    yield "stb317_literal_past_end.hdr", HEAD + b"-Y 1 +X 8\n" + rle_line(
        8, [ok_channel, literal(list(range(50))), ok_channel, exp_channel])
    yield "stb318_size_overflow.hdr", HEAD + b"-Y 65536 +X 65536\n" + bytes(64)
    yield "cve_2021_42715_zero_count.hdr", HEAD + b"-Y 4 +X 16\n" + bytes([2, 2, 0, 16]) + bytes(40)
    full = rle_line(16, [run(16, 1), run(16, 2), run(16, 3), run(16, 130)])
    yield "cve_2021_42715_truncated_rle.hdr", HEAD + b"-Y 4 +X 16\n" + full * 3 + full[:7]
    # Scanline 0 RLE, scanline 1 flat (stb_image #1865 decoded row 1 wrong after an RLE row).
    rle_row = rle_line(8, [run(8, 200), run(8, 100), run(8, 50), run(8, 129)])
    flat_row = bytes([10, 20, 30, 131] * 8)
    yield "stb1865_flat_after_rle.hdr", HEAD + b"-Y 2 +X 8\n" + rle_row + flat_row
    yield "directxtex_truncated_header.hdr", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOS"
    yield "directxtex_truncated_resolution.hdr", HEAD + b"-Y 12"
    yield "oiio5342_bomb.hdr", HEAD + b"-Y 8192 +X 32768\n" + bytes([2, 2, 0x80, 0]) + bytes(100)
    yield "imagemagick90_length_mismatch.hdr", HEAD + b"-Y 1 +X 8\n" + rle_line(
        0x7FFF, [run(8, 1), run(8, 1), run(8, 1), run(8, 1)])
    yield "old_rle_repeat_past_end.hdr", HEAD + b"-Y 1 +X 4\n" + bytes([50, 60, 70, 130, 1, 1, 1, 200])
    yield "old_rle_repeat_at_start.hdr", HEAD + b"-Y 1 +X 4\n" + bytes([1, 1, 1, 3, 50, 60, 70, 130])
    # Valid old RLE: one pixel, then 43 repeats, then 1 << 8 = 256 more (shift grows): 300.
    yield "old_rle_valid_shift.hdr", HEAD + b"-Y 1 +X 300\n" + bytes(
        [50, 60, 70, 130, 1, 1, 1, 43, 1, 1, 1, 1])


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, data in files():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
        print(f"{name}: {len(data)} bytes")


if __name__ == "__main__":
    main()
