"""A live view of the node in Foxglove: a Foxglove WebSocket server (view_server.py) that offers every
topic the node publishes, with the same ``ros2msg`` schema text and CDR bytes as its bags, and sim
time as the server's time (docs/ros.md, "Foxglove").

A browser sees the simulation but steers it only while ``foxglove_client_publish`` is true (it
applies live, so the ClientPublish and Services capabilities are always announced): then
``sensor_msgs/msg/Joy`` on the node's toggles topic is taken, and the node's ``deploy``,
``cutaway``, ``deploy_reserve`` and ``reset`` are offered as the protocol's services
(``std_srvs/srv/Trigger`` in CDR, answered as the DDS services answer); nothing else a viewer sends
reaches the node. Only pages from an allowed Origin connect. The server's
callbacks run on its own thread; toggles and calls received there wait in queues that the node
drains on its own thread, so the run core is only ever touched by one thread (a call's answer is
sent once the node has taken it, within a tick).
"""
import collections
import concurrent.futures
import math
import time

from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Joy
from std_srvs.srv import Trigger

from ..bags.schema import schema_text, service_texts, type_name
from ..core.commands import MAX_TOGGLE_AXES, MAX_TOGGLE_BUTTONS, MAX_TOGGLE_FRAME_ID_CHARS
from .view_server import ViewServer, ViewServerError, ViewService, set_result_once

MESSAGE_ENCODING = "cdr"
TOGGLES_SCHEMA = "sensor_msgs/msg/Joy"
# Frames at least this share of the cap's interval apart in sim time (LiveView.__init__): below 1 so
# that at real time the wall clock is what caps the rate (frames 30 or 40 ms apart at 30 Hz).
VIEWER_INTERVAL_SHARE = 0.9
TRIGGER = "std_srvs/srv/Trigger"
MAX_WAITING_CALLS = 8    # beyond these a viewer's calls are refused at once: a flood queues nothing
# The longest CDR of a toggle message a device could send (commands.MAX_TOGGLE_*): encapsulation,
# the header's stamp and frame id (length, characters, NUL, padding to 4), then the axes' and the
# buttons' lengths and values, 4 bytes each. A longer one is refused before it is decoded; the run
# core checks the counts themselves.
MAX_TOGGLE_CDR_BYTES = (4 + 8 + 4 + MAX_TOGGLE_FRAME_ID_CHARS + 1 + 3 + 4 + 4 * MAX_TOGGLE_AXES
                        + 4 + 4 * MAX_TOGGLE_BUTTONS)


class ViewerCall:
    """A viewer's call of one of the node's Trigger services, answered from the node's thread."""

    def __init__(self, name):
        self.name = name
        self.answered = concurrent.futures.Future()  # the Trigger response's CDR

    def reply(self, success, message):
        set_result_once(self.answered, serialize_message(Trigger.Response(success=bool(success), message=str(message))))


class LiveViewError(RuntimeError):
    """The server could not start (the port is taken, the address is not this host's)."""


class LiveView:
    """The node's live view; ``offer`` each topic once, ``publish`` each message."""

    def __init__(self, address, port, toggles_topic, client_publish=False, name="parafoil_sim", max_rate_hz=0.0,
                 allowed_origins=(), services=(), log=None):
        """services: {name a viewer calls: the node's action} (deploy, cutaway, deploy_reserve, reset);
        log: where the server's lines go (a logger's warning), at most one a second of each kind."""
        self._toggles_topic = toggles_topic
        self.client_publish = client_publish  # live (foxglove_client_publish): read on the server's thread
        self.received_calls = collections.deque()  # ViewerCall, drained by the node
        self._channels = {}            # topic -> (channel id, latched)
        self._latched = {}             # channel id -> cdr bytes of a latched topic's last message
        self._resend = collections.deque()  # (viewer id, latched channel id) just subscribed to
        self.received_toggles = collections.deque(maxlen=64)
        self.refused_toggles = 0       # viewers' toggle messages too long to be a device's, or not CDR of Joy
        # Each channel (and the server time) at no more than max_rate_hz of wall time: a display
        # draws at its refresh rate, and each message costs the node a WebSocket send. Whole frames
        # fall due, at least 1 / max_rate_hz apart, so the channels published every step go out
        # from the same steps (a viewer's plots line up); a channel published no faster than the
        # cap (the markers at 10 Hz, the diagnostics) goes out every time. A frame must also be
        # VIEWER_INTERVAL_SHARE of the interval after the last one in the viewer's time, the sim
        # stamps: when the node catches up on steps it owes (several in one tick after a late one),
        # a wall-clock cap alone would send a frame one step after the last.
        self._min_interval_s = 1.0 / max_rate_hz if max_rate_hz > 0 else 0.0
        self._next_frame_s = 0.0       # monotonic time from which the next frame goes out
        self._next_frame_stamp_ns = -math.inf  # and the sim stamp (which never goes back) from which it does
        self._min_interval_ns = VIEWER_INTERVAL_SHARE * self._min_interval_s * 1e9
        self._frame_time_ns = None     # the server Time of the frame being gathered, if it goes out
        self._last_published = {}      # channel id -> (monotonic time, sim stamp) of its last message
        # The newest step's messages the cap held back: sent by send_held when the run pauses, so a
        # paused view shows where the run stands and not a frame up to a cap's interval old.
        self._held = {}                # channel id -> (cdr bytes, sim stamp)
        # What a frame sends, handed to the server's thread together by flush(): one wake-up of its
        # loop a frame (docs/ros.md, "Foxglove").
        self._outbox = []              # (channel id, payload, log time, viewer id or None)
        request, response = service_texts(TRIGGER)
        try:
            self.server = ViewServer(address, port, name=name, allowed_origins=allowed_origins,
                                     services=[ViewService(called, TRIGGER, request, response, self._caller(action))
                                               for called, action in dict(services).items()],
                                     on_subscribe=self._on_subscribe, on_client_message=self._on_client_message,
                                     log=log)
        except ViewServerError as error:
            raise LiveViewError(f"Foxglove server on {address}:{port} could not start: {error}") from None

    @property
    def port(self):
        return self.server.port

    def _caller(self, action):
        def call(_request):
            """A viewer's call (the server's thread): queued for the node, answered when it has taken
            it; raising refuses it, the reason sent to the viewer."""
            if not self.client_publish:
                raise PermissionError("this node takes no viewer's commands (foxglove_client_publish is false)")
            if len(self.received_calls) >= MAX_WAITING_CALLS:
                raise PermissionError(f"{MAX_WAITING_CALLS} calls are already waiting for the node")
            viewer_call = ViewerCall(action)
            self.received_calls.append(viewer_call)
            return viewer_call.answered
        return call

    def offer(self, topic, msg_class, latched=False):
        """Advertise a topic: its ROS type as a ros2msg schema, CDR messages."""
        name = type_name(msg_class)
        self._channels[topic] = (self.server.add_channel(topic, name, schema_text(name)), latched)

    def begin_frame(self, stamp_ns):
        """Start gathering one step's messages (and whether the frame goes out under the rate cap):
        the server's time is the simulation's clock, and the latched topics' last messages go to
        the viewers that subscribed since the last frame."""
        now = time.monotonic()
        self._frame_time_ns = None
        if now >= self._next_frame_s and stamp_ns >= self._next_frame_stamp_ns:
            self._next_frame_s = now + self._min_interval_s
            self._next_frame_stamp_ns = stamp_ns + self._min_interval_ns
            self._frame_time_ns = stamp_ns
            self._held.clear()
        while self._resend:  # stamped with this frame, as a transient-local publisher's late join
            viewer_id, channel_id = self._resend.popleft()
            if channel_id in self._latched:
                self._outbox.append((channel_id, self._latched[channel_id], stamp_ns, viewer_id))

    def _due(self, key, stamp_ns, of_step):
        """True when a message on key goes out under the rate cap: with a frame that does, or at
        any time on a channel published no faster than the cap, in wall time and, for a message of
        a step, in sim time (a channel of every step is not slow because a late tick left a gap in
        wall time); one a wall-time timer publishes goes out while paused, when sim time stands."""
        now = time.monotonic()
        previous_s, previous_ns = self._last_published.get(key, (-math.inf, -math.inf))
        self._last_published[key] = (now, stamp_ns)
        return self._frame_time_ns is not None or (now - previous_s >= self._min_interval_s and (
            not of_step or stamp_ns - previous_ns >= self._min_interval_ns))

    def publish(self, topic, cdr, stamp_ns, of_step=True):
        """Queue a message (its CDR bytes) for the viewers subscribed to topic, of_step False for one
        a wall-time timer publishes (_due); a latched topic's every message is kept and sent,
        whatever the rate cap."""
        channel_id, latched = self._channels[topic]
        if latched:
            self._latched[channel_id] = cdr
            if self.server.subscribed(channel_id):
                self._outbox.append((channel_id, cdr, stamp_ns, None))
        elif self._due(channel_id, stamp_ns, of_step) and self.server.subscribed(channel_id):  # every message counts
            self._outbox.append((channel_id, cdr, stamp_ns, None))
            self._held.pop(channel_id, None)
        elif of_step and self.server.subscribed(channel_id):
            self._held[channel_id] = (cdr, stamp_ns)

    def send_held(self):
        """Send the newest step's messages the rate cap held back, once, as a frame of its own: the
        node calls this while the run is paused, when sim time stands and no later frame comes."""
        if not self._held:
            return
        self._outbox.extend((channel_id, cdr, stamp_ns, None) for channel_id, (cdr, stamp_ns) in self._held.items())
        self._frame_time_ns = max(stamp_ns for _, stamp_ns in self._held.values())
        self._held.clear()
        self.flush()

    def flush(self):
        """Hand what the frame gathered to the server in one burst."""
        if self._outbox or self._frame_time_ns is not None:
            self.server.send(self._frame_time_ns, self._outbox)
            self._outbox = []
        self._frame_time_ns = None

    def status(self):
        """The view's figures for /diagnostics: viewers connected, their toggle messages refused, and
        messages a slow viewer was never sent because a newer one replaced them (view_server.py)."""
        return {"view_viewers": self.server.viewers(), "view_toggles_refused": self.refused_toggles,
                "view_messages_skipped": self.server.replaced()}

    def close(self):
        self.server.close()

    # -- the server's thread ---------------------------------------------------------------------
    def _on_subscribe(self, viewer_id, channel_id):
        """A late subscriber to a latched topic gets its last message with the next frame's time."""
        self._resend.append((viewer_id, channel_id))

    def _on_client_message(self, viewer_id, channel, data):
        if not (self.client_publish and channel.topic == self._toggles_topic
                and channel.encoding == MESSAGE_ENCODING and channel.schema_name == TOGGLES_SCHEMA):
            return
        if len(data) > MAX_TOGGLE_CDR_BYTES:
            self.refused_toggles += 1
            return
        try:
            self.received_toggles.append(deserialize_message(data, Joy))
        except Exception:  # a malformed message from a browser is dropped, not raised into the server
            self.refused_toggles += 1
