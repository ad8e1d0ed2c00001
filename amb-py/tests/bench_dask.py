"""Benchmark (not a test): the rotor run-up swept on a local Dask cluster
of 1 and 2 worker processes, and the overhead of one task. Run:
python amb-py/tests/bench_dask.py (needs dask[distributed])."""

import time

import distributed

import amb

SWEEP = """
[sweep]
"rotor.plant.rotor.density" = { distribution = "uniform", percent = 5.0 }
"rotor.plant.unbalance_eccentricity" = { distribution = "uniform", percent = 50.0 }
"""


def main(runs=8):
    t0 = time.perf_counter()
    amb.sweep("rotor-runup", 2, seed=1, config=SWEEP)
    here = (time.perf_counter() - t0) / 2
    print(f"rotor-runup here (rayon, all cores): {here:.2f} s per run")
    for workers in (1, 2):
        with distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                      processes=True, dashboard_address=None) as cluster, \
                distributed.Client(cluster) as client:
            amb.sweep("fig3", 2, config="[sweep]\n\"plant.params.mass\" = { distribution = \"normal\", percent = 1.0 }\n",
                      client=client)  # warm the workers
            t0 = time.perf_counter()
            amb.sweep("rotor-runup", runs, seed=1, config=SWEEP, client=client, chunk=1)
            dt = time.perf_counter() - t0
            print(f"{workers} worker(s): {runs} rotor run-ups in {dt:.1f} s, {runs / dt:.2f} runs/s")
            # per-task overhead: tasks that run no simulation
            n = 200
            t0 = time.perf_counter()
            futures = [client.submit(amb._native.sweep_chunk, "fig3", 0, [], SWEEP.replace("rotor.plant.rotor.density", "plant.params.mass"), pure=False)
                       for _ in range(n)]
            client.gather(futures)
            print(f"  per-task overhead: {(time.perf_counter() - t0) / n * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
