//! The machines on the fence and the rally points, against the simulated vehicle
//! ([`super::sim`]): upload, read-back, verify and clear, clean and through loss, with each list
//! kept apart from the others.

use std::time::Duration;

use super::clear::Clear;
use super::download::{Download, DEFAULT_WINDOW};
use super::machine::{Timing, Transfer};
use super::sim::{Path, Server, Sim};
use super::testkit::{adaptive, mission, same_mission, VEHICLE};
use super::upload::Upload;
use super::verify::verify_list;
use super::LinkError;
use crate::fence::{Geofence, LatLonE7, RallyPoint, Zone};
use crate::mission::{Mission, MissionItem, MissionKind, Vehicle};

const S: fn(u64) -> Duration = Duration::from_secs;

fn at(i: i32) -> LatLonE7 {
    LatLonE7 {
        lat_e7: 473_977_420 + 1000 * i,
        lon_e7: 85_455_940 - 700 * i,
    }
}

/// A mission with a fence of two polygons, a circle and a return point, and three rally points
/// whose altitudes are not whole metres (the vehicle keeps whole metres).
fn fenced() -> Mission {
    let mut m = mission(20);
    m.fence = Geofence {
        zones: vec![
            Zone::Polygon {
                inclusion: true,
                vertices: (0..6).map(at).collect(),
            },
            Zone::Circle {
                inclusion: false,
                center: at(3),
                radius_m: 12.75,
            },
            Zone::Polygon {
                inclusion: false,
                vertices: (10..14).map(at).collect(),
            },
        ],
        return_point: Some(at(20)),
    };
    m.rally = (0..3)
        .map(|i| RallyPoint {
            position: at(30 + i),
            alt_m: 45.6 + i as f32,
        })
        .collect();
    m
}

/// Upload the list `kind` of `m` and read it back, as the session does.
fn send_and_read(
    sim: &mut Sim,
    m: &Mission,
    kind: MissionKind,
    timing: Timing,
) -> Result<Vec<MissionItem>, LinkError> {
    let mut up = Upload::of_kind(kind, &m.items_of(kind), VEHICLE, timing).unwrap();
    let (r, _) = sim.run(&mut up, S(3600));
    if let Err(e) = r {
        if !e.upload_may_be_complete() {
            return Err(e);
        }
    }
    let mut down =
        Download::of_kind(kind, VEHICLE, Vehicle::Copter, timing, 10_000).windowed(DEFAULT_WINDOW);
    down.seed_rtt(up.rtt());
    Ok(sim.run(&mut down, S(3600)).0?.items)
}

#[test]
fn mission_fence_and_rally_are_sent_read_back_and_verified_through_twenty_percent_loss() {
    let m = fenced();
    for seed in 1..=8 {
        let mut sim = Sim::new(Path::radio().lossy(0.2, 0.05), seed);
        for kind in MissionKind::ALL {
            let got = send_and_read(&mut sim, &m, kind, adaptive())
                .unwrap_or_else(|e| panic!("seed {seed}, {}: {e}", kind.name()));
            verify_list(kind, Vehicle::Copter, &m.items_of(kind), &got)
                .unwrap_or_else(|e| panic!("seed {seed}, {}: {e:?}", kind.name()));
        }
        // Each list is its own: the fence and rally uploads left the mission alone.
        let mission_back = Mission::new(
            Vehicle::Copter,
            sim.vehicle
                .stored(MissionKind::Mission)
                .iter()
                .map(|i| super::wire::item_from_wire(i).unwrap())
                .collect(),
        );
        assert!(same_mission(&mission_back, &mission(20)), "seed {seed}");
        assert_eq!(sim.vehicle.stored(MissionKind::Fence).len(), 12);
        assert_eq!(sim.vehicle.stored(MissionKind::Rally).len(), 3);
    }
}

#[test]
fn the_read_back_is_the_stored_form_and_verify_names_the_list_item_and_field() {
    let m = fenced();
    let mut sim = Sim::new(Path::loopback(), 1);
    let rally = send_and_read(&mut sim, &m, MissionKind::Rally, adaptive()).unwrap();
    // 45.6 m is kept as the int16 45, in frame 3 with zero params: verify takes it as stored.
    assert_eq!(
        rally.iter().map(|i| i.alt_m).collect::<Vec<_>>(),
        [45.0, 46.0, 47.0]
    );
    assert!(rally.iter().all(|i| i.frame == 3 && i.params == [0.0; 4]));
    let fence = send_and_read(&mut sim, &m, MissionKind::Fence, adaptive()).unwrap();
    assert_eq!(fence[6].params[0], 12.75, "the radius is kept as a float");
    assert!(fence.iter().all(|i| i.frame == 0 && i.alt_m == 0.0));
    // Another rally point read back: the item and field are named, and the list.
    let mut other = rally.clone();
    other[1].lat_e7 += 50;
    let e = verify_list(
        MissionKind::Rally,
        Vehicle::Copter,
        &m.items_of(MissionKind::Rally),
        &other,
    )
    .unwrap_err();
    assert_eq!(e.len(), 1);
    assert!(
        e[0].to_string().starts_with("rally item 1 latitude"),
        "{}",
        e[0]
    );
    // A fence with one item fewer: the count differs, and item 0 is compared too (no home).
    let mut short = fence.clone();
    short.pop();
    short[0].params[0] = 5.0;
    let e = verify_list(
        MissionKind::Fence,
        Vehicle::Copter,
        &m.items_of(MissionKind::Fence),
        &short,
    )
    .unwrap_err();
    let text: Vec<String> = e.iter().map(|x| x.to_string()).collect();
    assert!(
        text[0].starts_with("fence item count: sent 12, read back 11"),
        "{text:?}"
    );
    assert!(
        text[1].starts_with("fence item 0 param1: sent 6"),
        "{text:?}"
    );
}

#[test]
fn clearing_the_fence_leaves_the_mission_and_the_rally_points() {
    let m = fenced();
    let mut sim = Sim::new(Path::radio().lossy(0.2, 0.0), 5);
    for kind in MissionKind::ALL {
        send_and_read(&mut sim, &m, kind, adaptive()).unwrap();
    }
    let mut clear = Clear::of_kind(MissionKind::Fence, VEHICLE, adaptive());
    sim.run(&mut clear, S(60)).0.unwrap();
    assert!(sim.vehicle.stored(MissionKind::Fence).is_empty());
    assert_eq!(sim.vehicle.stored(MissionKind::Mission).len(), 20);
    assert_eq!(sim.vehicle.stored(MissionKind::Rally).len(), 3);
    let mut down = Download::of_kind(MissionKind::Fence, VEHICLE, Vehicle::Copter, adaptive(), 99);
    assert!(sim.run(&mut down, S(60)).0.unwrap().items.is_empty());
}

#[test]
fn a_refused_fence_keeps_the_old_one_and_too_many_rally_points_are_refused_up_front() {
    let m = fenced();
    let mut sim = Sim::new(Path::loopback(), 2);
    sim.vehicle = Server::ardupilot(sim.now).max_items(MissionKind::Rally, 2);
    send_and_read(&mut sim, &m, MissionKind::Fence, adaptive()).unwrap();
    // A polygon whose vertices disagree on their count: ArduPilot takes every item, then
    // `validate_fence` fails and the fence stays as it was.
    let mut bad = m.items_of(MissionKind::Fence);
    bad[2].params[0] = 5.0;
    let mut up = Upload::of_kind(MissionKind::Fence, &bad, VEHICLE, adaptive()).unwrap();
    let err = sim.run(&mut up, S(60)).0.unwrap_err();
    assert!(err.to_string().contains("MAV_MISSION_ERROR"), "{err}");
    assert_eq!(sim.vehicle.stored(MissionKind::Fence).len(), 12);
    assert_eq!(sim.vehicle.stored(MissionKind::Fence)[2].param1, 6.0);
    // Three rally points for a vehicle that keeps two: NO_SPACE before anything changed.
    let mut up = Upload::of_kind(
        MissionKind::Rally,
        &m.items_of(MissionKind::Rally),
        VEHICLE,
        adaptive(),
    )
    .unwrap();
    let err = sim.run(&mut up, S(60)).0.unwrap_err();
    assert!(matches!(err, LinkError::CountRefused { .. }), "{err}");
}
