#!/usr/bin/env sh
# Builds the firmware for QEMU's MPS2 boards and replays the trace:
#   f64 on the AN500 (Cortex-M7, double-precision FPU: target-cpu=cortex-m7)
#   f32 on the AN386 (Cortex-M4, single-precision FPU: target-cpu=cortex-m4)
# Each prints one JSON line and QEMU exits 1 if a bound is broken.
# Needs: rustup target add thumbv7em-none-eabihf; qemu-system-arm (Debian).
# Usage: sh amb-firmware/run.sh [m7|m4 ...] [-- extra cargo flags]
set -eu
cd "$(dirname "$0")"
boards="${*:-m7 m4}"
for board in $boards; do
  case "$board" in
    m7) cpu=cortex-m7; machine=mps2-an500; features="" ;;
    m4) cpu=cortex-m4; machine=mps2-an386; features="--features f32" ;;
    *) echo "unknown board '$board' (m7 or m4)" >&2; exit 2 ;;
  esac
  # shellcheck disable=SC2086
  RUSTFLAGS="-C link-arg=-Tlink.x -C target-cpu=$cpu" \
    cargo build --release --locked -q --target-dir "target/$board" $features
  elf="target/$board/thumbv7em-none-eabihf/release/amb-firmware"
  # -icount shift=6: 64 ns of virtual time an instruction (SysTick: 1.6
  # ticks each); the firmware calibrates and prints the rate
  timeout 600 qemu-system-arm -machine "$machine" -cpu "$cpu" -nographic \
    -semihosting-config enable=on,target=native -icount shift=6 -kernel "$elf"
done
