"""What every executable shares: standard ROS arguments and clean stops.

Arguments: ``--ros-args ... [--]`` blocks go to rclpy (remapping, -p, logging), the rest to the
tool's own argparse; split here rather than with rclpy's remove_ros_args, which also takes bare
``a:=b`` tokens (rcl's deprecated remap syntax) that a tool's own ``--remap FROM:=TO`` uses.

Stops: Ctrl-C and SIGTERM ask to stop, and the loop stops. Before an executable has installed its
handlers (while it imports rclpy, numba and the model), Ctrl-C ends it quietly: the console scripts
are parafoil_sim_ros/launchers.py's, which import the tool's module only when they run.

rclpy's own handlers shut the context down from inside the signal, so a publish that is under way
at that moment fails ("publisher's context is invalid") with a traceback. Each executable here
instead inits rclpy with its signal handlers off and installs these, which only set a flag: the
main loop sees it between callbacks, closes what it has open (the bag) and then shuts rclpy down.
"""
import signal
import sys


class StopRequest:
    """Set by SIGINT or SIGTERM; ``requested`` is polled by the main loop."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self.requested = False
        self._previous = {}

    def __enter__(self):
        for sig in self.SIGNALS:
            self._previous[sig] = signal.signal(sig, self._on_signal)
        return self

    def __exit__(self, *_):
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)

    def _on_signal(self, _signum, _frame):
        self.requested = True


def split_ros_args(argv):
    """(own arguments, ROS arguments) of argv without the program name; ROS arguments are
    everything inside ``--ros-args`` blocks, each ended by ``--`` or the end."""
    own, ros, inside = [], [], False
    for token in argv:
        if token == "--ros-args":
            inside = True
        elif inside and token == "--":
            inside = False
        else:
            (ros if inside else own).append(token)
    return own, ros


def parse_own_args(parser, argv=None):
    """argparse result of a tool that is not a ROS node: its --ros-args blocks (which `ros2 run` users
    and launch files pass to every executable) are accepted and have nothing to configure."""
    return parser.parse_args(split_ros_args(sys.argv[1:] if argv is None else argv)[0])


def init_rclpy(args):
    """rclpy.init with these ROS arguments (a list, as after --ros-args) and without rclpy's
    signal handlers (StopRequest's instead)."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    rclpy.init(args=["--ros-args", *args] if args else [], signal_handler_options=SignalHandlerOptions.NO)


def start_rclpy(prog, ros_args):
    """init_rclpy, or False after saying why not (rcl's argument parser raises RCLError)."""
    try:
        init_rclpy(ros_args)
    except Exception as error:  # noqa: BLE001 - any rcl failure is a bad argument here
        print(f"{prog}: cannot start: bad ROS arguments: {error}", file=sys.stderr)
        return False
    return True
