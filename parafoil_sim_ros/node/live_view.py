"""A live view of the node in Foxglove: a Foxglove WebSocket server (foxglove-sdk) that offers every
topic the node publishes, with the same ``ros2msg`` schema text and CDR bytes as its bags, and sim
time as the server's time (docs/ros.md, "Foxglove").

A browser sees the simulation but steers it only while ``foxglove_client_publish`` is true (it
applies live, so the ClientPublish and Services capabilities are always announced): then
``sensor_msgs/msg/Joy`` on the node's toggles topic is taken, and the node's ``deploy``,
``cutaway``, ``deploy_reserve`` and ``reset`` are offered as the protocol's services
(``std_srvs/srv/Trigger`` in CDR, answered as the DDS services answer); nothing else a viewer sends
reaches the node. Only pages from an allowed Origin connect (origin_gate.py). The server's
callbacks run on its own thread; toggles and calls received there wait in queues that the node
drains on its own thread, so the run core is only ever touched by one thread (a call's answer is
sent once the node has taken it, within a tick).
"""
import collections
import logging
import math
import threading
import time

import foxglove
from foxglove import MessageSchema, Schema, Service, ServiceSchema
from foxglove.websocket import Capability
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Joy
from std_srvs.srv import Trigger

from ..bags.schema import schema_text, service_texts, type_name
from ..core.commands import MAX_TOGGLE_AXES, MAX_TOGGLE_BUTTONS, MAX_TOGGLE_FRAME_ID_CHARS
from .log_limits import CauseLog
from .origin_gate import OriginGate

SCHEMA_ENCODING = "ros2msg"
MESSAGE_ENCODING = "cdr"
TOGGLES_SCHEMA = "sensor_msgs/msg/Joy"
# Frames at least this share of the cap's interval apart in sim time (LiveView.__init__): below 1 so
# that at real time the wall clock is what caps the rate (frames 30 or 40 ms apart at 30 Hz).
VIEWER_INTERVAL_SHARE = 0.9
TRIGGER = "std_srvs/srv/Trigger"
CALL_ANSWER_S = 2.0      # a call the node has not taken by then (paused executor, a stall) is failed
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
        self.answer = None          # (success, message) once the node has taken it
        self._done = threading.Event()

    def reply(self, success, message):
        self.answer = (bool(success), str(message))
        self._done.set()

    def wait(self, seconds):
        return self._done.wait(seconds)


class SdkLog(logging.Handler):
    """The SDK's own log lines (Python logging, under "foxglove") written through a CauseLog: at most
    one a second of each kind, since a viewer sending invalid frames makes a line of each (8,319
    lines in 10 s), on the server's thread."""

    def __init__(self, write):
        super().__init__(logging.INFO)
        self._log = CauseLog(write)
        self._lock = threading.Lock()  # the server's threads log concurrently

    def emit(self, record):
        message = record.getMessage()
        kind = message.split(" from ", 1)[0].split(":", 1)[0]  # "Invalid message from 127.0.0.1:38120: ..."
        with self._lock:
            self._log(f"{record.name}: {kind}", f"live view: {message}")


class LiveViewError(RuntimeError):
    """The server could not start (the port is taken, the address is not this host's)."""


class LiveView:
    """Foxglove WebSocket server for one node; ``offer`` each topic once, ``publish`` each message."""

    def __init__(self, address, port, toggles_topic, client_publish=False, name="parafoil_sim", max_rate_hz=0.0,
                 allowed_origins=(), services=(), log=None):
        """services: {name a viewer calls: the node's action} (deploy, cutaway, deploy_reserve, reset);
        log: where the SDK's own lines go (a logger's warning), rate-limited by SdkLog."""
        self._sdk_log = None
        if log is not None:
            self._sdk_log = SdkLog(log)
            sdk_logger = logging.getLogger("foxglove")
            sdk_logger.addHandler(self._sdk_log)
            sdk_logger.propagate = False
        capabilities = [Capability.Time, Capability.ClientPublish, Capability.Services]
        self._toggles_topic = toggles_topic
        self.client_publish = client_publish  # live (foxglove_client_publish): read on the server's thread
        self.received_calls = collections.deque()  # ViewerCall, drained by the node
        self._channels = {}            # topic -> (foxglove Channel, latched)
        self._by_id = {}               # channel id -> foxglove Channel
        self._latched = {}             # channel id -> cdr bytes of a latched topic's last message
        self._resend = collections.deque()  # latched channel ids a viewer has just subscribed to
        self._client_toggles = set()   # (client id, client channel id) of the accepted Joy channels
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
        self._frame_sends = False      # the frame being gathered goes out
        self._last_published = {}      # channel id -> (monotonic time, sim stamp) of its last message
        # What a frame sends, handed to the SDK together by flush(): the first message after a pause
        # wakes the server's sending thread, which costs the caller about 60 us on this project's
        # machine, and every message after it in the same burst about 1 us (docs/ros.md, "Foxglove").
        self._outbox = []              # (channel, payload, log time)
        # The server listens on a loopback port of its own; viewers reach it through the Origin gate
        # on the view's address and port (origin_gate.py).
        server = None
        try:
            server = foxglove.start_server(name=name, host="127.0.0.1", port=0, capabilities=capabilities,
                                           supported_encodings=[MESSAGE_ENCODING], server_listener=self,
                                           services=[self._service(called, action)
                                                     for called, action in dict(services).items()])
            self.gate = OriginGate(address, port, server.port, allowed_origins)
        except Exception as error:  # the SDK raises its own RuntimeError subclasses; the gate OSError
            if server is not None:
                server.stop()
            if self._sdk_log is not None:
                logging.getLogger("foxglove").removeHandler(self._sdk_log)
            raise LiveViewError(f"Foxglove server on {address}:{port} could not start: {error}") from None
        self.server = server

    @property
    def port(self):
        return self.gate.port

    def _service(self, called, action):
        request, response = service_texts(TRIGGER)
        schema = ServiceSchema(TRIGGER, request=MessageSchema(encoding=MESSAGE_ENCODING, schema=Schema(
            name=f"{TRIGGER}_Request", encoding=SCHEMA_ENCODING, data=request.encode())), response=MessageSchema(
            encoding=MESSAGE_ENCODING, schema=Schema(name=f"{TRIGGER}_Response", encoding=SCHEMA_ENCODING,
                                                     data=response.encode())))
        return Service(called, schema=schema, handler=lambda _request: self._on_call(action))

    def _on_call(self, action):
        """A viewer's call (the server's thread): queued for the node, answered when it has taken it.
        Raising makes the SDK answer the viewer with a call failure and the reason."""
        if not self.client_publish:
            raise PermissionError("this node takes no viewer's commands (foxglove_client_publish is false)")
        if len(self.received_calls) >= MAX_WAITING_CALLS:
            raise PermissionError(f"{MAX_WAITING_CALLS} calls are already waiting for the node")
        call = ViewerCall(action)
        self.received_calls.append(call)
        if not call.wait(CALL_ANSWER_S):
            raise TimeoutError(f"the node did not take {action} within {CALL_ANSWER_S:g} s")
        success, message = call.answer
        return serialize_message(Trigger.Response(success=success, message=message))

    def offer(self, topic, msg_class, latched=False):
        """Advertise a topic: its ROS type as a ros2msg schema, CDR messages."""
        name = type_name(msg_class)
        channel = foxglove.Channel(topic, message_encoding=MESSAGE_ENCODING,
                                   schema=Schema(name=name, encoding=SCHEMA_ENCODING,
                                                 data=schema_text(name).encode()))
        self._channels[topic] = (channel, latched)
        self._by_id[channel.id()] = channel

    def begin_frame(self, stamp_ns):
        """Start gathering one step's messages (and whether the frame goes out under the rate cap):
        the server's time is the simulation's clock, and the latched topics' last messages go to
        the viewers that subscribed since the last frame."""
        now = time.monotonic()
        self._frame_sends = now >= self._next_frame_s and stamp_ns >= self._next_frame_stamp_ns
        if self._frame_sends:
            self._next_frame_s = now + self._min_interval_s
            self._next_frame_stamp_ns = stamp_ns + self._min_interval_ns
            self.server.broadcast_time(stamp_ns)
        while self._resend:  # stamped with this frame, as a transient-local publisher's late join
            channel_id = self._resend.popleft()
            if channel_id in self._latched:
                self._outbox.append((self._by_id[channel_id], self._latched[channel_id], stamp_ns))

    def _due(self, key, stamp_ns):
        """True when a message on key goes out under the rate cap: with a frame that does, or at
        any time on a channel published no faster than the cap, in wall time and in sim time (a
        channel of every step is not slow because a late tick left a gap in wall time)."""
        now = time.monotonic()
        previous_s, previous_ns = self._last_published.get(key, (-math.inf, -math.inf))
        self._last_published[key] = (now, stamp_ns)
        return self._frame_sends or (now - previous_s >= self._min_interval_s
                                     and stamp_ns - previous_ns >= self._min_interval_ns)

    def publish(self, topic, cdr, stamp_ns):
        """Queue a message (its CDR bytes) for the viewers subscribed to topic; a latched topic's
        every message is kept and sent, whatever the rate cap."""
        channel, latched = self._channels[topic]
        if latched:
            self._latched[channel.id()] = cdr
            if channel.has_sinks():
                self._outbox.append((channel, cdr, stamp_ns))
        elif self._due(channel.id(), stamp_ns) and channel.has_sinks():  # every message counts for the cap
            self._outbox.append((channel, cdr, stamp_ns))

    def flush(self):
        """Hand what the frame gathered to the server in one burst."""
        for channel, payload, log_time in self._outbox:
            channel.log(payload, log_time=log_time)
        self._outbox.clear()
        self._frame_sends = False

    def close(self):
        self.gate.close()
        self.server.stop()
        if self._sdk_log is not None:
            logging.getLogger("foxglove").removeHandler(self._sdk_log)

    # -- ServerListener (the server's thread) ----------------------------------------------------
    def on_subscribe(self, client, channel):
        """A late subscriber to a latched topic gets its last message with the next tick's time."""
        self._resend.append(channel.id)

    def on_unsubscribe(self, client, channel):
        pass

    def on_client_advertise(self, client, channel):
        if (channel.topic == self._toggles_topic
                and channel.encoding == MESSAGE_ENCODING and channel.schema_name == TOGGLES_SCHEMA):
            self._client_toggles.add((client.id, channel.id))

    def on_client_unadvertise(self, client, client_channel_id):
        self._client_toggles.discard((client.id, client_channel_id))

    def on_message_data(self, client, client_channel_id, data):
        if self.client_publish and (client.id, client_channel_id) in self._client_toggles:
            if len(data) > MAX_TOGGLE_CDR_BYTES:
                self.refused_toggles += 1
                return
            try:
                self.received_toggles.append(deserialize_message(data, Joy))
            except Exception:  # a malformed message from a browser is dropped, not raised into the SDK
                self.refused_toggles += 1
