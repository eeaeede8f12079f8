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

/// Appends `x` with `decimals` decimals (at most 8), the same text as `{:.decimals$}`, faster.
///
/// The standard library rounds the exact binary value, through Grisu with a bignum fallback
/// that a control file's 20,000 numbers hit often. Here |x| · 10^decimals is formed in one
/// rounding (error at most 2⁻⁵³ of it), and whenever that product lies further than twice the
/// error from a rounding tie, its nearest integer is the correctly rounded decimal; the digits
/// are then an integer's. Ties within the error, magnitudes past 2⁵³ and non-finite values go
/// to the standard library.
pub(crate) fn push_fixed(out: &mut String, x: f64, decimals: usize) {
    use std::fmt::Write;
    const TEN: [u64; 9] = [
        1,
        10,
        100,
        1_000,
        10_000,
        100_000,
        1_000_000,
        10_000_000,
        100_000_000,
    ];
    let scaled = x.abs() * TEN[decimals] as f64;
    let frac = scaled - scaled.floor();
    let clear = scaled < 9.0e15 && (frac - 0.5).abs() > scaled * f64::EPSILON + f64::MIN_POSITIVE;
    if !clear {
        let _ = write!(out, "{x:.decimals$}");
        return;
    }
    let m = scaled.round() as u64;
    if x.is_sign_negative() {
        out.push('-');
    }
    // The integer's digits written from the right: `decimals` of them after the point and at
    // least one before it, as `{:.N}` writes them (the formatter's padding machinery cost
    // more than the number). At most 16 + 1 + 8 bytes, since m < 9e15.
    let (mut whole, mut part) = (m / TEN[decimals], m % TEN[decimals]);
    let mut buf = [0u8; 32];
    let mut i = buf.len();
    for _ in 0..decimals {
        i -= 1;
        buf[i] = b'0' + (part % 10) as u8;
        part /= 10;
    }
    if decimals > 0 {
        i -= 1;
        buf[i] = b'.';
    }
    loop {
        i -= 1;
        buf[i] = b'0' + (whole % 10) as u8;
        whole /= 10;
        if whole == 0 {
            break;
        }
    }
    out.push_str(std::str::from_utf8(&buf[i..]).expect("ASCII digits"));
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

    #[test]
    fn push_fixed_writes_what_the_standard_library_writes() {
        let mut state = 7u64;
        let check = |x: f64, d: usize| {
            let mut ours = String::new();
            push_fixed(&mut ours, x, d);
            assert_eq!(ours, format!("{x:.d$}"), "{x:e} with {d} decimals");
        };
        for d in 0..=8 {
            for special in [
                0.0,
                -0.0,
                0.5,
                -0.5,
                1.5,
                2.5,
                1e-9,
                -1e-9,
                9.0e15,
                1e300,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::MIN_POSITIVE,
                47.39414439,
                8.54162052,
            ] {
                check(special, d);
            }
            for _ in 0..50_000 {
                let r = next(&mut state);
                // Any magnitude from 1e-12 to 1e12, either sign.
                let mag = 10f64.powf((r >> 11) as f64 / (1u64 << 53) as f64 * 24.0 - 12.0);
                let x = if r & 1 == 1 { -mag } else { mag };
                check(x, d);
                // Decimal ties and their neighbours: k + 1/2 units of the last place.
                let k = (next(&mut state) % 10_000_000) as f64;
                let tie = (k + 0.5) / 10f64.powi(d as i32);
                check(tie, d);
                check(f64::from_bits(tie.to_bits() + 1), d);
                check(f64::from_bits(tie.to_bits() - 1), d);
            }
        }
    }
}
