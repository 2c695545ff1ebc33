"""The Python vector environment against the C++ environment batch, in the
same process on the same houses: 64 environments, 64x64 RGB + depth +
semantic, random movement actions. Prints JSON.

    PYTHONPATH=build/release/python /usr/bin/python3 python/bench/vector_env_bench.py \
        --data out/small/data
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import nmc
from nmc import _core


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def import_seconds(module, runs=5):
    """Median wall time of `import module` in a fresh interpreter."""
    code = ("import time; t = time.perf_counter(); import " + module +
            "; print(time.perf_counter() - t)")
    times = [float(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                                  text=True, env=os.environ).stdout) for _ in range(runs)]
    return round(statistics.median(times), 3)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", help="dataset directory (default: build a tiny one in a temp dir)")
    p.add_argument("--task", default="eqa", help="eqa, exit-room, find-room or find-object")
    p.add_argument("--split", default="train")
    p.add_argument("--envs", type=int, default=64)
    p.add_argument("--seconds", type=float, default=3.0, help="per measurement")
    p.add_argument("--rounds", type=int, default=3, help="interleaved C++ / Python rounds")
    p.add_argument("--threads", type=int, default=0, help="0: every core")
    a = p.parse_args()

    tmp = None
    if a.data is None:
        tmp = tempfile.TemporaryDirectory()
        a.data = os.path.join(tmp.name, "tiny")
        nmc.Dataset.build(a.data, "tiny", {"num_threads": 2})
    data = nmc.Dataset.load(a.data)
    vec = nmc.make_vec(a.task, data, num_envs=a.envs, split=a.split, num_threads=a.threads)
    # Steady state: every target field built before timing (resets would
    # otherwise build them on first use, in whichever measurement came first).
    vec.task_set.prepare()
    rng = np.random.default_rng(1)
    vec.reset(seed=1)
    cpp_batch, cpp_vec, python = [], [], []
    for _ in range(a.rounds):  # interleaved, so that drifts in clock speed hit both
        cpp = _core.bench_env_batch(vec.task_set, a.envs, ["rgb", "depth", "semantic"],
                                    a.seconds, a.threads, 1)
        cpp_batch.append(cpp["env_batch_steps_per_s"])
        cpp_vec.append(cpp["vector_task_env_steps_per_s"])
        for _ in range(5):  # warm up
            vec.step(rng.integers(0, 3, size=a.envs))
        steps, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < a.seconds:
            vec.step(rng.integers(0, 3, size=a.envs))
            steps += 1
        python.append(steps * a.envs / (time.perf_counter() - t0))
    med = statistics.median
    py_rate = med(python)

    print(json.dumps({
        "machine": {"cpu": cpu_model(), "hardware_threads": os.cpu_count()},
        "data": a.data, "task": a.task, "split": a.split, "envs": a.envs,
        "image_size": vec.task_set.image_size, "outputs": ["rgb", "depth", "semantic"],
        "rounds": a.rounds, "seconds_each": a.seconds,
        "cpp_env_batch_steps_per_s": round(med(cpp_batch), 1),
        "cpp_vector_task_env_steps_per_s": round(med(cpp_vec), 1),
        "python_vector_env_steps_per_s": round(py_rate, 1),
        "python_over_cpp_env_batch": round(py_rate / med(cpp_batch), 3),
        "python_over_cpp_env_batch_per_round": [round(p / c, 3) for p, c in zip(python, cpp_batch)],
        "import_nmc_s": import_seconds("nmc"),
        "import_nmc_agents_s": import_seconds("nmc.agents"),
    }, indent=2))


if __name__ == "__main__":
    main()
