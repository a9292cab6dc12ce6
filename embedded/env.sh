# Sourced by the scripts in embedded/: the embedded toolchain set-up (Debian rustc 1.63 +
# rust-src, RUSTC_BOOTSTRAP, -Zbuild-std=core, arm-none-eabi binutils, qemu-system-arm; see
# docs/design.md §9 and embedded/README.md). Defines functions and variables only.

emb_here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
emb_root=$(cd "$emb_here/.." && pwd)
# Build outputs (gitignored by `**/target`); override with EMB_TARGET=/some/dir.
emb_target=${EMB_TARGET:-$emb_here/target}
emb_triple=thumbv7em-none-eabihf

emb_log() { printf 'embedded: %s\n' "$*" >&2; }
emb_die() { printf 'embedded: error: %s\n' "$*" >&2; exit 1; }

# Installs the Debian packages named as arguments that are missing (idempotent: no apt call
# when everything is there). Needs root (CI runs as root) or passwordless sudo.
emb_apt_install() {
  local need=() pkg
  for pkg in "$@"; do
    dpkg-query -W -f='${Status}\n' "$pkg" 2>/dev/null | grep -q '^install ok installed$' ||
      need+=("$pkg")
  done
  [ ${#need[@]} -eq 0 ] && return 0
  local sudo=()
  if [ "$(id -u)" != 0 ]; then
    command -v sudo >/dev/null || emb_die "need root to install: ${need[*]}"
    sudo=(sudo)
  fi
  emb_log "installing ${need[*]}"
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    "${need[@]}" >/dev/null
}

# Debian's rustc 1.63 / cargo 1.65 for the target builds. ~/.cargo/bin (rustup) comes first on
# PATH, so the Debian tools are always called by absolute path.
emb_debian_env() {
  export RUSTC=/usr/bin/rustc RUSTDOC=/usr/bin/rustdoc
  export RUSTC_BOOTSTRAP=1 CARGO_UNSTABLE_SPARSE_REGISTRY=true
  export CARGO_TARGET_THUMBV7EM_NONE_EABIHF_LINKER=arm-none-eabi-ld
  # -Zbuild-std needs a Cargo.lock in the std source root; Debian's rust-src ships none. The
  # committed std-1.63.Cargo.lock (see README.md here) goes into a source root of symlinks.
  local src=/usr/lib/rustlib/src/rust/library root="$emb_target/std-src" d
  [ -d "$src/core" ] || emb_die "$src/core missing (apt-get install rust-src)"
  if ! cmp -s "$emb_here/std-1.63.Cargo.lock" "$root/Cargo.lock" 2>/dev/null; then
    mkdir -p "$root/library"
    for d in "$src"/*; do ln -sfn "$d" "$root/library/$(basename "$d")"; done
    cp "$emb_here/std-1.63.Cargo.lock" "$root/Cargo.lock"
  fi
  # Cargo's internal override of the rust-src root (the folder holding `library/`).
  export __CARGO_TESTS_ONLY_SRC_ROOT="$root"
}

# `cargo build` of the crate in directory $1 for the Cortex-M4F with Debian's toolchain; the
# remaining arguments go to cargo. All target builds share one target dir, so that core and
# compiler_builtins are built once: $emb_target/thumbv7em (crates must differ in name).
# Cargo.lock must be current (--locked) unless EMB_LOCKED is set to empty.
emb_build_target() {
  local dir=$1
  shift
  (
    emb_debian_env
    cd "$dir"
    export CARGO_TARGET_DIR="$emb_target/thumbv7em"
    RUSTFLAGS="-C target-cpu=cortex-m4" \
      /usr/bin/cargo build -q --release ${EMB_LOCKED---locked} --target "$emb_triple" \
      -Zbuild-std=core "$@"
  )
}
emb_target_out() { printf '%s\n' "$emb_target/thumbv7em/$emb_triple/release"; }
