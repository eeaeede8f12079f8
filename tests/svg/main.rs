//! The pictures (map, altitude profile, V̄ sweep): each parses as XML, has its title, axis
//! labels, legend and data elements, puts the data where the axes say (read back from the
//! picture's own tick labels), keeps one scale on both axes of the map, and refuses bad input.
//!
//! plotters writes plain SVG elements, so the tests find things as a reader of the picture
//! would: by their text, colour, shape and place (inside the plot's frame or beside it). And
//! plotters puts every point on a whole pixel: a position is checked to the pixel — half a
//! pixel for the point drawn, half for the tick labels the axis is read from — converted to
//! data units. That is the renderer's resolution, not a looser check of our numbers.
//!
//! Set `MAVPLAN_SVG_DIR` to a folder to keep the pictures drawn here for a look.

mod fence;
mod map;
mod plots;
mod refusals;

use std::path::Path;

use mavplan::formats::svg::{
    map_svg, profile_svg, sweep_svg, MapInput, ProfileInput, SvgError, SweepInput,
};
use mavplan::plan::SweepRow;
use mavplan::risk::{Field, Shape, Source};
use mavplan_testkit::paper::{self, field as paper_field};
use roxmltree::{Document, Node};

// ---------------------------------------------------------------- test data

const A: [f64; 2] = paper::START;
const B: [f64; 2] = paper::GOAL;

/// A cubic Bézier from A to B with inner control points p1, p2, as `n` points.
fn bezier(p1: [f64; 2], p2: [f64; 2], n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            let s = 1.0 - t;
            let w = [s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t];
            [
                w[0] * A[0] + w[1] * p1[0] + w[2] * p2[0] + w[3] * B[0],
                w[0] * A[1] + w[1] * p1[1] + w[2] * p2[1] + w[3] * B[1],
            ]
        })
        .collect()
}

/// The extremals of a sweep, from nearly straight (t = 0) to a wide detour (t = 1) round the
/// south-east of all hazards, as the planner finds for this mission.
fn detour(t: f64) -> Vec<[f64; 2]> {
    bezier(
        [-1.5 + 2.5 * t, -2.2 - 4.3 * t],
        [1.5 + 5.0 * t, 1.2 - 2.2 * t],
        2001,
    )
}

/// The chosen path: round the big hazard well to its south-east, 2001 points as the planner
/// gives.
fn paper_path() -> Vec<[f64; 2]> {
    detour(0.9)
}

/// Five other extremals of the sweep.
fn paper_family() -> Vec<Vec<[f64; 2]>> {
    (0..5).map(|k| detour(k as f64 / 4.0)).collect()
}

fn paper_map<'a>(field: &'a Field) -> MapInput<'a> {
    let path = paper_path();
    let waypoints = path.iter().step_by(125).copied().collect();
    MapInput {
        name: "paper-fig2".into(),
        unit_m: paper::UNIT_M,
        field,
        hazards: paper::named_centres(),
        path,
        family: paper_family(),
        waypoints,
        start: A,
        goal: B,
        flown: None,
        fence: Default::default(),
    }
}

/// A route over two hills and a valley, the lowest altitude that keeps 60 m clearance and a
/// 12° climb limit, and waypoints every ~150 m on it.
fn hilly_profile() -> ProfileInput {
    let n = 1457;
    let distance_m: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let terrain_m: Vec<f64> = distance_m
        .iter()
        .map(|&d| {
            488.0
                + 70.0 * (-((d - 420.0) / 140.0).powi(2)).exp()
                + 110.0 * (-((d - 1050.0) / 180.0).powi(2)).exp()
                - 25.0 * (-((d - 720.0) / 90.0).powi(2)).exp()
                + 6.0 * (d / 37.0).sin()
        })
        .collect();
    let clearance_m = 60.0;
    let slope = 12f64.to_radians().tan();
    let mut altitude_m: Vec<f64> = terrain_m.iter().map(|t| t + clearance_m).collect();
    for i in 1..n {
        altitude_m[i] = altitude_m[i].max(altitude_m[i - 1] - slope);
    }
    for i in (0..n - 1).rev() {
        altitude_m[i] = altitude_m[i].max(altitude_m[i + 1] - slope);
    }
    let waypoints = (0..n)
        .step_by(150)
        .chain([n - 1])
        .map(|i| (distance_m[i], altitude_m[i]))
        .collect();
    ProfileInput {
        name: "paper-fig2".into(),
        distance_m,
        terrain_m,
        altitude_m,
        clearance_m,
        tolerance_m: 3.0,
        waypoints,
        glide: vec![],
        flown: None,
    }
}

/// 64 rows over the paper's V̄ ∈ [9.22, 14.56], falling monotonely from 21 to 5.7; row 20
/// failed.
fn sweep_rows() -> Vec<SweepRow> {
    let [lo, hi] = paper::PATH_LENGTH;
    (0..64)
        .map(|i| {
            let vbar = lo + (hi - lo) * i as f64 / 63.0;
            let x = (vbar - lo) / (hi - lo);
            let value = 5.7 + 15.3 * ((-4.0 * x).exp() - x * (-4.0f64).exp());
            let converged = i != 20;
            SweepRow {
                vbar,
                j_aux: if converged { value / vbar } else { f64::NAN },
                vbar_j_aux: if converged { value } else { f64::NAN },
                converged,
                terminal_miss: if converged { 1e-12 } else { f64::NAN },
                hamiltonian_drift: 1e-9,
                iterations: 6,
                error: (!converged).then(|| "Newton did not converge".to_string()),
            }
        })
        .collect()
}

/// Keeps a picture for a look when `MAVPLAN_SVG_DIR` says where.
fn keep(name: &str, svg: &str) {
    if let Some(dir) = std::env::var_os("MAVPLAN_SVG_DIR") {
        std::fs::write(Path::new(&dir).join(name), svg).unwrap();
    }
}

// ---------------------------------------------------------------- reading the picture

/// The colours the pictures use, as plotters writes them.
const INK: &str = "#222222";
const BLUE: &str = "#0072B2";
const VERMILLION: &str = "#D55E00";
const ORANGE: &str = "#E69F00";
const GREEN: &str = "#009E73";
const PURPLE: &str = "#CC79A7";
const WHITE: &str = "#FFFFFF";
const FAMILY: &str = "#1B2A49";
const TERRAIN: &str = "#D8C6A0";
/// The grey border of the scale bar's and the legends' boxes.
const BORDER: &str = "#999999";

fn parse(svg: &str) -> Document<'_> {
    let doc = Document::parse(svg).unwrap_or_else(|e| panic!("not XML: {e}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc
}

fn elements<'a, 'i>(doc: &'a Document<'i>, tag: &str) -> Vec<Node<'a, 'i>> {
    doc.descendants()
        .filter(|n| n.is_element() && n.tag_name().name() == tag)
        .collect()
}

fn num(n: Node, attr: &str) -> f64 {
    n.attribute(attr)
        .unwrap_or_else(|| panic!("no {attr} on {n:?}"))
        .parse()
        .unwrap()
}

/// Whether the element's `attr` is the colour `colour` (plotters writes upper-case hex).
fn is(n: Node, attr: &str, colour: &str) -> bool {
    n.attribute(attr)
        .is_some_and(|c| c.eq_ignore_ascii_case(colour))
}

fn text_of(n: Node) -> String {
    n.descendants()
        .filter(|t| t.is_text())
        .filter_map(|t| t.text())
        .collect::<String>()
        .trim()
        .to_string()
}

/// A `<text>` of the picture: its text, anchor point and `text-anchor`.
#[derive(Debug, Clone)]
struct Label {
    text: String,
    x: f64,
    y: f64,
    anchor: String,
    rotated: bool,
    bold: bool,
}

fn labels(doc: &Document) -> Vec<Label> {
    elements(doc, "text")
        .into_iter()
        .map(|t| Label {
            text: text_of(t),
            x: num(t, "x"),
            y: num(t, "y"),
            anchor: t.attribute("text-anchor").unwrap_or("start").to_string(),
            rotated: t.attribute("transform").is_some(),
            bold: t.attribute("font-weight") == Some("bold"),
        })
        .collect()
}

/// The one text that is exactly `text`.
fn label(doc: &Document, text: &str) -> Label {
    let found: Vec<Label> = labels(doc).into_iter().filter(|l| l.text == text).collect();
    assert_eq!(found.len(), 1, "exactly one text {text:?}: {found:?}");
    found[0].clone()
}

/// The texts containing `part`.
fn labels_with(doc: &Document, part: &str) -> Vec<Label> {
    labels(doc)
        .into_iter()
        .filter(|l| l.text.contains(part))
        .collect()
}

fn points(n: Node) -> Vec<(f64, f64)> {
    n.attribute("points")
        .unwrap()
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

/// A rectangle in pixels: left, top, right, bottom.
#[derive(Debug, Clone, Copy)]
struct Box4 {
    l: f64,
    t: f64,
    r: f64,
    b: f64,
}

impl Box4 {
    fn of(n: Node) -> Box4 {
        let (x, y) = (num(n, "x"), num(n, "y"));
        Box4 {
            l: x,
            t: y,
            r: x + num(n, "width"),
            b: y + num(n, "height"),
        }
    }
    fn contains(&self, p: (f64, f64)) -> bool {
        p.0 >= self.l && p.0 <= self.r && p.1 >= self.t && p.1 <= self.b
    }
}

/// The plot's frame: the largest unfilled ink rectangle.
fn frame(doc: &Document) -> Box4 {
    elements(doc, "rect")
        .into_iter()
        .filter(|r| r.attribute("fill") == Some("none") && is(*r, "stroke", INK))
        .map(Box4::of)
        .max_by(|a, b| ((a.r - a.l) * (a.b - a.t)).total_cmp(&((b.r - b.l) * (b.b - b.t))))
        .expect("a frame")
}

/// The box of a legend or scale bar over the plot (grey border), if there is one.
fn grey_box(doc: &Document) -> Option<Box4> {
    elements(doc, "rect")
        .into_iter()
        .find(|r| is(*r, "stroke", BORDER))
        .map(Box4::of)
}

/// Elements `tag` whose every point is inside `frame` and none inside `except`.
fn in_plot<'a, 'i>(
    nodes: Vec<Node<'a, 'i>>,
    frame: Box4,
    except: Option<Box4>,
) -> Vec<Node<'a, 'i>> {
    nodes
        .into_iter()
        .filter(|n| {
            let pts: Vec<(f64, f64)> = match n.tag_name().name() {
                "circle" => vec![(num(*n, "cx"), num(*n, "cy"))],
                "line" => vec![
                    (num(*n, "x1"), num(*n, "y1")),
                    (num(*n, "x2"), num(*n, "y2")),
                ],
                _ => points(*n),
            };
            pts.iter().all(|p| frame.contains(*p))
                && !except.is_some_and(|e| pts.iter().any(|p| e.contains(*p)))
        })
        .collect()
}

/// Elements `tag` with `attr` of colour `colour`.
fn coloured<'a, 'i>(
    doc: &'a Document<'i>,
    tag: &str,
    attr: &str,
    colour: &str,
) -> Vec<Node<'a, 'i>> {
    elements(doc, tag)
        .into_iter()
        .filter(|n| is(*n, attr, colour))
        .collect()
}

/// One axis as the picture's tick labels give it: pixel = `k` × value + `p0`, and the pixels
/// from the first tick to the last.
#[derive(Debug, Clone, Copy)]
struct AxisMap {
    k: f64,
    p0: f64,
    span_px: f64,
}

impl AxisMap {
    fn px(&self, v: f64) -> f64 {
        self.k * v + self.p0
    }
    /// One pixel in data units.
    fn pixel(&self) -> f64 {
        1.0 / self.k.abs()
    }
}

/// The axis along the bottom (`x`) or the left (`y`) of the frame, by least squares through
/// its tick labels (numbers centred under the frame, or right-aligned left of it).
fn axis(doc: &Document, x: bool) -> AxisMap {
    let f = frame(doc);
    let ticks: Vec<(f64, f64)> = labels(doc)
        .into_iter()
        .filter(|l| {
            if x {
                l.anchor == "middle" && l.y > f.b && l.y < f.b + 30.0 && !l.rotated
            } else {
                l.anchor == "end" && l.x < f.l && l.y >= f.t - 1.0 && l.y <= f.b + 1.0
            }
        })
        .filter_map(|l| {
            let v: f64 = l.text.replace('−', "-").parse().ok()?;
            Some((v, if x { l.x } else { l.y }))
        })
        .collect();
    assert!(
        ticks.len() >= 3,
        "{} ticks on the {} axis",
        ticks.len(),
        if x { "x" } else { "y" }
    );
    let n = ticks.len() as f64;
    let (mv, mp) = (
        ticks.iter().map(|t| t.0).sum::<f64>() / n,
        ticks.iter().map(|t| t.1).sum::<f64>() / n,
    );
    let k = ticks.iter().map(|t| (t.0 - mv) * (t.1 - mp)).sum::<f64>()
        / ticks.iter().map(|t| (t.0 - mv).powi(2)).sum::<f64>();
    // Each tick is within half a pixel of the exact line, so within a pixel of the fit.
    for t in &ticks {
        assert!(
            (mp + k * (t.0 - mv) - t.1).abs() <= 1.0,
            "ticks not on one line: {ticks:?}"
        );
    }
    let span_px = ticks.iter().map(|t| t.1).fold(f64::NEG_INFINITY, f64::max)
        - ticks.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
    AxisMap {
        k,
        p0: mp - k * mv,
        span_px,
    }
}

/// The distance in pixels from `p` to the polyline `line`.
fn distance_to(p: (f64, f64), line: &[(f64, f64)]) -> f64 {
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len2 = dx * dx + dy * dy;
            let t = if len2 == 0.0 {
                0.0
            } else {
                (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
            };
            (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The centre of a cross: the midpoint of one of its arms.
fn centre_of_line(n: Node) -> (f64, f64) {
    (
        (num(n, "x1") + num(n, "x2")) / 2.0,
        (num(n, "y1") + num(n, "y2")) / 2.0,
    )
}

/// The mean of a polygon's vertices (the markers are drawn symmetric about their centre).
fn centre_of_polygon(n: Node) -> (f64, f64) {
    let p = points(n);
    let k = p.len() as f64;
    (
        p.iter().map(|q| q.0).sum::<f64>() / k,
        p.iter().map(|q| q.1).sum::<f64>() / k,
    )
}
