"""What one frame of the run sends out, as ROS messages formed once; the node publishes, records and
relays each of them (ParafoilSimNode._emit), and nothing here touches rclpy.

Every frame: /clock (when the node publishes it), the state's topics (msg_adapters/state.py) and /tf.
The latched words (phase, canopy, malfunction) at a run's start and whenever they change; the landing
report at touchdown; the landing pattern's plan (latched) whenever the run core plans one; the
scene's markers at a run's start and every MARKER_PERIOD_S of sim time.
"""
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage  # built from its definition at set-up (interfaces/)

from msg_adapters.markers import MARKER_PERIOD_S
from msg_adapters.state import StateMessages

from ..core.frames import enu_state

LATCHED_WORDS = ("phase", "canopy", "malfunction")


class FrameOutputs:
    """scene: the run's SceneMarkers; publish_clock: whether /clock goes out; target_in_map: the landing
    target as (east, north, radius) in the map frame, or None. Topics are named as the node's
    publishers are (relative but for /clock and /tf)."""

    def __init__(self, scene, publish_clock, target_in_map):
        self.scene = scene
        self.publish_clock = publish_clock
        self.target_in_map = target_in_map
        self._latched_words = {}   # topic -> the last word sent on it
        self._markers_due_ns = None
        self._pattern_in_map = None  # the plan's points, map frame, for the markers

    def messages(self, frame, origin_enu_m, landing, pattern=None):
        """[(topic, message)] of a core.session.Frame in the order they go out; landing is the run's
        LandingReport (core/landing.py), sent at the touchdown's frame; pattern the run's PatternPlan
        (core/pattern.py), sent at the frame that planned it."""
        observation = frame.observation
        m = StateMessages(enu_state(observation, origin_enu_m), observation, frame.clock_ns)
        out = [("/clock", m.clock)] if self.publish_clock else []
        out += [("pose", m.pose), ("twist", m.twist), ("odom", m.odom), ("air_data/velocity", m.air_velocity),
                ("air_data/wind", m.wind), ("air_data/static_pressure", m.static_pressure),
                ("air_data/temperature", m.temperature), ("toggles/applied", m.toggles),
                ("/tf", TFMessage(transforms=[m.transform]))]
        run_started = any(event.kind == "run_started" for event in frame.events)
        for topic, word in zip(LATCHED_WORDS, (frame.phase, observation.canopy, observation.malfunction)):
            if run_started or self._latched_words.get(topic) != word:
                out.append((topic, String(data=word)))
                self._latched_words[topic] = word
        if any(event.kind == "touchdown" for event in frame.events):
            out.append(("landing", String(data=landing.to_json())))
        if run_started:
            self._pattern_in_map = None
        if any(event.kind == "pattern_planned" for event in frame.events):
            out.append(("pattern", String(data=pattern.to_json())))
            east0, north0, _ = origin_enu_m
            self._pattern_in_map = [(c.east_m - east0, c.north_m - north0, c.height_m) for c in pattern.checkpoints]
            self._pattern_in_map.append((pattern.target_east_m - east0, pattern.target_north_m - north0, 0.0))
        if run_started or frame.clock_ns >= self._markers_due_ns:
            if run_started:
                self.scene.reset()
            out.append(("markers", self.scene.markers(m.enu, frame.clock_ns, self.target_in_map,
                                                      observation.canopy, observation.inflated_share,
                                                      self._pattern_in_map)))
            self._markers_due_ns = frame.clock_ns + round(MARKER_PERIOD_S * 1e9)
        return out
