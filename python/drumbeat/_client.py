"""drumbeat.Client (``drumbeat-analyze serve``, docs/SERVICE_PROTOCOL.md) and drumbeat.live
(running totals of a streaming run, the analyzer's live source)."""

import json
import math

import numpy as np

from . import _core


def _seconds(value, name, allowed):
    """A finite, positive number of seconds, else ValueError naming `name`."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name}: {value!r}; allowed: {allowed}")
    return v


class ServiceError(Exception):
    """An error reply of the query service: ``code`` (bad_request, bad_path, not_found, bad_run,
    too_large, forbidden, unknown_op, internal) and the service's one-line ``message``."""

    def __init__(self, code, message):
        super().__init__(f"{code}: {message}")
        self.code = code
        self.message = message


def _maps(result):
    """The rrte results of a reply with radial and axial maps as numpy arrays (NaN = null)."""
    for m in result.get("results", []):
        for key in ("radial", "axial"):
            m[key] = np.array([[np.nan if v is None else v for v in row] for row in m[key]],
                              dtype=float)
    return result


class Client:
    """A client of ``drumbeat-analyze serve`` (ZeroMQ REQ, JSON requests).

        c = drumbeat.Client("tcp://127.0.0.1:5557")
        c.ping(); c.list(); c.info("run.h5")
        r = c.rrte("run.h5", grid=[10, 20], window=[(0, 1), (1, 2)])
        r["results"][0]["radial"]          # numpy array, NaN where undefined

    Every method sends one request and returns its "result"; an error reply raises
    ServiceError (with ``code``), no reply within `timeout` seconds raises TimeoutError (the
    socket is then reset, so the client stays usable)."""

    def __init__(self, endpoint, timeout=30.0):
        import zmq  # python3-zmq; only the client needs it

        self._zmq = zmq
        self._ctx = zmq.Context.instance()
        # Checked here, not at the first request (ZeroMQ said only "Invalid argument").
        if not isinstance(endpoint, str) or not endpoint.startswith(("tcp://", "ipc://")):
            raise ValueError(f"endpoint: {endpoint!r}; allowed: tcp://HOST:PORT or ipc://PATH "
                             f"(the --bind of drumbeat-analyze serve)")
        self.endpoint = endpoint
        self.timeout = _seconds(timeout, "timeout", "a finite number of seconds > 0")
        self._socket = None
        self._id = 0

    def _connect(self):
        s = self._ctx.socket(self._zmq.REQ)
        s.setsockopt(self._zmq.LINGER, 0)
        s.RCVTIMEO = int(self.timeout * 1000)
        s.connect(self.endpoint)
        self._socket = s

    def request(self, op, **fields):
        """Sends {"op": op, **fields}; returns the reply's result (fields left None are
        omitted, so the service's defaults apply)."""
        if self._socket is None:
            self._connect()
        self._id += 1
        req = {"op": op, "id": self._id}
        req.update({k: v for k, v in fields.items() if v is not None})
        self._socket.send_string(json.dumps(req))
        try:
            reply = json.loads(self._socket.recv_string())
        except self._zmq.Again:
            self._socket.close()
            self._socket = None
            raise TimeoutError(f"no reply from {self.endpoint} within {self.timeout} s") from None
        if not reply.get("ok"):
            err = reply.get("error", {})
            raise ServiceError(err.get("code", "internal"), err.get("message", str(reply)))
        return reply["result"]

    def ping(self):
        return self.request("ping")

    def list(self):
        """Names of the runs in the service's data directory."""
        return [r["name"] for r in self.request("list")["runs"]]

    def info(self, run):
        return self.request("info", run=run)

    def rrte(self, run, grid=None, window=None, pairs=None, normalize=None, time_norm=None,
             min_particles=None):
        """The service's rrte (fields as docs/SERVICE_PROTOCOL.md; window (t0, t1) or a list of
        them); maps as numpy arrays."""
        if window is not None:
            window = list(window)
            if window and not isinstance(window[0], (list, tuple)):
                window = [window]
            window = [list(w) for w in window]
        return _maps(self.request("rrte", run=run, grid=grid, window=window, pairs=pairs,
                                  normalize=normalize, time_norm=time_norm,
                                  min_particles=min_particles))

    def si(self, run, window=None, grid=None, method=None, repeats=None, seed=None):
        if window is not None:
            window = list(window)
            if window and not isinstance(window[0], (list, tuple)):
                window = [window]
            window = [list(w) for w in window]
        return self.request("si", run=run, window=window, grid=grid, method=method,
                            repeats=repeats, seed=seed)

    def stats(self):
        return self.request("stats")

    def close(self):
        if self._socket is not None:
            self._socket.close()
            self._socket = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def live(endpoint, every=0.5, listen=True, grid=20, pairs=None, timeout=None):
    """Running totals of a streaming run (``drumbeat-analyze live``), as an iterator.

        for p in drumbeat.live("ipc:///tmp/run.ipc", every=0.5):
            print(p["time"], p["total_rrte"], p["si"])

    listen=True binds `endpoint` (PULL, lossless: start this before ``drumbeat-sim --stream``);
    listen=False connects to a ``pub:`` stream. Every `every` s of simulated time it yields a
    dict: time, total_rrte (W per particle so far, NaN if undefined), si, events, energy (J),
    lost. The last item has "final": True and "result": the final rrte JSON (as
    ``drumbeat-analyze live`` writes it), and "complete". `timeout` (s): stop after that long
    without a message (default: wait for bye). The endpoint is bound when live() returns, so
    the sender may start right after."""
    pair_text = "" if pairs is None else (pairs if isinstance(pairs, str) else ",".join(pairs))
    if pairs is not None and not pair_text:
        raise ValueError(f"pairs: empty ({pairs!r}); allowed: pair names (a list or a comma "
                         f"string) or 'all'; pairs=None for the run's media-abrasive pair")
    stream = _core.LiveStream(endpoint, bool(listen), float(every), str(grid), pair_text,
                              0.0 if timeout is None else _seconds(
                                  timeout, "timeout", "a finite number of seconds > 0, or None "
                                  "to wait for the bye"))
    return _Live(stream)


class _Live:
    """The iterator of drumbeat.live; the endpoint is bound (or connected) when it is made."""

    def __init__(self, stream):
        self._stream = stream
        self.endpoint = stream.endpoint

    def __iter__(self):
        return self

    def __next__(self):
        item = self._stream.next()
        if item is None:
            raise StopIteration
        return item
