"""ZMQ transport: a replayed clip as a live G1 source, the retargeting bridge, a reference subscriber.

Topology (all PUB/SUB, messages = [topic, payload], see :mod:`xmorph.interfaces.schema`)::

    replay  --(XPUB bind, topic g1)-->  bridge (SUB connect → CausalRetargeter → XPUB bind, topic ref)  --> SUB

Publishers are XPUB sockets so they can wait until a subscriber has joined (no lost first frames, the
"slow joiner" problem). Every receive polls with a deadline; every loop ends by itself (frame count,
duration, or ``idle_timeout`` seconds without a message).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import zmq

from xmorph.interfaces.schema import Frame, MessageError, decode, encode

log = logging.getLogger("xmorph.stream")
SOURCE_TOPIC, REF_TOPIC = b"g1", b"ref"
HWM = 100_000


def _context() -> zmq.Context:
    return zmq.Context.instance()


class Publisher:
    """XPUB socket bound to ``endpoint``; :meth:`wait_for_subscriber` blocks until one joins (or the deadline)."""

    def __init__(self, endpoint: str, topic: bytes, encoding: str = "binary"):
        self.topic, self.encoding = topic, encoding
        self.sock = _context().socket(zmq.XPUB)
        self.sock.setsockopt(zmq.SNDHWM, HWM)
        self.sock.setsockopt(zmq.LINGER, 200)
        self.sock.bind(endpoint)
        self.endpoint = self.sock.getsockopt_string(zmq.LAST_ENDPOINT)
        self.subscribers = 0

    def poll_subscriptions(self, timeout_ms: int = 0) -> int:
        while self.sock.poll(timeout_ms, zmq.POLLIN):
            msg = self.sock.recv()
            self.subscribers += 1 if msg[:1] == b"\x01" else -1
            timeout_ms = 0
        return self.subscribers

    def wait_for_subscriber(self, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while self.poll_subscriptions(0) <= 0:
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            self.poll_subscriptions(int(min(left, 0.05) * 1000) + 1)
        return True

    def send(self, frame: Frame) -> None:
        self.send_raw(encode(frame, self.encoding))

    def send_raw(self, payload: bytes) -> None:
        # small messages: copying is cheaper than zero-copy's bookkeeping (pyzmq's own advice below ~64 kB)
        self.sock.send_multipart([self.topic, payload])

    def close(self) -> None:
        self.sock.close()


class Subscriber:
    """SUB socket connected to ``endpoint`` for ``topic``; :meth:`recv` returns the payload or ``None`` at the deadline."""

    def __init__(self, endpoint: str, topic: bytes):
        self.sock = _context().socket(zmq.SUB)
        self.sock.setsockopt(zmq.RCVHWM, HWM)
        self.sock.setsockopt(zmq.LINGER, 0)
        self.sock.setsockopt(zmq.SUBSCRIBE, topic)
        self.sock.connect(endpoint)

    def recv(self, timeout_s: float) -> bytes | None:
        try:                                    # a queued message needs no poll (one system call less)
            parts = self.sock.recv_multipart(zmq.NOBLOCK)
        except zmq.Again:
            if not self.sock.poll(max(0, int(timeout_s * 1000)), zmq.POLLIN):
                return None
            parts = self.sock.recv_multipart()
        return parts[-1] if len(parts) == 2 else b""

    def close(self) -> None:
        self.sock.close()


@dataclass
class StreamStats:
    received: int = 0
    published: int = 0
    malformed: int = 0
    dropped: int = 0
    elapsed_s: float = 0.0
    faults: dict = field(default_factory=dict)

    @property
    def rate_hz(self) -> float:
        return self.published / self.elapsed_s if self.elapsed_s > 0 else 0.0

    def to_dict(self) -> dict:
        return {"received": self.received, "published": self.published, "malformed": self.malformed,
                "dropped": self.dropped, "elapsed_s": round(self.elapsed_s, 4), "rate_hz": round(self.rate_hz, 1),
                "faults": dict(self.faults)}


def replay(frames: list[Frame], endpoint: str, rate: float = 30.0, encoding: str = "binary", *,
           wait_s: float = 5.0, publisher: Publisher | None = None, duration_s: float | None = None,
           loop: bool = False, stop=None) -> StreamStats:
    """Publish ``frames`` at ``rate`` Hz (0 = as fast as possible) after a subscriber joins (or ``wait_s``);
    ``stop`` (a ``threading.Event``) ends it early when set."""
    pub = publisher or Publisher(endpoint, SOURCE_TOPIC, encoding)
    stats = StreamStats()
    try:
        pub.wait_for_subscriber(wait_s)
        start = time.perf_counter()
        period = 1.0 / rate if rate > 0 else 0.0
        i = 0
        while i < len(frames) or loop:
            if stop is not None and stop.is_set():
                break
            if duration_s is not None and time.perf_counter() - start >= duration_s:
                break
            frame = frames[i % len(frames)]
            if loop and i >= len(frames):  # keep timestamps and seq increasing across loops
                cycle, span = i // len(frames), frames[-1].timestamp - frames[0].timestamp + 1.0 / max(rate, 1e-9)
                frame = Frame(frame.kind, i, frame.timestamp + cycle * span, frame.root_pos, frame.root_rot, frame.dof_pos)
            if period:
                delay = start + i * period - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
            pub.send(frame)
            stats.published += 1
            i += 1
        stats.elapsed_s = time.perf_counter() - start
    finally:
        if publisher is None:
            pub.close()
    return stats


def run_bridge(retargeter, source: str, output: str, encoding: str = "binary", *, max_frames: int | None = None,
               duration_s: float | None = None, idle_timeout_s: float = 2.0, first_timeout_s: float = 10.0,
               wait_output_s: float = 0.0, publisher: Publisher | None = None, ready=None) -> StreamStats:
    """Subscribe to G1 frames at ``source``, publish robot references on ``output`` until a stop condition.

    Stops after ``max_frames`` received messages, ``duration_s`` seconds, ``first_timeout_s`` without a
    first message, or ``idle_timeout_s`` without a message once the stream has begun. With
    ``wait_output_s`` it first waits (up to that long) for a subscriber on ``output``, so that none of
    the first references is lost. ``ready`` (a ``threading.Event``) is set once the sockets are up.
    """
    pub = publisher or Publisher(output, REF_TOPIC, encoding)
    if wait_output_s > 0:
        pub.wait_for_subscriber(wait_output_s)
    sub = Subscriber(source, SOURCE_TOPIC)
    stats = StreamStats()
    if ready is not None:
        ready.set()
    start = time.perf_counter()
    begun = last = None
    try:
        while max_frames is None or stats.received < max_frames:
            now = time.perf_counter()
            if duration_s is not None and now - start >= duration_s:
                break
            payload = sub.recv(idle_timeout_s if begun else first_timeout_s)
            if payload is None:
                break
            last = time.perf_counter()
            begun = begun or last
            stats.received += 1
            if stats.received % 64 == 1:        # drain (un)subscription notices now and then, not per frame
                pub.poll_subscriptions(0)
            try:
                frame = decode(payload, retargeter.num_source)
            except MessageError as exc:
                stats.malformed += 1
                log.warning("stream fault malformed: %s", exc)
                continue
            ref = retargeter.step(frame)
            if ref is None:
                stats.dropped += 1
                continue
            if not ref.is_finite():  # the runtime never returns one; belt and braces
                stats.dropped += 1
                continue
            pub.send(ref)
            stats.published += 1
        stats.elapsed_s = (last - begun) if begun else 0.0
    finally:
        sub.close()
        if publisher is None:
            pub.close()
    stats.faults = dict(retargeter.faults)
    if stats.malformed:
        stats.faults["malformed"] = stats.malformed
    return stats


def collect(endpoint: str, topic: bytes = REF_TOPIC, *, max_frames: int | None = None, idle_timeout_s: float = 2.0,
            first_timeout_s: float = 10.0, ready=None) -> list[Frame]:
    """Receive frames from ``endpoint`` until ``max_frames`` or a timeout (the test/benchmark consumer)."""
    sub = Subscriber(endpoint, topic)
    if ready is not None:
        ready.set()
    out: list[Frame] = []
    try:
        while max_frames is None or len(out) < max_frames:
            payload = sub.recv(idle_timeout_s if out else first_timeout_s)
            if payload is None:
                break
            out.append(decode(payload))
    finally:
        sub.close()
    return out
