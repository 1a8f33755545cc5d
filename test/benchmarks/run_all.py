"""./dev bench [NAME] [ARGS...]: run one benchmark (with its own arguments) or, with no NAME, all.

Each writes test/benchmarks/results/NAME.json.
"""
import runpy
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ALL = sorted(p.stem[len("bench_"):] for p in HERE.glob("bench_*.py"))

if len(sys.argv) > 1 and sys.argv[1] not in ALL:
    sys.exit(f"unknown benchmark {sys.argv[1]!r}; choose from {ALL}")
names, extra = (sys.argv[1:2], sys.argv[2:]) if len(sys.argv) > 1 else (ALL, [])
for name in names:
    print(f"== benchmark {name}", flush=True)
    sys.argv = [str(HERE / f"bench_{name}.py"), *extra]
    runpy.run_path(sys.argv[0], run_name="__main__")
