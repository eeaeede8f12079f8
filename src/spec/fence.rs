//! `[fence]` and `[[rally]]`: the geofence and rally points, checked into the fence stage's
//! options (docs/mission-file.md).

use toml::Spanned;

use super::check::{check_point, count, finite, or_default, positive, refuse, within, Check};
use super::raw::{RawFence, RawFile};
use super::RallySpec;
use crate::fence::{FenceOptions, LatLonE7, Zone};
use crate::geo::MapFrame;

/// The default vertex budget of one polygon: with a few zones, well inside the 70 fence items
/// an ArduCopter keeps (docs/geofence.md).
pub const DEFAULT_MAX_VERTICES: usize = 20;
/// The default distance from the level set to a zone's edge, metres.
pub const DEFAULT_MARGIN_M: f64 = 10.0;
/// The default reach of picked rally points from the route, metres.
pub const DEFAULT_RALLY_REACH_M: f64 = 300.0;

fn latlon(frame: &MapFrame, p: [f64; 2]) -> LatLonE7 {
    let (lat, lon) = frame.to_latlon(p);
    LatLonE7::from_deg(lat, lon)
}

/// `[fence]`, if the file has one.
pub(super) fn check_fence(
    raw: Option<&Spanned<RawFence>>,
    frame: &MapFrame,
) -> Check<Option<FenceOptions>> {
    let Some(table) = raw else {
        return Ok(None);
    };
    let f = table.get_ref();
    let level = f
        .level
        .as_ref()
        .map(|v| positive("fence.level", v))
        .transpose()?;
    let max_vertices = count(
        "fence.max_vertices",
        &f.max_vertices,
        DEFAULT_MAX_VERTICES,
        within(3, 255),
    )?;
    let mut zones = Vec::new();
    for (i, poly) in f.polygon.iter().enumerate() {
        let key = format!("fence.polygon[{i}]");
        let p = poly.get_ref();
        if p.points.len() < 3 || p.points.len() > 255 {
            return refuse(
                &format!("{key}.points"),
                poly.span(),
                format!(
                    "has {} points; a fence polygon has 3 to 255 (ArduPilot keeps the count in a \
                     byte)",
                    p.points.len()
                ),
            );
        }
        let vertices = p
            .points
            .iter()
            .enumerate()
            .map(|(k, q)| {
                Ok(latlon(
                    frame,
                    check_point(frame, &format!("{key}.points[{k}]"), q)?,
                ))
            })
            .collect::<Check<Vec<_>>>()?;
        zones.push(Zone::Polygon {
            inclusion: p.inclusion,
            vertices,
        });
    }
    for (i, circle) in f.circle.iter().enumerate() {
        let key = format!("fence.circle[{i}]");
        let c = circle.get_ref();
        zones.push(Zone::Circle {
            inclusion: c.inclusion,
            center: latlon(
                frame,
                check_point(frame, &format!("{key}.center"), &c.center)?,
            ),
            radius_m: positive(&format!("{key}.radius_m"), &c.radius_m)? as f32,
        });
    }
    let inclusion_buffer_m = f
        .inclusion_buffer_m
        .as_ref()
        .map(|v| positive("fence.inclusion_buffer_m", v))
        .transpose()?;
    if level.is_none() && zones.is_empty() && inclusion_buffer_m.is_none() {
        return refuse(
            "fence",
            table.span(),
            "makes no zone: give fence.level (exclusion zones round the hazards), \
             fence.inclusion_buffer_m, or [[fence.polygon]] / [[fence.circle]]",
        );
    }
    let margin_m = or_default("fence.margin_m", &f.margin_m, DEFAULT_MARGIN_M, |k, v| {
        let x = finite(k, v)?;
        if x < 0.0 {
            return refuse(k, v.span(), format!("must be 0 or more, not {x}"));
        }
        Ok(x)
    })?;
    let return_point = f
        .return_point
        .as_ref()
        .map(|p| check_point(frame, "fence.return_point", p).map(|q| latlon(frame, q)))
        .transpose()?;
    Ok(Some(FenceOptions {
        level,
        shape: f.zones.unwrap_or_default(),
        margin_m,
        max_vertices,
        inclusion_buffer_m,
        zones,
        return_point,
    }))
}

/// `[[rally]]` and `fence.rally_pick` / `fence.rally_reach_m`.
pub(super) fn check_rally(raw: &RawFile, frame: &MapFrame) -> Check<RallySpec> {
    let points = raw
        .rally
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let r = r.get_ref();
            let at = check_point(frame, &format!("rally[{i}].at"), &r.at)?;
            let alt = r
                .alt_m
                .as_ref()
                .map(|v| {
                    let a = finite(&format!("rally[{i}].alt_m"), v)?;
                    if a.abs() > f64::from(i16::MAX) {
                        return refuse(
                            &format!("rally[{i}].alt_m"),
                            v.span(),
                            format!("{a} m does not fit ArduPilot's int16 metres"),
                        );
                    }
                    Ok(a)
                })
                .transpose()?;
            Ok((latlon(frame, at), alt))
        })
        .collect::<Check<Vec<_>>>()?;
    let fence = raw.fence.as_ref().map(|f| f.get_ref());
    let pick = count(
        "fence.rally_pick",
        &fence.and_then(|f| f.rally_pick.clone()),
        0,
        within(0, 46),
    )?;
    let reach_m = or_default(
        "fence.rally_reach_m",
        &fence.and_then(|f| f.rally_reach_m.clone()),
        DEFAULT_RALLY_REACH_M,
        positive,
    )?;
    Ok(RallySpec {
        points,
        pick,
        reach_m,
    })
}
