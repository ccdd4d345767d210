# Shared by scripts/serve and scripts/test: install missing Debian packages, configure, build.
# Sourced, not run. Idempotent: does nothing that is already done.

HDRCAST_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"

# What building and testing hdrcast needs (see README, "Dependencies").
HDRCAST_BUILD_PACKAGES=(
  g++ cmake ninja-build pkg-config
  libopenimageio-dev libopenexr-dev libdeflate-dev libturbojpeg0-dev libcpp-httplib-dev libconcurrentqueue-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev libstb-dev libexpat1-dev
)

# What the browser test needs besides Node.js and npm (on the machine): Debian's Chromium.
HDRCAST_BROWSER_PACKAGES=(chromium)

# Installs playwright-core for the browser test from tests/browser/package-lock.json.
ensure_browser_test_deps() {
  ensure_packages "${HDRCAST_BROWSER_PACKAGES[@]}"
  local dir="$HDRCAST_ROOT/tests/browser"
  if [ ! -d "$dir/node_modules/playwright-core" ] || [ ! -d "$dir/node_modules/hls.js" ]; then
    log "npm ci in tests/browser"
    (cd "$dir" && npm ci --no-audit --no-fund --silent)
  fi
}

log() { printf '[hdrcast %s] %s\n' "$(date +%T)" "$*" >&2; }

# Installs those of the given packages that are not installed; apt-get update only then.
ensure_packages() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  log "installing: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# configure_and_build DIR [CMAKE_ARGS...] [-- TARGET...]: configures once (the log in
# DIR/configure.log), then builds the targets (default: all) incrementally.
configure_and_build() {
  local dir="$1"
  shift
  local args=() targets=()
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do args+=("$1"); shift; done
  [ $# -gt 0 ] && shift && targets=("$@")
  set -- "${args[@]}"
  if [ ! -f "$dir/build.ninja" ]; then
    log "configuring $dir $*"
    mkdir -p "$dir"
    cmake -S "$HDRCAST_ROOT" -B "$dir" -G Ninja "$@" >"$dir/configure.log" 2>&1 || {
      cat "$dir/configure.log" >&2
      return 1
    }
  fi
  if [ ${#targets[@]} -gt 0 ]; then
    log "building $dir (${targets[*]})"
    cmake --build "$dir" --parallel "$(nproc)" --target "${targets[@]}"
  else
    log "building $dir"
    cmake --build "$dir" --parallel "$(nproc)"
  fi
}

# Unpacks the eight CC0 equirectangular HDRIs of Debian's blender-data into third_party_data/
# (the package only: no Blender install). Returns 1 if the package cannot be had.
ensure_real_environments() {
  local dir="$HDRCAST_ROOT/third_party_data/blender-studiolights"
  [ -f "$dir/forest.exr" ] && return 0
  local tmp
  tmp="$(mktemp -d)"
  if ! (cd "$tmp" && { apt-get download blender-data >/dev/null 2>&1 ||
                       { apt-get update -qq && apt-get download blender-data >/dev/null 2>&1; }; }); then
    log "could not fetch blender-data: the real-HDRI samples are left out"
    rm -rf "$tmp"
    return 1
  fi
  dpkg-deb --fsys-tarfile "$tmp"/blender-data_*.deb |
    tar -x -C "$tmp" --wildcards './usr/share/blender/datafiles/studiolights/world/*'
  mkdir -p "$dir"
  cp "$tmp"/usr/share/blender/datafiles/studiolights/world/* "$dir/"
  rm -rf "$tmp"
  log "real HDRIs in $dir"
}

# Unpacks promtool (Prometheus' checker of the exposition format) from Debian's prometheus
# package into third_party_data/promtool/ (a static binary: nothing else of the server is
# installed) and exports HDRCAST_PROMTOOL for the metrics test. Returns 1 if it cannot be had.
ensure_promtool() {
  local dir="$HDRCAST_ROOT/third_party_data/promtool"
  if [ ! -x "$dir/promtool" ]; then
    local tmp
    tmp="$(mktemp -d)"
    if ! (cd "$tmp" && { apt-get download prometheus >/dev/null 2>&1 ||
                         { apt-get update -qq && apt-get download prometheus >/dev/null 2>&1; }; }); then
      log "could not fetch prometheus: the promtool check of /metrics is left out"
      rm -rf "$tmp"
      return 1
    fi
    dpkg-deb --fsys-tarfile "$tmp"/prometheus_*.deb | tar -x -C "$tmp" ./usr/bin/promtool
    mkdir -p "$dir"
    cp "$tmp/usr/bin/promtool" "$dir/promtool"
    rm -rf "$tmp"
    log "promtool in $dir"
  fi
  export HDRCAST_PROMTOOL="$dir/promtool"
}

# Writes sample_sequences/generated/ when it is absent or a generator's source changed.
ensure_samples() {
  local exe="$1" out="$HDRCAST_ROOT/sample_sequences/generated"
  local stamp
  stamp="$(cat "$HDRCAST_ROOT"/core/generate/*.cpp "$HDRCAST_ROOT"/core/rgbe/encode.cpp \
    "$HDRCAST_ROOT"/core/rgbe/writer.cpp | sha256sum | cut -c1-16)"
  if [ -f "$out/.stamp" ] && [ "$(cat "$out/.stamp")" = "$stamp" ]; then return 0; fi
  log "generating sample sequences into $out"
  rm -rf "$out"
  mkdir -p "$out"
  "$exe" generate sky-day tunnel-exit strobe night-city cuts orbit sweep --out "$out"
  if ensure_real_environments; then
    local forest="$HDRCAST_ROOT/third_party_data/blender-studiolights/forest.exr"
    "$exe" generate orbit --from "$forest" --as forest-orbit --out "$out"
    "$exe" generate sweep --from "$forest" --as forest-sweep --frames 60 --fps 10 --out "$out"
  fi
  echo "$stamp" >"$out/.stamp"
}
