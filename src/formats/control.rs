//! `NAME-control.csv`: the optimal control in real time (paper §3.6), for a flight computer or
//! a spreadsheet: γ(t) = γ(t / T*), the heading along the costate.

use std::fmt::Write;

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
        let _ = writeln!(
            out,
            "{:.4},{:.6},{:.3},{:.3},{:.8},{:.8},{:.4},{:.4},{:e},{:e}",
            r.t_s,
            r.s,
            r.east_m,
            r.north_m,
            r.lat_deg,
            r.lon_deg,
            r.gamma_deg(),
            r.course_deg(),
            r.psi[0],
            r.psi[1]
        );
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
