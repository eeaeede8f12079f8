#!/usr/bin/env python3
"""Self-test of the mock's terrain client (sitl/terrain.py): a pymavlink ground station serves it.

The ground station here has its own terrain server, written from ArduPilot's grid rules
independently of the mock's code: a height field affine in latitude and longitude (so that a
bilinear DEM sampled from it reproduces it exactly), written out as an ESRI ASCII grid for the
mock's ``--terrain-dem``, and served at each requested grid point as ArduPilot places it.
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mock_gcs import HOME, MOCK, Gcs, Mock  # noqa: E402
from terrain_check import AscDem  # noqa: E402

ARM, SET_MODE = 400, 176
ACCEPTED, FAILED = 0, 4
COPTER_GUIDED = 4
SPEEDUP = "20"
LSF = 0.011131884502145034  # metres per 1e-7 degree (ArduPilot's LOCATION_SCALING_FACTOR)
SPACING = 100
WAITING = "Arm: waiting for terrain data"


def field(lat, lon):
    """The test's terrain: affine in degrees, about 0.2 m per metre both ways."""
    return 4000.0 + 20000.0 * (lat - HOME[0]) - 15000.0 * (lon - HOME[1])


def write_dem(path, cell=0.002, south=47.30, west=8.40, rows=100, cols=150):
    """A corner-registered ESRI grid of ``field``: the samples at the cells' centres."""
    with open(path, "w") as f:
        f.write("ncols %d\nnrows %d\nxllcorner %r\nyllcorner %r\ncellsize %r\n"
                "NODATA_value -9999\n" % (cols, rows, west, south, cell))
        for r in range(rows):
            lat = south + (rows - 1 - r + 0.5) * cell
            f.write(" ".join("%.4f" % field(lat, west + (c + 0.5) * cell)
                             for c in range(cols)) + "\n")


def point(req_lat, req_lon, spacing, x, y):
    """Where height[x][y] of the block with SW corner (req_lat, req_lon) is: ArduPilot's
    blocks start at whole degrees and step 24 points north, 28 east; a point is where
    Location::get_distance_NE from the degree corner is whole spacings."""
    ref_lat = math.floor(req_lat / 1e7) * 1e7
    ref_lon = math.floor(req_lon / 1e7) * 1e7

    def scale(lat_e7):
        return max(math.cos(math.radians(lat_e7 * 1e-7)), 0.01)

    north = (req_lat - ref_lat) * LSF
    east = (req_lon - ref_lon) * LSF * scale((ref_lat + req_lat) / 2)
    gx, gy = round(north / (24 * spacing)), round(east / (28 * spacing))
    n = (gx * 24 + x) * spacing
    e = (gy * 28 + y) * spacing
    lat = ref_lat + n / LSF
    lon = ref_lon + e / (LSF * scale((ref_lat + lat) / 2))
    return lat * 1e-7, lon * 1e-7


class TerrainGcs(Gcs):
    """A ground station that answers TERRAIN_REQUEST (``serve``) and records what it hears."""

    def __init__(self, test, url, wrong_bit=None, answer=True, extent=None):
        super().__init__(test, url)
        self.wrong_bit = wrong_bit
        self.answer = answer
        self.extent = extent  # (south, north, west, east): no heights outside
        self.requests = []
        self.reports = []
        self.texts = []
        self.acks = []

    def data_for(self, req, bit):
        """The 16 heights of sub-grid ``bit``, or None where the server has none."""
        heights = []
        for i in range(16):
            x, y = bit // 8 * 4 + i // 4, bit % 8 * 4 + i % 4
            lat, lon = point(req.lat, req.lon, req.grid_spacing, x, y)
            if self.extent is not None:
                south, north, west, east = self.extent
                if not (south <= lat <= north and west <= lon <= east):
                    return None
            h = field(lat, lon)
            heights.append(int(round(h + (3.0 if bit == self.wrong_bit else 0.0))))
        return heights

    def pump(self, window):
        """Hear (and serve) the vehicle for ``window`` seconds."""
        deadline = time.time() + window
        while True:
            m = self.recv(["TERRAIN_REQUEST", "TERRAIN_REPORT", "STATUSTEXT", "COMMAND_ACK"],
                          deadline - time.time())
            if m is None:
                return
            kind = m.get_type()
            if kind == "TERRAIN_REQUEST":
                self.requests.append(m)
                if self.answer:
                    for bit in range(56):
                        data = self.data_for(m, bit) if m.mask >> bit & 1 else None
                        if data is not None:
                            self.mav.terrain_data_send(m.lat, m.lon, m.grid_spacing, bit, data)
            elif kind == "TERRAIN_REPORT":
                self.reports.append(m)
            elif kind == "STATUSTEXT":
                self.texts.append(m.text)
            else:
                self.acks.append(m)

    def arm(self):
        """ARM once; the COMMAND_ACK's result (texts and reports heard meanwhile are kept)."""
        self.acks = []
        self.mav.command_long_send(1, 1, ARM, 0, 1, 0, 0, 0, 0, 0, 0)
        deadline = time.time() + 5
        while time.time() < deadline:
            arm = [a for a in self.acks if a.command == ARM]
            if arm:
                return arm[0].result
            self.pump(0.05)
        return None

    def upload_terrain_mission(self, points=((1500, 0), (1500, 1500))):
        """Home, takeoff, waypoints (north, east metres from home) in the terrain frame, RTL."""
        def at(north, east):
            lat = HOME[0] + north / (LSF * 1e7)
            lon = HOME[1] + east / (LSF * 1e7 * math.cos(math.radians(HOME[0])))
            return int(round(lat * 1e7)), int(round(lon * 1e7))
        items = [dict(command=16, frame=0, p=(0, 0, 0, 0), x=at(0, 0)[0], y=at(0, 0)[1],
                      z=HOME[2]),
                 dict(command=22, frame=3, p=(0, 0, 0, 0), x=0, y=0, z=20.0)]
        for n, e in points:
            x, y = at(n, e)
            items.append(dict(command=16, frame=10, p=(0, 0, 0, 0), x=x, y=y, z=50.0))
        items.append(dict(command=20, frame=0, p=(0, 0, 0, 0), x=0, y=0, z=0.0))
        result, _ = self.upload(items)
        if result != ACCEPTED:
            raise AssertionError("upload refused: %d" % result)
        self.mav.command_long_send(1, 1, SET_MODE, 0, 1, COPTER_GUIDED, 0, 0, 0, 0, 0)


class TerrainTest(unittest.TestCase):
    def start(self, *flags, dem=None, **gcs):
        tmp = tempfile.mkdtemp(prefix="terrain-")
        self.dem = os.path.join(tmp, "dem.asc")
        self.log = os.path.join(tmp, "terrain.json")
        write_dem(self.dem, **(dem or {}))
        mock = Mock(self, "--fly", "--speedup", SPEEDUP, "--ekf-delay", "1",
                    "--terrain-dem", self.dem, "--terrain-log", self.log, *flags)
        g = TerrainGcs(self, mock.url, **gcs)
        g.hello()
        return mock, g

    def summary(self):
        # The mock writes its summary within terrain_check.Check.WRITE_PERIOD_S of a change.
        time.sleep(0.4)
        with open(self.log) as f:
            return json.load(f)

    def serve_until_armed(self, g, timeout=25):
        deadline = time.time() + timeout
        while time.time() < deadline:
            g.pump(0.3)
            if g.arm() == ACCEPTED:
                return
        raise AssertionError("never armed: %s" % g.texts[-3:])

    def test_served_terrain_loads_checks_and_arms(self):
        mock, g = self.start()
        g.upload_terrain_mission()
        self.assertEqual(g.arm(), FAILED)  # nothing loaded yet
        self.assertIn(WAITING, g.texts)
        self.serve_until_armed(g)
        s = self.summary()
        self.assertGreaterEqual(s["blocks_complete"], 4)
        self.assertEqual(s["blocks_complete"], s["blocks_received"])
        self.assertEqual(s["unanswered"], [])
        self.assertEqual(s["points_checked"], 16 * s["data_received"])
        self.assertEqual(s["points_outside_dem"], 0)
        self.assertLessEqual(s["max_abs_error_m"], 0.5)  # int16 rounding only
        self.assertEqual(s["vehicle"]["pending"], 0)
        self.assertEqual(s["vehicle"]["loaded"], 56 * s["blocks_complete"])
        report = g.reports[-1]
        self.assertEqual((report.spacing, report.pending), (SPACING, 0))
        self.assertEqual(report.loaded, 56 * s["blocks_complete"])
        # TERRAIN_CHECK: a report for that point, with the served height there
        lat, lon = HOME[0] + 0.004, HOME[1] + 0.003
        g.reports = []
        g.mav.terrain_check_send(int(round(lat * 1e7)), int(round(lon * 1e7)))
        g.pump(1.0)
        answers = [r for r in g.reports if (r.lat, r.lon) == (int(round(lat * 1e7)),
                                                              int(round(lon * 1e7)))]
        self.assertEqual(len(answers), 1)
        self.assertEqual(answers[0].spacing, SPACING)
        self.assertAlmostEqual(answers[0].terrain_height, field(lat, lon), delta=0.5)
        # every request named a block corner the server's own rules can place
        for req in g.requests:
            self.assertEqual(req.grid_spacing, SPACING)

    def test_wrong_heights_are_caught(self):
        _, g = self.start(wrong_bit=17)
        g.upload_terrain_mission()
        self.serve_until_armed(g)  # the vehicle cannot tell; the check can
        s = self.summary()
        self.assertGreater(s["max_abs_error_m"], 2.4)
        self.assertLess(s["max_abs_error_m"], 3.6)
        self.assertEqual(s["worst"]["gridbit"], 17)
        self.assertGreater(s["worst"]["served"], s["worst"]["dem"])

    def test_unanswered_requests_are_repeated_and_arming_waits(self):
        _, g = self.start(answer=False)
        g.upload_terrain_mission()
        g.pump(1.5)  # 30 simulated seconds
        self.assertEqual(g.arm(), FAILED)
        self.assertIn(WAITING, g.texts)
        s = self.summary()
        times = [r["t_ms"] for r in s["requests"]]
        self.assertGreaterEqual(len(times), 5)
        self.assertTrue(all(b - a >= 2000 for a, b in zip(times, times[1:])), times)
        # the current location's block, asked again and again for all its 56 grids
        first = s["requests"][0]
        self.assertEqual(first["mask"], (1 << 56) - 1)
        self.assertTrue(all((r["lat"], r["lon"], r["mask"]) == (first["lat"], first["lon"],
                                                                first["mask"])
                            for r in s["requests"]))
        # every request the summary lists reached the ground station (the mock went on asking
        # while the summary was being written, so listen a little longer first)
        g.pump(0.3)
        self.assertGreaterEqual(len(g.requests), len(times))
        self.assertEqual(s["unanswered"], [dict(lat=first["lat"], lon=first["lon"],
                                                spacing=SPACING, bits_missing=56)])
        self.assertGreater(g.reports[-1].pending, 0)
        self.assertEqual((g.reports[-1].loaded, g.reports[-1].spacing), (0, 0))
        # handle_terrain_data's rules: another spacing, gridbit 56, a corner 1e-6 deg off
        # (beyond newer firmware's TERRAIN_MARGIN tolerance of 5e-7 deg too)
        req = g.requests[-1]
        heights = g.data_for(req, 0)
        g.mav.terrain_data_send(req.lat, req.lon, 50, 0, heights)
        g.mav.terrain_data_send(req.lat, req.lon, SPACING, 56, heights)
        g.mav.terrain_data_send(req.lat + 10, req.lon, SPACING, 0, heights)
        g.pump(0.5)
        s = self.summary()
        self.assertEqual((s["data_received"], s["data_ignored"]), (3, 3))
        self.assertEqual(s["vehicle"]["loaded"], 0)
        # a forced arm skips the terrain check, as it is not a mandatory one
        g.acks = []
        g.mav.command_long_send(1, 1, ARM, 0, 1, 2989, 0, 0, 0, 0, 0)
        g.pump(1.0)
        self.assertEqual([a.result for a in g.acks if a.command == ARM], [ACCEPTED])

    def test_the_blocks_around_the_vehicle_must_be_complete_too(self):
        # a server with heights only 2.2 km around home: the home block (2.7 x 3.1 km at
        # 100 m spacing) fits, the 3 x 3 around it does not, and arming waits for them
        extent = dict(south=HOME[0] - 0.02, west=HOME[1] - 0.03, rows=20, cols=30)
        box = (extent["south"], extent["south"] + 0.04, extent["west"], extent["west"] + 0.06)
        _, g = self.start(dem=extent, extent=box)
        g.upload_terrain_mission(points=((500, 500),))
        g.pump(2.0)  # 40 simulated seconds
        self.assertEqual(g.arm(), FAILED)
        self.assertIn(WAITING, g.texts)
        s = self.summary()
        first = s["requests"][0]
        home_block = [b for b in s["blocks"] if (b["lat"], b["lon"]) == (first["lat"],
                                                                       first["lon"])]
        self.assertTrue(home_block[0]["complete"])
        self.assertGreater(len(s["unanswered"]), 0)
        self.assertGreater(s["vehicle"]["pending"], 0)
        self.assertLessEqual(s["max_abs_error_m"], 0.5)
        self.assertEqual(s["points_outside_dem"], 0)

    def test_a_finer_spacing_fits_the_same_server(self):
        extent = dict(south=HOME[0] - 0.02, west=HOME[1] - 0.03, rows=20, cols=30)
        box = (extent["south"], extent["south"] + 0.04, extent["west"], extent["west"] + 0.06)
        _, g = self.start("--terrain-spacing", "30", dem=extent, extent=box)
        g.upload_terrain_mission(points=((500, 500),))
        self.serve_until_armed(g)
        s = self.summary()
        self.assertEqual(s["unanswered"], [])
        self.assertTrue(all(r["spacing"] == 30 for r in s["requests"]))
        self.assertLessEqual(s["max_abs_error_m"], 0.5)
        self.assertEqual(g.reports[-1].spacing, 30)

    def test_terrain_request_without_a_terrain_mission(self):
        _, g = self.start("--terrain-request", answer=False)
        g.pump(0.5)
        self.assertGreaterEqual(len(g.requests), 2)
        self.assertEqual(g.arm(), ACCEPTED)  # no terrain item: the database is not required

    def test_the_dem_reads_as_mavplans_reader(self):
        # the grids and answers of src/terrain/asc.rs's own tests
        tmp = tempfile.mkdtemp(prefix="terrain-")
        corner, centre = os.path.join(tmp, "corner.asc"), os.path.join(tmp, "centre.asc")
        with open(corner, "w") as f:
            f.write("ncols 3\nnrows 2\nxllcorner 8.0\nyllcorner 47.0\ncellsize 0.5\n"
                    "NODATA_value -9999\n1 2 3\n4 5 -9999\n")
        with open(centre, "w") as f:
            f.write("NCOLS 2\nNROWS 2\nXLLCENTER 8.0\nYLLCENTER 47.0\nDX 0.25\nDY 0.5\n"
                    "0 1\n2 3\n")
        g = AscDem(corner)
        self.assertEqual((g.lat_north, g.lon_west, g.south, g.east), (47.75, 8.25, 47.0, 9.5))
        self.assertEqual([g.height(47.75, 8.25), g.height(47.25, 8.25), g.height(47.5, 8.5)],
                         [1.0, 4.0, 3.0])
        self.assertIsNone(g.height(47.5, 9.0))  # a void with weight
        self.assertIsNone(g.height(46.9, 8.25))  # outside
        g = AscDem(centre)
        self.assertEqual((g.north, g.east), (47.5, 8.25))
        self.assertEqual([g.height(47.5, 8.25), g.height(47.0, 8.0)], [1.0, 2.0])

    def test_bad_terrain_flags(self):
        tmp = tempfile.mkdtemp(prefix="terrain-")
        bad = os.path.join(tmp, "bad.asc")
        with open(bad, "w") as f:
            f.write("ncols 2\nnrows 2\nxllcorner 8\nyllcorner 47\ncellsize 1\n1 2\n3\n")
        for flags, word in ((["--terrain-request"], "--fly"),
                            (["--fly", "--terrain-spacing", "0"], "terrain-spacing"),
                            (["--fly", "--terrain-dem", os.path.join(tmp, "none.asc")],
                             "none.asc"),
                            (["--fly", "--terrain-dem", bad], "3 values for a 2 x 2 grid")):
            proc = subprocess.run([sys.executable, MOCK, "--udp", "0"] + flags,
                                  stdin=subprocess.DEVNULL, capture_output=True, timeout=10)
            self.assertEqual(proc.returncode, 2, flags)
            self.assertIn(word, proc.stderr.decode(), flags)


if __name__ == "__main__":
    unittest.main()
