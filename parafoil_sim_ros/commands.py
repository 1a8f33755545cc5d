"""Toggle commands from trainee consoles: validation, counters and the sim-time watchdog (no rclpy).

Toggles are levels, not edges: the latest valid message holds until a newer one arrives. If none
arrives for command_timeout_s of sim time (Stage/MVSim measure their watchdog in sim time too, so
it does not misfire at other real-time factors), the command falls back to hands up, and the
model's rate limit eases the toggles there: a canopy cannot stop, hands up is its safe state.
"""
from dataclasses import dataclass

from msg_adapters.ros_messages import BadToggleMessage, toggles_from_joy


@dataclass
class CommandCounters:
    received: int = 0
    rejected: int = 0
    clamped: int = 0
    timeouts: int = 0


class ToggleCommands:
    def __init__(self, toggle_axes, input_range, command_timeout_s):
        if len(toggle_axes) != 2 or min(toggle_axes) < 0 or toggle_axes[0] == toggle_axes[1]:
            raise ValueError(f"toggle_axes must be two different indices >= 0, got {list(toggle_axes)}")
        if len(input_range) != 2 or input_range[0] == input_range[1]:
            raise ValueError(f"toggle_input_range must be [hands_up, full_brake] with two different values, "
                             f"got {list(input_range)}")
        if not command_timeout_s > 0:
            raise ValueError(f"command_timeout_s must be > 0, got {command_timeout_s}")
        self.toggle_axes = tuple(int(i) for i in toggle_axes)
        self.input_range = tuple(float(v) for v in input_range)
        self.timeout_ns = int(round(command_timeout_s * 1e9))
        self.counters = CommandCounters()
        self.left = self.right = 0.0
        self.received_clock_ns = None
        self._timed_out = False

    def accept(self, msg, clock_ns):
        """Take a sensor_msgs/Joy received at sim time clock_ns; raise BadToggleMessage if unusable."""
        self.counters.received += 1
        try:
            left, right, clamped = toggles_from_joy(msg, self.toggle_axes, self.input_range)
        except BadToggleMessage:
            self.counters.rejected += 1
            raise
        self.counters.clamped += int(clamped)
        self.left, self.right = left, right
        self.received_clock_ns = clock_ns
        self._timed_out = False
        return clamped

    def age_s(self, clock_ns):
        """Sim seconds since the last valid command (None before the first)."""
        return None if self.received_clock_ns is None else (clock_ns - self.received_clock_ns) / 1e9

    def command(self, clock_ns):
        """(left, right, timed_out) to apply at sim time clock_ns."""
        if self.received_clock_ns is None:
            return 0.0, 0.0, False  # nobody has spoken yet: hands up, and nothing to warn about
        if clock_ns - self.received_clock_ns > self.timeout_ns:
            if not self._timed_out:
                self.counters.timeouts += 1
                self._timed_out = True
            return 0.0, 0.0, True
        return self.left, self.right, False

    def reset(self):
        self.left = self.right = 0.0
        self.received_clock_ns = None
        self._timed_out = False
