"""Loopback transports of the mock vehicle: UDP listen, UDP send (as SITL does), TCP listen.

Each offers ``fds()`` for select, ``readable(fd)`` -> bytes, ``accept_peer()``, ``has_peer()``,
``write(bytes)``, ``close()`` and the ``name`` and ``port`` that the READY line shows.
"""

import socket

LOOPBACK = "127.0.0.1"


def free_udp_port():
    """A UDP port on 127.0.0.1 that was free a moment ago (for ``--udp-send 0``)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind((LOOPBACK, 0))
    port = s.getsockname()[1]
    s.close()
    return port


class UdpListen:
    """``--udp PORT``: listen on 127.0.0.1:PORT, answer whoever sent the latest good packet."""

    name = "udp"

    def __init__(self, port):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((LOOPBACK, port))
        self.port = self.sock.getsockname()[1]
        self.peer = None
        self.pending_peer = None

    def fds(self):
        return [self.sock]

    def readable(self, sock):
        """Read one datagram: returns its bytes (possibly empty) and remembers its sender."""
        try:
            data, addr = self.sock.recvfrom(65536)
        except (ConnectionRefusedError, BlockingIOError):
            return b""
        self.pending_peer = addr
        return data

    def accept_peer(self):
        """The datagram just read held a good MAVLink message: reply to its sender from now on.

        Returns True when that sender is new (so the vehicle can greet it with a heartbeat).
        """
        new = self.pending_peer is not None and self.pending_peer != self.peer
        if new:
            self.peer = self.pending_peer
        return new

    def has_peer(self):
        return self.peer is not None

    def write(self, data):
        if self.peer is not None:
            try:
                self.sock.sendto(data, self.peer)
            except OSError:
                pass  # the client went away; keep serving whoever comes next

    def close(self):
        self.sock.close()


class UdpSend(UdpListen):
    """``--udp-send PORT``: send to 127.0.0.1:PORT from an ephemeral port, as SITL does to 14550."""

    name = "udp-send"

    def __init__(self, port):
        self.port = port if port else free_udp_port()
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((LOOPBACK, 0))
        self.peer = (LOOPBACK, self.port)
        self.pending_peer = None

    def accept_peer(self):
        return False  # the destination is fixed


class TcpListen:
    """``--tcp PORT``: listen on 127.0.0.1:PORT and serve one client at a time, as SITL does."""

    name = "tcp"

    def __init__(self, port, on_new_client):
        self.server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.server.bind((LOOPBACK, port))
        self.server.listen(4)
        self.port = self.server.getsockname()[1]
        self.client = None
        self.on_new_client = on_new_client

    def fds(self):
        # While a client is connected, others wait in the backlog and hear nothing.
        return [self.client] if self.client is not None else [self.server]

    def readable(self, sock):
        if sock is self.server:
            self.client, _ = self.server.accept()
            self.client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            self.on_new_client()
            return b""
        try:
            data = self.client.recv(65536)
        except OSError:
            data = b""
        if not data:
            self.client.close()
            self.client = None
        return data

    def accept_peer(self):
        return False  # a new client is greeted on accept

    def has_peer(self):
        return self.client is not None

    def write(self, data):
        if self.client is None:
            return
        try:
            self.client.sendall(data)
        except OSError:
            self.client.close()
            self.client = None

    def close(self):
        if self.client is not None:
            self.client.close()
        self.server.close()
