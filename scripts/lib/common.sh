# Shared by scripts/serve and scripts/test: install missing Debian packages, configure, build.
# Sourced, not run. Idempotent: does nothing that is already done.

HDRCAST_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"

# What building and testing hdrcast needs (see README, "Dependencies").
HDRCAST_BUILD_PACKAGES=(
  g++ cmake ninja-build pkg-config
  libopenimageio-dev libturbojpeg0-dev libcpp-httplib-dev libconcurrentqueue-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev libstb-dev
)

log() { printf '[hdrcast] %s\n' "$*" >&2; }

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

# configure_and_build DIR [CMAKE_ARGS...]: configures once, then builds incrementally.
configure_and_build() {
  local dir="$1"
  shift
  if [ ! -f "$dir/build.ninja" ]; then
    log "configuring $dir $*"
    cmake -S "$HDRCAST_ROOT" -B "$dir" -G Ninja "$@" >"$dir.configure.log" 2>&1 || {
      cat "$dir.configure.log" >&2
      return 1
    }
  fi
  log "building $dir"
  cmake --build "$dir" --parallel "$(nproc)"
}
