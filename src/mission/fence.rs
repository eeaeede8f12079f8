//! The geofence and rally points as MAVLink items, in ArduPilot's encoding (docs/geofence.md).
//!
//! The encoding is the one ArduPilot reads back (`MissionItemProtocol_Fence::
//! get_item_as_mission_item`, `MissionItemProtocol_Rally::get_item`), so a read-back compares
//! equal item by item: fence items in frame GLOBAL with z = 0 and params 2–4 = 0; a polygon is
//! one item per vertex, each with the polygon's vertex count in param1; a circle is one item
//! with its radius in param1; rally points in frame GLOBAL_RELATIVE_ALT with the altitude in
//! whole metres (ArduPilot keeps an int16). Both read back with autocontinue 0 (ArduPilot fills
//! a zeroed packet), so mavplan sends them so.

use super::{cmd, frame, MissionItem};
use crate::fence::{Geofence, LatLonE7, RallyPoint, Zone};

fn fence_item(command: u16, p1: f32, at: LatLonE7) -> MissionItem {
    MissionItem {
        autocontinue: false,
        ..MissionItem::new(
            command,
            frame::GLOBAL,
            [p1, 0.0, 0.0, 0.0],
            at.lat_e7,
            at.lon_e7,
            0.0,
        )
    }
}

/// The fence as FENCE-type items, in upload order: the zones as listed, then the return point.
pub fn fence_items(fence: &Geofence) -> Vec<MissionItem> {
    let mut items = Vec::new();
    for zone in &fence.zones {
        match zone {
            Zone::Polygon {
                inclusion,
                vertices,
            } => {
                let command = if *inclusion {
                    cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION
                } else {
                    cmd::NAV_FENCE_POLYGON_VERTEX_EXCLUSION
                };
                let n = vertices.len() as f32;
                items.extend(vertices.iter().map(|v| fence_item(command, n, *v)));
            }
            Zone::Circle {
                inclusion,
                center,
                radius_m,
            } => {
                let command = if *inclusion {
                    cmd::NAV_FENCE_CIRCLE_INCLUSION
                } else {
                    cmd::NAV_FENCE_CIRCLE_EXCLUSION
                };
                items.push(fence_item(command, *radius_m, *center));
            }
        }
    }
    if let Some(p) = fence.return_point {
        items.push(fence_item(cmd::NAV_FENCE_RETURN_POINT, 0.0, p));
    }
    items
}

/// The fence that FENCE-type `items` describe; fails, naming the item, on a command that is not
/// a fence item, a polygon with fewer than 3 vertices, vertex counts that disagree within a
/// polygon or a polygon cut short, a radius that is not a positive number, and a second return
/// point.
pub fn fence_from_items(items: &[MissionItem]) -> Result<Geofence, String> {
    let mut fence = Geofence::default();
    let mut i = 0;
    while i < items.len() {
        let item = &items[i];
        let at = LatLonE7 {
            lat_e7: item.lat_e7,
            lon_e7: item.lon_e7,
        };
        match item.command {
            cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION | cmd::NAV_FENCE_POLYGON_VERTEX_EXCLUSION => {
                let p1 = item.params[0];
                if !(p1.is_finite() && p1 >= 3.0 && p1.fract() == 0.0) {
                    return Err(format!(
                        "fence item {i}: a polygon vertex with vertex count (param1) {p1}; a \
                         polygon needs a whole count of at least 3"
                    ));
                }
                let n = p1 as usize;
                let Some(polygon) = items.get(i..i + n) else {
                    return Err(format!(
                        "fence item {i}: a polygon of {n} vertices, but only {} items follow",
                        items.len() - i
                    ));
                };
                if let Some((k, odd)) = polygon
                    .iter()
                    .enumerate()
                    .find(|(_, v)| v.command != item.command || v.params[0] != p1)
                {
                    return Err(format!(
                        "fence item {}: vertex {k} of the polygon that starts at item {i} \
                         (command {}, count {}) disagrees with its first (command {}, count {n})",
                        i + k,
                        odd.command,
                        odd.params[0],
                        item.command
                    ));
                }
                fence.zones.push(Zone::Polygon {
                    inclusion: item.command == cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                    vertices: polygon
                        .iter()
                        .map(|v| LatLonE7 {
                            lat_e7: v.lat_e7,
                            lon_e7: v.lon_e7,
                        })
                        .collect(),
                });
                i += n;
                continue;
            }
            cmd::NAV_FENCE_CIRCLE_INCLUSION | cmd::NAV_FENCE_CIRCLE_EXCLUSION => {
                let r = item.params[0];
                if !(r.is_finite() && r > 0.0) {
                    return Err(format!(
                        "fence item {i}: a circle of radius (param1) {r}; it must be a positive \
                         number of metres"
                    ));
                }
                fence.zones.push(Zone::Circle {
                    inclusion: item.command == cmd::NAV_FENCE_CIRCLE_INCLUSION,
                    center: at,
                    radius_m: r,
                });
            }
            cmd::NAV_FENCE_RETURN_POINT => {
                if fence.return_point.replace(at).is_some() {
                    return Err(format!("fence item {i}: a second return point"));
                }
            }
            other => {
                return Err(format!(
                    "fence item {i}: command {other} is not a fence item (5000–5004)"
                ))
            }
        }
        i += 1;
    }
    Ok(fence)
}

/// The rally points as RALLY-type items.
pub fn rally_items(rally: &[RallyPoint]) -> Vec<MissionItem> {
    rally
        .iter()
        .map(|r| MissionItem {
            autocontinue: false,
            ..MissionItem::new(
                cmd::NAV_RALLY_POINT,
                frame::GLOBAL_RELATIVE_ALT,
                [0.0; 4],
                r.position.lat_e7,
                r.position.lon_e7,
                r.alt_m,
            )
        })
        .collect()
}

/// The rally points that RALLY-type `items` describe; fails, naming the item, on another command,
/// a frame other than relative to home, or an altitude that is not a number.
pub fn rally_from_items(items: &[MissionItem]) -> Result<Vec<RallyPoint>, String> {
    items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            if item.command != cmd::NAV_RALLY_POINT {
                return Err(format!(
                    "rally item {i}: command {} is not NAV_RALLY_POINT (5100)",
                    item.command
                ));
            }
            if frame::canonical(item.frame) != frame::GLOBAL_RELATIVE_ALT {
                return Err(format!(
                    "rally item {i}: frame {} is not relative to home (3 or 6), the only frame \
                     ArduPilot accepts for a rally point",
                    item.frame
                ));
            }
            if !item.alt_m.is_finite() {
                return Err(format!("rally item {i}: altitude {}", item.alt_m));
            }
            Ok(RallyPoint {
                position: LatLonE7 {
                    lat_e7: item.lat_e7,
                    lon_e7: item.lon_e7,
                },
                alt_m: item.alt_m,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(lat: i32, lon: i32) -> LatLonE7 {
        LatLonE7 {
            lat_e7: lat,
            lon_e7: lon,
        }
    }

    fn fence() -> Geofence {
        Geofence {
            zones: vec![
                Zone::Polygon {
                    inclusion: true,
                    vertices: vec![p(0, 0), p(10, 0), p(10, 10), p(0, 10)],
                },
                Zone::Circle {
                    inclusion: false,
                    center: p(5, 5),
                    radius_m: 12.5,
                },
                Zone::Polygon {
                    inclusion: false,
                    vertices: vec![p(1, 1), p(2, 1), p(2, 2)],
                },
            ],
            return_point: Some(p(3, 4)),
        }
    }

    #[test]
    fn the_fence_round_trips_through_its_items_in_ardupilots_encoding() {
        let items = fence_items(&fence());
        assert_eq!(items.len(), 4 + 1 + 3 + 1);
        assert!(items[..4]
            .iter()
            .all(|i| i.command == 5001 && i.params == [4.0, 0.0, 0.0, 0.0]));
        assert_eq!((items[4].command, items[4].params[0]), (5004, 12.5));
        assert_eq!((items[5].command, items[5].params[0]), (5002, 3.0));
        assert_eq!(items[8].command, 5000);
        assert!(items
            .iter()
            .all(|i| i.frame == 0 && i.alt_m == 0.0 && !i.autocontinue));
        assert_eq!(fence_from_items(&items).unwrap(), fence());
    }

    #[test]
    fn broken_fence_lists_are_refused_naming_the_item() {
        let items = fence_items(&fence());
        let err = fence_from_items(&items[..3]).unwrap_err();
        assert!(
            err.contains("fence item 0") && err.contains("only 3"),
            "{err}"
        );
        let mut odd = items.clone();
        odd[2].params[0] = 5.0;
        let err = fence_from_items(&odd).unwrap_err();
        assert!(err.contains("fence item 2"), "{err}");
        let mut two = items.clone();
        two[5].params[0] = 2.0;
        two.truncate(7);
        assert!(fence_from_items(&two).unwrap_err().contains("at least 3"));
        let mut circle = items.clone();
        circle[4].params[0] = -1.0;
        assert!(fence_from_items(&circle)
            .unwrap_err()
            .contains("fence item 4"));
        let mut ret = items.clone();
        ret.push(ret[8]);
        assert!(fence_from_items(&ret)
            .unwrap_err()
            .contains("second return"));
    }

    #[test]
    fn rally_points_round_trip_and_other_frames_are_refused() {
        let rally = vec![RallyPoint {
            position: p(7, 8),
            alt_m: 60.0,
        }];
        let items = rally_items(&rally);
        assert_eq!((items[0].command, items[0].frame), (5100, 3));
        assert_eq!(rally_from_items(&items).unwrap(), rally);
        let mut amsl = items.clone();
        amsl[0].frame = frame::GLOBAL;
        assert!(rally_from_items(&amsl).unwrap_err().contains("frame 0"));
    }
}
