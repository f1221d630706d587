"""The explorer's web server: the standard library's threading HTTP server, bound to
127.0.0.1 by default, serving one page (``page.html``: plain JavaScript drawing SVG, no
file fetched from elsewhere) and one JSON endpoint.

- ``GET /`` — the page;
- ``GET /api/options`` — the defaults, the records of the suites and the limits;
- ``POST /api/run`` — body ``{"system": …, "record": …, "scale": …}``; answer
  :func:`~rockflex.explore.compute.evaluate`'s dictionary, or status 400 with
  ``{"error": "<field>: <what is wrong>"}``.
"""
from __future__ import annotations

import json
import math
import sys
import threading
import webbrowser
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources

from ..errors import InputError
from .compute import DEFAULTS, MAX_SCALE, MAX_STORIES, evaluate, record_choices

__all__ = ["HOST", "LOOPBACK", "PORT", "MAX_BODY", "make_server", "serve"]

HOST = "127.0.0.1"
LOOPBACK = ("127.0.0.1", "::1")
PORT = 8050
MAX_BODY = 64 * 1024
"""Largest request body accepted [bytes] (a system document is a few hundred)."""


def _page() -> bytes:
    return resources.files(__package__).joinpath("page.html").read_bytes()


def _finite(value):
    """NaN and ±inf never reach the page (JSON has no such numbers)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value


class Handler(BaseHTTPRequestHandler):
    """One request: the page, the options, or a run."""

    server_version = "rockflex-explore"

    def log_message(self, format, *args):          # quiet: the terminal shows the address only
        pass

    def _send(self, status: int, body: bytes, ctype: str):
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, status: int, doc):
        self._send(status, json.dumps(_finite(doc), allow_nan=False).encode(), "application/json")

    def _local_host(self) -> bool:
        """Bound to this machine, requests must name it (a page elsewhere cannot reach the
        explorer through a DNS name that points here); bound to another address
        (``--host``), the user chose who may ask."""
        if self.server.server_address[0] not in LOOPBACK:
            return True
        host = (self.headers.get("Host") or "").rsplit(":", 1)[0].strip("[]")
        return host in LOOPBACK + ("localhost",)

    def do_GET(self):
        if not self._local_host():
            return self._json(403, {"error": "host: the explorer answers requests to this machine only"})
        if self.path in ("/", "/index.html"):
            return self._send(200, _page(), "text/html; charset=utf-8")
        if self.path == "/api/options":
            return self._json(200, {"defaults": DEFAULTS, "records": record_choices(),
                                    "max_stories": MAX_STORIES, "max_scale": MAX_SCALE})
        if self.path == "/favicon.ico":
            return self._send(204, b"", "image/x-icon")
        self._json(404, {"error": f"path: no such page {self.path!r}"})

    def do_POST(self):
        if not self._local_host():
            return self._json(403, {"error": "host: the explorer answers requests to this machine only"})
        if self.path != "/api/run":
            return self._json(404, {"error": f"path: no such endpoint {self.path!r}"})
        try:
            size = int(self.headers.get("Content-Length") or 0)
            if not 0 < size <= MAX_BODY:
                raise InputError("request", f"body must be 1 to {MAX_BODY} bytes of JSON, got {size}")
            try:
                doc = json.loads(self.rfile.read(size))
            except (UnicodeDecodeError, json.JSONDecodeError) as exc:
                raise InputError("request", f"not JSON ({exc})") from None
            self._json(200, evaluate(doc))
        except InputError as exc:
            self._json(400, {"error": str(exc), "field": exc.field})
        except Exception as exc:  # an internal fault: one line to the page, the server goes on
            self._json(500, {"error": f"internal error: {exc.__class__.__name__}: {exc}"})


def make_server(host: str = HOST, port: int = PORT) -> ThreadingHTTPServer:
    """The explorer's server bound to ``host:port`` (``port=0``: any free port), not yet
    serving; ``server.server_address`` says where it listens."""
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise InputError("port", f"must be an integer from 0 to 65535, got {port!r}")
    try:
        server = ThreadingHTTPServer((host, port), Handler)
    except OSError as exc:
        raise InputError("port", f"cannot listen on {host}:{port} ({exc.strerror or exc}); "
                                 "choose another with --port") from None
    server.daemon_threads = True
    return server


def serve(host: str = HOST, port: int = PORT, *, open_browser: bool = True, out=sys.stdout) -> None:
    """Serve the explorer until interrupted (Ctrl-C), opening it in the browser unless
    ``open_browser`` is False."""
    server = make_server(host, port)
    h, p = server.server_address[:2]
    url = f"http://{'localhost' if h in ('127.0.0.1', '::1') else h}:{p}/"
    evaluate({})                          # the suites are read and the kernel compiled before the page asks
    print(f"rockflex explorer at {url} (Ctrl-C stops it)", file=out, flush=True)
    if open_browser:
        threading.Timer(0.3, webbrowser.open, args=(url,)).start()
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
