//! ArduPilot's terrain grid: where each height of a TERRAIN_DATA stands
//! (`libraries/AP_Terrain`, `libraries/AP_Common/Location.cpp`; docs/mavlink.md, "Terrain
//! from mavplan", gives the layout with its sources). Both directions are here: the ground
//! station's (a requested block's place and its points) and the vehicle's
//! ([`grid_info`], `calculate_grid_info`), so tests and checks can play the vehicle.

/// Points per side of the sub-block one TERRAIN_DATA carries (`TERRAIN_GRID_MAVLINK_SIZE`).
pub const GRID_MAVLINK_SIZE: u32 = 4;
/// Sub-blocks per grid block northwards (`TERRAIN_GRID_BLOCK_MUL_X`).
pub const BLOCK_MUL_X: u32 = 7;
/// Sub-blocks per grid block eastwards (`TERRAIN_GRID_BLOCK_MUL_Y`).
pub const BLOCK_MUL_Y: u32 = 8;
/// Sub-blocks in a grid block: the bits of a request's mask.
pub const BLOCK_BITS: u32 = BLOCK_MUL_X * BLOCK_MUL_Y;
/// Grid steps between block corners northwards (`TERRAIN_GRID_BLOCK_SPACING_X` =
/// (MUL_X − 1)·4 = 24: of a block's 28 rows, the top 4 are the next block's bottom 4).
pub const BLOCK_SPACING_X: u32 = (BLOCK_MUL_X - 1) * GRID_MAVLINK_SIZE;
/// Grid steps between block corners eastwards (`TERRAIN_GRID_BLOCK_SPACING_Y` = 28 of 32).
pub const BLOCK_SPACING_Y: u32 = (BLOCK_MUL_Y - 1) * GRID_MAVLINK_SIZE;
/// Metres per 1e-7 degree of latitude (`LOCATION_SCALING_FACTOR`, AP_Math/location.h).
pub const LOCATION_SCALING_FACTOR: f64 = 0.011131884502145034;
/// Its inverse as ArduPilot writes it (`LOCATION_SCALING_FACTOR_INV`).
pub const LOCATION_SCALING_FACTOR_INV: f64 = 89.83204953368922;

/// ArduPilot's `Location::longitude_scale`: cos(latitude), at least 0.01.
pub fn longitude_scale(lat_e7: i32) -> f64 {
    (f64::from(lat_e7) * 1e-7).to_radians().cos().max(0.01)
}

/// ArduPilot's `Location::offset_latlng`: move `north_m`, `east_m` from a position in 1e-7
/// degrees, truncating each step to whole units as its integer casts do.
pub fn offset_latlng(lat_e7: i32, lng_e7: i32, north_m: f64, east_m: f64) -> (i32, i32) {
    let dlat = (north_m * LOCATION_SCALING_FACTOR_INV) as i32;
    let dlng = ((east_m * LOCATION_SCALING_FACTOR_INV) / longitude_scale(lat_e7 + dlat / 2)) as i64;
    let mut lat = i64::from(lat_e7) + i64::from(dlat);
    // limit_lattitude, then wrap_longitude.
    if lat > 900_000_000 {
        lat = 1_800_000_000 - lat;
    } else if lat < -900_000_000 {
        lat = -(1_800_000_000 + lat);
    }
    let mut lng = dlng + i64::from(lng_e7);
    if lng > 1_800_000_000 {
        lng -= 3_600_000_000;
    } else if lng < -1_800_000_000 {
        lng += 3_600_000_000;
    }
    (lat as i32, lng as i32)
}

/// The whole degree (in 1e-7 units) below a coordinate, as `calculate_grid_info` rounds it.
pub fn degree_floor_e7(v_e7: i32) -> i32 {
    let v = i64::from(v_e7);
    ((if v < 0 { v - 9_999_999 } else { v }) / 10_000_000 * 10_000_000) as i32
}

/// A grid block as the vehicle names it in TERRAIN_REQUEST and TERRAIN_DATA.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Block {
    /// South-west corner, latitude in 1e-7 degrees.
    pub lat_e7: i32,
    /// South-west corner, longitude in 1e-7 degrees.
    pub lon_e7: i32,
    /// Metres between grid points.
    pub spacing: u16,
}

/// Where a block sits: its degree corner and its index north (`gx`) and east (`gy`) in that
/// degree's grid of blocks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Place {
    /// The degree corner's latitude, 1e-7 degrees.
    pub ref_lat_e7: i32,
    /// The degree corner's longitude, 1e-7 degrees.
    pub ref_lon_e7: i32,
    /// Blocks north of the degree corner.
    pub gx: u32,
    /// Blocks east of the degree corner.
    pub gy: u32,
}

/// Why part of a request was not served.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Refusal {
    /// A point of the sub-block is outside the height model (or its height does not fit the
    /// message's int16 metres).
    Outside,
    /// Grid spacing 0.
    Spacing,
    /// The corner's latitude or longitude is beyond ±90° / ±180°.
    Corner,
    /// The corner is not one of the vehicle's block corners for that spacing.
    OffGrid,
    /// Mask bits beyond the 56 sub-blocks.
    Bits,
}

/// Where block `b` sits in its degree's grid, or why it is no block of the vehicle's.
///
/// The corner is `ref.offset(24·gx·s, 28·gy·s)` of a degree corner `ref` (`calculate_grid_info`);
/// `gx`, `gy` are recovered by rounding and the corner recomputed with [`offset_latlng`]. It
/// must come out within 4 units plus 1e-6 of the offset: ArduPilot boards compute it in
/// single precision. The degree below the corner is tried first, then the one below that
/// (a corner rounded just past a degree line).
pub fn place(b: Block) -> Result<Place, Refusal> {
    if b.spacing == 0 {
        return Err(Refusal::Spacing);
    }
    if !(-900_000_000..=900_000_000).contains(&b.lat_e7)
        || !(-1_800_000_000..=1_800_000_000).contains(&b.lon_e7)
    {
        return Err(Refusal::Corner);
    }
    let s = f64::from(b.spacing);
    let close = |got: i32, want: i32, from: i32| {
        let d = (i64::from(got) - i64::from(want)).abs() as f64;
        d <= 4.0 + 1e-6 * (i64::from(want) - i64::from(from)).abs() as f64
    };
    for dlat in [0, 10_000_000] {
        for dlon in [0, 10_000_000] {
            let ref_lat = degree_floor_e7(b.lat_e7) - dlat;
            let ref_lon = degree_floor_e7(b.lon_e7) - dlon;
            if ref_lat < -900_000_000 || ref_lon < -1_800_000_000 {
                continue;
            }
            let north = f64::from(b.lat_e7 - ref_lat) * LOCATION_SCALING_FACTOR;
            let gx = (north / (f64::from(BLOCK_SPACING_X) * s)).round();
            if !(0.0..1e6).contains(&gx) {
                continue;
            }
            let north_m = gx * f64::from(BLOCK_SPACING_X) * s;
            let dlat_c = (north_m * LOCATION_SCALING_FACTOR_INV) as i32;
            let east = f64::from(b.lon_e7 - ref_lon)
                * LOCATION_SCALING_FACTOR
                * longitude_scale(ref_lat + dlat_c / 2);
            let gy = (east / (f64::from(BLOCK_SPACING_Y) * s)).round();
            if !(0.0..1e6).contains(&gy) {
                continue;
            }
            let east_m = gy * f64::from(BLOCK_SPACING_Y) * s;
            let (lat, lon) = offset_latlng(ref_lat, ref_lon, north_m, east_m);
            if close(lat, b.lat_e7, ref_lat) && close(lon, b.lon_e7, ref_lon) {
                return Ok(Place {
                    ref_lat_e7: ref_lat,
                    ref_lon_e7: ref_lon,
                    gx: gx as u32,
                    gy: gy as u32,
                });
            }
        }
    }
    Err(Refusal::OffGrid)
}

/// The latitude and longitude (degrees) of grid point (`x` north, `y` east) of the block at
/// `p` with spacing `spacing`: the place whose `get_distance_NE` from the degree corner is
/// ((24·gx + x)·s, (28·gy + y)·s), that function inverted (its mid-latitude is the integer
/// mean of the two latitudes, as ArduPilot's). `None` beyond a pole.
pub fn point_latlon(p: Place, spacing: u16, x: u32, y: u32) -> Option<(f64, f64)> {
    let s = f64::from(spacing);
    let north = f64::from(p.gx * BLOCK_SPACING_X + x) * s;
    let east = f64::from(p.gy * BLOCK_SPACING_Y + y) * s;
    let lat_e7 = f64::from(p.ref_lat_e7) + north / LOCATION_SCALING_FACTOR;
    if lat_e7 > 900_000_000.0 {
        return None;
    }
    let mid = ((i64::from(p.ref_lat_e7) + lat_e7.round() as i64) / 2) as i32;
    let lon_e7 = f64::from(p.ref_lon_e7) + east / (LOCATION_SCALING_FACTOR * longitude_scale(mid));
    let mut lon = lon_e7 * 1e-7;
    if lon >= 180.0 {
        lon -= 360.0;
    }
    Some((lat_e7 * 1e-7, lon))
}

/// The grid point (x north, y east) within its block of `data[i]` of TERRAIN_DATA gridbit
/// `bit` (`AP_Terrain::handle_terrain_data`).
pub fn data_point(bit: u8, i: usize) -> (u32, u32) {
    let b = u32::from(bit);
    let i = i as u32;
    (
        (b / BLOCK_MUL_Y) * GRID_MAVLINK_SIZE + i / GRID_MAVLINK_SIZE,
        (b % BLOCK_MUL_Y) * GRID_MAVLINK_SIZE + i % GRID_MAVLINK_SIZE,
    )
}

/// What the vehicle's `calculate_grid_info` makes of a location: the block it falls in and
/// the grid square within it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridInfo {
    /// The block (its corner as the vehicle computes it, and the spacing).
    pub block: Block,
    /// Grid square north within the block (0..=23).
    pub idx_x: u32,
    /// Grid square east within the block (0..=27).
    pub idx_y: u32,
    /// Fraction of the square north (0..1).
    pub frac_x: f64,
    /// Fraction of the square east (0..1).
    pub frac_y: f64,
}

/// ArduPilot's `AP_Terrain::calculate_grid_info` (in double precision) for a location in
/// 1e-7 degrees and a spacing in metres; `None` for spacing 0.
pub fn grid_info(lat_e7: i32, lon_e7: i32, spacing: u16) -> Option<GridInfo> {
    if spacing == 0 {
        return None;
    }
    let s = f64::from(spacing);
    let ref_lat = degree_floor_e7(lat_e7);
    let ref_lon = degree_floor_e7(lon_e7);
    // Location::get_distance_NE(ref, loc); diff_longitude is a plain difference here.
    let north = f64::from(lat_e7 - ref_lat) * LOCATION_SCALING_FACTOR;
    let mid = ((i64::from(ref_lat) + i64::from(lat_e7)) / 2) as i32;
    let east = (i64::from(lon_e7) - i64::from(ref_lon)) as f64
        * LOCATION_SCALING_FACTOR
        * longitude_scale(mid);
    let ix = (north / s) as u32;
    let iy = (east / s) as u32;
    let gx = ix / BLOCK_SPACING_X;
    let gy = iy / BLOCK_SPACING_Y;
    let (lat, lon) = offset_latlng(
        ref_lat,
        ref_lon,
        f64::from(gx * BLOCK_SPACING_X) * s,
        f64::from(gy * BLOCK_SPACING_Y) * s,
    );
    Some(GridInfo {
        block: Block {
            lat_e7: lat,
            lon_e7: lon,
            spacing,
        },
        idx_x: ix % BLOCK_SPACING_X,
        idx_y: iy % BLOCK_SPACING_Y,
        frac_x: (north - f64::from(ix) * s) / s,
        frac_y: (east - f64::from(iy) * s) / s,
    })
}

/// The gridbit of the sub-block holding point (`x` north, `y` east) of a block
/// (`AP_Terrain::grid_bitnum`).
pub fn grid_bitnum(x: u32, y: u32) -> u8 {
    ((y / GRID_MAVLINK_SIZE) + BLOCK_MUL_Y * (x / GRID_MAVLINK_SIZE)) as u8
}
