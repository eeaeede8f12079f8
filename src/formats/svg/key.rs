//! The map's key and styles: the band colours, the marker styles shared by the map and its
//! legend, the legend entries, and the colour bar of the contour levels.

use super::axes::{marker, Entry, Swatch};
use super::doc::{num, Anchor, Doc, BLUE, GREEN, INK, PURPLE, SMALL_PX, TICK_PX};
use super::map::MapInput;
use super::{metres, pretty, SvgError};

/// Light-to-dark sequential colours for the bands (ColorBrewer's YlOrRd, softened): low risk
/// stays pale so that the paths and labels stand out, and lightness falls steadily, which reads
/// in grey and with any colour-vision deficiency.
pub(super) const RAMP: [(u8, u8, u8); 9] = [
    (255, 255, 242),
    (255, 243, 200),
    (253, 224, 165),
    (250, 196, 138),
    (245, 160, 112),
    (232, 120, 92),
    (207, 82, 80),
    (166, 48, 72),
    (110, 22, 60),
];

pub(super) fn ramp(t: f64) -> String {
    let t = t.clamp(0.0, 1.0) * (RAMP.len() - 1) as f64;
    let k = (t.floor() as usize).min(RAMP.len() - 2);
    let f = t - k as f64;
    let (a, b) = (RAMP[k], RAMP[k + 1]);
    let mix = |x: u8, y: u8| (x as f64 + f * (y as f64 - x as f64)).round() as u8;
    format!(
        "#{:02x}{:02x}{:02x}",
        mix(a.0, b.0),
        mix(a.1, b.1),
        mix(a.2, b.2)
    )
}

/// The faint extremals' colour, and how faint: a sweep of 64 paths would otherwise hatch the
/// map dark, so the more paths the fainter each.
pub(super) const FAMILY: &str = "#1b2a49";
pub(super) fn family_opacity(n: usize) -> f64 {
    (0.45 * (5.0 / n.max(1) as f64).sqrt()).clamp(0.12, 0.45)
}

pub(super) const WAYPOINT_R: f64 = 3.6;
pub(super) const HAZARD_R: f64 = 5.5;
pub(super) const END_R: f64 = 8.0;

pub(super) fn waypoint_attrs() -> String {
    format!("fill=\"#ffffff\" stroke=\"{INK}\" stroke-width=\"1.4\"")
}
pub(super) fn hazard_attrs() -> String {
    format!("fill=\"none\" stroke=\"{INK}\" stroke-width=\"2.4\" stroke-linecap=\"round\"")
}
pub(super) fn start_attrs() -> String {
    format!("fill=\"{GREEN}\" stroke=\"{INK}\" stroke-width=\"1.3\"")
}
pub(super) fn goal_attrs() -> String {
    format!("fill=\"{PURPLE}\" stroke=\"{INK}\" stroke-width=\"1.3\"")
}

pub(super) fn at(c: (f64, f64)) -> String {
    format!("transform=\"translate({} {})\"", num(c.0), num(c.1))
}

pub(super) fn legend(input: &MapInput) -> Result<Vec<Entry>, SvgError> {
    let length_m: f64 = input
        .path
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum::<f64>()
        * input.unit_m;
    let risk = input.field.path_integral(&input.path);
    if !risk.is_finite() {
        return Err(SvgError::new(
            "map.field",
            format!("∫ f dℓ along the path is {risk}: the hazard field must be finite on the path"),
        ));
    }
    let mut entries = vec![Entry {
        swatch: Swatch::Line(format!(
            "stroke=\"{BLUE}\" stroke-width=\"3.2\" stroke-linecap=\"round\""
        )),
        text: "planned path".into(),
        detail: Some(format!("{}, ∫f dℓ = {}", metres(length_m), pretty(risk, 3))),
    }];
    if !input.family.is_empty() {
        entries.push(Entry {
            swatch: Swatch::Line(format!(
                "stroke=\"{FAMILY}\" stroke-opacity=\"{}\" stroke-width=\"1.2\"",
                num(family_opacity(input.family.len()).max(0.3))
            )),
            text: format!("other V̄ extremals ({})", input.family.len()),
            detail: None,
        });
    }
    if !input.waypoints.is_empty() {
        entries.push(Entry {
            swatch: Swatch::Marker(marker::circle(WAYPOINT_R), waypoint_attrs()),
            text: format!("waypoints ({})", input.waypoints.len()),
            detail: None,
        });
    }
    if !input.hazards.is_empty() {
        entries.push(Entry {
            swatch: Swatch::Marker(marker::cross(HAZARD_R), hazard_attrs()),
            text: "hazard centre".into(),
            detail: None,
        });
    }
    entries.push(Entry {
        swatch: Swatch::Marker(marker::triangle(END_R), start_attrs()),
        text: "start A".into(),
        detail: None,
    });
    entries.push(Entry {
        swatch: Swatch::Marker(marker::star(END_R + 1.5), goal_attrs()),
        text: "goal B".into(),
        detail: None,
    });
    Ok(entries)
}

/// The bands' colours and their lower bounds, highest at the top.
pub(super) fn draw_colour_bar(doc: &mut Doc, levels: &[f64], x: f64, top: f64, bottom: f64) {
    doc.open_group("class=\"colour-bar\"");
    doc.text(
        (x, top + TICK_PX),
        TICK_PX,
        Anchor::Start,
        "hazard rate f (contours)",
        "font-weight=\"bold\"",
    );
    if levels.is_empty() {
        doc.text(
            (x, top + 2.0 * TICK_PX + 8.0),
            SMALL_PX,
            Anchor::Start,
            "f is flat over the map: no contours",
            "fill=\"#555555\"",
        );
        doc.close_group();
        return;
    }
    let n = levels.len();
    let band_h = ((bottom - top - 30.0) / (n + 1) as f64).clamp(8.0, 22.0);
    let y0 = top + TICK_PX + 12.0;
    // Band k (0 = below the first level) is drawn at row n − k.
    for k in 0..=n {
        let y = y0 + (n - k) as f64 * band_h;
        doc.rect(
            x,
            y,
            24.0,
            band_h,
            &format!(
                "fill=\"{}\" stroke=\"#5a3a1a\" stroke-opacity=\"0.35\" stroke-width=\"0.7\"",
                ramp(k as f64 / n as f64)
            ),
        );
    }
    for (k, &level) in levels.iter().enumerate() {
        // Level k is the boundary between bands k and k + 1.
        let y = y0 + (n - k) as f64 * band_h;
        doc.line((x + 24.0, y), (x + 29.0, y), &format!("stroke=\"{INK}\""));
        doc.text(
            (x + 33.0, y + 0.35 * SMALL_PX),
            SMALL_PX,
            Anchor::Start,
            &pretty(level, 2),
            "class=\"level-label\"",
        );
    }
    doc.text(
        (x, y0 + (n + 1) as f64 * band_h + SMALL_PX + 8.0),
        SMALL_PX,
        Anchor::Start,
        "levels spaced evenly in log f",
        "fill=\"#555555\"",
    );
    doc.close_group();
}
