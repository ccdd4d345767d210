#!/usr/bin/env bash
# Writes small .hdr seed files for the `rgbe` fuzz target with the writers of other tools
# (OpenImageIO's oiiotool, ImageMagick's convert, pfstools' pfsout, stb_image_write) and ours,
# into tests/fuzz/corpus/rgbe/. Run by hand (apt-get install openimageio-tools imagemagick
# pfstools libstb-dev first); the output is committed.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="$root/tests/fuzz/corpus/rgbe"
exe="$root/build/hdrcast"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"

# A small float picture to convert: ours, from the sky generator, 24x12 and 9x5 (flat lines).
"$exe" generate sky-day --size 24x12 --frames 1 --out "$tmp" >/dev/null
cp "$tmp/sky-day/0000.hdr" "$out/hdrcast_rle_24x12.hdr"
"$exe" generate extremes --size 16x8 --frames 4 --out "$tmp" >/dev/null
for i in 0 1 2 3; do cp "$tmp/extremes/000$i.hdr" "$out/hdrcast_extremes_$i.hdr"; done
"$exe" decode "$tmp/sky-day/0000.hdr" --out "$tmp/sky.exr"

if command -v oiiotool >/dev/null; then
  oiiotool "$tmp/sky.exr" -o "$out/oiiotool_24x12.hdr"
  oiiotool "$tmp/sky.exr" --resize 9x5 -o "$out/oiiotool_flat_9x5.hdr"
fi
if command -v convert >/dev/null; then
  convert "$tmp/sky.exr" "$out/imagemagick_24x12.hdr" 2>/dev/null || true
  convert "$tmp/sky.exr" -flop "$out/imagemagick_flop.hdr" 2>/dev/null || true
fi
if command -v pfsin >/dev/null && command -v pfsouthdrhtml >/dev/null || command -v pfsoutrgbe >/dev/null; then
  pfsin "$tmp/sky.exr" | pfsoutrgbe "$out/pfstools_24x12.hdr" 2>/dev/null || true
fi
if [ -f /usr/include/stb/stb_image_write.h ]; then
  cat >"$tmp/stbw.c" <<'C'
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
int main(int argc, char** argv) {
  float px[20 * 10 * 3];
  for (int i = 0; i < 20 * 10 * 3; ++i) px[i] = (float)(i % 17) * 0.37f + (i % 5 == 0 ? 1000.0f : 0.0f);
  stbi_write_hdr(argv[1], 20, 10, 3, px);
  stbi_write_hdr(argv[2], 5, 3, 3, px);
  return 0;
}
C
  cc -O1 -o "$tmp/stbw" "$tmp/stbw.c" -lm && "$tmp/stbw" "$out/stb_rle_20x10.hdr" "$out/stb_flat_5x3.hdr"
fi
ls -la "$out"
