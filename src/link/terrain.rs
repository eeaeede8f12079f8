//! Serving the vehicle's terrain requests from the mission's own height model (sans IO).
//!
//! An ArduPilot vehicle flying heights above the ground asks its ground station for terrain
//! with TERRAIN_REQUEST: a grid block's south-west corner, its spacing and a 56-bit mask of
//! 4 × 4 sub-blocks; each sub-block is answered by one TERRAIN_DATA. The layout is
//! ArduPilot's own (`libraries/AP_Terrain`, docs/mavlink.md "Terrain from mavplan"): blocks
//! are anchored at whole degrees, and grid point (x, y) of block (gx, gy) is the place whose
//! `Location::get_distance_NE` from the degree corner is ((24·gx + x)·s, (28·gy + y)·s) metres
//! north and east (a block is 28 × 32 points; neighbours share a row or column of sub-blocks). The [`TerrainServer`] inverts that exactly, asks a [`HeightSource`] for the
//! height there and rounds it to the metre. A sub-block with any point the model does not
//! cover is not sent (nothing is invented); the server records it. Sends are paced by a token
//! bucket, which also bounds the work done per message or tick.

use std::collections::{HashMap, VecDeque};
use std::sync::Arc;
use std::time::Instant;

use mavlink::dialects::common::{
    MavMessage, TERRAIN_DATA_DATA, TERRAIN_REPORT_DATA, TERRAIN_REQUEST_DATA,
};

pub use crate::terrain::ardupilot::grid::*;
use crate::terrain::ardupilot::served_height;

/// Heights of the ground for the terrain server: the bridge from a mission's height model,
/// given where it is in the world.
pub trait HeightSource: Send + Sync {
    /// The ground's height above mean sea level in metres at `lat_deg`, `lon_deg` (WGS-84
    /// degrees), or `None` where the model has no height (outside it, a void).
    fn height_amsl(&self, lat_deg: f64, lon_deg: f64) -> Option<f64>;
}

const MASK_56: u64 = (1 << BLOCK_BITS) - 1;
/// Refused blocks remembered for the report; beyond them refusals are still counted.
const MAX_RECORDED: usize = 1024;

/// A request (or the part of one) that was not served.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Refused {
    /// The block asked for.
    pub block: Block,
    /// The sub-blocks not served (every request for the block, OR-ed together).
    pub bits: u64,
    /// Why.
    pub why: Refusal,
}

/// The vehicle's last TERRAIN_REPORT.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleReport {
    /// Where it reports, 1e-7 degrees.
    pub lat_e7: i32,
    /// Where it reports, 1e-7 degrees.
    pub lon_e7: i32,
    /// Its grid spacing; 0 when it has no terrain there.
    pub spacing: u16,
    /// The terrain's height there (AMSL, metres).
    pub terrain_height_m: f32,
    /// Its height above that terrain, metres.
    pub current_height_m: f32,
    /// Sub-blocks it still waits for.
    pub pending: u16,
    /// Sub-blocks it holds.
    pub loaded: u16,
}

/// What the terrain server did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TerrainStats {
    /// TERRAIN_REQUESTs heard.
    pub requests: u64,
    /// TERRAIN_DATA sent (a sub-block asked for again is sent again).
    pub blocks_sent: u64,
    /// Distinct sub-blocks refused because the model does not cover them.
    pub blocks_refused: u64,
    /// Requests with a part that is no request at all (spacing 0, a corner off the grid or
    /// beyond the poles, bits beyond 56).
    pub invalid_requests: u64,
    /// TERRAIN_CHECKs answered.
    pub checks: u64,
    /// The vehicle's last TERRAIN_REPORT.
    pub report: Option<VehicleReport>,
    /// What was not served, by block (at most 1024 blocks are remembered).
    pub refused: Vec<Refused>,
}

impl TerrainStats {
    /// Whether the vehicle asked for anything or reported its terrain.
    pub fn asked(&self) -> bool {
        self.requests > 0 || self.checks > 0 || self.report.is_some()
    }

    /// One line for the operator: "served N terrain blocks, M refused (outside the DEM); the
    /// vehicle reports P pending, L loaded".
    pub fn summary(&self) -> String {
        let mut s = format!(
            "served {} terrain blocks, {} refused (outside the DEM)",
            self.blocks_sent, self.blocks_refused
        );
        if self.invalid_requests > 0 {
            s.push_str(&format!(
                ", {} invalid requests ignored",
                self.invalid_requests
            ));
        }
        match &self.report {
            Some(r) => s.push_str(&format!(
                "; the vehicle reports {} pending, {} loaded",
                r.pending, r.loaded
            )),
            None => s.push_str("; no TERRAIN_REPORT from the vehicle"),
        }
        s
    }
}

/// How fast the server sends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainOptions {
    /// Sub-blocks sent per second at most (default 50: 2.8 kB/s, half a 57,600-baud radio,
    /// so a whole block of 56 goes in about a second, before ArduPilot asks again after 2 s).
    pub rate_per_s: f64,
    /// Sub-blocks sent at once at most after a pause (default 8).
    pub burst: u32,
}

impl Default for TerrainOptions {
    fn default() -> Self {
        TerrainOptions {
            rate_per_s: 50.0,
            burst: 8,
        }
    }
}

/// The bytes of one TERRAIN_DATA on the wire: its 43-byte payload and MAVLink 2's 12 bytes of
/// header and checksum.
const TERRAIN_DATA_FRAME_BYTES: f64 = 55.0;

impl TerrainOptions {
    /// The pacing for a link: on a serial line half of what its baud rate carries (10 bits a
    /// byte), so that the mission protocol and the telemetry keep the other half; on UDP and
    /// TCP a whole block (56 sub-blocks) at once and 2,000 a second, which a loopback or a
    /// network takes without loss (a 5 km route's blocks in well under a second).
    pub fn for_link(scheme: super::connection::Scheme, url: &str) -> TerrainOptions {
        use super::connection::Scheme;
        match scheme {
            Scheme::Serial => {
                let baud = url
                    .rsplit(':')
                    .next()
                    .and_then(|b| b.parse::<f64>().ok())
                    .filter(|b| b.is_finite() && *b > 0.0)
                    .unwrap_or(57_600.0);
                TerrainOptions {
                    rate_per_s: (0.5 * baud / 10.0 / TERRAIN_DATA_FRAME_BYTES).max(1.0),
                    burst: 8,
                }
            }
            _ => TerrainOptions {
                rate_per_s: 2000.0,
                burst: 56,
            },
        }
    }
}

/// What the server asks its driver to do.
// Nearly every answer is a send: boxing the message would only add an allocation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub enum Served {
    /// Send this message to the vehicle.
    Send(MavMessage),
    /// A line for the operator (the first request, the first refusal).
    Note(String),
}

/// A block waiting to be sent, with the sub-blocks still to go.
#[derive(Debug)]
struct Pending {
    block: Block,
    place: Place,
    bits: u64,
}

/// The terrain server; see the module documentation.
pub struct TerrainServer {
    source: Arc<dyn HeightSource>,
    opts: TerrainOptions,
    queue: VecDeque<Pending>,
    tokens: f64,
    refilled: Option<Instant>,
    stats: TerrainStats,
    refused: HashMap<(Block, Refusal), u64>,
    noted_refusal: bool,
    /// The spacing of the last valid request.
    spacing: Option<u16>,
}

impl std::fmt::Debug for TerrainServer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TerrainServer")
            .field("opts", &self.opts)
            .field("queue", &self.queue)
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

impl TerrainServer {
    /// A server answering from `source`, paced by `opts`.
    pub fn new(source: Arc<dyn HeightSource>, opts: TerrainOptions) -> Self {
        TerrainServer {
            source,
            opts,
            queue: VecDeque::new(),
            tokens: f64::from(opts.burst.max(1)),
            refilled: None,
            stats: TerrainStats::default(),
            refused: HashMap::new(),
            noted_refusal: false,
            spacing: None,
        }
    }

    /// What it did so far.
    pub fn stats(&self) -> TerrainStats {
        let mut stats = self.stats.clone();
        let mut refused: Vec<Refused> = self
            .refused
            .iter()
            .map(|(&(block, why), &bits)| Refused { block, bits, why })
            .collect();
        refused.sort_by_key(|r| (r.block, r.why as u8));
        stats.refused = refused;
        stats
    }

    /// Sub-blocks waiting to be sent.
    pub fn queued(&self) -> u32 {
        self.queue.iter().map(|p| p.bits.count_ones()).sum()
    }

    /// A message from the vehicle at `now`: TERRAIN_REQUEST is queued (a block already queued
    /// gets exactly the bits asked for now), TERRAIN_CHECK answered with a TERRAIN_REPORT of
    /// the model's height, TERRAIN_REPORT noted; then whatever the pacing allows is sent.
    pub fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Vec<Served> {
        let mut out = Vec::new();
        match msg {
            MavMessage::TERRAIN_REQUEST(r) => out.extend(self.on_request(r)),
            MavMessage::TERRAIN_CHECK(c) => {
                self.stats.checks += 1;
                let h = self
                    .source
                    .height_amsl(f64::from(c.lat) * 1e-7, f64::from(c.lon) * 1e-7)
                    .filter(|h| h.is_finite());
                // Spacing 0 says "no terrain here" (the message's definition); current_height
                // is the vehicle's to know.
                out.push(Served::Send(MavMessage::TERRAIN_REPORT(
                    TERRAIN_REPORT_DATA {
                        lat: c.lat,
                        lon: c.lon,
                        terrain_height: h.unwrap_or(0.0) as f32,
                        current_height: 0.0,
                        spacing: if h.is_some() { self.spacing() } else { 0 },
                        pending: 0,
                        loaded: 0,
                    },
                )));
            }
            MavMessage::TERRAIN_REPORT(r) => {
                self.stats.report = Some(VehicleReport {
                    lat_e7: r.lat,
                    lon_e7: r.lon,
                    spacing: r.spacing,
                    terrain_height_m: r.terrain_height,
                    current_height_m: r.current_height,
                    pending: r.pending,
                    loaded: r.loaded,
                });
            }
            _ => return out,
        }
        out.extend(self.on_tick(now));
        out
    }

    /// The spacing the vehicle last asked for (ArduPilot's TERRAIN_SPACING default, 100 m,
    /// before any request).
    fn spacing(&self) -> u16 {
        self.spacing.unwrap_or(100)
    }

    fn on_request(&mut self, r: &TERRAIN_REQUEST_DATA) -> Vec<Served> {
        let mut out = Vec::new();
        self.stats.requests += 1;
        if self.stats.requests == 1 {
            out.push(Served::Note(
                "the vehicle asks for terrain: serving it from the mission's terrain model"
                    .to_string(),
            ));
        }
        let block = Block {
            lat_e7: r.lat,
            lon_e7: r.lon,
            spacing: r.grid_spacing,
        };
        let beyond = r.mask & !MASK_56;
        if beyond != 0 {
            self.stats.invalid_requests += 1;
            self.record(block, beyond, Refusal::Bits);
        }
        let bits = r.mask & MASK_56;
        let place = match place(block) {
            Ok(p) => p,
            Err(why) => {
                if beyond == 0 {
                    self.stats.invalid_requests += 1;
                }
                self.record(block, bits, why);
                return out;
            }
        };
        self.spacing = Some(block.spacing);
        match self.queue.iter_mut().find(|p| p.block == block) {
            // ArduPilot asks again for what it still lacks: only that is owed now.
            Some(p) => p.bits = bits,
            None if bits != 0 => self.queue.push_back(Pending { block, place, bits }),
            None => {}
        }
        self.queue.retain(|p| p.bits != 0);
        out
    }

    /// Remember that `bits` of `block` were not served for `why`; count new refusals.
    fn record(&mut self, block: Block, bits: u64, why: Refusal) {
        if bits == 0 && why == Refusal::Outside {
            return;
        }
        let full = self.refused.len() >= MAX_RECORDED;
        let new_bits = match self.refused.get_mut(&(block, why)) {
            Some(had) => {
                let new = bits & !*had;
                *had |= bits;
                new
            }
            None if !full => {
                self.refused.insert((block, why), bits);
                bits
            }
            None => bits,
        };
        if why == Refusal::Outside {
            self.stats.blocks_refused += u64::from(new_bits.count_ones());
        }
    }

    /// When the next sub-block may go, if any waits.
    pub fn deadline(&self) -> Option<Instant> {
        if self.queue.is_empty() {
            return None;
        }
        let last = self.refilled?;
        if self.tokens >= 1.0 {
            return Some(last);
        }
        // At least a microsecond: a wait that rounds to nothing would be a tick that refills
        // nothing, again and again (the terrain fuzzer found that livelock).
        let wait = std::time::Duration::from_secs_f64(((1.0 - self.tokens) / self.rate()).min(1e6));
        Some(last + wait.max(std::time::Duration::from_micros(1)))
    }

    fn rate(&self) -> f64 {
        if self.opts.rate_per_s.is_finite() && self.opts.rate_per_s > 0.0 {
            self.opts.rate_per_s
        } else {
            TerrainOptions::default().rate_per_s
        }
    }

    /// The clock reached `now`: send what the pacing allows (at most `burst` sub-blocks).
    pub fn on_tick(&mut self, now: Instant) -> Vec<Served> {
        let burst = f64::from(self.opts.burst.max(1));
        if let Some(last) = self.refilled {
            let dt = now.saturating_duration_since(last).as_secs_f64();
            self.tokens = (self.tokens + dt * self.rate()).min(burst);
        }
        self.refilled = Some(now);
        let mut out = Vec::new();
        while self.tokens >= 1.0 {
            let Some(front) = self.queue.front_mut() else {
                break;
            };
            let bit = front.bits.trailing_zeros() as u8;
            front.bits &= !(1u64 << bit);
            let (block, place) = (front.block, front.place);
            if front.bits == 0 {
                self.queue.pop_front();
            }
            // A refused sub-block costs its lookups but sends nothing: it spends a token too,
            // so that a request outside the model cannot make one call do unbounded work.
            self.tokens -= 1.0;
            match self.sub_block(block, place, bit) {
                Some(data) => {
                    self.stats.blocks_sent += 1;
                    out.push(Served::Send(MavMessage::TERRAIN_DATA(TERRAIN_DATA_DATA {
                        lat: block.lat_e7,
                        lon: block.lon_e7,
                        grid_spacing: block.spacing,
                        data,
                        gridbit: bit,
                    })));
                }
                None => {
                    self.record(block, 1u64 << bit, Refusal::Outside);
                    if !self.noted_refusal {
                        self.noted_refusal = true;
                        out.push(Served::Note(format!(
                            "the vehicle asked for terrain outside the mission's terrain model \
                             (block at {:.5}, {:.5}, spacing {} m): not sent",
                            f64::from(block.lat_e7) * 1e-7,
                            f64::from(block.lon_e7) * 1e-7,
                            block.spacing
                        )));
                    }
                }
            }
        }
        out
    }

    /// The 16 heights of sub-block `bit`, rounded to the metre; `None` if any is missing.
    fn sub_block(&self, block: Block, place: Place, bit: u8) -> Option<[i16; 16]> {
        let mut data = [0i16; 16];
        for (i, d) in data.iter_mut().enumerate() {
            let (x, y) = data_point(bit, i);
            let (lat, lon) = point_latlon(place, block.spacing, x, y)?;
            *d = served_height(self.source.height_amsl(lat, lon)?)?;
        }
        Some(data)
    }
}
