#!/usr/bin/env python3
"""The firmware engineer's table of the paper's design, measured.

For each build -- f64 on QEMU's MPS2 AN500 (Cortex-M7, double-precision
FPU), f32 on the AN386 (Cortex-M4, single-precision FPU) and, for
contrast, f64 there (emulated in software), each at opt-level 3 and "s" --
this builds the firmware, replays the trace on QEMU
(one JSON line per build: deviations, instructions per period, stack),
reads flash and RAM from the ELF sections of the `footprint` binary less
the `baseline` one (readelf), and prints the table as Markdown, with the
time implied at 480 MHz (STM32H7) and 168 MHz (STM32F4) for an assumed
cycles-per-instruction figure (QEMU counts instructions, not cycles).
Exits 1 if a replay breaks a bound (QEMU's exit status) or a figure is
missing.

Usage: python3 amb-firmware/table.py [--boards m7,m4,m4-f64] [--opt 3,s]
       [--cpi 1.0] [--json FILE]
Needs: rustup target add thumbv7em-none-eabihf; qemu-system-arm; readelf.
"""

import argparse
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TARGET = "thumbv7em-none-eabihf"
BOARDS = {
    # board: (cpu, QEMU machine, scalar feature, clock of a part [Hz], part)
    "m7": ("cortex-m7", "mps2-an500", None, 480e6, "STM32H7"),
    "m4": ("cortex-m4", "mps2-an386", "f32", 168e6, "STM32F4"),
    # f64 on the single-precision FPU: emulated in software (for contrast)
    "m4-f64": ("cortex-m4", "mps2-an386", None, 168e6, "STM32F4"),
}
# -icount shift=6: 64 ns of virtual time an instruction; the MPS2 boards
# clock SysTick at 25 MHz, 1.6 ticks an instruction (the firmware
# calibrates on a run of nops and prints the rate)
ICOUNT_SHIFT = "6"


def build(board, opt):
    cpu, _, feature, _, _ = BOARDS[board]
    target_dir = os.path.join(HERE, "target", f"{board}-o{opt}")
    env = dict(os.environ)
    env["RUSTFLAGS"] = f"-C link-arg=-Tlink.x -C target-cpu={cpu}"
    env["CARGO_PROFILE_RELEASE_OPT_LEVEL"] = opt
    cmd = ["cargo", "build", "--release", "--locked", "-q", "--bins",
           "--target-dir", target_dir]
    if feature:
        cmd += ["--features", feature]
    subprocess.run(cmd, cwd=HERE, env=env, check=True)
    return os.path.join(target_dir, TARGET, "release")


def replay(board, elf):
    _, machine, _, _, _ = BOARDS[board]
    cpu = BOARDS[board][0]
    p = subprocess.run(
        ["qemu-system-arm", "-machine", machine, "-cpu", cpu, "-nographic",
         "-semihosting-config", "enable=on,target=native",
         "-icount", f"shift={ICOUNT_SHIFT}", "-kernel", elf],
        capture_output=True, text=True, timeout=600)
    lines = [l for l in p.stdout.splitlines() if l.startswith("{")]
    if len(lines) != 1:
        sys.exit(f"{board}: no result line from QEMU (exit {p.returncode}):\n{p.stdout}{p.stderr}")
    result = json.loads(lines[0])
    result["qemu_exit"] = p.returncode
    return result


def sections(elf):
    """Section name -> size [bytes], from readelf."""
    out = subprocess.run(["readelf", "-S", "-W", elf], capture_output=True,
                         text=True, check=True).stdout
    sizes = {}
    for m in re.finditer(r"\]\s+(\.\S+)\s+\S+\s+[0-9a-f]+\s+[0-9a-f]+\s+([0-9a-f]+)", out):
        sizes[m.group(1)] = int(m.group(2), 16)
    return sizes


def symbol_size(elf, pattern):
    out = subprocess.run(["readelf", "-s", "-W", elf], capture_output=True,
                         text=True, check=True).stdout
    for line in out.splitlines():
        f = line.split()
        if len(f) >= 8 and re.search(pattern, f[7]):
            return int(f[2])
    return None


def footprint(release):
    fp, base = sections(os.path.join(release, "footprint")), sections(os.path.join(release, "baseline"))
    flash = lambda s: s.get(".text", 0) + s.get(".rodata", 0) + s.get(".data", 0)
    ram = lambda s: s.get(".data", 0) + s.get(".bss", 0) + s.get(".uninit", 0)
    design = symbol_size(os.path.join(release, "footprint"), r"6design6DESIGN")
    state = symbol_size(os.path.join(release, "footprint"), r"9footprint3CTL")
    return {
        "code_bytes": flash(fp) - flash(base) - (design or 0),
        "design_bytes": design,
        "flash_bytes": flash(fp) - flash(base),
        "ram_bytes": ram(fp) - ram(base),
        "controller_state_bytes": state,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--boards", default="m7,m4,m4-f64",
                    help="m7 (f64), m4 (f32), m4-f64 (f64 emulated), comma-separated")
    ap.add_argument("--opt", default="3,s", help="opt-levels, comma-separated (3, s, z, 2)")
    ap.add_argument("--cpi", type=float, default=1.0,
                    help="cycles per instruction assumed for the time on a part (default 1.0)")
    ap.add_argument("--json", help="also write the rows as JSON to this file")
    a = ap.parse_args()
    if not a.cpi > 0:
        sys.exit("--cpi must be > 0")
    rows, failed = [], False
    for board in a.boards.split(","):
        if board not in BOARDS:
            sys.exit(f"unknown board '{board}' (m7, m4 or m4-f64)")
        for opt in a.opt.split(","):
            if opt not in ("0", "1", "2", "3", "s", "z"):
                sys.exit(f"unknown opt-level '{opt}'")
            release = build(board, opt)
            r = replay(board, os.path.join(release, "amb-firmware"))
            print(json.dumps(r), flush=True)
            failed |= r["qemu_exit"] != 0 or not r["ok"]
            row = {"board": board, "opt_level": opt, **r, **footprint(release)}
            clock = BOARDS[board][3]
            for key in ("instructions_median", "instructions_max", "corner_instructions_max",
                        "certified_instructions_max"):
                row[key.replace("instructions", "us") + "_at_part"] = row[key] * a.cpi / clock * 1e6
            rows.append(row)
    print()
    print(f"| build | flash: code + design (B) | RAM: state (B) | stack of a period (B) | "
          f"instructions per period: median / max (trace) / worst corner | "
          f"box QP over the certificate's pieces: instructions, max (iterations, bound) | "
          f"time at the part's clock, CPI {a.cpi:g}: median / worst corner / certified QP |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        cpu, _, _, clock, part = BOARDS[r["board"]]
        print(f"| {r['scalar']} on {cpu} (QEMU {BOARDS[r['board']][1]}), opt-level {r['opt_level']} "
              f"| {r['code_bytes']:,} + {r['design_bytes']:,} | {r['ram_bytes']:,} "
              f"| {r['step_stack_bytes']:,} | {r['instructions_median']:,} / {r['instructions_max']:,} / "
              f"{r['corner_instructions_max']:,} ({r['corner_max_iterations']} iterations) "
              f"| {r['certified_instructions_max']:,} ({r['certified_max_iterations']}, bound {r['certified_bound']}; "
              f"{r['certified_points']} points) "
              f"| {r['us_median_at_part']:.2f} / {r['corner_us_max_at_part']:.2f} / "
              f"{r['certified_us_max_at_part']:.2f} us at {clock / 1e6:.0f} MHz ({part}) |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
