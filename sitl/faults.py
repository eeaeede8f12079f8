"""Seeded fault decisions for the mock vehicle's packets (drop, duplicate, delay, reorder, garbage).

Every decision comes from its own ``random.Random`` stream derived from ``--seed`` and a name, so
the faults one direction sees do not depend on how many packets the other direction carried.
"""

import random


def stream(seed, name):
    """A random stream for one purpose, reproducible from the seed and the purpose's name."""
    return random.Random("%s/%s" % (seed, name))


class PacketFaults:
    """What happens to each packet of one direction: independent per packet.

    ``decide()`` returns the copies to deliver, each ``(delay_s, hold)``: an empty list is a
    drop, two entries a duplicate; ``hold`` asks the caller to keep the packet back until the
    next packet of that direction has gone (a reorder).
    """

    def __init__(self, rng, drop=0.0, dup=0.0, delay_ms=0.0, jitter_ms=0.0, reorder=0.0):
        self.rng = rng
        self.drop = drop
        self.dup = dup
        self.delay_ms = delay_ms
        self.jitter_ms = jitter_ms
        self.reorder = reorder

    def decide(self):
        """Draw the fate of one packet (see the class text)."""
        # Always draw the same number of values per packet so one packet's fate never shifts
        # the stream for the next ones.
        drop, dup, reorder = self.rng.random(), self.rng.random(), self.rng.random()
        jitters = (self.rng.random(), self.rng.random())
        if drop < self.drop:
            return []
        copies = 2 if dup < self.dup else 1
        hold = reorder < self.reorder
        return [((self.delay_ms + self.jitter_ms * jitters[i]) / 1000.0, hold and i == 0)
                for i in range(copies)]

    def drops(self):
        """Draw only a drop decision (heartbeats under ``--drop-heartbeats``)."""
        return self.rng.random() < self.drop


class Garbage:
    """Random bytes or truncated frames sent along with outgoing packets (``--garbage P``)."""

    def __init__(self, rng, probability):
        self.rng = rng
        self.probability = probability

    def before(self, packet):
        """Bytes to send before ``packet``, or None: noise, a cut frame, or a lone start byte."""
        if self.probability <= 0.0 or self.rng.random() >= self.probability:
            return None
        kind = self.rng.randrange(3)
        if kind == 0:  # line noise
            return bytes(self.rng.randrange(256) for _ in range(self.rng.randrange(1, 48)))
        if kind == 1 and len(packet) > 2:  # a frame cut short, as a lost radio byte run leaves
            return bytes(packet[:self.rng.randrange(1, len(packet) - 1)])
        # a MAVLink 2 start byte followed by a length that promises more than follows
        return bytes([0xFD, self.rng.randrange(20, 255)]) + bytes(
            self.rng.randrange(256) for _ in range(self.rng.randrange(0, 8)))
