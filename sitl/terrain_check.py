"""The mock's independent check of served terrain (``--terrain-dem``, ``--terrain-log``).

An ESRI ASCII grid read here, in Python, georeferenced as mavplan's reader does (src/terrain/
asc.rs: ``xllcorner``/``yllcorner`` are the outer corner of the lower-left cell, so the samples
sit at the cells' centres, half a cell in; ``xllcenter``/``yllcenter`` are the sample itself;
rows run north to south; half a cell past the outer samples of a corner-registered grid answers
the edge value; a NODATA corner with weight spoils the point) and interpolated bilinearly in
latitude and longitude.  ``Check`` compares every height a ground station serves with it and
keeps the JSON summary that tests read (sitl/README.md, "Terrain").
"""

import json
import math
import os
import time

VOID_WEIGHT = 1e-9  # a void corner with less weight than this is rounding, not a void
EDGE_DEG = 1e-9


class AscDem:
    """A geographic ESRI ASCII grid: ``height(lat, lon)`` in metres, or None outside/void."""

    def __init__(self, path):
        with open(path) as f:
            tokens = f.read().split()
        header, k = {}, 0
        while k + 1 < len(tokens) and not _is_number(tokens[k]):
            if not _is_number(tokens[k + 1]):
                raise ValueError("%s: header key %s has no number" % (path, tokens[k]))
            header[tokens[k].lower()] = float(tokens[k + 1])
            k += 2
        try:
            self.ncols, self.nrows = int(header["ncols"]), int(header["nrows"])
            if "cellsize" in header:
                self.dlon = self.dlat = header["cellsize"]
            else:
                self.dlon, self.dlat = header["dx"], header["dy"]
            centre = "xllcenter" in header
            x = header["xllcenter" if centre else "xllcorner"]
            y = header["yllcenter" if centre else "yllcorner"]
        except KeyError as e:
            raise ValueError("%s: the ESRI grid header lacks %s" % (path, e)) from None
        self.nodata = header.get("nodata_value")
        try:
            values = [float(t) for t in tokens[k:]]
        except ValueError as e:
            raise ValueError("%s: %s" % (path, e)) from None
        if len(values) != self.ncols * self.nrows or self.ncols < 2 or self.nrows < 2:
            raise ValueError("%s: %d values for a %d x %d grid"
                             % (path, len(values), self.ncols, self.nrows))
        self.values = values
        self.margin = 0.0 if centre else 0.5  # in cells, past the outer samples
        self.lon_west = x + self.margin * self.dlon
        self.lat_north = y + (self.margin + self.nrows - 1) * self.dlat
        self.south = self.lat_north - (self.nrows - 1 + self.margin) * self.dlat
        self.north = self.lat_north + self.margin * self.dlat
        self.west = self.lon_west - self.margin * self.dlon
        self.east = self.lon_west + (self.ncols - 1 + self.margin) * self.dlon

    def height(self, lat, lon):
        if not (self.south - EDGE_DEG <= lat <= self.north + EDGE_DEG
                and self.west - EDGE_DEG <= lon <= self.east + EDGE_DEG):
            return None
        x = min(max((lon - self.lon_west) / self.dlon, 0.0), self.ncols - 1.0)
        y = min(max((self.lat_north - lat) / self.dlat, 0.0), self.nrows - 1.0)
        c, r = min(int(x), self.ncols - 2), min(int(y), self.nrows - 2)
        tx, ty = x - c, y - r
        i = r * self.ncols + c
        h = w_sum = 0.0
        for v, w in ((self.values[i], (1 - tx) * (1 - ty)), (self.values[i + 1], tx * (1 - ty)),
                     (self.values[i + self.ncols], (1 - tx) * ty),
                     (self.values[i + self.ncols + 1], tx * ty)):
            if math.isnan(v) or v == self.nodata:
                if w > VOID_WEIGHT:
                    return None
                continue
            h += w * v
            w_sum += w
        return h / w_sum


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


class Check:
    """What the vehicle asked for and got, each served height against the DEM; the summary is
    written to ``path`` (atomically) after every change and by ``write()``."""

    MAX_LISTED = 200  # requests kept in the summary, so that it stays small

    def __init__(self, dem=None, path=None, log=None):
        self.dem = dem
        self.path = path
        self.log = log or (lambda text: None)
        self.requests = []
        self.requests_sent = 0
        self.reports_sent = 0
        self.data_received = 0
        self.data_ignored = 0
        self.points_checked = 0
        self.points_outside = 0
        self.max_abs_error = None
        self.worst = None
        self.blocks = {}  # (lat, lon, spacing) -> {"requested": n, "bits": set}
        self.state = {}
        self.dirty = False
        self.last_write = float("-inf")

    def flush(self):
        """Write a summary marked due once its period has passed (the event loop calls it)."""
        if self.dirty:
            self.write()

    def request(self, t_ms, lat, lon, spacing, mask):
        self.requests_sent += 1
        if len(self.requests) < self.MAX_LISTED:
            self.requests.append(dict(t_ms=t_ms, lat=lat, lon=lon, spacing=spacing, mask=mask))
        b = self.blocks.setdefault((lat, lon, spacing), {"requested": 0, "bits": set()})
        b["requested"] += 1
        self.write()

    def report(self):
        self.reports_sent += 1

    def data(self, msg, points):
        """A TERRAIN_DATA; ``points`` are the (lat, lon) degrees of its 16 heights when the
        vehicle accepted it, else None."""
        self.data_received += 1
        if points is None:
            self.data_ignored += 1
            self.write()
            return
        key = (msg.lat, msg.lon, msg.grid_spacing)
        self.blocks.setdefault(key, {"requested": 0, "bits": set()})["bits"].add(msg.gridbit)
        if self.dem is not None:
            for i, (lat, lon) in enumerate(points):
                dem = self.dem.height(lat, lon)
                if dem is None:
                    self.points_outside += 1
                    continue
                self.points_checked += 1
                err = msg.data[i] - dem
                if self.max_abs_error is None or abs(err) > self.max_abs_error:
                    self.max_abs_error = abs(err)
                    self.worst = dict(lat=lat, lon=lon, served=msg.data[i], dem=round(dem, 3),
                                      error=round(err, 3), block_lat=msg.lat, block_lon=msg.lon,
                                      gridbit=msg.gridbit, index=i)
        self.write()

    def set_state(self, **state):
        """The vehicle's terrain state (pending, loaded, armable, ...) for the summary."""
        if state != self.state:
            self.state = state
            self.write()

    def summary(self):
        blocks = []
        for (lat, lon, spacing), b in sorted(self.blocks.items()):
            blocks.append(dict(lat=lat, lon=lon, spacing=spacing, requested=b["requested"],
                               bits_received=len(b["bits"]), complete=len(b["bits"]) == 56))
        return dict(
            requests_sent=self.requests_sent, requests=self.requests,
            reports_sent=self.reports_sent, data_received=self.data_received,
            data_ignored=self.data_ignored,
            blocks_received=sum(1 for b in blocks if b["bits_received"]),
            blocks_complete=sum(1 for b in blocks if b["complete"]), blocks=blocks,
            unanswered=[dict(lat=b["lat"], lon=b["lon"], spacing=b["spacing"],
                             bits_missing=56 - b["bits_received"])
                        for b in blocks if b["requested"] and not b["complete"]],
            dem=self.dem is not None, points_checked=self.points_checked,
            points_outside_dem=self.points_outside,
            max_abs_error_m=None if self.max_abs_error is None else round(self.max_abs_error, 3),
            worst=self.worst, vehicle=self.state)

    WRITE_PERIOD_S = 0.2  # a summary per TERRAIN_DATA would cost O(n^2) for n blocks

    def write(self, force=False):
        """Write the summary now if ``force`` or the last write is WRITE_PERIOD_S old, else
        mark it due (``flush`` writes it then)."""
        if self.path is None:
            return
        now = time.monotonic()
        if not force and now - self.last_write < self.WRITE_PERIOD_S:
            self.dirty = True
            return
        self.dirty = False
        self.last_write = now
        tmp = self.path + ".tmp"
        with open(tmp, "w") as f:
            json.dump(self.summary(), f, indent=1, sort_keys=True)
        os.replace(tmp, self.path)
