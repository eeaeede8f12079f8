//! Local east/north/up ↔ WGS-84, around the mission's origin.
//!
//! The map of a mission is the tangent plane at the origin: a map point (east, north) is the
//! ENU point (east, north, 0), and its latitude and longitude are those of the ENU point
//! through ECEF. Heights are kept apart from the plane: mission altitudes are heights above
//! sea level (AMSL) at the point, not ENU "up", which falls away from the ground by about
//! d²/2R (7.8 m at 10 km). The origin's AMSL altitude stands in for its ellipsoidal height;
//! the geoid's undulation is constant to centimetres over a mission, so nothing moves.

/// WGS-84 semi-major axis (m).
const A: f64 = 6_378_137.0;
/// WGS-84 flattening.
const F: f64 = 1.0 / 298.257_223_563;
/// First eccentricity squared.
const E2: f64 = F * (2.0 - F);

/// A geodetic position: latitude and longitude in degrees, height in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodetic {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
    /// Height, metres.
    pub alt_m: f64,
}

/// Geodetic (degrees, metres) to Earth-centred Earth-fixed (metres).
pub fn geodetic_to_ecef(p: Geodetic) -> [f64; 3] {
    let (lat, lon) = (p.lat_deg.to_radians(), p.lon_deg.to_radians());
    let n = A / (1.0 - E2 * lat.sin().powi(2)).sqrt();
    [
        (n + p.alt_m) * lat.cos() * lon.cos(),
        (n + p.alt_m) * lat.cos() * lon.sin(),
        (n * (1.0 - E2) + p.alt_m) * lat.sin(),
    ]
}

/// Earth-centred Earth-fixed (metres) to geodetic, by fixed-point iteration on the latitude
/// (converges to 1e-12 rad in a handful of steps anywhere but at the Earth's centre).
pub fn ecef_to_geodetic(x: [f64; 3]) -> Geodetic {
    let p = x[0].hypot(x[1]);
    let lon = x[1].atan2(x[0]);
    let mut lat = x[2].atan2(p * (1.0 - E2));
    let mut h = 0.0;
    for _ in 0..10 {
        let n = A / (1.0 - E2 * lat.sin().powi(2)).sqrt();
        h = if lat.cos().abs() > 1e-9 {
            p / lat.cos() - n
        } else {
            x[2].abs() / lat.sin().abs() - n * (1.0 - E2)
        };
        let next = x[2].atan2(p * (1.0 - E2 * n / (n + h)));
        let done = (next - lat).abs() < 1e-14;
        lat = next;
        if done {
            break;
        }
    }
    Geodetic {
        lat_deg: lat.to_degrees(),
        lon_deg: lon.to_degrees(),
        alt_m: h,
    }
}

/// The local east/north/up frame at a mission's origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    origin: Geodetic,
    origin_ecef: [f64; 3],
    /// Rows: east, north, up unit vectors in ECEF.
    axes: [[f64; 3]; 3],
}

impl LocalFrame {
    /// The ENU frame whose origin is `origin` (its altitude is the frame's zero height).
    pub fn new(origin: Geodetic) -> Self {
        let (lat, lon) = (origin.lat_deg.to_radians(), origin.lon_deg.to_radians());
        let (sl, cl, so, co) = (lat.sin(), lat.cos(), lon.sin(), lon.cos());
        LocalFrame {
            origin,
            origin_ecef: geodetic_to_ecef(origin),
            axes: [
                [-so, co, 0.0],
                [-sl * co, -sl * so, cl],
                [cl * co, cl * so, sl],
            ],
        }
    }

    /// The origin this frame was built on.
    pub fn origin(&self) -> Geodetic {
        self.origin
    }

    /// ENU metres to geodetic.
    pub fn enu_to_geodetic(&self, enu: [f64; 3]) -> Geodetic {
        let mut x = self.origin_ecef;
        for (k, xk) in x.iter_mut().enumerate() {
            *xk += (0..3).map(|r| self.axes[r][k] * enu[r]).sum::<f64>();
        }
        ecef_to_geodetic(x)
    }

    /// Geodetic to ENU metres.
    pub fn geodetic_to_enu(&self, p: Geodetic) -> [f64; 3] {
        let x = geodetic_to_ecef(p);
        let d = [
            x[0] - self.origin_ecef[0],
            x[1] - self.origin_ecef[1],
            x[2] - self.origin_ecef[2],
        ];
        self.axes.map(|r| r[0] * d[0] + r[1] * d[1] + r[2] * d[2])
    }

    /// Latitude and longitude (degrees) of the map point (east, north) in metres.
    pub fn map_to_latlon(&self, east_m: f64, north_m: f64) -> (f64, f64) {
        let g = self.enu_to_geodetic([east_m, north_m, 0.0]);
        (g.lat_deg, g.lon_deg)
    }

    /// The map point (east, north) in metres of a latitude and longitude (degrees): the inverse
    /// of [`LocalFrame::map_to_latlon`], found by Newton on the tangent plane.
    pub fn latlon_to_map(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        // The point on the ellipsoid's surface under (lat, lon) lies slightly below the plane;
        // the tangent-plane point with the same latitude and longitude sits on the normal
        // through it, so solve map_to_latlon(e, n) = (lat, lon) by Newton.
        let g = Geodetic {
            lat_deg,
            lon_deg,
            alt_m: self.origin.alt_m,
        };
        let enu = self.geodetic_to_enu(g);
        let (mut e, mut n) = (enu[0], enu[1]);
        for _ in 0..6 {
            let (la, lo) = self.map_to_latlon(e, n);
            let (dla, dlo) = (lat_deg - la, lon_deg - lo);
            if dla.abs() < 1e-13 && dlo.abs() < 1e-13 {
                break;
            }
            let h = 1.0;
            let (la_e, lo_e) = self.map_to_latlon(e + h, n);
            let (la_n, lo_n) = self.map_to_latlon(e, n + h);
            let j = [[la_e - la, la_n - la], [lo_e - lo, lo_n - lo]];
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            e += (j[1][1] * dla - j[0][1] * dlo) / det;
            n += (-j[1][0] * dla + j[0][0] * dlo) / det;
        }
        (e, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zurich() -> LocalFrame {
        LocalFrame::new(Geodetic {
            lat_deg: 47.397742,
            lon_deg: 8.545594,
            alt_m: 488.0,
        })
    }

    #[test]
    fn known_ecef_of_equator_and_pole() {
        let x = geodetic_to_ecef(Geodetic {
            lat_deg: 0.0,
            lon_deg: 90.0,
            alt_m: 0.0,
        });
        assert!((x[0]).abs() < 1e-9 && (x[1] - A).abs() < 1e-9 && x[2].abs() < 1e-9);
        let b = A * (1.0 - F);
        let x = geodetic_to_ecef(Geodetic {
            lat_deg: 90.0,
            lon_deg: 0.0,
            alt_m: 100.0,
        });
        assert!((x[2] - b - 100.0).abs() < 1e-6, "{x:?}");
    }

    #[test]
    fn ecef_round_trip_is_sub_millimetre() {
        for &(lat, lon, h) in &[
            (47.4, 8.5, 488.0),
            (-33.9, 151.2, 0.0),
            (89.9, -120.0, 3000.0),
            (0.0, 0.0, -50.0),
        ] {
            let g = ecef_to_geodetic(geodetic_to_ecef(Geodetic {
                lat_deg: lat,
                lon_deg: lon,
                alt_m: h,
            }));
            assert!((g.lat_deg - lat).abs() < 1e-10 && (g.lon_deg - lon).abs() < 1e-10);
            assert!((g.alt_m - h).abs() < 1e-4, "{g:?}");
        }
    }

    #[test]
    fn map_round_trip_over_fifty_kilometres() {
        let f = zurich();
        for &(e, n) in &[
            (0.0, 0.0),
            (1234.5, -987.6),
            (50_000.0, 30_000.0),
            (-40_000.0, 45_000.0),
        ] {
            let (lat, lon) = f.map_to_latlon(e, n);
            let (e2, n2) = f.latlon_to_map(lat, lon);
            assert!(
                (e - e2).abs() < 1e-3 && (n - n2).abs() < 1e-3,
                "{e} {n} -> {e2} {n2}"
            );
        }
    }

    #[test]
    fn enu_is_a_rotation_of_ecef() {
        // The ENU norm equals the ECEF chord, whatever the direction.
        let f = zurich();
        let p = Geodetic {
            lat_deg: 47.5,
            lon_deg: 8.7,
            alt_m: 900.0,
        };
        let enu = f.geodetic_to_enu(p);
        let (a, b) = (geodetic_to_ecef(f.origin()), geodetic_to_ecef(p));
        let chord = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        let norm = (enu[0].powi(2) + enu[1].powi(2) + enu[2].powi(2)).sqrt();
        assert!((chord - norm).abs() < 1e-6);
        let back = f.enu_to_geodetic(enu);
        assert!((back.lat_deg - p.lat_deg).abs() < 1e-10 && (back.alt_m - p.alt_m).abs() < 1e-4);
    }

    #[test]
    fn one_degree_of_latitude_is_about_111_km() {
        let f = LocalFrame::new(Geodetic {
            lat_deg: 45.0,
            lon_deg: 0.0,
            alt_m: 0.0,
        });
        let (_, n) = f.latlon_to_map(45.5, 0.0);
        let (_, s) = f.latlon_to_map(44.5, 0.0);
        // Meridian arc for 1° at 45°: 111 132.9 m (the plane chord is shorter by < 1 m).
        assert!(((n - s) - 111_132.9).abs() < 5.0, "{}", n - s);
    }
}

/// The mission's map: the tangent plane at the origin, in map units of `unit_m` metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapFrame {
    /// The ENU frame at the origin (home).
    pub local: LocalFrame,
    /// Metres per map unit.
    pub unit_m: f64,
}

impl MapFrame {
    /// Latitude and longitude (degrees) of a map point in map units.
    pub fn to_latlon(&self, p: [f64; 2]) -> (f64, f64) {
        self.local
            .map_to_latlon(p[0] * self.unit_m, p[1] * self.unit_m)
    }

    /// The map point (map units) of a latitude and longitude (degrees).
    pub fn from_latlon(&self, lat_deg: f64, lon_deg: f64) -> [f64; 2] {
        let (e, n) = self.local.latlon_to_map(lat_deg, lon_deg);
        [e / self.unit_m, n / self.unit_m]
    }

    /// A map point in map units as (east, north) metres.
    pub fn to_metres(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] * self.unit_m, p[1] * self.unit_m]
    }
}
