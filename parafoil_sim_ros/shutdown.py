"""Clean stops for the executables: Ctrl-C and SIGTERM ask to stop, and the loop stops.

rclpy's own handlers shut the context down from inside the signal, so a publish that is under way
at that moment fails ("publisher's context is invalid") with a traceback. Each executable here
instead inits rclpy with its signal handlers off and installs these, which only set a flag: the
main loop sees it between callbacks, closes what it has open (the bag) and then shuts rclpy down.
"""
import signal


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


def init_rclpy(args):
    """rclpy.init with ROS arguments and without rclpy's signal handlers (StopRequest's instead)."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
