"""Re-record bags/sample_toggles, the short run the tests and the docs use:

    ./dev run python test/helpers/make_sample_bag.py

The default jump for about 8 s with a scripted console (right toggle, both, a NaN message that the
node rejects, release) and one live parameter change (command_timeout_s), stopped with Ctrl-C.
"""
import shutil
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

import rclpy  # noqa: E402
from geometry_msgs.msg import PoseStamped  # noqa: E402
from rcl_interfaces.srv import SetParameters  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

import ros_harness as rh  # noqa: E402
from conftest import REPO  # noqa: E402
from parafoil_sim_ros.model import build_simulator  # noqa: E402
from parafoil_sim_ros.bags.bag_files import mcap_file  # noqa: E402
from parafoil_sim_ros.bags.recovery import recover  # noqa: E402
from parafoil_sim_ros.common.paths import resolve_config_path  # noqa: E402
from parafoil_sim_ros.model.files.scenario import load_scenario  # noqa: E402

TARGET = REPO / "bags" / "sample_toggles"


def main():
    # The compiled model cached on disk first: a node that compiles it as it steps records too little
    # flight in the script's seconds (a bag of 1 s, seen after a change to the model).
    build_simulator(load_scenario(resolve_config_path("scenarios/default.yaml"))).step(0.0, 0.0)
    rclpy.init()
    visualiser = rh.Visualiser("sample_maker")
    with tempfile.TemporaryDirectory() as tmp:
        visualiser.subscribe(PoseStamped, "/pose")
        with rh.running_node(params={"record": "true", "bag_dir": tmp}):
            visualiser.wait_for("/pose", timeout_s=30.0)  # the node is up (its start-up time varies)
            time.sleep(1.0)
            console = rh.console("/toggles", "reliable", "2.0:0,0.4", "once:nan,0", "2.0:0.3,0.3", "2.0:0,0")
            time.sleep(3.0)
            request = SetParameters.Request(parameters=[Parameter("command_timeout_s", value=1.0).to_parameter_msg()])
            assert visualiser.call(SetParameters, "/parafoil_sim/set_parameters", request).results[0].successful
            assert console.wait(30) == 0
            time.sleep(1.0)
        (bag,) = [p for p in Path(tmp).iterdir() if p.is_dir()]
        shutil.rmtree(TARGET, ignore_errors=True)
        TARGET.mkdir(parents=True)
        shutil.copy(mcap_file(bag), TARGET / f"{TARGET.name}.mcap")
    recovery = recover(TARGET)  # rewritten under its new name, indexed, with metadata.yaml
    assert recovery.complete and not recovery.lost_chunks
    recovery.original.unlink()  # the copy recover keeps: here the same messages
    print(f"{TARGET}: {recovery.kept} messages, {(TARGET / f'{TARGET.name}.mcap').stat().st_size / 1e3:.0f} kB")
    visualiser.close()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
