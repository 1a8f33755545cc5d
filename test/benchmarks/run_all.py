"""Run the benchmarks named on the command line (default: all); each writes results/NAME.json."""
import runpy
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ALL = sorted(p.stem[len("bench_"):] for p in HERE.glob("bench_*.py"))

names = sys.argv[1:] or ALL
for name in names:
    if name not in ALL:
        sys.exit(f"unknown benchmark {name!r}; choose from {ALL}")
for name in names:
    print(f"== benchmark {name}", flush=True)
    runpy.run_path(str(HERE / f"bench_{name}.py"), run_name="__main__")
