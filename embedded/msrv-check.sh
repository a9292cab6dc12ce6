#!/usr/bin/env bash
# Builds and tests the controller core with Debian's rustc 1.63 (the embedded toolchain),
# for the host target: the core must stay buildable by it (docs/design.md §9).
# The core is copied to a scratch folder so that Debian's cargo 1.65 sees neither the
# workspace manifest nor its (newer-format) Cargo.lock.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
for tool in /usr/bin/cargo /usr/bin/rustc /usr/bin/rustdoc; do
  [ -x "$tool" ] || { echo "msrv-check: $tool missing (apt-get install rustc cargo)" >&2; exit 1; }
done
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cp -r "$root/core/controller" "$scratch/controller"
rm -rf "$scratch/controller/target"
cd "$scratch/controller"
export RUSTC=/usr/bin/rustc RUSTDOC=/usr/bin/rustdoc CARGO_UNSTABLE_SPARSE_REGISTRY=true CARGO_TARGET_DIR="$scratch/target"
# Cargo 1.65 does not choose versions by rust-version: pin what is known to build on 1.63.
/usr/bin/cargo generate-lockfile -q
/usr/bin/cargo update -q -p libm --precise 0.2.16
/usr/bin/rustc --version
/usr/bin/cargo build -q --release
if ! /usr/bin/cargo test -q >"$scratch/test.log" 2>&1; then
  cat "$scratch/test.log"
  echo "msrv-check: the controller's tests fail under rustc 1.63" >&2
  exit 1
fi
grep -E '^test result' "$scratch/test.log"
echo "msrv-check: controller builds and passes its tests with $(/usr/bin/rustc --version)"
