//! Mission Planner's file readers, modelled line by line from its source
//! (`ArduPilot/MissionPlanner`, `ExtLibs/Utilities/MissionFile.cs`):
//!
//! - [`read_waypoints`]: `WaypointFile.ReadWaypointFile`, which the Plan view's "Load WP File"
//!   calls for any file whose first line does not start with `{`;
//! - [`read_plan`]: `MissionFile.ReadFile` (Newtonsoft.Json into typed classes) and
//!   `ConvertToLocationwps`, for a QGroundControl `.plan`.
//!
//! Numbers go through [`super::dotnet`] (.NET Framework, the invariant culture).

use serde_json::Value;

use super::dotnet::{self, Thrown};

/// One item as Mission Planner holds it (`Locationwp`): index 0 is home.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Locationwp {
    /// The MAV_CMD (`id`).
    pub id: u16,
    /// The MAV_FRAME.
    pub frame: u8,
    /// Parameter 1.
    pub p1: f32,
    /// Parameter 2.
    pub p2: f32,
    /// Parameter 3.
    pub p3: f32,
    /// Parameter 4.
    pub p4: f32,
    /// Latitude, degrees.
    pub lat: f64,
    /// Longitude, degrees.
    pub lng: f64,
    /// Altitude, metres, in the item's frame.
    pub alt: f32,
}

/// What the user sees while Mission Planner reads a `.waypoints` file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Dialog {
    /// "Invalid Waypoint file": the header has no `QGC WPL`; nothing is read.
    InvalidFile,
    /// "Line invalid" and the line: parsing it threw, so it is dropped and reading goes on.
    LineInvalid {
        /// The line as read.
        line: String,
        /// What threw (for the test's messages; Mission Planner only logs it).
        why: String,
    },
}

/// The outcome of [`read_waypoints`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WaypointsRead {
    /// The items Mission Planner holds, home first.
    pub items: Vec<Locationwp>,
    /// The dialogs it showed, in order.
    pub dialogs: Vec<Dialog>,
    /// Lines it skipped without a word: `#` comments and lines of 9 fields or fewer.
    pub skipped: Vec<String>,
}

/// `WaypointFile.ReadWaypointFile` on the text of a file:
///
/// - the first line must *contain* `QGC WPL` (any version, anything around it), else an
///   "Invalid Waypoint file" dialog and no items;
/// - lines are split on `\n`, `\r\n` and `\r` (`StreamReader.ReadLine`); a line starting with
///   `#` is skipped; the rest is split on tab, space and comma with empty entries removed, and
///   a line of 9 fields or fewer is skipped silently;
/// - on the first line that gets this far, a blank home is added when its field 0 is not
///   exactly `0` (inside the `try`, so a line that then fails leaves it, and the next can add
///   another);
/// - frame `int.Parse` (cast to a byte), command `Enum.Parse(MAV_CMD)` (only the numeric form
///   is modelled: mavplan writes numbers; MAV_CMD is a `ushort` enum), p1 `float.Parse`,
///   alt, lat, lng, p2–p4 `double.Parse` (alt and p2–p4 cast to float), in that order; command
///   99 becomes 0; fields 1 (current) and 11 (autocontinue) and any past 11 are not read;
/// - a line that throws (a bad number, a 10-field line's missing `items[10]`) shows "Line
///   invalid" and is dropped; reading goes on.
pub fn read_waypoints(text: &str) -> WaypointsRead {
    let mut out = WaypointsRead::default();
    // StreamReader drops a byte order mark.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = read_lines(text).into_iter();
    match lines.next() {
        Some(header) if header.contains("QGC WPL") => {}
        _ => {
            out.dialogs.push(Dialog::InvalidFile);
            return out;
        }
    }
    let mut wp_count = 0;
    for line in lines {
        if line.starts_with('#') {
            out.skipped.push(line.to_string());
            continue;
        }
        let items: Vec<&str> = line
            .split(['\t', ' ', ','])
            .filter(|f| !f.is_empty())
            .collect();
        if items.len() <= 9 {
            out.skipped.push(line.to_string());
            continue;
        }
        if wp_count == 0 && items[0] != "0" {
            out.items.push(Locationwp::default());
        }
        match parse_item(&items) {
            Ok(item) => {
                out.items.push(item);
                wp_count += 1;
            }
            Err(why) => out.dialogs.push(Dialog::LineInvalid {
                line: line.to_string(),
                why,
            }),
        }
    }
    out
}

/// `StreamReader.ReadLine` over the whole text: lines end at `\n`, `\r\n` or `\r`; a last line
/// without an ending still counts, an ending at the very end makes no empty line.
fn read_lines(text: &str) -> Vec<&str> {
    let mut lines = Vec::new();
    let mut rest = text;
    while !rest.is_empty() {
        match rest.find(['\n', '\r']) {
            Some(at) => {
                lines.push(&rest[..at]);
                let skip = if rest[at..].starts_with("\r\n") { 2 } else { 1 };
                rest = &rest[at + skip..];
            }
            None => {
                lines.push(rest);
                rest = "";
            }
        }
    }
    lines
}

/// The body of the `try`: the fields in the order Mission Planner parses them.
fn parse_item(items: &[&str]) -> Result<Locationwp, String> {
    let field = |k: usize| {
        items
            .get(k)
            .copied()
            .ok_or_else(|| format!("IndexOutOfRangeException: items[{k}]"))
    };
    let thrown = |k: usize, e: Thrown| format!("{e:?}Exception in field {k} `{}`", items[k]);
    let frame = dotnet::parse_int32(field(2)?).map_err(|e| thrown(2, e))?;
    let id = dotnet::parse_uint16(field(3)?).map_err(|e| thrown(3, e))?;
    let p1 = dotnet::parse_single(field(4)?).map_err(|e| thrown(4, e))?;
    let double = |k: usize| -> Result<f64, String> {
        dotnet::parse_double(field(k)?).map_err(|e| thrown(k, e))
    };
    let alt = double(10)? as f32;
    let lat = double(8)?;
    let lng = double(9)?;
    let (p2, p3, p4) = (double(5)? as f32, double(6)? as f32, double(7)? as f32);
    Ok(Locationwp {
        id: if id == 99 { 0 } else { id },
        // C#'s `(byte)` cast, unchecked: the low 8 bits.
        frame: frame as u8,
        p1,
        p2,
        p3,
        p4,
        lat,
        lng,
        alt,
    })
}

/// `MissionFile.ReadFile` and `ConvertToLocationwps` on a `.plan`: the items, home first, or
/// the exception that stops the import.
///
/// Newtonsoft.Json fills the classes `Mission` (`int cruiseSpeed, firmwareType, hoverSpeed,
/// vehicleType, version`, `List<double> plannedHomePosition`, `List<Item> items`) and `Item`
/// (`int command, doJumpId, frame`, `bool autoContinue`, `string type`, `List<double?>
/// params`); other keys are ignored. An `int` must be a JSON integer within `Int32` (or a
/// string of one): `15.0` and `13.7` throw "not a valid integer", as does a `null`; a missing
/// key stays 0. Home is `plannedHomePosition` (frame and command 0); items whose `type` is not
/// `SimpleItem` are skipped (a `ComplexItem` is refused here: expanding survey items is not
/// modelled); `params` `null` becomes 0; `doJumpId` and `autoContinue` are not used, and a
/// DO_JUMP's param1 is kept as written.
pub fn read_plan(text: &str) -> Result<Vec<Locationwp>, String> {
    let doc: Value = serde_json::from_str(text).map_err(|e| format!("JsonReaderException: {e}"))?;
    let mission = &doc["mission"];
    if !mission.is_object() {
        return Err("NullReferenceException: no mission".into());
    }
    for key in [
        "cruiseSpeed",
        "firmwareType",
        "hoverSpeed",
        "vehicleType",
        "version",
    ] {
        int32(mission, key, "mission")?;
    }
    let home = doubles(
        &mission["plannedHomePosition"],
        "mission.plannedHomePosition",
    )?;
    let [lat, lng, alt] = home[..] else {
        return Err(format!(
            "ArgumentOutOfRangeException: plannedHomePosition has {} values",
            home.len()
        ));
    };
    let mut out = vec![Locationwp {
        alt: alt as f32,
        lat,
        lng,
        ..Locationwp::default()
    }];
    let items = mission["items"]
        .as_array()
        .ok_or("NullReferenceException: no mission.items")?;
    for (i, item) in items.iter().enumerate() {
        let path = format!("mission.items[{i}]");
        let command = int32(item, "command", &path)?;
        int32(item, "doJumpId", &path)?;
        let frame = int32(item, "frame", &path)?;
        match item.get("autoContinue") {
            None | Some(Value::Bool(_)) => {}
            Some(other) => {
                return Err(format!(
                    "JsonReaderException: {path}.autoContinue is {other}"
                ))
            }
        }
        match item["type"].as_str() {
            Some("SimpleItem") => {}
            Some("ComplexItem") => {
                return Err(format!("{path}: a ComplexItem's expansion is not modelled"))
            }
            _ => continue,
        }
        let params = nullable_doubles(&item["params"], &format!("{path}.params"))?;
        let p = |k: usize| params.get(k).copied().flatten().unwrap_or(0.0);
        if params.len() < 7 {
            return Err(format!(
                "ArgumentOutOfRangeException: {path}.params has {} values",
                params.len()
            ));
        }
        out.push(Locationwp {
            id: command as u16,
            frame: frame as u8,
            p1: p(0) as f32,
            p2: p(1) as f32,
            p3: p(2) as f32,
            p4: p(3) as f32,
            lat: p(4),
            lng: p(5),
            alt: p(6) as f32,
        });
    }
    Ok(out)
}

/// An `int` property (`JsonReader.ReadAsInt32`): absent is 0.
fn int32(obj: &Value, key: &str, path: &str) -> Result<i32, String> {
    let bad = |v: &Value| {
        format!(
            "JsonReaderException: Input string '{v}' is not a valid integer. Path '{path}.{key}'"
        )
    };
    match obj.get(key) {
        None => Ok(0),
        Some(v @ Value::Number(n)) => match n.as_i64() {
            Some(i) => i32::try_from(i).map_err(|_| {
                format!("JsonReaderException: JSON integer {i} is too large or small for an Int32. Path '{path}.{key}'")
            }),
            None if n.is_u64() => Err(format!(
                "JsonReaderException: JSON integer {n} is too large or small for an Int32. Path '{path}.{key}'"
            )),
            None => Err(bad(v)),
        },
        Some(Value::String(s)) => dotnet::parse_int32(s).map_err(|_| bad(&Value::String(s.clone()))),
        Some(other) => Err(format!(
            "JsonSerializationException: Error converting value {other} to type 'System.Int32'. Path '{path}.{key}'"
        )),
    }
}

/// A `List<double>`: numbers only.
fn doubles(v: &Value, path: &str) -> Result<Vec<f64>, String> {
    nullable_doubles(v, path)?
        .into_iter()
        .map(|d| d.ok_or_else(|| format!("JsonSerializationException: null in {path}")))
        .collect()
}

/// A `List<double?>`: numbers or `null`.
fn nullable_doubles(v: &Value, path: &str) -> Result<Vec<Option<f64>>, String> {
    let list = v
        .as_array()
        .ok_or_else(|| format!("NullReferenceException: {path} is not a list"))?;
    list.iter()
        .map(|x| match x {
            Value::Null => Ok(None),
            Value::Number(n) => Ok(n.as_f64()),
            other => Err(format!("JsonReaderException: {other} in {path}")),
        })
        .collect()
}
