"""The Python module's costs against the CLI's and numpy's (BENCHMARKS.md, "Python"), in
interleaved rounds, least and median of each:

- a run of a scene from Python (`thinning.run`) against `thinning run --quiet --json` of the same
  scene, both timed from outside (the process for the CLI, the call for Python) and by the
  summary's own wall_seconds;
- all frames of a recording into numpy (`Recording(path).fields`) against `numpy.load` of the same
  recording exported as `.npz` (every array read).

Usage, from the repository root with the module installed and the binary built:
    python python/benches/read_and_run.py [--rounds 7] [--bin target/release/thinning]
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import tempfile
import time

import numpy as np

import thinning

# 2000 euler steps at 128^2 below the threshold: a run of a few seconds that ends the same each time
RUN = ["creasing-below", {"time.t_end": 40.0}, ["--set", "time.t_end=40.0"]]
# 100 outputs of 256^2: t = 0, 0.25, ..., 24.75 (below the threshold all along)
RECORD = {"grid.n": [256, 256], "time.t_end": 24.75}


def stats(name, seconds):
    print(f"{name:40s} least {min(seconds):8.4f} s  median {statistics.median(seconds):8.4f} s")


def bench_run(binary, rounds):
    scene, sets, flags = RUN
    cli, cli_own, py, py_own = [], [], [], []
    for _ in range(rounds):
        start = time.perf_counter()
        done = subprocess.run([binary, "run", scene, *flags, "--quiet", "--json"], capture_output=True, check=True)
        cli.append(time.perf_counter() - start)
        cli_own.append(json.loads(done.stdout)["wall_seconds"])
        start = time.perf_counter()
        summary = thinning.run(scene, set=sets)
        py.append(time.perf_counter() - start)
        py_own.append(summary["wall_seconds"])
    stats("run, CLI (process)", cli)
    stats("run, Python (call)", py)
    stats("run, CLI (summary wall_seconds)", cli_own)
    stats("run, Python (summary wall_seconds)", py_own)
    print(f"Python / CLI, least: {min(py) / min(cli):.3f} (call / process), "
          f"{min(py_own) / min(cli_own):.3f} (wall_seconds)")


def bench_read(binary, rounds):
    with tempfile.TemporaryDirectory() as d:
        mcap, npz = pathlib.Path(d) / "r.mcap", pathlib.Path(d) / "r.npz"
        thinning.run("creasing-spots", set=RECORD, mcap=mcap)
        subprocess.run([binary, "export", str(mcap), "--format", "npz", "--out", str(npz)], capture_output=True,
                       check=True)
        assert len(thinning.Recording(mcap)) == 100
        ours, theirs = [], []
        for _ in range(rounds):
            start = time.perf_counter()
            fields = thinning.Recording(mcap).fields
            ours.append(time.perf_counter() - start)
            start = time.perf_counter()
            with np.load(npz) as archive:
                arrays = {k: archive[k] for k in archive.files}
            theirs.append(time.perf_counter() - start)
            assert np.array_equal(fields, arrays["lambda3"])
        stats("100 x 256^2 frames, Recording().fields", ours)
        stats("100 x 256^2 frames, numpy.load(npz)", theirs)
        print(f"Recording / numpy.load, least: {min(ours) / min(theirs):.3f}, "
              f"median: {statistics.median(ours) / statistics.median(theirs):.3f}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--bin", default="target/release/thinning")
    args = parser.parse_args()
    bench_run(args.bin, args.rounds)
    bench_read(args.bin, args.rounds)


if __name__ == "__main__":
    main()
