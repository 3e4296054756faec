"""The viewer's HTTP server: the page (static/), three.js (vendored by npm into the
venv), the bundle's files, a live-reload event stream and, for screenshots, a
report endpoint the page posts its picture and console errors to."""
from __future__ import annotations

import json
import mimetypes
import os
import queue
import sys
import threading
import time
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import unquote, urlsplit

from ..errors import fail

STATIC = Path(__file__).resolve().parent / "static"
THREE_VERSION = "0.187.0"  # the Makefile's THREE pin
MAX_REPORT_BYTES = 64 << 20


def find_three() -> Path:
    """The folder of the npm package three (build/three.module.js, examples/jsm/):
    $S2S_THREE_DIR, else node/node_modules/three under the venv (where `make` puts it)
    or under build/ of the working directory."""
    candidates = []
    if os.environ.get("S2S_THREE_DIR"):
        candidates.append(Path(os.environ["S2S_THREE_DIR"]))
    candidates += [Path(sys.prefix) / "node" / "node_modules" / "three",
                   Path(__file__).resolve().parents[3] / ".venv" / "node" / "node_modules" / "three",
                   Path("build") / "node" / "node_modules" / "three"]
    for c in candidates:
        if (c / "build" / "three.module.js").is_file() and (c / "examples" / "jsm").is_dir():
            return c.resolve()
    raise fail("S2S-E151", f"three.js is not installed for the viewer (make demo or make test installs it); or run: "
               f"npm install --prefix {Path(sys.prefix) / 'node'} three@{THREE_VERSION}",
               expected=[str(c) for c in candidates])


def _inside(root: Path, rel: str) -> Path | None:
    """root/rel if it is a file inside root (no '..', no symlink out), else None."""
    if not rel or rel.startswith("/") or "\\" in rel or any(part in ("", ".", "..") for part in rel.split("/")):
        return None
    path = (root / rel).resolve()
    try:
        path.relative_to(root.resolve())
    except ValueError:
        return None
    return path if path.is_file() else None


def bundle_stamp(bundle: Path) -> tuple:
    """Changes whenever the bundle is rewritten (the writer swaps the whole folder)."""
    try:
        st = (bundle / "manifest.json").stat()
        return (st.st_ino, st.st_mtime_ns, st.st_size)
    except OSError:
        return ()


class _Server(ThreadingHTTPServer):
    daemon_threads = True

    def handle_error(self, request, client_address):
        """A browser closing its connection (a reload, a closed tab) is no error."""
        if not isinstance(sys.exc_info()[1], (ConnectionError, TimeoutError)):
            super().handle_error(request, client_address)


class ViewerServer:
    """Serves one bundle at http://127.0.0.1:PORT/ in a background thread.

    reports: what the page posted to /report (screenshots: {kind: shot|error|done}).
    """

    def __init__(self, bundle: Path, port: int = 0, host: str = "127.0.0.1"):
        self.bundle = Path(bundle).absolute()
        if not (self.bundle / "manifest.json").is_file():
            raise fail("S2S-E001", "not a bundle folder: manifest.json is missing" if self.bundle.is_dir()
                       else "the bundle folder does not exist", file=str(self.bundle))
        self.three = find_three()
        self.reports: "queue.Queue[dict]" = queue.Queue()
        self._stop = threading.Event()
        server = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def log_message(self, *args):  # quiet: the CLI prints what matters
                pass

            def _send(self, status: int, body: bytes, ctype: str) -> None:
                self.send_response(status)
                self.send_header("Content-Type", ctype)
                self.send_header("Content-Length", str(len(body)))
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                self.wfile.write(body)

            def do_GET(self):
                path = unquote(urlsplit(self.path).path)
                if path == "/":
                    path = "/static/index.html"
                if path == "/events":
                    return self._events()
                for prefix, root in (("/static/", STATIC), ("/three/", server.three), ("/bundle/", server.bundle)):
                    if path.startswith(prefix):
                        file = _inside(root, path[len(prefix):])
                        if file is None:
                            break
                        ctype = mimetypes.guess_type(file.name)[0] or "application/octet-stream"
                        if file.suffix == ".js":
                            ctype = "text/javascript"
                        return self._send(HTTPStatus.OK, file.read_bytes(), ctype)
                self._send(HTTPStatus.NOT_FOUND, b"not found", "text/plain")

            def do_POST(self):
                if urlsplit(self.path).path != "/report":
                    return self._send(HTTPStatus.NOT_FOUND, b"not found", "text/plain")
                n = int(self.headers.get("Content-Length", "0"))
                if n > MAX_REPORT_BYTES:
                    return self._send(HTTPStatus.REQUEST_ENTITY_TOO_LARGE, b"too large", "text/plain")
                try:
                    server.reports.put(json.loads(self.rfile.read(n)))
                except ValueError:
                    return self._send(HTTPStatus.BAD_REQUEST, b"not json", "text/plain")
                self._send(HTTPStatus.OK, b"{}", "application/json")

            def _events(self):
                """Server-sent events: 'reload' when the bundle is rewritten."""
                self.send_response(HTTPStatus.OK)
                self.send_header("Content-Type", "text/event-stream")
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                stamp = bundle_stamp(server.bundle)
                try:
                    self.wfile.write(b": connected\n\n")
                    self.wfile.flush()
                    beats = 0
                    while not server._stop.wait(0.5):
                        now = bundle_stamp(server.bundle)
                        if now and now != stamp:
                            stamp = now
                            self.wfile.write(b"data: reload\n\n")
                            self.wfile.flush()
                        beats += 1
                        if beats % 30 == 0:
                            self.wfile.write(b": alive\n\n")
                            self.wfile.flush()
                except (BrokenPipeError, ConnectionResetError):
                    pass
                self.close_connection = True

        self.httpd = _Server((host, port), Handler)
        self.httpd.daemon_threads = True
        self.port = self.httpd.server_address[1]
        self.url = f"http://{host}:{self.port}/"
        self._thread = threading.Thread(target=self.httpd.serve_forever, name="s2s-viewer", daemon=True)

    def start(self) -> "ViewerServer":
        """Serve in a background thread; returns self."""
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop serving and free the port."""
        self._stop.set()
        self.httpd.shutdown()
        self.httpd.server_close()

    def __enter__(self) -> "ViewerServer":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()

    def wait_report(self, kind: str, timeout_s: float) -> list[dict]:
        """Every report up to and including the first of `kind` (or to the timeout)."""
        got, end = [], time.monotonic() + timeout_s
        while time.monotonic() < end:
            try:
                r = self.reports.get(timeout=max(0.05, end - time.monotonic()))
            except queue.Empty:
                break
            got.append(r)
            if r.get("kind") == kind:
                break
        return got
