//! `NAME-control.csv`: the optimal control in real time (paper §3.6), for a flight computer or
//! a spreadsheet: γ(t) = γ(t / T*), the heading along the costate.

use std::fmt::Write;

use super::numbers::push_fixed;

/// One sample of the optimal control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlRow {
    /// Time since the start, seconds (t = s T*).
    pub t_s: f64,
    /// Scaled time s ∈ [0, 1].
    pub s: f64,
    /// Position, metres east of the origin.
    pub east_m: f64,
    /// Position, metres north of the origin.
    pub north_m: f64,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// The costate ψ (map units of risk per length).
    pub psi: [f64; 2],
}

impl ControlRow {
    /// γ = atan2(ψy, ψx): the course angle of the paper, degrees counter-clockwise from east.
    pub fn gamma_deg(&self) -> f64 {
        self.psi[1].atan2(self.psi[0]).to_degrees()
    }

    /// The same course as a compass heading, degrees clockwise from north in [0, 360).
    pub fn course_deg(&self) -> f64 {
        (90.0 - self.gamma_deg()).rem_euclid(360.0)
    }
}

/// The CSV text: a header line, then one row per sample.
pub fn to_string(rows: &[ControlRow]) -> String {
    let mut out =
        String::from("t_s,s,east_m,north_m,lat_deg,lon_deg,gamma_deg,course_deg,psi_x,psi_y\n");
    for r in rows {
        let fixed = [
            (r.t_s, 4),
            (r.s, 6),
            (r.east_m, 3),
            (r.north_m, 3),
            (r.lat_deg, 8),
            (r.lon_deg, 8),
            (r.gamma_deg(), 4),
            (r.course_deg(), 4),
        ];
        for (x, decimals) in fixed {
            push_fixed(&mut out, x, decimals);
            out.push(',');
        }
        let _ = writeln!(out, "{:e},{:e}", r.psi[0], r.psi[1]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn course_is_the_compass_form_of_gamma() {
        let row = |psi| ControlRow {
            t_s: 0.0,
            s: 0.0,
            east_m: 0.0,
            north_m: 0.0,
            lat_deg: 0.0,
            lon_deg: 0.0,
            psi,
        };
        assert_eq!(row([1.0, 0.0]).course_deg(), 90.0);
        assert_eq!(row([0.0, 1.0]).course_deg(), 0.0);
        assert!((row([-1.0, -1.0]).course_deg() - 225.0).abs() < 1e-12);
        let text = to_string(&[row([0.0, -2.0])]);
        assert_eq!(text.lines().count(), 2);
        assert!(text.lines().nth(1).unwrap().contains(",-90.0000,180.0000,"));
    }
}
