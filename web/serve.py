#!/usr/bin/env python3
"""Serves a folder on 127.0.0.1 as a static host does, with the right MIME type for .wasm (so the
browser compiles the module while it downloads) and compression the browser accepts:

- brotli where the request accepts `br` and a precompressed FILE.br lies beside the file
  (web/build.sh writes one for the module), as Cloudflare Pages, Netlify and most CDNs do;
- else gzip where it accepts `gzip`: FILE.gz if present, else compressed here (.wasm, .js, .html,
  ...), as GitHub Pages does.

Usage: serve.py FOLDER PORT [--gzip-only]   (--gzip-only: never brotli, as GitHub Pages)"""
import functools
import gzip
import http.server
import io
import os
import sys

COMPRESSIBLE = {".wasm", ".js", ".html", ".css", ".json", ".svg"}


def accepted(header):
    """The codings an Accept-Encoding header accepts (q=0 refuses one)."""
    codings = set()
    for part in header.split(","):
        name, _, params = part.strip().partition(";")
        q = params.strip()
        if q.startswith("q=") and q[2:].strip() in ("0", "0.0", "0.00", "0.000"):
            continue
        if name:
            codings.add(name.strip().lower())
    return codings


class Handler(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, ".wasm": "application/wasm"}
    gzip_only = False
    cache = {}

    def body(self, path):
        """(coding, bytes) for `path` as this request accepts it, or None to send it as it is."""
        codings = accepted(self.headers.get("Accept-Encoding", ""))
        if "br" in codings and not self.gzip_only and os.path.isfile(path + ".br"):
            with open(path + ".br", "rb") as f:
                return "br", f.read()
        if "gzip" not in codings or os.path.splitext(path)[1] not in COMPRESSIBLE:
            return None
        if os.path.isfile(path + ".gz"):
            with open(path + ".gz", "rb") as f:
                return "gzip", f.read()
        stamp = os.stat(path).st_mtime_ns
        cached = self.cache.get(path)
        if cached is None or cached[0] != stamp:
            with open(path, "rb") as f:
                cached = (stamp, gzip.compress(f.read(), 6))
            self.cache[path] = cached
        return "gzip", cached[1]

    def send_head(self):
        path = self.translate_path(self.path)
        if os.path.isdir(path):
            path = os.path.join(path, "index.html")
        encoded = self.body(path) if os.path.isfile(path) else None
        if encoded is None:
            return super().send_head()
        coding, body = encoded
        self.send_response(200)
        self.send_header("Content-Type", self.guess_type(path))
        self.send_header("Content-Encoding", coding)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Vary", "Accept-Encoding")
        self.send_header("Cache-Control", "no-cache")
        self.end_headers()
        return io.BytesIO(body)

    def log_message(self, format, *args):
        sys.stderr.write("%s\n" % (format % args))


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--gzip-only"]
    if len(args) != 2 or not args[1].isdigit():
        sys.exit(__doc__)
    folder, port = args[0], int(args[1])
    handler = functools.partial(type("Host", (Handler,), {"gzip_only": "--gzip-only" in sys.argv}), directory=folder)
    http.server.ThreadingHTTPServer(("127.0.0.1", port), handler).serve_forever()
