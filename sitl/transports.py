"""Loopback transports of the mock vehicle: UDP listen, UDP send (as SITL does), TCP listen,
TCP connect (to a ground station that listens), and a pseudo-terminal for a serial line.

Each offers ``fds()`` for select, ``readable(fd)`` -> bytes, ``accept_peer()``, ``has_peer()``,
``write(bytes)``, ``close()``, and the ``name`` and ``address`` that the READY line shows.
"""

import os
import socket
import tty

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

    @property
    def address(self):
        return "%s:%d" % (LOOPBACK, self.port)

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

    @property
    def address(self):
        return "%s:%d" % (LOOPBACK, self.port)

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
        if self.server is not None:
            self.server.close()


class TcpConnect(TcpListen):
    """``--tcp-connect PORT``: connect to a ground station listening on 127.0.0.1:PORT (mavplan's
    ``tcpin:``), trying again on every turn of the loop until it listens, and again after it
    closes, as a vehicle's telemetry client would."""

    name = "tcp-connect"

    def __init__(self, port, on_new_client):
        if not port:
            raise ValueError("--tcp-connect needs the port the ground station listens on, not 0")
        self.server = None
        self.port = port
        self.client = None
        self.on_new_client = on_new_client

    def fds(self):
        if self.client is None:
            try:
                self.client = socket.create_connection((LOOPBACK, self.port), timeout=0.2)
            except OSError:
                return []  # not listening yet: the loop's next turn tries again
            self.client.settimeout(None)
            self.client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            self.on_new_client()
        return [self.client] if self.client is not None else []


class Pty:
    """``--pty``: a pseudo-terminal standing in for a serial cable.  The ground station opens the
    other end (the READY line's path) as ``serial:PATH:BAUD``; the baud rate means nothing here.

    The mock keeps the far end open itself, in raw mode (no echo, no line editing: bytes pass as
    through a UART), so that the line survives the ground station closing and opening it again.
    What the mock sends while nobody reads waits in the terminal's buffer, and what does not fit
    is lost, as on a serial line nobody listens to.
    """

    name = "pty"

    def __init__(self):
        self.master, self.far = os.openpty()
        tty.setraw(self.far)
        os.set_blocking(self.master, False)
        self.address = os.ttyname(self.far)

    def fds(self):
        return [self.master]

    def readable(self, fd):
        try:
            return os.read(self.master, 65536)
        except (BlockingIOError, OSError):
            return b""

    def accept_peer(self):
        return False  # a terminal cannot tell who opened it

    def has_peer(self):
        return True

    def write(self, data):
        try:
            os.write(self.master, data)
        except (BlockingIOError, OSError):
            pass  # the buffer is full: nobody has been reading

    def close(self):
        os.close(self.master)
        os.close(self.far)
