//! Decimal text for the numbers mission files carry, chosen so that every reader gets back
//! exactly the value we hold.

/// The shortest decimal text of `x` that reads back as exactly `x` both when parsed straight
/// into an `f32` (Rust, C `strtof`) and when parsed into an `f64` first and then rounded to
/// `f32` (Python's `float()` and `struct.pack`, Qt's `toDouble()`, JSON readers).
///
/// The second path rounds twice, and a decimal lying extremely close to the midpoint between
/// two `f32`s could land on the wrong one; for such a value the exact `f64` of `x` is written
/// instead, which both paths read back exactly.
///
/// NaN is written `NaN`: the one spelling that Mission Planner (.NET Framework's `Double.Parse`
/// with the invariant culture matches `NaN` exactly, case and all), QGroundControl (Qt's
/// `toDouble` lower-cases first), pymavlink (`float()`, any case) and Rust all read; a `nan`
/// line is dropped by Mission Planner. Infinities, which no autopilot accepts in a mission, are
/// written `inf` / `-inf`: no spelling suits every reader (Qt reads `inf` but turns `Infinity`
/// into 0 silently; .NET Framework reads only `Infinity`), and Mission Planner refusing the line
/// aloud is the lesser harm. docs/formats.md has the sources.
pub(crate) fn f32_text(x: f32) -> String {
    if x.is_nan() {
        return "NaN".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_string();
    }
    // Display is the shortest round-trip decimal, and never uses an exponent, which some
    // ground stations do not read.
    let shortest = format!("{x}");
    match shortest.parse::<f64>() {
        Ok(v) if v as f32 == x => shortest,
        _ => format!("{}", x as f64),
    }
}

/// The `f64` that [`f32_text`] denotes: what a JSON writer should emit for `x` so that a
/// reader that parses `f64` and rounds to `f32` gets `x` back. `None` for NaN and infinities,
/// which JSON cannot carry.
pub(crate) fn f32_json(x: f32) -> Option<f64> {
    if !x.is_finite() {
        return None;
    }
    f32_text(x).parse::<f64>().ok()
}

/// Degrees × 10⁷ as decimal degrees with exactly 8 decimals (the last one always 0): exact,
/// because the integer is formatted, never a binary fraction.
pub(crate) fn e7_text(e7: i32) -> String {
    let sign = if e7 < 0 { "-" } else { "" };
    let abs = e7.unsigned_abs();
    format!("{sign}{}.{:07}0", abs / 10_000_000, abs % 10_000_000)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64: a small deterministic generator, so the test needs no extra crate.
    fn next(state: &mut u64) -> u64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    #[test]
    fn f32_text_reads_back_exactly_on_both_paths() {
        let mut state = 7u64;
        let mut checked = 0;
        while checked < 200_000 {
            let x = f32::from_bits(next(&mut state) as u32);
            if !x.is_finite() {
                continue;
            }
            let t = f32_text(x);
            assert_eq!(t.parse::<f32>().unwrap().to_bits(), x.to_bits(), "{t}");
            assert_eq!(
                (t.parse::<f64>().unwrap() as f32).to_bits(),
                x.to_bits(),
                "{t}"
            );
            checked += 1;
        }
    }

    #[test]
    fn f32_text_avoids_the_double_rounding_trap() {
        // Found by a stride through all f32 bit patterns (1 in about 1.2e8): its shortest
        // decimal, read as f64 and rounded to f32, lands on the neighbouring f32.
        let x = f32::from_bits(0x95ae_43fd);
        let shortest = format!("{x}");
        assert_ne!(
            (shortest.parse::<f64>().unwrap() as f32).to_bits(),
            x.to_bits()
        );
        let t = f32_text(x);
        assert_eq!((t.parse::<f64>().unwrap() as f32).to_bits(), x.to_bits());
        assert_eq!(t.parse::<f32>().unwrap().to_bits(), x.to_bits());
    }

    #[test]
    fn f32_text_is_short_for_ordinary_values() {
        assert_eq!(f32_text(0.1), "0.1");
        assert_eq!(f32_text(14.0), "14");
        assert_eq!(f32_text(-2.5), "-2.5");
        assert_eq!(f32_text(123.456), "123.456");
        assert_eq!(f32_text(f32::NAN), "NaN");
        assert_eq!(f32_text(-f32::NAN), "NaN");
        assert_eq!(f32_text(f32::NEG_INFINITY), "-inf");
        assert_eq!(f32_json(0.1), Some(0.1));
        assert_eq!(f32_json(f32::NAN), None);
    }

    #[test]
    fn e7_text_is_exact() {
        assert_eq!(e7_text(473_977_420), "47.39774200");
        assert_eq!(e7_text(-5), "-0.00000050");
        assert_eq!(e7_text(0), "0.00000000");
        assert_eq!(e7_text(-1_800_000_000), "-180.00000000");
        assert_eq!(e7_text(i32::MIN), "-214.74836480");
    }
}
