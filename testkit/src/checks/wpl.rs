//! The `.waypoints` reader, `mavplan::formats::wpl::parse`: any text gives `Ok` or `Err` (with a
//! line number inside the text), never a panic; what it reads, written and read again, is the
//! same items, and writing is then a fixed point.

use mavplan::formats::wpl;

use super::{assert_same_items, Zero};

/// Parse `data` (as UTF-8, invalid bytes replaced) as a `.waypoints` file and check the outcome.
pub fn check(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match wpl::parse(&text) {
        Ok(items) => check_round_trip(&items),
        Err(e) => {
            let lines = text.lines().count().max(1);
            assert!(
                (1..=lines).contains(&e.line),
                "error on line {} of a {lines}-line text: {e}",
                e.line
            );
            assert!(!e.message.trim().is_empty(), "an error without a message");
        }
    }
}

/// `items` written as `.waypoints` text read back as the same items, and rewritten as the same
/// text.
pub fn check_round_trip(items: &[mavplan::mission::MissionItem]) {
    let text = wpl::to_string(items);
    let again = match wpl::parse(&text) {
        Ok(again) => again,
        Err(e) => panic!("the written text does not read back: {e}\n{text}"),
    };
    assert_same_items(items, &again, Zero::Signed, "wpl round trip");
    assert_eq!(wpl::to_string(&again), text, "writing is not a fixed point");
}
