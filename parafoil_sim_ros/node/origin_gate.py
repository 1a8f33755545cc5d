"""The live view's front door: lets a WebSocket upgrade through only from an allowed Origin (no ROS).

A browser lets any web page open a WebSocket to ws://127.0.0.1:8765 (the same-origin policy does
not cover WebSockets), so without a check any page a trainee opens could watch the jump and, with
client publishing on, steer it. Browsers always send the page's Origin with the upgrade;
foxglove-sdk's server (0.30) has no hook to check it. The gate listens on the view's address and
port, reads the upgrade request, answers 403 to an Origin that is not allowed, and otherwise
passes the connection, bytes unchanged, to the server on a loopback port of its own.

An allowed origin is a scheme and host (``http://localhost``), any port; a request with no Origin
is not from a browser page (a script, a bridge) and is let through.
"""
import asyncio
import socket
import threading
from urllib.parse import urlsplit

MAX_REQUEST_BYTES = 16 * 1024
REQUEST_TIMEOUT_S = 5.0
PIPE_CHUNK_BYTES = 64 * 1024


def origin_key(origin):
    """(scheme, host) of an Origin header or an allowed entry; None for one that is not a URL ("null")."""
    parts = urlsplit(origin.strip().lower())
    if not parts.scheme or (not parts.hostname and parts.scheme != "file"):
        return None
    return parts.scheme, parts.hostname or ""


def origin_header(request_head):
    """The Origin header of an HTTP request head (bytes), or None."""
    for line in request_head.split(b"\r\n")[1:]:
        name, _, value = line.partition(b":")
        if name.strip().lower() == b"origin":
            return value.strip().decode("latin-1")
    return None


class OriginGate:
    """Listens on (address, port) and forwards allowed connections to 127.0.0.1:upstream_port."""

    def __init__(self, address, port, upstream_port, allowed_origins):
        self.allowed = {key for key in map(origin_key, allowed_origins) if key is not None}
        self._upstream_port = upstream_port
        self._socket = socket.create_server((address, port))  # OSError if taken
        self.port = self._socket.getsockname()[1]
        self._loop = asyncio.new_event_loop()
        self._server = None
        started = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(started,), name="live-view-gate", daemon=True)
        self._thread.start()
        started.wait()

    def allows(self, origin):
        return origin is None or origin_key(origin) in self.allowed

    def close(self):
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(5)

    def _run(self, started):
        asyncio.set_event_loop(self._loop)
        self._server = self._loop.run_until_complete(asyncio.start_server(self._handle, sock=self._socket))
        started.set()
        self._loop.run_forever()
        self._server.close()

    async def _handle(self, reader, writer):
        try:
            head = await asyncio.wait_for(reader.readuntil(b"\r\n\r\n"), REQUEST_TIMEOUT_S)
            if len(head) > MAX_REQUEST_BYTES:
                raise ValueError("request too long")
        except (asyncio.TimeoutError, asyncio.IncompleteReadError, asyncio.LimitOverrunError, ValueError,
                ConnectionError):
            writer.close()
            return
        origin = origin_header(head)
        if not self.allows(origin):
            body = f"origin {origin} is not allowed (parameter foxglove_allowed_origins)\n".encode()
            writer.write(b"HTTP/1.1 403 Forbidden\r\nContent-Type: text/plain\r\nConnection: close\r\n"
                         + f"Content-Length: {len(body)}\r\n\r\n".encode() + body)
            await _drain_and_close(writer)
            return
        try:
            upstream_reader, upstream_writer = await asyncio.open_connection("127.0.0.1", self._upstream_port)
        except OSError:
            writer.close()
            return
        upstream_writer.write(head)
        await asyncio.gather(_pipe(reader, upstream_writer), _pipe(upstream_reader, writer))


async def _pipe(reader, writer):
    try:
        while data := await reader.read(PIPE_CHUNK_BYTES):
            writer.write(data)
            await writer.drain()
    except (ConnectionError, OSError):
        pass
    finally:
        await _drain_and_close(writer)


async def _drain_and_close(writer):
    try:
        await writer.drain()
        writer.close()
    except (ConnectionError, OSError):
        pass
