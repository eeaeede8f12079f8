//! Scattered height points (`.csv`, `.xyz`) on a Delaunay triangulation, interpolated
//! barycentrically as in the paper's §4.1–4.3: the height at a point is the convex combination
//! h = α₁h_A + α₂h_B + α₃h_C of the heights at the corners of the triangle that holds it, with
//! (x, y) = α₁A + α₂B + α₃C and α₁ + α₂ + α₃ = 1. Outside the convex hull there is no height.
//!
//! # Point files
//!
//! Blank lines and lines starting with `#` are skipped. The first other line is a header that
//! names the three columns, in any order, separated like the data (commas, tabs or spaces):
//!
//! - `lat,lon,alt_m`: WGS-84 degrees and metres above sea level;
//! - `east_m,north_m,alt_m`: metres east and north of the mission's origin;
//! - `east,north,alt_m`: map units (`frame.unit_m`) east and north of the origin.
//!
//! Every following line holds exactly three finite numbers. Two points at one place must
//! agree on the height (a repeat is dropped); at least three points not on one line are needed.

use std::path::Path;

use rayon::prelude::*;
use spade::handles::{FixedFaceHandle, InnerTag};
use spade::{DelaunayTriangulation, HasPosition, Point2, PositionInTriangulation, Triangulation};

use super::{file_error, read_error, Terrain, TerrainError};
use crate::geo::{LocalFrame, MapFrame};

/// A height sample: a map point in metres and its height AMSL.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spot {
    /// Metres east, north of the origin.
    pub position: Point2<f64>,
    /// Metres above mean sea level.
    pub alt_m: f64,
}

impl HasPosition for Spot {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.position
    }
}

/// A triangulated irregular network of height points (the paper's §4 relief).
pub struct Tin {
    name: String,
    frame: LocalFrame,
    triangulation: DelaunayTriangulation<Spot>,
    coverage: String,
    /// The points' box [west, east, south, north] in metres, which holds the convex hull.
    bounds: [f64; 4],
}

/// How a point file gives positions.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Columns {
    LatLon,
    Metres,
    MapUnits,
}

const HEADERS: &str = "`lat,lon,alt_m` (WGS-84 degrees, metres AMSL), `east_m,north_m,alt_m` \
                       (metres from the origin) or `east,north,alt_m` (map units)";

fn fields(line: &str) -> impl Iterator<Item = &str> {
    line.split(|c: char| c == ',' || c == ';' || c.is_whitespace())
        .filter(|s| !s.is_empty())
}

/// Parse the header: which kind of position, and where each of the three columns is.
fn header(line: &str, n: usize) -> Result<(Columns, [usize; 3]), String> {
    let names: Vec<String> = fields(line).map(|s| s.to_ascii_lowercase()).collect();
    if names.iter().all(|s| s.parse::<f64>().is_ok()) {
        return Err(format!(
            "line {n}: there is no header line; the first line must name the columns: {HEADERS}"
        ));
    }
    let find = |k: &str| names.iter().position(|s| s == k);
    for (kind, [x, y]) in [
        (Columns::LatLon, ["lat", "lon"]),
        (Columns::Metres, ["east_m", "north_m"]),
        (Columns::MapUnits, ["east", "north"]),
    ] {
        if let (Some(ix), Some(iy), Some(ih), 3) = (find(x), find(y), find("alt_m"), names.len()) {
            // lat,lon name (y, x): keep [east-like, north-like, height] indices.
            let order = if kind == Columns::LatLon {
                [iy, ix, ih]
            } else {
                [ix, iy, ih]
            };
            return Ok((kind, order));
        }
    }
    Err(format!(
        "line {n}: the header `{}` must name the columns: {HEADERS}",
        line.trim()
    ))
}

/// Parse a point file into map points in metres (east, north, alt_m) with their line numbers.
fn parse_points(text: &str, frame: &MapFrame) -> Result<Vec<([f64; 3], usize)>, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (hn, hl) = lines.next().ok_or("has no points (and no header line)")?;
    let (kind, order) = header(hl, hn)?;
    let mut raw = Vec::new();
    for (n, line) in lines {
        let mut v = [0.0; 3];
        let mut count = 0;
        for tok in fields(line) {
            if count < 3 {
                v[count] = tok
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| format!("line {n}: `{tok}` is not a finite number"))?;
            }
            count += 1;
        }
        if count != 3 {
            return Err(format!(
                "line {n}: {count} fields, but the header names 3 (`{}`)",
                hl.trim()
            ));
        }
        let p = [v[order[0]], v[order[1]], v[order[2]]];
        if kind == Columns::LatLon
            && !((-90.0..=90.0).contains(&p[1]) && (-180.0..=360.0).contains(&p[0]))
        {
            return Err(format!(
                "line {n}: lat {} / lon {} is not a latitude/longitude in degrees",
                p[1], p[0]
            ));
        }
        raw.push((p, n));
    }
    // Geodesy is the costly part for large files: spread it over the cores.
    Ok(raw
        .into_par_iter()
        .map(|(p, n)| {
            let (e, no) = match kind {
                Columns::LatLon => frame.local.latlon_to_map(p[1], p[0]),
                Columns::Metres => (p[0], p[1]),
                Columns::MapUnits => (p[0] * frame.unit_m, p[1] * frame.unit_m),
            };
            ([e, no, p[2]], n)
        })
        .collect())
}

impl Tin {
    /// Triangulate `points` (metres east, north of the origin of `frame`, and height AMSL);
    /// `label(i)` names point `i` in messages ("line 7"), `name` the whole set.
    pub fn new(
        name: String,
        frame: &MapFrame,
        points: &[[f64; 3]],
        label: impl Fn(usize) -> String,
    ) -> Result<Self, String> {
        if let Some(i) = points.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
            return Err(format!("{}: the point is not finite", label(i)));
        }
        // Repeats: sort by position, drop the ones that agree, refuse the ones that do not.
        let mut idx: Vec<usize> = (0..points.len()).collect();
        idx.sort_by(|&a, &b| {
            (points[a][0], points[a][1], a)
                .partial_cmp(&(points[b][0], points[b][1], b))
                .expect("finite")
        });
        let mut spots = Vec::with_capacity(points.len());
        for (k, &i) in idx.iter().enumerate() {
            if k > 0 {
                let j = idx[k - 1];
                if points[j][..2] == points[i][..2] {
                    if points[j][2] != points[i][2] {
                        return Err(format!(
                            "{} and {} are at the same place with different heights ({} m and {} m)",
                            label(j),
                            label(i),
                            points[j][2],
                            points[i][2]
                        ));
                    }
                    continue;
                }
            }
            let p = points[i];
            spots.push(Spot {
                position: Point2::new(p[0], p[1]),
                alt_m: p[2],
            });
        }
        let count = spots.len();
        if count < 3 {
            return Err(format!(
                "has {count} distinct points; a triangulation needs at least 3"
            ));
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for s in &spots {
            lo = [lo[0].min(s.position.x), lo[1].min(s.position.y)];
            hi = [hi[0].max(s.position.x), hi[1].max(s.position.y)];
        }
        let triangulation = DelaunayTriangulation::<Spot>::bulk_load(spots)
            .map_err(|e| format!("cannot be triangulated: {e}"))?;
        if triangulation.num_inner_faces() == 0 {
            return Err(format!(
                "its {count} points lie on one line, so there is no triangle to interpolate in"
            ));
        }
        let coverage = format!(
            "{name} covers the convex hull of {count} points within east {:.1}..{:.1} m, north \
             {:.1}..{:.1} m of the origin",
            lo[0], hi[0], lo[1], hi[1]
        );
        Ok(Tin {
            name,
            frame: frame.local,
            triangulation,
            coverage,
            bounds: [lo[0], hi[0], lo[1], hi[1]],
        })
    }

    /// Read and triangulate a point file (see the module's documentation for its format).
    pub fn read(path: &Path, frame: &MapFrame) -> Result<Self, TerrainError> {
        let text = std::fs::read_to_string(path).map_err(|e| read_error(path, &e))?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        Tin::parse(&text, format!("TIN {name}"), frame).map_err(|m| file_error(path, m))
    }

    /// Parse and triangulate the text of a point file (see the module's documentation for its
    /// format) under the map of `frame`; `name` names the set in messages.
    pub fn parse(text: &str, name: String, frame: &MapFrame) -> Result<Self, String> {
        let parsed = parse_points(text, frame)?;
        let points: Vec<[f64; 3]> = parsed.iter().map(|(p, _)| *p).collect();
        Tin::new(name, frame, &points, |i| format!("line {}", parsed[i].1))
    }

    /// How many distinct points the triangulation holds.
    pub fn len(&self) -> usize {
        self.triangulation.num_vertices()
    }

    /// Whether the triangulation holds no points (never, once built).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The paper's §4.3 system: α with (x, y) = α₁A + α₂B + α₃C, Σα = 1, and h = Σ αᵢ hᵢ.
    fn in_face(&self, face: FixedFaceHandle<InnerTag>, p: [f64; 2]) -> f64 {
        let [a, b, c] = self.triangulation.face(face).vertices().map(|v| *v.data());
        let (ax, ay) = (a.position.x, a.position.y);
        let (x1, y1) = (b.position.x - ax, b.position.y - ay);
        let (x2, y2) = (c.position.x - ax, c.position.y - ay);
        let (px, py) = (p[0] - ax, p[1] - ay);
        let det = x1 * y2 - x2 * y1;
        let a2 = (px * y2 - x2 * py) / det;
        let a3 = (x1 * py - px * y1) / det;
        let a1 = 1.0 - a2 - a3;
        // The point is in the triangle (exact predicates), so every α lies in [0, 1] up to
        // rounding, unless the triangle is a sliver of nearly collinear points whose `det`
        // rounds to (almost) nothing: then the α are NaN or huge, and the sliver is flown as
        // the line it almost is.
        let slack = 1e-6;
        if [a1, a2, a3]
            .iter()
            .all(|w| (-slack..=1.0 + slack).contains(w))
        {
            a1 * a.alt_m + a2 * b.alt_m + a3 * c.alt_m
        } else {
            along_sliver([a, b, c], p)
        }
    }
}

/// The height at `p` on a sliver triangle (its corners nearly on one line): piecewise linear
/// along the line through its corners in their order on it, so that it agrees with each
/// corner's height and stays within them.
fn along_sliver(corners: [Spot; 3], p: [f64; 2]) -> f64 {
    // The longest side gives the line's direction.
    let pos = |s: &Spot| [s.position.x, s.position.y];
    let sides = [(0, 1), (1, 2), (2, 0)];
    let length = |(i, j): (usize, usize)| {
        let (u, w) = (pos(&corners[i]), pos(&corners[j]));
        (w[0] - u[0]).hypot(w[1] - u[1])
    };
    let (i, j) = sides
        .into_iter()
        .max_by(|&s, &t| length(s).total_cmp(&length(t)))
        .expect("three sides");
    let (u, w) = (pos(&corners[i]), pos(&corners[j]));
    let d = [w[0] - u[0], w[1] - u[1]];
    let along = |q: [f64; 2]| (q[0] - u[0]) * d[0] + (q[1] - u[1]) * d[1];
    let mut on_line: Vec<(f64, f64)> = corners.iter().map(|c| (along(pos(c)), c.alt_m)).collect();
    on_line.sort_by(|x, y| x.0.total_cmp(&y.0));
    let t = along(p).clamp(on_line[0].0, on_line[2].0);
    let k = if t <= on_line[1].0 { 0 } else { 1 };
    let ((t0, h0), (t1, h1)) = (on_line[k], on_line[k + 1]);
    if t1 > t0 {
        let s = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
        (1.0 - s) * h0 + s * h1
    } else {
        h0
    }
}

impl Terrain for Tin {
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, TerrainError> {
        let outside = || {
            let (lat_deg, lon_deg) = self.frame.map_to_latlon(east_m, north_m);
            TerrainError::NotCovered {
                east_m,
                north_m,
                lat_deg,
                lon_deg,
                what: self.coverage.clone(),
            }
        };
        // Outside the points' box there is no triangle; and spade's search fails (panics) for
        // points far beyond the coordinates it was built with (1e300 m).
        let [west, east, south, north] = self.bounds;
        if !((west..=east).contains(&east_m) && (south..=north).contains(&north_m)) {
            return Err(outside());
        }
        let p = [east_m, north_m];
        match self.triangulation.locate(Point2::new(east_m, north_m)) {
            PositionInTriangulation::OnVertex(v) => Ok(self.triangulation.vertex(v).data().alt_m),
            PositionInTriangulation::OnFace(f) => Ok(self.in_face(f, p)),
            PositionInTriangulation::OnEdge(e) => {
                // Either triangle beside the edge gives the same value on it; a hull edge has
                // only one.
                let e = self.triangulation.directed_edge(e);
                let face = e
                    .face()
                    .as_inner()
                    .or_else(|| e.rev().face().as_inner())
                    .expect("an edge of a triangulation with faces borders an inner face");
                Ok(self.in_face(face.fix(), p))
            }
            PositionInTriangulation::OutsideOfConvexHull(_)
            | PositionInTriangulation::NoTriangulation => Err(outside()),
        }
    }

    fn describe(&self) -> String {
        format!("{} ({} points, Delaunay)", self.name, self.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geo::Geodetic;

    fn frame() -> MapFrame {
        MapFrame {
            local: LocalFrame::new(Geodetic {
                lat_deg: 47.397742,
                lon_deg: 8.545594,
                alt_m: 488.0,
            }),
            unit_m: 100.0,
        }
    }

    #[test]
    fn headers_name_the_columns_in_any_order() {
        assert_eq!(
            header("lat,lon,alt_m", 1).unwrap(),
            (Columns::LatLon, [1, 0, 2])
        );
        assert_eq!(
            header("alt_m lon lat", 1).unwrap(),
            (Columns::LatLon, [1, 2, 0])
        );
        assert_eq!(
            header("North_m;East_m;ALT_M", 1).unwrap(),
            (Columns::Metres, [1, 0, 2])
        );
        assert_eq!(
            header("east\tnorth\talt_m", 1).unwrap(),
            (Columns::MapUnits, [0, 1, 2])
        );
        assert!(header("x,y,z", 3)
            .unwrap_err()
            .contains("line 3: the header `x,y,z`"));
        assert!(header("lat,lon,alt_m,extra", 1).is_err());
        assert!(header("1,2,3", 1).unwrap_err().contains("no header line"));
    }

    #[test]
    fn map_units_and_lat_lon_land_in_metres() {
        let f = frame();
        let pts = parse_points("# c\n\neast,north,alt_m\n1.5, -2, 400\n", &f).unwrap();
        assert_eq!(pts, vec![([150.0, -200.0, 400.0], 4)]);
        let (lat, lon) = f.local.map_to_latlon(300.0, -700.0);
        let text = format!("lat,lon,alt_m\n{lat:.12},{lon:.12},500\n");
        let p = parse_points(&text, &f).unwrap()[0].0;
        assert!(
            (p[0] - 300.0).abs() < 1e-3 && (p[1] + 700.0).abs() < 1e-3,
            "{p:?}"
        );
        let bad = parse_points("lat,lon,alt_m\n95,8,500\n", &f).unwrap_err();
        assert!(bad.contains("line 2: lat 95"), "{bad}");
    }

    #[test]
    fn the_located_triangle_gives_the_convex_combination() {
        // One triangle A(0,0) 100 m, B(90,10) 130 m, C(20,80) 40 m; P = 0.2A + 0.5B + 0.3C.
        let pts = [[0.0, 0.0, 100.0], [90.0, 10.0, 130.0], [20.0, 80.0, 40.0]];
        let tin = Tin::new("t".into(), &frame(), &pts, |i| format!("point {i}")).unwrap();
        let p = [0.5 * 90.0 + 0.3 * 20.0, 0.5 * 10.0 + 0.3 * 80.0];
        let h = tin.height_m(p[0], p[1]).unwrap();
        assert!(
            (h - (0.2 * 100.0 + 0.5 * 130.0 + 0.3 * 40.0)).abs() < 1e-9,
            "{h}"
        );
        // On an edge (midpoint of AB) and on a vertex.
        assert!((tin.height_m(45.0, 5.0).unwrap() - 115.0).abs() < 1e-9);
        assert_eq!(tin.height_m(20.0, 80.0).unwrap(), 40.0);
        assert!(matches!(
            tin.height_m(-1.0, -1.0),
            Err(TerrainError::NotCovered { .. })
        ));
        assert!(matches!(
            tin.height_m(f64::NAN, 0.0),
            Err(TerrainError::NotCovered { .. })
        ));
        // Inside the points' bounding box but beyond the hull (past edge BC): the hull, not
        // the box check, refuses it.
        assert!(matches!(
            tin.height_m(80.0, 70.0),
            Err(TerrainError::NotCovered { .. })
        ));
    }
}
