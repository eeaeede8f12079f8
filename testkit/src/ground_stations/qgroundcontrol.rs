//! QGroundControl's loader for `.waypoints` text, modelled from its source
//! (`mavlink/qgroundcontrol`, `src/MissionManager/MissionController.cc`,
//! `MissionController::_loadTextMissionFile`, and `src/MissionManager/MissionItem.cc`,
//! `MissionItem::load(QTextStream&)`). Numbers go through [`super::qt`].

use super::qt;

/// One item as QGroundControl's `MissionItem` holds it after `load`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QgcItem {
    /// Field 0, `toInt()`.
    pub seq: i32,
    /// Field 1 is exactly the integer 1.
    pub current: bool,
    /// Field 2, `toInt()`.
    pub frame: i32,
    /// Field 3, `toInt()`.
    pub command: i32,
    /// Fields 4–10, `toDouble()`: p1–p4, latitude, longitude, altitude.
    pub params: [f64; 7],
    /// Field 11 is exactly the integer 1.
    pub autocontinue: bool,
}

/// A text mission QGroundControl loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct TextMission {
    /// The header's version: 110 (item 0 is the planned home) or 120 (no home in the file).
    pub version: u16,
    /// Every line's item, in file order (for 110, item 0 becomes the planned home: only its
    /// coordinate is kept).
    pub items: Vec<QgcItem>,
}

/// QGroundControl's message when it refuses a header.
pub const NOT_COMPATIBLE: &str =
    "The mission file is not compatible with this version of QGroundControl.";
/// QGroundControl's message when any line is not a 12-field item.
pub const CORRUPTED: &str = "The mission file is corrupted.";

/// `_loadTextMissionFile` on the text of a file: the whole mission, or QGC's message (then
/// nothing at all is loaded).
///
/// - The first line split on single spaces must be exactly `QGC`, `WPL`, `110` or `120`.
/// - Then, while the stream is not at its end, each line (`QTextStream::readLine`: ends at
///   `\n`, one `\r` before it dropped) is split on TAB only, empty fields kept, and must have
///   exactly 12 fields; a blank line, a space-separated line or a trailing TAB fails the
///   whole load. A final line ending is fine.
/// - Numbers are `toInt()` / `toDouble()` without `ok`: what Qt refuses is 0, silently.
pub fn load_text(text: &str) -> Result<TextMission, &'static str> {
    // QTextStream detects and drops a byte order mark.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = read_lines(text).into_iter();
    let first = lines.next().unwrap_or("");
    let version = match first.split(' ').collect::<Vec<_>>()[..] {
        ["QGC", "WPL", "110"] => 110,
        ["QGC", "WPL", "120"] => 120,
        _ => return Err(NOT_COMPATIBLE),
    };
    let items = lines.map(load_item).collect::<Option<Vec<_>>>();
    items
        .map(|items| TextMission { version, items })
        .ok_or(CORRUPTED)
}

/// `QTextStream::readLine` until `atEnd()`: lines end at `\n` (a `\r` before it is dropped);
/// a last line without an ending counts, an ending at the very end makes no empty line.
fn read_lines(text: &str) -> Vec<&str> {
    let mut lines: Vec<&str> = text.split('\n').collect();
    if text.ends_with('\n') || text.is_empty() {
        lines.pop();
    }
    lines
        .into_iter()
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .collect()
}

/// `MissionItem::load(QTextStream&)` on one line: `None` unless it has exactly 12 TAB fields.
fn load_item(line: &str) -> Option<QgcItem> {
    let f: Vec<&str> = line.split('\t').collect();
    if f.len() != 12 {
        return None;
    }
    let mut params = [0.0; 7];
    for (k, p) in params.iter_mut().enumerate() {
        *p = qt::to_double(f[4 + k]);
    }
    Some(QgcItem {
        seq: qt::to_int(f[0]),
        current: qt::to_int(f[1]) == 1,
        frame: qt::to_int(f[2]),
        command: qt::to_int(f[3]),
        params,
        autocontinue: qt::to_int(f[11]) == 1,
    })
}
