//! The vehicle's view of a height model, against closed forms.

use super::*;
use crate::geo::{Geodetic, LocalFrame};

fn frame() -> MapFrame {
    MapFrame {
        local: LocalFrame::new(Geodetic {
            lat_deg: 47.3977,
            lon_deg: 8.5456,
            alt_m: 400.0,
        }),
        unit_m: 1.0,
    }
}

/// h = 420 + 0.03·east − 0.02·north (a plane in the map), covered within `half_m` of the
/// origin on each axis.
struct Plane {
    half_m: f64,
}

impl Terrain for Plane {
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, TerrainError> {
        if east_m.abs() > self.half_m || north_m.abs() > self.half_m {
            return Err(TerrainError::NotCovered {
                east_m,
                north_m,
                lat_deg: 0.0,
                lon_deg: 0.0,
                what: "plane".into(),
            });
        }
        Ok(420.0 + 0.03 * east_m - 0.02 * north_m)
    }
    fn describe(&self) -> String {
        "plane".into()
    }
}

#[test]
fn served_heights_round_to_the_metre_within_int16() {
    assert_eq!(served_height(411.5), Some(412));
    assert_eq!(served_height(411.49), Some(411));
    assert_eq!(served_height(-12.5), Some(-13));
    assert_eq!(served_height(32767.4), Some(32767));
    assert_eq!(served_height(32767.6), None);
    assert_eq!(served_height(f64::NAN), None);
}

#[test]
fn a_plane_is_held_within_the_rounding() {
    let (f, plane) = (frame(), Plane { half_m: 5000.0 });
    for spacing in [30u16, 100] {
        let v = VehicleGround::new(&plane, &f, spacing);
        let mut worst: f64 = 0.0;
        for i in 0..40 {
            for j in 0..40 {
                let (e, n) = (
                    -2000.0 + 101.3 * f64::from(i),
                    -1900.0 + 97.1 * f64::from(j),
                );
                let got = v.height_m(e, n).unwrap();
                worst = worst.max((got - plane.height_m(e, n).unwrap()).abs());
            }
        }
        // Bilinear interpolation of a plane is exact up to the map's curvature against the
        // grid's (centimetres over a few km); the rest is the metre rounding.
        assert!(worst <= 0.5 + 0.02, "spacing {spacing}: {worst}");
        assert!(worst > 0.1, "the rounding shows: {worst}");
    }
}

#[test]
fn no_height_where_a_corner_of_the_square_is_not_covered() {
    let (f, plane) = (frame(), Plane { half_m: 1000.0 });
    let v = VehicleGround::new(&plane, &f, 100);
    assert!(v.height_m(0.0, 0.0).is_ok());
    // Within a grid step of the edge some square has a corner outside.
    assert!((0..20).any(|k| v.height_m(1000.0 - 5.0 * f64::from(k), 0.0).is_err()));
    let err = v.height_m(1100.0, 0.0).unwrap_err().to_string();
    assert!(err.contains("100 m terrain grid"), "{err}");
}
