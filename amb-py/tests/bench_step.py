"""Benchmark (not a test): the cost of one `Controller.step` call from
Python, the Rust period included. Run: python amb-py/tests/bench_step.py"""

import math
import platform
import statistics
import time

import amb


def main(calls=200_000, repeats=7):
    c = amb.Controller()
    ys = [2e-6 * math.sin(0.01 * k) for k in range(calls)]
    per_call = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for y in ys:
            c.step(0.0, y)
        per_call.append((time.perf_counter() - t0) / calls)
    t0 = time.perf_counter()
    for y in ys:
        pass
    loop = (time.perf_counter() - t0) / calls
    med = statistics.median(per_call)
    print(f"python {platform.python_version()}, {calls} calls x {repeats}")
    print(f"Controller.step: median {med * 1e9:.0f} ns per call, best {min(per_call) * 1e9:.0f} ns")
    print(f"empty Python loop: {loop * 1e9:.0f} ns per iteration")


if __name__ == "__main__":
    main()
