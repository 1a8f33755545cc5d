"""The debrief of a cutaway and reserve ride that docs/flight_model.md shows, docs/images/debrief_cutaway.png:

    ./dev run python test/helpers/make_cutaway_debrief.py

The node flies config/scenarios/cutaway_reserve.yaml flat out (real_time_factor 0) and records it;
the bag, once its run is complete, is drawn by parafoil-plot, as an instructor would debrief it.
"""
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

import rclpy  # noqa: E402
from std_msgs.msg import String  # noqa: E402

import ros_harness as rh  # noqa: E402
from conftest import REPO  # noqa: E402

SCENARIO = "scenarios/cutaway_reserve.yaml"  # as a user passes it: relative to the package's config/
TARGET = REPO / "docs" / "images" / "debrief_cutaway.png"


def main():
    rclpy.init()
    visualiser = rh.Visualiser("debrief_maker")
    visualiser.subscribe(String, "/phase", rh.LATCHED)
    with tempfile.TemporaryDirectory() as tmp:
        with rh.running_node(params={"scenario": SCENARIO, "real_time_factor": 0.0, "record": "true",
                                     "bag_dir": tmp}):
            visualiser.wait_for("/phase", predicate=lambda m: m.data == "landed", timeout_s=120.0)
            time.sleep(2.0)  # the run's last second after touchdown is on record, the bag finished
        (bag,) = [p for p in Path(tmp).iterdir() if p.is_dir()]
        subprocess.run([rh.command("parafoil-plot"), str(bag), "-o", str(TARGET)], check=True)
    visualiser.close()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
