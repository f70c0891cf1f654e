"""One deadline per request to a SPARQL server: connecting, sending and every byte of the
answer, all of it within PMK_KB_TIMEOUT (:mod:`http`). Standard library only.

A timeout per socket operation does not bound the request: a server that sends a byte every
2 s answers every read in time, and with PMK_KB_TIMEOUT=10 a command ran past 400 s (issue
34). So the connection's socket is seen through :class:`TimedSocket`, which gives each send
and receive only the time left of the request; the connect gets the time left too. When the
time is up, the next wait raises TimeoutError, which :mod:`http` reports as the deadline's.
Both ways a request goes out keep it: :mod:`wire` (pmk's own client) and :mod:`viaurllib`.
"""

from __future__ import annotations

import io
import socket
import time


class Deadline:
    def __init__(self, seconds: float) -> None:
        self.end = time.monotonic() + seconds

    def left(self) -> float:
        left = self.end - time.monotonic()
        if left <= 0:
            raise TimeoutError("the request's time is up")
        return left


class TimedSocket:
    """A connected socket whose every send and receive waits at most the deadline's time left."""

    def __init__(self, sock: socket.socket, deadline: Deadline) -> None:
        self.sock, self.deadline = sock, deadline
        self.files, self.closing = 0, False

    def __getattr__(self, name: str):  # the rest (fileno, setsockopt...) is the socket's own
        return getattr(self.sock, name)

    def sendall(self, data) -> None:
        view, sent = memoryview(data).cast("B"), 0
        while sent < len(view):  # send by send: an SSL socket's sendall gives each send the whole timeout
            self.sock.settimeout(self.deadline.left())
            sent += self.sock.send(view[sent:])

    def makefile(self, mode: str = "rb", *args, **kwargs) -> io.BufferedReader:
        """The answer as http.client reads it (status line, headers, body): through
        :class:`_TimedReader`, each receive within the time left."""
        self.files += 1
        return io.BufferedReader(_TimedReader(self))

    def close(self) -> None:
        # as a socket does: urllib closes the connection before the answer's body is read
        # through the file, so the socket closes with the last file
        self.closing = True
        if not self.files:
            self.sock.close()

    def file_closed(self) -> None:
        self.files -= 1
        if self.closing and not self.files:
            self.sock.close()


class _TimedReader(io.RawIOBase):
    def __init__(self, timed: TimedSocket) -> None:
        self.timed = timed

    def readable(self) -> bool:
        return True

    def readinto(self, buffer) -> int:
        self.timed.sock.settimeout(self.timed.deadline.left())
        return self.timed.sock.recv_into(buffer)

    def fileno(self) -> int:
        return self.timed.sock.fileno()

    def close(self) -> None:
        if not self.closed:
            super().close()
            self.timed.file_closed()
