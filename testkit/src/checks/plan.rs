//! The QGroundControl `.plan` reader, `mavplan::formats::qgc::parse`: any text gives `Ok` or
//! `Err`, never a panic; a mission that reads can be written, reads back as the same mission,
//! and writing is then a fixed point.

use mavplan::formats::qgc;
use mavplan::mission::Mission;

use super::{assert_same_items, Zero};

/// Parse `data` (as UTF-8, invalid bytes replaced) as a `.plan` file and check the outcome.
pub fn check(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match qgc::parse(&text) {
        Ok(mission) => {
            // JSON has no infinity, so what was read can always be written.
            if let Err(e) = qgc::to_string(&mission) {
                panic!("a read plan cannot be written: {e}");
            }
            check_round_trip(&mission)
        }
        Err(e) => assert!(!e.message.trim().is_empty(), "an error without a message"),
    }
}

/// `mission` written as a `.plan` reads back as the same mission, when it can be written (a
/// mission built in memory may hold an infinity, which JSON cannot carry).
pub fn check_round_trip(mission: &Mission) {
    assert!(
        !mission.items.is_empty(),
        "a read plan always has its home item"
    );
    let text = match qgc::to_string(mission) {
        Ok(text) => text,
        // Only an infinite value cannot be written (JSON has no infinity).
        Err(e) => {
            let infinite = mission
                .items
                .iter()
                .any(|it| it.alt_m.is_infinite() || it.params.iter().any(|p| p.is_infinite()));
            assert!(infinite, "a read plan cannot be written: {e}");
            return;
        }
    };
    let again = match qgc::parse(&text) {
        Ok(again) => again,
        Err(e) => panic!("the written plan does not read back: {e}\n{text}"),
    };
    assert_eq!(mission.vehicle, again.vehicle, "vehicle changed");
    // The .plan lists polygons before circles: a fence read from one is already in that order.
    assert_eq!(
        plan_order(&mission.fence.zones),
        again.fence.zones,
        "fence changed"
    );
    assert_eq!(
        mission.fence.return_point, again.fence.return_point,
        "return point changed"
    );
    assert_eq!(mission.rally, again.rally, "rally points changed");
    assert_same_items(
        &mission.items,
        &again.items,
        Zero::Unsigned,
        "plan round trip",
    );
    assert_eq!(
        qgc::to_string(&again).ok().as_deref(),
        Some(text.as_str()),
        "writing is not a fixed point"
    );
}

/// `zones` in the order a `.plan` holds them: polygons, then circles.
fn plan_order(zones: &[mavplan::fence::Zone]) -> Vec<mavplan::fence::Zone> {
    let (mut polygons, circles): (Vec<_>, Vec<_>) = zones
        .iter()
        .cloned()
        .partition(|z| matches!(z, mavplan::fence::Zone::Polygon { .. }));
    polygons.extend(circles);
    polygons
}
