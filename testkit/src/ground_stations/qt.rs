//! Qt's `QString::toDouble()` and `QString::toInt()`, as QGroundControl's text loader calls them
//! (without `ok`, so a refused number is 0), written from `qt/qtbase`,
//! `src/corelib/text/qlocale.cpp` (`QLocaleData::numberToCLocale`, `stringToDouble`,
//! `stringToLongLong`) and `src/corelib/text/qlocale_tools.cpp` (`qt_asciiToDouble`, on
//! Google's double-conversion with no flags and no infinity or NaN symbol).
//!
//! Both trim white space, refuse a group separator (`,`) and lower-case ASCII letters before
//! parsing; `toDouble` then takes exactly `nan`, `inf`, `+inf`, `-inf` (so `NaN`, `NAN`, `Inf`
//! too), refuses `+nan`, `-nan` and `infinity`, and otherwise parses a plain decimal.

/// `QString::toDouble(&ok)`: the value and `ok`. A refused string is `(0.0, false)`; an
/// overflow is `(±inf, false)` and an underflow `(0.0, false)`, as Qt returns them.
pub fn to_double_ok(s: &str) -> (f64, bool) {
    let Some(c) = c_locale(s) else {
        return (0.0, false);
    };
    match c.as_str() {
        "nan" => return (f64::NAN, true),
        "+nan" | "-nan" => return (0.0, false),
        "inf" | "+inf" => return (f64::INFINITY, true),
        "-inf" => return (f64::NEG_INFINITY, true),
        _ => {}
    }
    if !plain_decimal(&c) {
        return (0.0, false);
    }
    let v: f64 = c.parse().unwrap_or(0.0);
    if v.is_infinite() {
        return (v, false);
    }
    let mantissa = c.split('e').next().unwrap_or("");
    if v == 0.0 && mantissa.bytes().any(|b| (b'1'..=b'9').contains(&b)) {
        // A non-zero number too small for a double.
        return (0.0, false);
    }
    (v, true)
}

/// `QString::toDouble()` without `ok`, as QGroundControl calls it: a refused number is 0.
pub fn to_double(s: &str) -> f64 {
    to_double_ok(s).0
}

/// `QString::toInt()` without `ok` (base 10): an optional sign and decimal digits, within
/// `int`; anything else (`3.0`, `1e3`, `x`, an overflow) is 0.
pub fn to_int(s: &str) -> i32 {
    let Some(c) = c_locale(s) else {
        return 0;
    };
    let digits = c.strip_prefix(['+', '-']).unwrap_or(&c);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return 0;
    }
    c.parse::<i32>().unwrap_or(0)
}

/// `numberToCLocale` for the C locale with `RejectGroupSeparator`: trimmed, ASCII letters
/// lower-cased; `None` when Qt refuses the characters (a `,`, a non-ASCII one).
fn c_locale(s: &str) -> Option<String> {
    let t = s.trim();
    if t.is_empty() || !t.is_ascii() || t.contains(',') {
        return None;
    }
    Some(t.to_ascii_lowercase())
}

/// double-conversion's grammar with no flags: `[+-]? (digits [. digits?] | . digits)
/// (e [+-]? digits)?`, nothing before or after.
fn plain_decimal(c: &str) -> bool {
    let b = c.strip_prefix(['+', '-']).unwrap_or(c).as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - start
    };
    let mut mantissa = digits(&mut i);
    if i < b.len() && b[i] == b'.' {
        i += 1;
        mantissa += digits(&mut i);
    }
    if mantissa == 0 {
        return false;
    }
    if i < b.len() && b[i] == b'e' {
        i += 1;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        if digits(&mut i) == 0 {
            return false;
        }
    }
    i == b.len()
}
