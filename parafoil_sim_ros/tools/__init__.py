"""Headless tools with no DDS: fly a scenario to a CSV (``parafoil-sim-run``), sweeps of many jumps
(``parafoil-sim-batch``) and stability-derivative identification (``parafoil-identify``). The bag
tools are in bags/."""
