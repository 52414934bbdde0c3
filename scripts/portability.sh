#!/usr/bin/env bash
# Checks that the shipped FMUs load on older Linux (glibc 2.17 baseline: CentOS/RHEL 7,
# Ubuntu 14.04 and newer):
#  - the highest GLIBC_x.y symbol version (objdump -T) is at most 2.17;
#  - its NEEDED libraries (readelf -d) are only libc, libm, libdl, libpthread, ld-linux and
#    libgcc_s (the unwinder of panic = "unwind"; part of every glibc distribution's base
#    system, Debian/Ubuntu priority "required", RHEL's libgcc).
#   scripts/portability.sh [--build] [FILE.fmu|LIB.so ...]
# Without files: target/fmu/WheelRail.fmu and, if packaged, target/fmu/Vehicle.fmu.
# --build first packages both with `cargo fmu --zig` (cargo-zigbuild for
# x86_64-unknown-linux-gnu.2.17; needs pip install ziglang==0.15.2 cargo-zigbuild==0.24.0,
# on PATH or in .venv/bin). Needs binutils, python3. Prints "max GLIBC" and "NEEDED" lines.
set -euo pipefail
cd "$(dirname "$0")/.."
BASELINE=2.17
if [ "${1:-}" = "--build" ]; then
  shift
  cargo fmu --zig >&2
  cargo fmu --vehicle --zig >&2
fi
files=("$@")
if [ ${#files[@]} -eq 0 ]; then
  files=(target/fmu/WheelRail.fmu)
  [ -f target/fmu/Vehicle.fmu ] && files+=(target/fmu/Vehicle.fmu)
fi
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail=0
for f in "${files[@]}"; do
  [ -f "$f" ] || { echo "no $f (run cargo fmu)" >&2; exit 2; }
  so="$f"
  if [[ "$f" == *.fmu ]]; then
    dir="$WORK/$(basename "$f" .fmu)"
    python3 -c "import zipfile,sys; zipfile.ZipFile(sys.argv[1]).extractall(sys.argv[2])" "$f" "$dir"
    so=$(ls "$dir"/binaries/linux64/*.so)
  fi
  max=$(objdump -T "$so" | grep -o 'GLIBC_[0-9][0-9.]*' | sed 's/GLIBC_//' | sort -t. -k1,1n -k2,2n -k3,3n -u | tail -1)
  needed=$(readelf -d "$so" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | tr '\n' ' ')
  linker=$(readelf -p .comment "$so" | grep -o 'Linker: [^(]*' | head -1 || true)
  grep -q ziglang <(readelf -p .comment "$so") && linker="$linker(zig)"
  echo "$f: max GLIBC: $max; NEEDED: $needed; $linker"
  if [ "$(printf '%s\n%s\n' "$max" "$BASELINE" | sort -t. -k1,1n -k2,2n | tail -1)" != "$BASELINE" ]; then
    echo "FAIL: $f needs GLIBC_$max > $BASELINE:"; objdump -T "$so" | grep "GLIBC_$max" | head; fail=1
  fi
  for lib in $needed; do
    case "$lib" in
      libc.so.6|libm.so.6|libdl.so.2|libpthread.so.0|libgcc_s.so.1|ld-linux-x86-64.so.2) ;;
      *) echo "FAIL: $f depends on $lib"; fail=1 ;;
    esac
  done
done
[ $fail -eq 0 ] && echo "portability passed: GLIBC <= $BASELINE, only base-system libraries"
exit $fail
