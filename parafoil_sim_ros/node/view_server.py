"""The live view's WebSocket server: the Foxglove WebSocket protocol (github.com/foxglove/ws-protocol,
the subset below), on one port, on a thread of its own (asyncio, the `websockets` package); no ROS.

It does what a view over a real network needs and foxglove-sdk's server (0.30) could not be made to
do (docs/ros.md, "Foxglove"):
- **The Origin is checked at the upgrade.** Browsers let any web page open a WebSocket to
  ws://127.0.0.1:8765 (the same-origin policy does not cover WebSockets), so a page from a site not
  in the allowed list gets HTTP 403. An allowed origin is a scheme and host (``http://localhost``),
  any port; a request with no Origin is not from a browser page (a script, a bridge) and is let
  through. There is no other port: the server is the only listener.
- **A dead viewer is found and closed.** Over a cut link or to a frozen page TCP reports nothing
  for minutes, and a browser cannot ping. The server pings every viewer each PING_INTERVAL_S and
  closes one that has not answered within PING_TIMEOUT_S; a ping waits behind what is already
  buffered, so a viewer whose socket has taken nothing for STALLED_S (its buffers full) is dropped
  at once.
- **A viewer that falls behind skips to now.** Each viewer holds at most one unsent message per
  channel (and one Time): a newer message replaces the one still waiting, so what waits is bounded
  by the number of channels and a viewer whose link stalls is sent the latest state when it
  recovers, never a backlog played as if live. Replies and announcements are never replaced.
- Input is bounded: frames over MAX_FRAME_BYTES close the connection (1009), at most
  MAX_QUEUED_FRAMES wait to be read, and a viewer's invalid messages are answered with a status
  and logged at most once a second (``log``).

Both subprotocol names are accepted: ``foxglove.sdk.v1``, which the current Foxglove app and
Lichtblick 1.22.1 and later offer, and ``foxglove.websocket.v1``, the same protocol under the name
Foxglove Studio (1.x) and earlier Lichtblick offer.
"""
import asyncio
import collections
import json
import logging
import socket
import struct
import threading
import time
from concurrent.futures import InvalidStateError
from http import HTTPStatus
from urllib.parse import urlsplit

from websockets.asyncio.server import serve
from websockets.exceptions import ConnectionClosed

from .log_limits import CauseLog

SUBPROTOCOLS = ("foxglove.sdk.v1", "foxglove.websocket.v1")  # preferred first
MESSAGE_DATA, TIME, SERVICE_CALL_RESPONSE = 0x01, 0x02, 0x03   # server binary opcodes
CLIENT_MESSAGE_DATA, SERVICE_CALL_REQUEST = 0x01, 0x02          # client binary opcodes
STATUS_WARNING, STATUS_ERROR = 1, 2
PING_INTERVAL_S = 1.0
PING_TIMEOUT_S = 3.0      # a viewer silent for this long after a ping is closed: found within 5 s
CLOSE_TIMEOUT_S = 1.0     # and its closing handshake waited for no longer
STALLED_S = 3.0           # a viewer whose socket takes nothing for this long is dropped
OPEN_TIMEOUT_S = 5.0      # an upgrade request not complete by then is dropped
MAX_FRAME_BYTES = 64 * 1024   # a toggle message is at most 860 bytes, a subscription list a few kB
MAX_QUEUED_FRAMES = 16
# What a stalled link holds outside the viewer's latest-wins queue, and so delivers late when it
# recovers: the kernel's send buffer of its socket (Linux doubles it: 32 kB) and the asyncio
# transport's buffer, above which websockets' send waits (its write_limit, 32 kB by default). The
# send buffer is a third of a second at the view's rate (about 100 kB/s at 30 Hz) and five times
# what a link's bandwidth-delay product needs at that rate (6 kB at 60 ms); the transport keeps
# about one frame, so that a newer message replaces the waiting one instead of queueing behind it.
SEND_BUFFER_BYTES = 16 * 1024
WRITE_LIMIT_BYTES = 4 * 1024
MAX_WAITING_REPLIES = 64  # a viewer's replies and statuses not yet sent; beyond, statuses are dropped
SERVICE_ANSWER_S = 2.0    # a call not answered by then fails
TIME_KEY = "time"


def origin_key(origin):
    """(scheme, host) of an Origin header or an allowed entry; None for one that is not a URL ("null")."""
    parts = urlsplit(origin.strip().lower())
    if not parts.scheme or (not parts.hostname and parts.scheme != "file"):
        return None
    return parts.scheme, parts.hostname or ""


class ViewService:
    """A service a viewer may call: ``call(request_bytes)`` returns a concurrent.futures.Future of the
    response's bytes, or raises with the reason it is refused (sent to the viewer as the failure)."""

    def __init__(self, name, type_name, request_schema, response_schema, call, encoding="cdr",
                 schema_encoding="ros2msg"):
        self.name, self.type_name, self.call, self.encoding = name, type_name, call, encoding
        self.advertised = {"name": name, "type": type_name,
                           "request": {"encoding": encoding, "schemaName": f"{type_name}_Request",
                                       "schemaEncoding": schema_encoding, "schema": request_schema},
                           "response": {"encoding": encoding, "schemaName": f"{type_name}_Response",
                                        "schemaEncoding": schema_encoding, "schema": response_schema},
                           # the protocol's earlier form, which Foxglove Studio 1.x reads
                           "requestSchema": request_schema, "responseSchema": response_schema}


class ClientChannel:
    """A channel a viewer advertised to publish on."""

    def __init__(self, advertised):
        self.id = int(advertised["id"])
        self.topic = str(advertised["topic"])
        self.encoding = str(advertised["encoding"])
        self.schema_name = str(advertised.get("schemaName", ""))


class Viewer:
    """One connection: its subscriptions, its client channels and what waits to be sent to it."""

    def __init__(self, viewer_id, connection):
        self.id = viewer_id
        self.connection = connection
        self.subscription_of = {}      # channel id -> the viewer's subscription id
        self.client_channels = {}      # client channel id -> ClientChannel
        self.replies = collections.deque()   # announcements, answers and statuses: all sent, in order
        self.latest = {}               # channel id (or TIME_KEY) -> the newest unsent frame: latest wins
        self.sending_since = None      # loop time at which the frame being sent was handed over
        self.wake = asyncio.Event()

    def put(self, key, frame):
        """Queue frame under key; True when it replaced one that had not gone out."""
        replaced = key in self.latest
        self.latest[key] = frame
        self.wake.set()
        return replaced

    def reply(self, frame, essential=True):
        if essential or len(self.replies) < MAX_WAITING_REPLIES:
            self.replies.append(frame)
            self.wake.set()


class ViewServerError(RuntimeError):
    """The server could not start (the port is taken, the address is not this host's)."""


class ViewServer:
    """The protocol's server: channels to offer, services to call, frames to send.

    Called from the node's thread: add_channel, subscribed, send, viewers, replaced, close. on_subscribe
    (viewer id, channel id) and on_client_message (viewer id, ClientChannel, payload) are called on
    the server's thread."""

    def __init__(self, address, port, *, name, allowed_origins=(), services=(), on_subscribe=None,
                 on_client_message=None, log=None):
        self.allowed = {key for key in map(origin_key, allowed_origins) if key is not None}
        self._name = name
        self._services = {service_id: service for service_id, service in enumerate(services, start=1)}
        self._on_subscribe = on_subscribe or (lambda viewer_id, channel_id: None)
        self._on_client_message = on_client_message or (lambda viewer_id, channel, payload: None)
        self._log = CauseLog(log or (lambda line: None))
        self._channels = {}            # channel id -> advertised dict
        self._subscribers = collections.Counter()   # channel id -> viewers subscribed (read by the node)
        self._viewers = {}             # viewer id -> Viewer
        self._next_viewer_id = 1
        self._replaced = 0             # frames replaced by newer ones before they went out, all viewers
        self._answering = set()        # tasks waiting for the node's answer to a call
        self._session_id = str(time.time_ns())
        try:
            self._socket = socket.create_server((address, port))
        except OSError as error:
            raise ViewServerError(f"cannot listen on {address}:{port}: {error}") from None
        self.port = self._socket.getsockname()[1]
        self._loop = asyncio.new_event_loop()
        self._server = None
        self._start_error = None
        self._watchdog = None
        self._websockets_log = logging.getLogger(f"{__name__}.{self.port}")
        self._websockets_log.propagate = False  # its warnings go through self._log (_WebsocketsLog)
        self._websockets_log.addHandler(_WebsocketsLog(self._log))
        started = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(started,), name="live-view", daemon=True)
        self._thread.start()
        started.wait()
        if self._server is None:
            self._thread.join(1)
            raise ViewServerError(f"the WebSocket server on {address}:{port} did not start: {self._start_error}")

    def allows(self, origin):
        return origin is None or origin_key(origin) in self.allowed

    # -- the node's thread ----------------------------------------------------------------------
    def add_channel(self, topic, schema_name, schema, encoding="cdr", schema_encoding="ros2msg"):
        """Offer a channel (to the viewers connected now and later); its id."""
        channel = {"id": len(self._channels) + 1, "topic": topic, "encoding": encoding, "schemaName": schema_name,
                   "schemaEncoding": schema_encoding, "schema": schema}
        self._channels[channel["id"]] = channel
        self._loop.call_soon_threadsafe(self._advertise_to_all, channel)
        return channel["id"]

    def subscribed(self, channel_id):
        return self._subscribers[channel_id] > 0

    def send(self, time_ns, messages):
        """One frame, handed over at once: the server's Time (None: none this frame) and messages
        (channel id, payload, log time ns, the one viewer it is for or None for every subscriber)."""
        self._loop.call_soon_threadsafe(self._deliver, time_ns, messages)

    def viewers(self):
        return len(self._viewers)

    def replaced(self):
        """Frames replaced by newer ones before they went out, over every viewer so far."""
        return self._replaced

    def close(self):
        if self._loop.is_running():
            future = asyncio.run_coroutine_threadsafe(self._stop(), self._loop)
            try:
                future.result(CLOSE_TIMEOUT_S + 2.0)
            except Exception:  # a viewer that does not close in time is dropped with the loop
                pass
            self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(5)
        self._websockets_log.handlers.clear()

    # -- the server's thread --------------------------------------------------------------------
    def _run(self, started):
        asyncio.set_event_loop(self._loop)
        try:
            self._server = self._loop.run_until_complete(self._start())
        except Exception as error:  # the caller finds no server and says why
            self._start_error = error
            return
        finally:
            started.set()
        self._loop.run_forever()

    async def _start(self):
        self._watchdog = asyncio.create_task(self._drop_stalled())
        return await serve(
            self._serve, sock=self._socket, process_request=self._check_origin, subprotocols=list(SUBPROTOCOLS),
            compression=None, ping_interval=PING_INTERVAL_S, ping_timeout=PING_TIMEOUT_S,
            close_timeout=CLOSE_TIMEOUT_S, open_timeout=OPEN_TIMEOUT_S, max_size=MAX_FRAME_BYTES,
            max_queue=MAX_QUEUED_FRAMES, write_limit=WRITE_LIMIT_BYTES, logger=self._websockets_log)

    async def _stop(self):
        self._watchdog.cancel()
        self._server.close()
        await self._server.wait_closed()

    def _check_origin(self, connection, request):
        origins = request.headers.get_all("Origin")
        origin = origins[0] if len(origins) == 1 else None
        if len(origins) > 1 or not self.allows(origin):
            return connection.respond(HTTPStatus.FORBIDDEN, f"origin {', '.join(origins)} is not allowed "
                                                            "(parameter foxglove_allowed_origins)\n")
        return None

    async def _serve(self, connection):
        viewer = Viewer(self._next_viewer_id, connection)
        connection.transport.get_extra_info("socket").setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER_BYTES)
        self._next_viewer_id += 1
        self._viewers[viewer.id] = viewer
        viewer.reply(json.dumps({"op": "serverInfo", "name": self._name,
                                 "capabilities": ["time", "clientPublish", "services"],
                                 "supportedEncodings": ["cdr"], "metadata": {}, "sessionId": self._session_id}))
        viewer.reply(json.dumps({"op": "advertise", "channels": list(self._channels.values())}))
        viewer.reply(json.dumps({"op": "advertiseServices", "services": [
            {"id": service_id, **service.advertised} for service_id, service in self._services.items()]}))
        sender = asyncio.create_task(self._send_loop(viewer))
        try:
            async for frame in connection:
                self._receive(viewer, frame)
        except ConnectionClosed:
            pass
        finally:
            sender.cancel()
            del self._viewers[viewer.id]
            for channel_id in viewer.subscription_of:
                self._subscribers[channel_id] -= 1

    async def _send_loop(self, viewer):
        """Send what waits, oldest first; a frame replaced meanwhile goes out as its newest."""
        try:
            while True:
                await viewer.wake.wait()
                viewer.wake.clear()
                while viewer.replies or viewer.latest:
                    if viewer.replies:
                        frame = viewer.replies.popleft()
                    else:
                        frame = viewer.latest.pop(next(iter(viewer.latest)))
                    viewer.sending_since = self._loop.time()
                    await viewer.connection.send(frame)
                    viewer.sending_since = None
        except ConnectionClosed:
            pass

    async def _drop_stalled(self):
        """Abort the connection of every viewer whose socket has taken nothing for STALLED_S."""
        while True:
            await asyncio.sleep(STALLED_S / 4)
            now = self._loop.time()
            for viewer in list(self._viewers.values()):
                if viewer.sending_since is not None and now - viewer.sending_since > STALLED_S:
                    peer = viewer.connection.remote_address
                    self._log("stalled", f"live view: dropped viewer {peer[0]}:{peer[1]}: its link has taken "
                                         f"nothing for {STALLED_S:g} s")
                    viewer.connection.transport.abort()

    def _advertise_to_all(self, channel):
        for viewer in self._viewers.values():
            viewer.reply(json.dumps({"op": "advertise", "channels": [channel]}))

    def _deliver(self, time_ns, messages):
        for viewer in self._viewers.values():
            if time_ns is not None:
                self._replaced += viewer.put(TIME_KEY, struct.pack("<BQ", TIME, time_ns))
            for channel_id, payload, log_time_ns, only_viewer in messages:
                subscription = viewer.subscription_of.get(channel_id)
                if subscription is not None and only_viewer in (None, viewer.id):
                    self._replaced += viewer.put(channel_id, struct.pack("<BIQ", MESSAGE_DATA, subscription,
                                                                         log_time_ns) + payload)

    def _refuse(self, viewer, message):
        """A viewer's message that cannot be taken: a status to it, a line in the log (rate-limited)."""
        viewer.reply(json.dumps({"op": "status", "level": STATUS_ERROR, "message": message}), essential=False)
        peer = viewer.connection.remote_address
        self._log(message.split(":", 1)[0], f"live view: {message} (from {peer[0]}:{peer[1]})" if peer else message)

    def _receive(self, viewer, frame):
        if isinstance(frame, str):
            try:
                message = json.loads(frame)
                op = message["op"]
            except (ValueError, TypeError, KeyError) as error:
                self._refuse(viewer, f"Invalid message: {error}")
                return
            handler = {"subscribe": self._subscribe, "unsubscribe": self._unsubscribe,
                       "advertise": self._client_advertise, "unadvertise": self._client_unadvertise}.get(op)
            if handler is None:
                self._refuse(viewer, f"Unsupported operation: {op!r} (capabilities: time, clientPublish, services)")
                return
            try:
                handler(viewer, message)
            except (TypeError, KeyError, ValueError, AttributeError) as error:
                self._refuse(viewer, f"Invalid message: {op}: {error!r}")
        elif len(frame) >= 5 and frame[0] == CLIENT_MESSAGE_DATA:
            channel_id, = struct.unpack_from("<I", frame, 1)
            channel = viewer.client_channels.get(channel_id)
            if channel is None:
                self._refuse(viewer, f"Unknown channel ID: {channel_id}")
            else:
                self._on_client_message(viewer.id, channel, bytes(frame[5:]))
        elif len(frame) >= 13 and frame[0] == SERVICE_CALL_REQUEST:
            self._call(viewer, frame)
        else:
            self._refuse(viewer, f"Invalid message: binary frame of {len(frame)} bytes, opcode {frame[:1].hex()}")

    def _subscribe(self, viewer, message):
        for subscription in message["subscriptions"]:
            channel_id, subscription_id = int(subscription["channelId"]), int(subscription["id"])
            if channel_id not in self._channels:
                self._refuse(viewer, f"Unknown channel ID: {channel_id}")
                continue
            if channel_id not in viewer.subscription_of:
                self._subscribers[channel_id] += 1
            viewer.subscription_of[channel_id] = subscription_id
            self._on_subscribe(viewer.id, channel_id)

    def _unsubscribe(self, viewer, message):
        ended = {int(subscription_id) for subscription_id in message["subscriptionIds"]}
        for channel_id, subscription_id in list(viewer.subscription_of.items()):
            if subscription_id in ended:
                del viewer.subscription_of[channel_id]
                viewer.latest.pop(channel_id, None)
                self._subscribers[channel_id] -= 1

    def _client_advertise(self, viewer, message):
        for advertised in message["channels"]:
            if len(viewer.client_channels) >= len(self._channels) + 8:
                self._refuse(viewer, "Too many client channels")
                return
            channel = ClientChannel(advertised)
            viewer.client_channels[channel.id] = channel

    def _client_unadvertise(self, viewer, message):
        for channel_id in message["channelIds"]:
            viewer.client_channels.pop(int(channel_id), None)

    def _call(self, viewer, frame):
        service_id, call_id, encoding_length = struct.unpack_from("<III", frame, 1)
        service = self._services.get(service_id)
        if service is None:
            self._call_failed(viewer, service_id, call_id, "Unknown service")
            return
        try:
            answer = service.call(bytes(frame[13 + encoding_length:]))
        except Exception as error:  # the service's refusal, its reason sent to the viewer
            self._call_failed(viewer, service_id, call_id, f"{type(error).__name__}: {error}")
            return
        task = self._loop.create_task(self._answer(viewer, service_id, call_id, service, answer))
        self._answering.add(task)  # held until done: the loop keeps only a weak reference
        task.add_done_callback(self._answering.discard)

    async def _answer(self, viewer, service_id, call_id, service, answer):
        try:
            response = await asyncio.wait_for(asyncio.wrap_future(answer), SERVICE_ANSWER_S)
        except asyncio.TimeoutError:
            self._call_failed(viewer, service_id, call_id,
                              f"TimeoutError: the node did not take {service.name} within {SERVICE_ANSWER_S:g} s")
            return
        encoding = service.encoding.encode()
        viewer.reply(struct.pack("<BIII", SERVICE_CALL_RESPONSE, service_id, call_id, len(encoding)) + encoding
                     + response)

    def _call_failed(self, viewer, service_id, call_id, message):
        viewer.reply(json.dumps({"op": "serviceCallFailure", "serviceId": service_id, "callId": call_id,
                                 "message": message}))


def set_result_once(future, result):
    """Complete a concurrent.futures.Future that its waiter may have given up on (a timed-out call)."""
    try:
        future.set_result(result)
    except InvalidStateError:
        pass


class _WebsocketsLog(logging.Handler):
    """The websockets package's own warnings and errors (a handshake it could not complete), at most
    one a second of each kind, through the server's rate-limited log."""

    def __init__(self, log):
        super().__init__(logging.WARNING)
        self._write = log

    def emit(self, record):
        message = record.getMessage()
        self._write(message.split(":", 1)[0][:60], f"live view: {message}")
