"""Build once, reuse: building and assembling a configured stage against loading it from the model cache.

In one process, for a configuration (default: the flexible 5-MW stage), each of ``repeats`` rounds times

* the **build**: configuration → stage → assembled :class:`gearsym.Model`
  (``components.planetary.load(..., cache=False)``), the work every process does without the cache, and
* the **load** of the same stage and model from the model cache (``components.planetary.load(...)`` with its
  entry present, its provenance checked), the work a second process or a sweep worker does with it,

one after the other, so that each round's ratio build/load compares runs under the same machine load; the
speed-up reported is the median of those paired ratios (the ratio of the medians is given too). The
process's CPU time of each is reported besides the wall time (on a shared machine it is the steadier figure). The entry is
written once, before the rounds, into a fresh cache folder (``$GEARSYM_CACHE`` pointed at a temporary folder
while the benchmark runs); that first call (build, serialise, write and rename the file) is timed apart.
Reported as well: the entry's size, the model's size, the machine.

``python -m studies.model_cache_bench [--config five_mw] [--ring flexible|rigid] [--repeats 3] [--json]``
"""

from __future__ import annotations

import gc
import json
import os
import statistics
import tempfile
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from components.planetary import PlanetaryModel
from components.planetary.api import read_spec
from gearsym.model_cache import SWITCH
from studies.bench import machine_info


@contextmanager
def _fresh_cache_root() -> Iterator[Path]:
    """``$GEARSYM_CACHE`` set to a new temporary folder (and the model cache on) while the block runs."""
    saved = {name: os.environ.get(name) for name in ("GEARSYM_CACHE", SWITCH)}
    with tempfile.TemporaryDirectory(prefix="gearsym-model-cache-bench-") as folder:
        os.environ["GEARSYM_CACHE"] = folder
        os.environ.pop(SWITCH, None)
        try:
            yield Path(folder)
        finally:
            for name, value in saved.items():
                if value is None:
                    os.environ.pop(name, None)
                else:
                    os.environ[name] = value


def run_model_cache_bench(config: str = "five_mw", ring: str | None = "flexible", repeats: int = 3) -> dict[str, Any]:
    """Median build and load times [s] of the stage of ``config`` with ``ring`` (None: the configuration's own ring),
    their paired ratio, the entry size."""
    if repeats < 1:
        raise ValueError(f"repeats must be ≥ 1, got {repeats}")
    spec, source = read_spec(config, ring=ring)
    with _fresh_cache_root():
        start = time.perf_counter()
        first = PlanetaryModel(spec, source)
        first_call = time.perf_counter() - start
        if first.provenance["loaded_from_cache"]:
            raise RuntimeError("the first call loaded from a fresh cache folder")
        size = Path(first.provenance["cache_entry"]).stat().st_size
        coordinates = first.model.size
        del first
        builds, loads, build_cpu, load_cpu = [], [], [], []
        for _ in range(repeats):
            gc.collect()
            start, cpu = time.perf_counter(), time.process_time()
            built = PlanetaryModel(spec, source, cache=False)
            builds.append(time.perf_counter() - start)
            build_cpu.append(time.process_time() - cpu)
            del built
            gc.collect()
            start, cpu = time.perf_counter(), time.process_time()
            loaded = PlanetaryModel(spec, source)
            loads.append(time.perf_counter() - start)
            load_cpu.append(time.process_time() - cpu)
            if not loaded.provenance["loaded_from_cache"]:
                raise RuntimeError(f"the model cache built instead of loading: {loaded.provenance['cache_entry']} was not reused")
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
