"""``parafoil-trainer [--address A] [--port P] [--view URL]``: serves the trainee's page (a
first-person view under the canopy that flies the live node with keyboard or gamepad; docs/trainer.md)
on 127.0.0.1 and says its URL. The page needs no ROS: it talks to the node's live view over
WebSocket (``ws://HOST:8765``, given to the page in its URL), so a trainee's machine needs only a
browser. Steering needs the node's ``foxglove_client_publish:=true``.

The page is parafoil_sim_ros/stations/trainer/ and three.js, which ``./dev trainer`` installs from the npm
registry into web/trainer/ (pinned in its package-lock.json). Only those files are served, so
nothing else on this machine is reachable through the server. It is not a ROS node; ``--ros-args``
blocks are accepted and ignored, as every executable here takes them.
"""
import argparse
import http.server
import sys
import threading
from pathlib import Path

from ..common.cli import StopRequest, split_ros_args

PAGE_DIR = Path(__file__).resolve().parent / "trainer"
THREE_BUILD = Path(__file__).resolve().parents[2] / "web" / "trainer" / "node_modules" / "three" / "build"
DEFAULT_PORT = 8080
DEFAULT_VIEW_PORT = 8765  # the node's foxglove_port default
CONTENT_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8"}
# A page load takes five files over a browser's six connections: the server keeps at most
# MAX_CONNECTIONS threads, closes a connection idle for REQUEST_TIMEOUT_S, and refuses the rest at
# once, so a peer holding connections half-sent ties up a few threads for seconds, never the machine.
MAX_CONNECTIONS = 16
REQUEST_TIMEOUT_S = 5.0
LISTEN_BACKLOG = 64
# Never drawn inside another site's page (clickjacking: a frame over the trainee's toggles)
NOT_FRAMED = {"X-Frame-Options": "DENY", "Content-Security-Policy": "frame-ancestors 'none'",
              "X-Content-Type-Options": "nosniff"}


def page_files():
    """{URL path: file} of everything the page loads."""
    files = {"/" + path.name: path for path in sorted(PAGE_DIR.iterdir()) if path.suffix in CONTENT_TYPES}
    files["/"] = PAGE_DIR / "index.html"
    for name in ("three.module.js", "three.core.js"):
        files["/" + name] = THREE_BUILD / name
    return files


class PageServer(http.server.ThreadingHTTPServer):
    daemon_threads = True
    request_queue_size = LISTEN_BACKLOG

    def __init__(self, address, port):
        files = page_files()
        self._slots = threading.BoundedSemaphore(MAX_CONNECTIONS)

        class Handler(http.server.BaseHTTPRequestHandler):
            timeout = REQUEST_TIMEOUT_S  # on the connection's socket: an idle or half-sent request ends

            def do_GET(self):  # noqa: N802 - http.server's name
                path = files.get(self.path.split("?")[0])
                if path is None:
                    self.send_error(404)
                    return
                data = path.read_bytes()
                self.send_response(200)
                self.send_header("Content-Type", CONTENT_TYPES[path.suffix])
                self.send_header("Content-Length", str(len(data)))
                self.send_header("Cache-Control", "no-cache")
                for name, value in NOT_FRAMED.items():
                    self.send_header(name, value)
                self.end_headers()
                self.wfile.write(data)

            def log_message(self, *args):
                pass

        super().__init__((address, port), Handler)

    def process_request(self, request, client_address):
        if not self._slots.acquire(blocking=False):
            self.shutdown_request(request)  # every thread busy: closed at once, a browser retries
            return
        super().process_request(request, client_address)

    def process_request_thread(self, request, client_address):
        try:
            super().process_request_thread(request, client_address)
        finally:
            self._slots.release()

    def handle_error(self, request, client_address):
        pass  # a browser dropping a connection it no longer needs (a reload), or one timed out


def missing_files():
    return [str(path) for path in page_files().values() if not path.is_file()]


def main(argv=None):
    own, _ros_args = split_ros_args(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="parafoil-trainer", description=__doc__.split("\n\n")[0])
    parser.add_argument("--address", default="127.0.0.1", help="where the page is served (default 127.0.0.1)")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"(default {DEFAULT_PORT}; 0: any free port)")
    parser.add_argument("--view", help="the node's live view the page connects to "
                                       f"(default ws://<this page's host>:{DEFAULT_VIEW_PORT})")
    args = parser.parse_args(own)
    if missing := missing_files():
        print(f"parafoil-trainer: cannot start: {missing[0]} is missing (./dev trainer installs three.js)",
              file=sys.stderr)
        return 2
    try:
        server = PageServer(args.address, args.port)
    except (OSError, OverflowError) as error:
        reason = getattr(error, "strerror", None) or error
        print(f"parafoil-trainer: cannot serve on {args.address}:{args.port}: {reason}", file=sys.stderr)
        return 2
    host, port = server.server_address[:2]
    view = args.view or f"ws://{host}:{DEFAULT_VIEW_PORT}"
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.1}, daemon=True)
    with StopRequest() as stop:  # before the URL is said: a Ctrl-C from then on ends it cleanly
        thread.start()
        print(f"parafoil-trainer: open http://{host}:{port}/?view={view} "
              "(the node steers from it with -p foxglove_client_publish:=true)", flush=True)
        while not stop.requested:
            thread.join(0.1)
    server.shutdown()
    server.server_close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
