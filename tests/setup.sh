# Sourced by tests/run and tests/cross: what both install on a bare machine of the project's
# kind (Debian packages, a Python venv with the pinned test tools from PyPI) and the step timer.

step() { printf '\n=== [%d s] %s\n' "$SECONDS" "$*"; }  # seconds since the start

# Installs the Debian packages given that are not installed yet.
install_debian_packages() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -gt 0 ] || return 0
  step "apt-get install ${missing[*]}"
  local sudo=()
  [ "$(id -u)" = 0 ] || sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
}

# The venv (.venv) with the pinned test tools, first on PATH (pytest, fmpy, cargo-zigbuild, zig).
python_venv() {
  step "python venv (.venv) with pinned test tools"
  if [ ! -x .venv/bin/python ]; then python3 -m venv .venv; fi
  .venv/bin/python -m pip install -q --disable-pip-version-check \
    -r tests/requirements.txt -c tests/constraints.txt
  export PATH="$PWD/.venv/bin:$PATH"
}

# The Windows cross build and wine to run it (tests/run's smoke and tests/cross): Debian's Rust
# with std's sources, the MinGW-w64 linker.
WINDOWS_PACKAGES=(rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 wine wine64)
# The macOS and ARM Linux binaries besides (tests/cross): llvm-lipo, qemu-user and ARM's C runtime.
OTHER_CROSS_PACKAGES=(llvm-22 qemu-user libc6-dev-arm64-cross libgcc-s1-arm64-cross)

# Rust's std on Windows needs bcryptprimitives.dll, which wine 8.0 lacks: a test-only stand-in,
# in target/cross/wine-dlls (WINEPATH).
wine_stand_in() {
  mkdir -p target/cross/wine-dlls
  x86_64-w64-mingw32-gcc -shared -O1 -o target/cross/wine-dlls/bcryptprimitives.dll \
    tests/cross/bcryptprimitives.c -ladvapi32
}
