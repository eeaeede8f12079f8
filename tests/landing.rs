//! The items a vehicle flies as planned: a plane's airspeed target and its landing glide, a
//! copter's landing on the ground at the goal, the speed item where QGroundControl folds it;
//! each checked against an independent walk of the terrain.

use mavplan::mission::{cmd, AltFrame, Mission, MissionItem};
use mavplan::pipeline::{self, Planned};
use mavplan::progress::Silent;
use mavplan_testkit::repo;

/// A bundled mission with `[mission]` keys replaced (`"finish = \"rtl\""` → `"finish = \"land\""`).
fn planned(mission: &str, edits: &[(&str, &str)]) -> Result<Planned, String> {
    let path = repo().join("missions").join(mission);
    let mut text = std::fs::read_to_string(&path).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{mission} has no {from:?}");
        text = text.replace(from, to);
    }
    let spec = mavplan::spec::parse(&text, &path).map_err(|e| e.to_string())?;
    pipeline::plan_mission(spec, &Silent).map_err(|e| e.to_string())
}

fn commands(m: &Mission) -> Vec<u16> {
    m.items.iter().map(|i| i.command).collect()
}

/// Map metres (east, north) of an item's position.
fn metres(p: &Planned, item: &MissionItem) -> [f64; 2] {
    let (e, n) = p
        .spec
        .frame
        .local
        .latlon_to_map(item.lat_deg(), item.lon_deg());
    [e, n]
}

/// The speed item follows the first waypoint (QGroundControl folds it there; the route starts
/// there) with the vehicle's speed type.
fn assert_speed_after_first_waypoint(p: &Planned, speed_type: f32) {
    let c = commands(&p.mission);
    let first = c
        .iter()
        .skip(1)
        .position(|&k| k == cmd::NAV_WAYPOINT)
        .unwrap()
        + 1;
    let s = &p.mission.items[first + 1];
    assert_eq!(s.command, cmd::DO_CHANGE_SPEED, "{c:?}");
    assert_eq!(s.params[0], speed_type);
    assert_eq!(s.params[1], p.plan.timing.speed_mps as f32);
    assert_eq!(c.iter().filter(|&&k| k == cmd::DO_CHANGE_SPEED).count(), 1);
}

#[test]
fn a_plane_flies_airspeed_and_glides_on_from_the_goal_to_the_ground() {
    for (mission, edits) in [
        (
            "paper-fig6.toml",
            vec![("finish = \"rtl\"", "finish = \"land\"")],
        ),
        (
            "paper-fig2.toml",
            vec![
                ("finish = \"rtl\"", "finish = \"land\""),
                ("vehicle = \"copter\"", "vehicle = \"plane\""),
            ],
        ),
    ] {
        let p = planned(mission, &edits).unwrap();
        assert_speed_after_first_waypoint(&p, 0.0);
        let items = &p.mission.items;
        let c = commands(&p.mission);
        let n = items.len();
        // …, DO_LAND_START, the goal, NAV_LAND.
        assert_eq!(
            &c[n - 3..],
            [cmd::DO_LAND_START, cmd::NAV_WAYPOINT, cmd::NAV_LAND]
        );
        let (start, goal, land) = (&items[n - 3], &items[n - 2], &items[n - 1]);
        assert_eq!(
            (start.lat_e7, start.lon_e7, start.alt_m),
            (goal.lat_e7, goal.lon_e7, goal.alt_m)
        );

        // The glide, walked here every half metre against the terrain model: from the goal at
        // its altitude to the touchdown on the ground, never closer to the terrain than the
        // clearance less the tolerance, falling linearly to nothing at the touchdown.
        let t = p
            .landing
            .as_ref()
            .expect("a plane that lands has a touchdown")
            .touchdown;
        let home_alt = p.home.alt_m;
        let a = metres(&p, goal);
        let b = metres(&p, land);
        let ground = p.terrain.height_m(b[0], b[1]).unwrap();
        assert!(
            (f64::from(land.alt_m) - (ground - home_alt)).abs() < 0.01,
            "NAV_LAND on the ground"
        );
        let (alt_a, alt_b) = (
            f64::from(goal.alt_m) + home_alt,
            f64::from(land.alt_m) + home_alt,
        );
        let length = (b[0] - a[0]).hypot(b[1] - a[1]);
        let slope = (alt_a - alt_b) / length;
        assert!(
            slope > 0.0 && slope <= 0.10 + 1e-4,
            "{mission}: glide slope {slope}"
        );
        assert!(
            (length - t.glide_m).abs() < 0.05,
            "{mission}: {length} vs {}",
            t.glide_m
        );
        let need_at_goal = p.spec.altitude.clearance_m - p.spec.legs.tolerance_m;
        let steps = (length / 0.5).ceil() as usize;
        let mut least = f64::INFINITY;
        for k in 0..=steps {
            let u = k as f64 / steps as f64;
            let (e, nn) = (a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]));
            let height = alt_a + u * (alt_b - alt_a) - p.terrain.height_m(e, nn).unwrap();
            least = least.min(height - need_at_goal * (1.0 - u));
        }
        // f32 altitudes on the wire: a few centimetres.
        assert!(
            least > -0.05,
            "{mission}: the glide comes {least:.3} m too close"
        );
        assert!(
            (slope.atan().to_degrees() - t.glide_deg).abs() < 0.01,
            "{mission}: {slope} vs {}°",
            t.glide_deg
        );

        // The profile shows it.
        let dir = tempfile::tempdir().unwrap();
        let files = pipeline::render(&p, dir.path()).unwrap();
        let (_, profile) = files
            .iter()
            .find(|(f, _)| f.to_string_lossy().ends_with("-profile.svg"))
            .unwrap();
        let svg = String::from_utf8_lossy(profile);
        assert!(
            svg.contains("landing glide, "),
            "{mission}: the profile shows the glide"
        );
    }
}

#[test]
fn a_copter_lands_on_the_ground_at_the_goal_in_every_frame() {
    for frame in ["relative", "amsl", "terrain"] {
        let p = planned(
            "zurich-dem.toml",
            &[
                ("finish = \"rtl\"", "finish = \"land\""),
                ("frame = \"relative\"", &format!("frame = \"{frame}\"")),
            ],
        )
        .unwrap();
        assert!(p.landing.is_none());
        assert_speed_after_first_waypoint(&p, 1.0);
        let items = &p.mission.items;
        let (goal, land) = (&items[items.len() - 2], &items[items.len() - 1]);
        assert_eq!(land.command, cmd::NAV_LAND);
        assert_eq!((land.lat_e7, land.lon_e7), (goal.lat_e7, goal.lon_e7));
        let at = metres(&p, land);
        let ground = p.terrain.height_m(at[0], at[1]).unwrap();
        let want = match p.spec.items.frame {
            AltFrame::Relative => ground - p.home.alt_m,
            AltFrame::Amsl => ground,
            AltFrame::Terrain => 0.0,
        };
        assert!(
            (f64::from(land.alt_m) - want).abs() < 0.01,
            "{frame}: {} vs {want}",
            land.alt_m
        );
    }
}

#[test]
fn a_plane_that_would_glide_into_a_hill_is_refused() {
    // The paper's plane mission, landing, with a 200 m hill 50 m wide put halfway along the
    // glide it plans without the hill; the route itself ends before the hill.
    let land = [("finish = \"rtl\"", "finish = \"land\"")];
    let clear = planned("paper-fig6.toml", &land).unwrap();
    let t = clear.landing.as_ref().unwrap().touchdown;
    let goal = clear.waypoints.last().unwrap();
    let unit = clear.spec.frame.unit_m;
    let mid = [
        (goal.east_m + t.east_m) / 2.0 / unit,
        (goal.north_m + t.north_m) / 2.0 / unit,
    ];
    let hill = format!(
        "[[terrain.bump]]\ncenter = [{}, {}]\na = {}\nc = {c}\nd = {c}\n\n[altitude]",
        mid[0],
        mid[1],
        200.0 / unit,
        c = (unit / 50.0).powi(2)
    );
    let err = planned("paper-fig6.toml", &[land[0], ("[altitude]", &hill)])
        .err()
        .expect("refused");
    assert!(
        err.contains("mission.finish = \"land\" for a plane: the glide"),
        "{err}"
    );
    assert!(
        err.contains("finish = \"rtl\""),
        "says what to do instead: {err}"
    );
}
