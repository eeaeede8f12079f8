"""ArduPilot's terrain client (AP_Terrain) for the mock: it asks the ground station for terrain.

Sans-IO like flight.py: the flight model calls ``update`` (10 Hz, AP_Terrain::update) and
``stream`` (the SRn_EXTRA3 stream, 1 Hz here: TERRAIN_REPORT, and TERRAIN_REQUEST as
AP_Terrain::send_request sends it, at most one per 2 s) with simulated time and the vehicle's
position, ``handle`` with TERRAIN_DATA and TERRAIN_CHECK, and asks ``pre_arm_failure`` before
arming.  It keeps AP_Terrain's grid cache (12 blocks of 28 x 32 heights, LRU) in memory and walks
the mission as TerrainMission.cpp does.  Every rule and where ArduPilot has it is in
sitl/README.md, "Terrain"; terrain_check.py checks what is served.
"""

import math

# AP_Terrain.h
GRID_MAVLINK_SIZE = 4
BLOCK_MUL_X, BLOCK_MUL_Y = 7, 8
BLOCK_SPACING_X = (BLOCK_MUL_X - 1) * GRID_MAVLINK_SIZE  # 24 points north between blocks
BLOCK_SPACING_Y = (BLOCK_MUL_Y - 1) * GRID_MAVLINK_SIZE  # 28 points east
BLOCK_SIZE_X = GRID_MAVLINK_SIZE * BLOCK_MUL_X  # 28
BLOCK_SIZE_Y = GRID_MAVLINK_SIZE * BLOCK_MUL_Y  # 32
CACHE_SIZE = 12  # TERRAIN_GRID_BLOCK_CACHE_SIZE
BITS = BLOCK_MUL_X * BLOCK_MUL_Y  # 56
BITMAP_MASK = (1 << BITS) - 1
REQUEST_INTERVAL_MS = 2000  # send_request: "too soon to request again"

# AP_Common/Location.cpp, AP_Math
LSF = 0.011131884502145034  # LOCATION_SCALING_FACTOR: metres per 1e-7 degree
LSF_INV = 89.83204953368922
NAV_WAYPOINT, NAV_SPLINE_WAYPOINT = 16, 82
TERRAIN_FRAMES = (10, 11)
SEVERITY_CRITICAL = 2


def longitude_scale(lat_e7):
    return max(math.cos(lat_e7 * 1e-7 * math.pi / 180.0), 0.01)


def c_div(a, b):
    """C integer division (truncates toward zero)."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b >= 0) else -q


def offset(lat, lng, north, east):
    """Location::offset_latlng on int deg*1e7."""
    dlat = int(north * LSF_INV)
    dlng = int((east * LSF_INV) / longitude_scale(lat + c_div(dlat, 2)))
    return lat + dlat, lng + dlng


def distance_ne(lat1, lng1, lat2, lng2):
    """Location::get_distance_NE from 1 to 2, metres."""
    return ((lat2 - lat1) * LSF,
            (lng2 - lng1) * LSF * longitude_scale(c_div(lat1 + lat2, 2)))


def offset_bearing(lat, lng, bearing_deg, distance):
    b = math.radians(bearing_deg)
    return offset(lat, lng, math.cos(b) * distance, math.sin(b) * distance)


def grid_info(lat, lng, spacing):
    """AP_Terrain::calculate_grid_info: the block (SW corner, indices) and place in it."""
    lat_deg = c_div(lat - 9999999 if lat < 0 else lat, 10000000)
    lon_deg = c_div(lng - 9999999 if lng < 0 else lng, 10000000)
    ref_lat, ref_lng = lat_deg * 10000000, lon_deg * 10000000
    north, east = distance_ne(ref_lat, ref_lng, lat, lng)
    idx_x, idx_y = int(north / spacing), int(east / spacing)
    gx, gy = idx_x // BLOCK_SPACING_X, idx_y // BLOCK_SPACING_Y
    grid_lat, grid_lon = offset(ref_lat, ref_lng, float(gx * BLOCK_SPACING_X * spacing),
                                float(gy * BLOCK_SPACING_Y * spacing))
    return dict(lat_degrees=lat_deg, lon_degrees=lon_deg, grid_lat=grid_lat, grid_lon=grid_lon,
                grid_idx_x=gx, grid_idx_y=gy, idx_x=idx_x % BLOCK_SPACING_X,
                idx_y=idx_y % BLOCK_SPACING_Y, frac_x=(north - idx_x * spacing) / spacing,
                frac_y=(east - idx_y * spacing) / spacing)


def point_location(block, x, y, spacing):
    """(lat, lon) degrees that height[x][y] of ``block`` stands for: the point whose
    get_distance_NE from the block's degree reference is ((gx*24+x)*s, (gy*28+y)*s)."""
    ref_lat, ref_lng = block["lat_degrees"] * 1e7, block["lon_degrees"] * 1e7
    north = (block["grid_idx_x"] * BLOCK_SPACING_X + x) * spacing
    east = (block["grid_idx_y"] * BLOCK_SPACING_Y + y) * spacing
    lat = ref_lat + north / LSF
    # longitude_scale at the mean latitude, as get_distance_NE takes it
    lng = ref_lng + east / (LSF * longitude_scale((ref_lat + lat) / 2))
    return lat * 1e-7, lng * 1e-7


def bitcount(b):
    return bin(b).count("1")


class Block:
    """One grid_cache entry; a new one starts empty and valid (no disk to wait for)."""

    def __init__(self, info=None, spacing=0, now_ms=0):
        info = info or {}
        self.lat, self.lon = info.get("grid_lat", 0), info.get("grid_lon", 0)
        self.spacing = spacing
        self.info = info
        self.bitmap = 0
        self.height = [[0] * BLOCK_SIZE_Y for _ in range(BLOCK_SIZE_X)]
        self.valid = bool(info)  # GRID_CACHE_INVALID until first used
        self.last_access_ms = now_ms


class Terrain:
    """AP_Terrain for one ground station link; see the module text."""

    def __init__(self, mav, out, spacing=100, always=False, check=None, log=None):
        self.mav = mav
        self.out = out
        self.spacing = spacing
        self.always = always
        self.check = check
        self.log = log or (lambda text: None)
        self.cache = [Block() for _ in range(CACHE_SIZE)]
        self.active = False
        self.now_ms = 0
        self.last_request_ms = 0
        self.home_loc = (0, 0)
        self.home_height = 0.0
        self.have_home_height = False
        self.have_current_loc_height = False
        self.last_current_loc_height = 0.0
        self.next_mission_index = 0
        self.next_mission_pos = 0
        self.mission_signature = None

    # -- what the mission asks for ------------------------------------------------------------

    @staticmethod
    def mission_has_terrain(items):
        """AP_Mission::contains_terrain_alt_items: an item after home in a terrain frame."""
        return any(it["frame"] in TERRAIN_FRAMES for it in items[1:])

    def activate(self, items):
        """On with --terrain-request, or from the first terrain-frame mission on."""
        if not self.active and (self.always or self.mission_has_terrain(items)):
            self.active = True
            self.log("terrain: on (spacing %d m)" % self.spacing)
        return self.active

    # -- the cache (TerrainUtil.cpp, AP_Terrain.cpp) -----------------------------------------

    def find_grid_cache(self, info):
        oldest = 0
        for i, b in enumerate(self.cache):
            if b.lat == info["grid_lat"] and b.lon == info["grid_lon"] and \
                    b.spacing == self.spacing:
                b.last_access_ms = self.now_ms
                return b
            if b.last_access_ms < self.cache[oldest].last_access_ms:
                oldest = i
        self.cache[oldest] = Block(info, self.spacing, self.now_ms)
        return self.cache[oldest]

    def height_amsl(self, lat, lng):
        if (lat, lng) == self.home_loc and self.have_home_height:
            return self.home_height
        info = grid_info(lat, lng, self.spacing)
        b = self.find_grid_cache(info)
        x, y = info["idx_x"], info["idx_y"]
        for dx, dy in ((0, 0), (0, 1), (1, 0), (1, 1)):
            bit = (y + dy) // GRID_MAVLINK_SIZE + BLOCK_MUL_Y * ((x + dx) // GRID_MAVLINK_SIZE)
            if not b.bitmap >> bit & 1:
                return None
        fx, fy = info["frac_x"], info["frac_y"]
        h = b.height
        avg1 = (1 - fx) * h[x][y] + fx * h[x + 1][y]
        avg2 = (1 - fx) * h[x][y + 1] + fx * h[x + 1][y + 1]
        return (1 - fy) * avg1 + fy * avg2

    def statistics(self):
        """AP_Terrain::get_statistics: (pending, loaded) 4x4 grids of the cached blocks."""
        pending = loaded = 0
        for b in self.cache:
            if b.spacing != self.spacing or not b.valid:
                continue
            n = bitcount(b.bitmap)
            pending += BITS - n
            loaded += n
        return pending, loaded

    # -- the 10 Hz update ---------------------------------------------------------------------

    def update(self, now_ms, position, home, items):
        """AP_Terrain::update: home and current heights, the mission walk, the 3x3 tiles.
        ``position`` and ``home`` are (lat, lon) deg*1e7 or None when unknown."""
        self.now_ms = now_ms
        if not self.activate(items):
            return
        if home is not None:
            h = self.height_amsl(*home)
            if h is not None and home != self.home_loc:
                self.home_loc, self.home_height, self.have_home_height = home, h, True
        here = self.height_amsl(*position) if position is not None else None
        if here is not None:
            self.have_current_loc_height, self.last_current_loc_height = True, here
        self._update_mission(position is not None, items)
        if position is not None:
            for x in (-1, 0, 1):  # update_surrounding_tiles
                for y in (-1, 0, 1):
                    self.height_amsl(*offset(*position, x * BLOCK_SIZE_X * 0.7 * self.spacing,
                                             y * BLOCK_SIZE_Y * 0.7 * self.spacing))
        self._publish()

    def _update_mission(self, gps_fix, items):
        """TerrainMission.cpp update_mission_data: 5 points per waypoint (the waypoint last,
        four 10 spacings away at 45, 135, 225, 315 degrees), waiting while data is pending."""
        signature = tuple((it["command"], it["x"], it["y"]) for it in items)
        if signature != self.mission_signature:
            self.mission_signature = signature
            self.next_mission_index, self.next_mission_pos = 1, 0
        if self.next_mission_index == 0:
            return
        if self.statistics()[0] and gps_fix:
            return
        for _ in range(20):
            while True:
                if self.next_mission_index >= len(items):
                    self.next_mission_index = self.next_mission_pos = 0
                    return
                it = items[self.next_mission_index]
                if it["command"] in (NAV_WAYPOINT, NAV_SPLINE_WAYPOINT) and \
                        (it["x"] != 0 or it["y"] != 0):
                    break
                self.next_mission_index += 1
            lat, lng = it["x"], it["y"]
            if self.next_mission_pos != 4:
                lat, lng = offset_bearing(lat, lng, 45 + 90 * self.next_mission_pos,
                                          self.spacing * 10)
            if self.height_amsl(lat, lng) is None:
                return
            self.next_mission_pos += 1
            if self.next_mission_pos == 5:
                self.next_mission_index += 1
                self.next_mission_pos = 0

    # -- the stream (TerrainGCS.cpp) ----------------------------------------------------------

    def stream(self, now_ms, position, rel_alt_m):
        """AP_Terrain::send_request on SRn_EXTRA3: a TERRAIN_REPORT, then at most one
        TERRAIN_REQUEST: the current block, the 3x3 around, any other cached block, each
        asked for its missing 4x4 grids; nothing before 2 s since the last request."""
        self.now_ms = now_ms
        if not self.active or position is None:
            return
        self.send_report(position, True, rel_alt_m)
        if now_ms - self.last_request_ms < REQUEST_INTERVAL_MS:
            return
        here = self.find_grid_cache(grid_info(*position, self.spacing))
        if self._request_missing(here):
            return
        for x in (-1, 0, 1):
            for y in (-1, 0, 1):
                loc2 = offset(*position, x * BLOCK_SIZE_X * 0.7 * self.spacing,
                              y * BLOCK_SIZE_Y * 0.7 * self.spacing)
                if self._request_missing(self.find_grid_cache(grid_info(*loc2, self.spacing))):
                    return
        for b in list(self.cache):
            if b.valid and self._request_missing(b):
                return
        self._request_missing(self.find_grid_cache(grid_info(*position, self.spacing)))

    def _request_missing(self, b):
        if b.spacing != self.spacing or b.bitmap & BITMAP_MASK == BITMAP_MASK:
            return False
        mask = BITMAP_MASK & ~b.bitmap
        self.out.send(self.mav.terrain_request_encode(b.lat, b.lon, self.spacing, mask))
        self.last_request_ms = self.now_ms
        self.log("terrain: TERRAIN_REQUEST %d,%d mask %014x" % (b.lat, b.lon, mask))
        if self.check is not None:
            self.check.request(self.now_ms, b.lat, b.lon, self.spacing, mask)
        return True

    def send_report(self, loc, extrapolate, rel_alt_m, position_known=True):
        """AP_Terrain::send_terrain_report for ``loc`` (lat, lon deg*1e7)."""
        terrain_height = home_terrain = 0.0
        spacing = 0
        home = self.height_amsl(*self.home_loc) if self.have_home_height else None
        here = self.height_amsl(*loc) if home is not None else None
        if position_known and home is not None and here is not None:
            spacing, terrain_height, home_terrain = self.spacing, here, home
        elif extrapolate and self.have_current_loc_height:
            terrain_height = self.last_current_loc_height
        pending, loaded = self.statistics()
        if spacing == 0 and not (extrapolate and self.have_current_loc_height):
            current = 0.0
        else:
            current = rel_alt_m
        current += home_terrain - terrain_height
        self.out.send(self.mav.terrain_report_encode(loc[0], loc[1], spacing, terrain_height,
                                                     current, pending, loaded))
        if self.check is not None:
            self.check.report()

    # -- messages in --------------------------------------------------------------------------

    def handle(self, msg, now_ms, position, home, items, rel_alt_m):
        kind = msg.get_type()
        if not self.active or kind not in ("TERRAIN_DATA", "TERRAIN_CHECK"):
            return
        self.now_ms = now_ms
        if kind == "TERRAIN_CHECK":
            # handle_terrain_check: a report for that point, not extrapolated
            self.send_report((msg.lat, msg.lon), False, rel_alt_m, position is not None)
            return
        block = None
        for b in self.cache:  # handle_terrain_data
            if b.lat == msg.lat and b.lon == msg.lon and b.spacing == msg.grid_spacing and \
                    self.spacing == msg.grid_spacing and msg.gridbit < BITS:
                block = b
                break
        points = None
        if block is not None:
            x0 = msg.gridbit // BLOCK_MUL_Y * GRID_MAVLINK_SIZE
            y0 = msg.gridbit % BLOCK_MUL_Y * GRID_MAVLINK_SIZE
            points = []
            for i in range(GRID_MAVLINK_SIZE * GRID_MAVLINK_SIZE):
                x, y = x0 + i // GRID_MAVLINK_SIZE, y0 + i % GRID_MAVLINK_SIZE
                block.height[x][y] = msg.data[i]
                points.append(point_location(block.info, x, y, self.spacing))
            block.bitmap |= 1 << msg.gridbit
        if self.check is not None:
            self.check.data(msg, points)
        if block is not None:
            self.update(now_ms, position, home, items)  # as handle_terrain_data ends

    # -- arming -------------------------------------------------------------------------------

    def pre_arm_failure(self, items):
        """AP_Arming::terrain_checks -> AP_Terrain::pre_arm_checks, for a mission with terrain
        items (terrain_database_required): the text, or None when armable."""
        if not self.mission_has_terrain(items):
            return None
        if not self.active:
            return "waiting for terrain data"
        pending, _ = self.statistics()
        if pending or not self.have_current_loc_height or not self.have_home_height or \
                self.next_mission_index != 0:
            return "waiting for terrain data"
        return None

    def _publish(self):
        if self.check is not None:
            pending, loaded = self.statistics()
            self.check.set_state(pending=pending, loaded=loaded,
                                 have_home_height=self.have_home_height,
                                 have_current_loc_height=self.have_current_loc_height,
                                 mission_walk_done=self.next_mission_index == 0,
                                 cached_blocks=[dict(lat=b.lat, lon=b.lon, bits=bitcount(b.bitmap))
                                                for b in self.cache if b.valid])
