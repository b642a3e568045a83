"""Build once, reuse: building and assembling a configured stage against loading it from the model cache.

In one process, for a configuration (default: the flexible 5-MW stage), each of ``repeats`` rounds times

* the **build**: configuration → stage → assembled :class:`gearsym.Model`
  (:func:`components.planetary.build`), the work every process does without the cache, and
* the **load** of the same stage and model from the model cache (:func:`gearsym.model_cache.load_or_build`,
  an entry present), the work a second process or a sweep worker does with it,

one after the other, so that each round's ratio build/load compares runs under the same machine load; the
speed-up reported is the median of those paired ratios (the ratio of the medians is given too). The
process's CPU time of each is reported besides the wall time (on a shared machine it is the steadier figure). The entry is
written once, before the rounds, into a fresh cache folder; that first save (serialising the graph, writing
and renaming the file) is timed apart. Reported as well: the entry's size, the model's size, the machine.

``python -m studies.model_cache_bench [--config five_mw] [--ring flexible|rigid] [--repeats 3] [--json]``
"""

from __future__ import annotations

import gc
import json
import statistics
import tempfile
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from components.planetary import build as build_stage_model
from components.planetary.api import read_spec
from gearsym.model_cache import load_or_build
from studies.bench import machine_info


def run_model_cache_bench(config: str = "five_mw", ring: str | None = "flexible", repeats: int = 3) -> dict[str, Any]:
    """Median build and load times [s] of the stage of ``config`` with ``ring`` (None: the configuration's own ring),
    their paired ratio, the entry size."""
    if repeats < 1:
        raise ValueError(f"repeats must be ≥ 1, got {repeats}")
    spec, _ = read_spec(config, ring=ring)
    key: Mapping[str, object] = {"configuration": spec.to_mapping()}

    def build():
        return build_stage_model(spec)

    with tempfile.TemporaryDirectory(prefix="gearsym-model-cache-bench-") as folder:
        start = time.perf_counter()
        first = load_or_build(key, build, folder=Path(folder))
        first_call = time.perf_counter() - start
        size = first.path.stat().st_size
        coordinates = first.value[1].size
        del first
        builds, loads, build_cpu, load_cpu = [], [], [], []
        for _ in range(repeats):
            gc.collect()
            start, cpu = time.perf_counter(), time.process_time()
            built = build()
            builds.append(time.perf_counter() - start)
            build_cpu.append(time.process_time() - cpu)
            del built
            gc.collect()
            start, cpu = time.perf_counter(), time.process_time()
            loaded = load_or_build(key, build, folder=Path(folder))
            loads.append(time.perf_counter() - start)
            load_cpu.append(time.process_time() - cpu)
            if not loaded.loaded:
                raise RuntimeError(f"the model cache built instead of loading: the entry {loaded.path} was not reused")
            del loaded
    ratios = [b / l for b, l in zip(builds, loads)]
    return {
        "config": config,
        "ring": ring,
        "coordinates": coordinates,
        "repeats": repeats,
        "build_and_assembly_s": {"median": statistics.median(builds), "runs": builds},
        "cache_load_s": {"median": statistics.median(loads), "runs": loads},
        "build_and_assembly_cpu_s": {"median": statistics.median(build_cpu), "runs": build_cpu},
        "cache_load_cpu_s": {"median": statistics.median(load_cpu), "runs": load_cpu},
        "speedup_paired_median": statistics.median(ratios),
        "speedup_of_medians": statistics.median(builds) / statistics.median(loads),
        "first_call_build_and_save_s": first_call,
        "save_overhead_s": first_call - statistics.median(builds),
        "entry_bytes": size,
        "machine": machine_info(),
    }


def format_report(data: Mapping[str, Any]) -> str:
    """The measurement as a few lines of text."""
    return "\n".join([
        f"{data['config']} ({data['ring'] or 'configured'} ring, {data['coordinates']} coordinates), {data['repeats']} rounds:",
        f"  build + assembly  {data['build_and_assembly_s']['median']:.2f} s (median; CPU"
        f" {data['build_and_assembly_cpu_s']['median']:.2f} s)",
        f"  load from cache   {data['cache_load_s']['median']:.2f} s (median; CPU {data['cache_load_cpu_s']['median']:.2f} s)",
        f"  speed-up          {data['speedup_paired_median']:.2f}x (median of paired ratios;"
        f" {data['speedup_of_medians']:.2f}x of the medians)",
        f"  first call        {data['first_call_build_and_save_s']:.2f} s (build and save; entry"
        f" {data['entry_bytes'] / 1e6:.0f} MB)",
        f"  machine           {data['machine']['cpu']}, {data['machine']['cores']} cores, load"
        f" {data['machine']['load_average_1_5_15min']}",
    ])


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m studies.model_cache_bench``: print the measurement (``--json``: as one JSON object)."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m studies.model_cache_bench", description=__doc__.split("\n", 1)[0])
    parser.add_argument("--config", default="five_mw", help="configuration file or built-in name (default five_mw)")
    parser.add_argument("--ring", default="flexible", help="ring model: flexible | rigid (default flexible)")
    parser.add_argument("--repeats", type=int, default=3, help="paired rounds, medians reported (default 3)")
    parser.add_argument("--json", action="store_true", help="print the data as one JSON object")
    args = parser.parse_args(argv)
    data = run_model_cache_bench(args.config, args.ring, args.repeats)
    print(json.dumps(data, indent=2) if args.json else format_report(data))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
