//! .NET Framework's number parsing with `CultureInfo.InvariantCulture`, as Mission Planner's
//! readers call it, written from `microsoft/referencesource`, `mscorlib/system/number.cs`
//! (`ParseNumber`, `TryStringToNumber`, `ParseDouble`, `ParseSingle`, `ParseInt32`).
//!
//! The grammar is modelled exactly; the value of a decimal is the correctly rounded one, which
//! .NET Framework does not always give for long digit strings (`dotnet/docs` issue #14350, the
//! .NET Core 3.0 change that made parsing IEEE-compliant). Nor is the sign of a zero modelled.

/// Why a parse throws, as .NET names the exception.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Thrown {
    /// `FormatException`: not a number in the allowed style.
    Format,
    /// `OverflowException`: a number too large for the type.
    Overflow,
}

/// `NumberFormatInfo.InvariantInfo`'s special symbols, matched exactly (case-sensitive) after
/// `String.Trim()` when the numeric parse fails.
pub const NAN_SYMBOL: &str = "NaN";
/// The invariant positive infinity symbol.
pub const POSITIVE_INFINITY_SYMBOL: &str = "Infinity";
/// The invariant negative infinity symbol.
pub const NEGATIVE_INFINITY_SYMBOL: &str = "-Infinity";

/// `Double.Parse(s, CultureInfo.InvariantCulture)`: `NumberStyles.Float | AllowThousands`.
pub fn parse_double(s: &str) -> Result<f64, Thrown> {
    match decimal(s) {
        Some(text) => {
            let v: f64 = text.parse().map_err(|_| Thrown::Format)?;
            // `NumberBufferToDouble` fails on overflow; underflow is a quiet 0.
            if v.is_infinite() {
                Err(Thrown::Overflow)
            } else {
                Ok(v)
            }
        }
        None => special(s).ok_or(Thrown::Format),
    }
}

/// `Single.Parse(s, CultureInfo.InvariantCulture)`: parsed as a double, then cast; a cast that
/// overflows to an infinity throws.
pub fn parse_single(s: &str) -> Result<f32, Thrown> {
    match decimal(s) {
        Some(_) => {
            let single = parse_double(s)? as f32;
            if single.is_infinite() {
                Err(Thrown::Overflow)
            } else {
                Ok(single)
            }
        }
        None => special(s).map(|v| v as f32).ok_or(Thrown::Format),
    }
}

/// `Int32.Parse(s, CultureInfo.InvariantCulture)`: `NumberStyles.Integer`, i.e. white space
/// around, a leading sign, decimal digits.
pub fn parse_int32(s: &str) -> Result<i32, Thrown> {
    integer(s)?.try_into().map_err(|_| Thrown::Overflow)
}

/// `UInt16.Parse(s, NumberStyles.Integer, CultureInfo.InvariantCulture)`, which
/// `Enum.Parse` uses for a numeric string when the enum's underlying type is `ushort`.
pub fn parse_uint16(s: &str) -> Result<u16, Thrown> {
    integer(s)?.try_into().map_err(|_| Thrown::Overflow)
}

/// `NumberStyles.Integer`: the value (wide enough for any digits we meet), or why not.
fn integer(s: &str) -> Result<i128, Thrown> {
    let body = trim_white(s);
    let (negative, digits) = sign(body);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return Err(Thrown::Format);
    }
    // Leading zeros are fine; more digits than an i128 holds overflow any type we model.
    let significant = digits.trim_start_matches('0');
    let v: i128 = if significant.is_empty() {
        0
    } else {
        significant.parse().map_err(|_| Thrown::Overflow)?
    };
    Ok(if negative { -v } else { v })
}

/// .NET's `IsWhite` for the AllowLeadingWhite / AllowTrailingWhite styles: U+0009–U+000D and
/// the space; `TrailingZeros` also lets NULs end the string.
fn trim_white(s: &str) -> &str {
    s.trim_start_matches(|c| matches!(c, '\u{9}'..='\u{d}' | ' '))
        .trim_end_matches('\0')
        .trim_end_matches(|c| matches!(c, '\u{9}'..='\u{d}' | ' '))
}

/// A leading invariant sign (`+` or `-`), no white space after it.
fn sign(s: &str) -> (bool, &str) {
    if let Some(rest) = s.strip_prefix('-') {
        (true, rest)
    } else {
        (false, s.strip_prefix('+').unwrap_or(s))
    }
}

/// `ParseNumber` with `NumberStyles.Float | AllowThousands` and the invariant symbols: the
/// number as plain text that Rust parses to the same value (group separators dropped), or `None`
/// when .NET's numeric parse fails. The grammar: white space, an optional sign, digits with
/// `,` group separators after the first digit, an optional `.` and digits (at least one digit
/// in all), an optional exponent `e`/`E` with an optional sign and at least one digit (without
/// a digit the `e` is left over and the parse fails), white space.
fn decimal(s: &str) -> Option<String> {
    let body = trim_white(s);
    let (negative, rest) = sign(body);
    let b = rest.as_bytes();
    let mut out = String::with_capacity(b.len() + 1);
    if negative {
        out.push('-');
    }
    let mut i = 0;
    let mut digits = 0;
    while i < b.len() && (b[i].is_ascii_digit() || (b[i] == b',' && digits > 0)) {
        if b[i] != b',' {
            out.push(b[i] as char);
            digits += 1;
        }
        i += 1;
    }
    if i < b.len() && b[i] == b'.' {
        out.push('.');
        i += 1;
        while i < b.len() && b[i].is_ascii_digit() {
            out.push(b[i] as char);
            digits += 1;
            i += 1;
        }
    }
    if digits == 0 {
        return None;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        let mut exponent = String::from("e");
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            exponent.push(b[j] as char);
            j += 1;
        }
        if j < b.len() && b[j].is_ascii_digit() {
            while j < b.len() && b[j].is_ascii_digit() {
                exponent.push(b[j] as char);
                j += 1;
            }
            out.push_str(&exponent);
            i = j;
        }
    }
    (i == b.len()).then_some(out)
}

/// The invariant special symbols, compared exactly with the `String.Trim()`med text.
fn special(s: &str) -> Option<f64> {
    match s.trim() {
        POSITIVE_INFINITY_SYMBOL => Some(f64::INFINITY),
        NEGATIVE_INFINITY_SYMBOL => Some(f64::NEG_INFINITY),
        NAN_SYMBOL => Some(f64::NAN),
        _ => None,
    }
}
