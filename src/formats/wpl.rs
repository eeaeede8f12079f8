//! `.waypoints` files (`QGC WPL 110`), the plain mission text that Mission Planner, MAVProxy,
//! pymavlink and QGroundControl all read.
//!
//! The first line is `QGC WPL 110`; then one line per item, item 0 being home:
//!
//! ```text
//! seq  current  frame  command  p1  p2  p3  p4  lat  lon  alt  autocontinue
//! ```
//!
//! Writing: fields are separated by one TAB (QGroundControl splits on tabs only); latitude and
//! longitude get 8 decimals, which is exact for our degrees × 10⁷ (pymavlink writes 6, about
//! 0.11 m); parameters and altitude get the shortest decimal that reads back as the same `f32`
//! in every known reader, and an unused (NaN) parameter is written `NaN`, the one spelling that
//! Mission Planner (.NET's `Double.Parse`, exact and case-sensitive), QGroundControl
//! (`QString::toDouble()`, any case) and pymavlink (`float()`, any case) all read.
//!
//! Reading: fields may be separated by tabs or any white space (pymavlink's `mavwp` splits on
//! any); blank lines and lines starting with `#` are skipped; `nan` in any case is NaN. A line
//! that is malformed is refused with its number and what is wrong, never guessed at.

use std::path::Path;

use super::numbers::{e7_text, f32_text};
use super::{read_text, write_atomic, FormatError};
use crate::mission::{deg_to_e7, MissionItem};

/// The header line that opens every file this module reads and writes.
pub const HEADER: &str = "QGC WPL 110";

/// The largest MAV_FRAME number (MAV_FRAME_LOCAL_FLU = 21) in MAVLink's common.xml.
pub const MAX_FRAME: u8 = 21;

/// A malformed `.waypoints` text: which line (1-based, the header being line 1) and what is
/// wrong with it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct WplError {
    /// Line number, 1-based.
    pub line: usize,
    /// What is wrong, and what was expected.
    pub message: String,
}

/// The `.waypoints` text of `items` (item 0 is home), header included, one line per item.
pub fn to_string(items: &[MissionItem]) -> String {
    let mut out = String::with_capacity(64 + items.len() * 96);
    out.push_str(HEADER);
    out.push('\n');
    for (seq, it) in items.iter().enumerate() {
        let fields = [
            seq.to_string(),
            u8::from(it.current).to_string(),
            it.frame.to_string(),
            it.command.to_string(),
            f32_text(it.params[0]),
            f32_text(it.params[1]),
            f32_text(it.params[2]),
            f32_text(it.params[3]),
            e7_text(it.lat_e7),
            e7_text(it.lon_e7),
            f32_text(it.alt_m),
            u8::from(it.autocontinue).to_string(),
        ];
        out.push_str(&fields.join("\t"));
        out.push('\n');
    }
    out
}

/// Parse `.waypoints` text into its items (item 0 being home), in file order.
///
/// Refuses, naming the line: a missing or other header (`QGC WPL 100`, `QGC WPL PB 110`), a
/// line without exactly 12 fields, a non-numeric field, a sequence number other than the
/// item's position, `current` or `autocontinue` other than 0 or 1, a frame outside MAV_FRAME
/// (0–21), a command outside 0–65535, and a latitude outside ±90° or longitude outside ±180°.
pub fn parse(text: &str) -> Result<Vec<MissionItem>, WplError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let header = lines.next().map(|(_, l)| l.trim()).unwrap_or("");
    if header != HEADER {
        let message = if header.is_empty() {
            format!(
                "expected the header `{HEADER}`, found an empty line (is this a .waypoints file?)"
            )
        } else if header.starts_with("QGC WPL") {
            format!("`{header}` is not supported: only `{HEADER}` files can be read (save the mission again as QGC WPL 110)")
        } else {
            format!(
                "expected the header `{HEADER}`, found `{}`",
                shorten(header)
            )
        };
        return Err(WplError { line: 1, message });
    }
    let mut items = Vec::new();
    for (line, raw) in lines {
        let content = raw.trim();
        if content.is_empty() || content.starts_with('#') {
            continue;
        }
        items.push(parse_item(content, items.len()).map_err(|message| WplError { line, message })?);
    }
    Ok(items)
}

/// Read a `.waypoints` file into its items.
pub fn read(path: &Path) -> Result<Vec<MissionItem>, FormatError> {
    parse(&read_text(path)?).map_err(|source| FormatError::Waypoints {
        path: path.to_path_buf(),
        source,
    })
}

/// Write `items` as a `.waypoints` file, atomically (see [`write_atomic`]).
pub fn write(path: &Path, items: &[MissionItem]) -> Result<(), FormatError> {
    write_atomic(path, to_string(items).as_bytes())
}

/// The names of the 12 fields, for messages.
const FIELD_NAMES: [&str; 12] = [
    "seq",
    "current",
    "frame",
    "command",
    "param1",
    "param2",
    "param3",
    "param4",
    "latitude",
    "longitude",
    "altitude",
    "autocontinue",
];

/// One item line (already trimmed, not a comment) that should be item number `expected_seq`.
fn parse_item(content: &str, expected_seq: usize) -> Result<MissionItem, String> {
    let fields: Vec<&str> = content.split_whitespace().collect();
    if fields.len() != FIELD_NAMES.len() {
        return Err(format!(
            "expected 12 fields (seq current frame command p1 p2 p3 p4 lat lon alt autocontinue), found {}",
            fields.len()
        ));
    }
    let seq = integer(fields[0], 0)?;
    if seq != expected_seq as i64 {
        return Err(format!(
            "seq {seq} is out of order: expected {expected_seq} (items are numbered 0, 1, 2, ... in file order)"
        ));
    }
    let current = flag(fields[1], 1)?;
    let frame = integer(fields[2], 2)?;
    if !(0..=i64::from(MAX_FRAME)).contains(&frame) {
        return Err(format!(
            "frame {frame} is out of range: a MAV_FRAME is 0 to {MAX_FRAME}"
        ));
    }
    let command = integer(fields[3], 3)?;
    if !(0..=i64::from(u16::MAX)).contains(&command) {
        return Err(format!(
            "command {command} is out of range: a MAV_CMD is 0 to 65535"
        ));
    }
    let mut params = [0f32; 4];
    for (k, p) in params.iter_mut().enumerate() {
        *p = real(fields[4 + k], 4 + k)?;
    }
    let lat = degrees(fields[8], 8, 90.0)?;
    let lon = degrees(fields[9], 9, 180.0)?;
    let alt_m = real(fields[10], 10)?;
    let autocontinue = flag(fields[11], 11)?;
    Ok(MissionItem {
        command: command as u16,
        frame: frame as u8,
        current,
        autocontinue,
        params,
        lat_e7: deg_to_e7(lat),
        lon_e7: deg_to_e7(lon),
        alt_m,
    })
}

/// An integer field (number `k` of the 12).
fn integer(s: &str, k: usize) -> Result<i64, String> {
    s.parse::<i64>()
        .map_err(|_| format!("{} `{}` is not an integer", FIELD_NAMES[k], shorten(s)))
}

/// A 0/1 field.
fn flag(s: &str, k: usize) -> Result<bool, String> {
    match integer(s, k)? {
        0 => Ok(false),
        1 => Ok(true),
        v => Err(format!("{} is {v}: expected 0 or 1", FIELD_NAMES[k])),
    }
}

/// A parameter or altitude: any decimal, `nan` (any case) for an unused one.
fn real(s: &str, k: usize) -> Result<f32, String> {
    let lower = s.to_ascii_lowercase();
    if matches!(lower.as_str(), "nan" | "-nan" | "+nan") {
        return Ok(f32::NAN);
    }
    s.parse::<f32>()
        .map_err(|_| format!("{} `{}` is not a number", FIELD_NAMES[k], shorten(s)))
}

/// A latitude or longitude in degrees, finite and within ±`limit`.
fn degrees(s: &str, k: usize, limit: f64) -> Result<f64, String> {
    let v = s
        .parse::<f64>()
        .map_err(|_| format!("{} `{}` is not a number", FIELD_NAMES[k], shorten(s)))?;
    if v.is_nan() {
        return Err(format!(
            "{} is nan: positions are kept as degrees x 1e7 and need a number (0 for a command without a position)",
            FIELD_NAMES[k]
        ));
    }
    if !v.is_finite() || v.abs() > limit {
        return Err(format!(
            "{} {} is out of range: expected -{limit} to {limit} degrees",
            FIELD_NAMES[k],
            shorten(s)
        ));
    }
    Ok(v)
}

/// Keep quoted file text short in messages.
fn shorten(s: &str) -> String {
    const MAX: usize = 40;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        let head: String = s.chars().take(MAX).collect();
        format!("{head}...")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_only_is_an_empty_mission() {
        assert_eq!(parse("QGC WPL 110\n").unwrap(), vec![]);
    }

    #[test]
    fn a_written_line_has_tabs_and_eight_decimals() {
        let item = MissionItem {
            command: 16,
            frame: 3,
            current: false,
            autocontinue: true,
            params: [0.0, 0.0, 0.0, f32::NAN],
            lat_e7: 473_977_420,
            lon_e7: 85_455_940,
            alt_m: 61.25,
        };
        let text = to_string(&[item]);
        assert_eq!(
            text,
            "QGC WPL 110\n0\t0\t3\t16\t0\t0\t0\tNaN\t47.39774200\t8.54559400\t61.25\t1\n"
        );
    }
}
