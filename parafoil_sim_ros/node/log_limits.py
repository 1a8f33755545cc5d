"""Logging that a flood of bad input cannot make expensive (no ROS).

rclpy's logger looks up its caller before it applies a throttle, about 1.3 ms a call on this
project's machine, so a peer sending a thousand refused messages a second took the node's thread
from its timer. ``CauseLog`` decides first, with a dictionary lookup and a clock read,
and hands a line to the logger at most once a period per cause, saying how many it held back.
"""
import time


class CauseLog:
    """``log(cause, text)`` at most once per ``period_s`` per cause; text may be a callable, made
    only when the line is written."""

    def __init__(self, write, period_s=1.0, clock=time.monotonic):
        self._write = write          # e.g. node.get_logger().warning
        self._period_s = period_s
        self._clock = clock
        self._next_s = {}            # cause -> clock time from which its next line is written
        self._held = {}              # cause -> lines held back since its last line

    def __call__(self, cause, text):
        now = self._clock()
        if now < self._next_s.get(cause, -1.0):
            self._held[cause] = self._held.get(cause, 0) + 1
            return False
        self._next_s[cause] = now + self._period_s
        held = self._held.pop(cause, 0)
        line = text() if callable(text) else text
        self._write(line + (f" ({held} more like it in the last {self._period_s:g} s)" if held else ""))
        return True

