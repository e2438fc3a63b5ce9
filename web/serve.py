#!/usr/bin/env python3
"""Serves a folder on 127.0.0.1 as a static host does: gzip for clients that accept it (GitHub
Pages and most CDNs compress .wasm, .js and .html), and the right MIME type for .wasm, so the
browser compiles the module while it downloads. Usage: serve.py FOLDER PORT"""
import functools
import gzip
import http.server
import io
import os
import sys

COMPRESSIBLE = {".wasm", ".js", ".html", ".css", ".json", ".svg"}


class Handler(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map, ".wasm": "application/wasm"}
    cache = {}

    def send_head(self):
        path = self.translate_path(self.path)
        if os.path.isdir(path):
            path = os.path.join(path, "index.html")
        accepts = "gzip" in self.headers.get("Accept-Encoding", "")
        if not accepts or os.path.splitext(path)[1] not in COMPRESSIBLE or not os.path.isfile(path):
            return super().send_head()
        stamp = os.stat(path).st_mtime_ns
        cached = self.cache.get(path)
        if cached is None or cached[0] != stamp:
            with open(path, "rb") as f:
                cached = (stamp, gzip.compress(f.read(), 6))
            self.cache[path] = cached
        body = cached[1]
        self.send_response(200)
        self.send_header("Content-Type", self.guess_type(path))
        self.send_header("Content-Encoding", "gzip")
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-cache")
        self.end_headers()
        return io.BytesIO(body)

    def log_message(self, format, *args):
        sys.stderr.write("%s\n" % (format % args))


if __name__ == "__main__":
    folder, port = sys.argv[1], int(sys.argv[2])
    handler = functools.partial(Handler, directory=folder)
    http.server.ThreadingHTTPServer(("127.0.0.1", port), handler).serve_forever()
