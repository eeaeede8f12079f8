//! The PARAM_SET machine on a fake clock, and against the simulated vehicle through loss.

use std::time::Duration;

use mavlink::dialects::common::{
    MavMessage, MavParamError, MavParamType, PARAM_ERROR_DATA, PARAM_VALUE_DATA,
};

use super::*;
use crate::link::sim::{Path, Server, Sim};
use crate::link::testkit::*;

fn value(name: &str, v: f32) -> MavMessage {
    MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
        param_value: v,
        param_count: 900,
        param_index: u16::MAX,
        param_id: name.into(),
        param_type: MavParamType::MAV_PARAM_TYPE_INT8,
    })
}

/// The (name, value) of each PARAM_SET among `actions`.
fn sets<T>(actions: &[Action<T>]) -> Vec<(String, f32)> {
    sent(actions)
        .into_iter()
        .filter_map(|m| match m {
            MavMessage::PARAM_SET(p) if p.target_system == 1 => {
                Some((wire::param_name(&p.param_id), p.param_value))
            }
            _ => None,
        })
        .collect()
}

fn fence_on() -> ParamSet {
    ParamSet::new(
        &[("FENCE_ENABLE", 1.0), ("FENCE_TYPE", 6.0)],
        VEHICLE,
        timing(),
    )
    .unwrap()
}

#[test]
fn each_parameter_is_set_in_turn_and_a_lost_param_value_sends_it_again() {
    let clock = Clock::new();
    let mut p = fence_on();
    let out = p.start(clock.at(0));
    assert_eq!(sets(&out), [("FENCE_ENABLE".to_string(), 1.0)]);
    // Another parameter's PARAM_VALUE (the vehicle streams them) is not the answer.
    assert!(p
        .on_message(&value("FENCE_ACTION", 1.0), clock.at(10))
        .is_empty());
    // The answer was lost: PARAM_SET goes again after the timeout.
    assert_eq!(
        sets(&p.on_tick(clock.at(100))),
        [("FENCE_ENABLE".to_string(), 1.0)]
    );
    let out = p.on_message(&value("FENCE_ENABLE", 1.0), clock.at(130));
    assert_eq!(sets(&out), [("FENCE_TYPE".to_string(), 6.0)]);
    let got = succeeded(p.on_message(&value("FENCE_TYPE", 6.0), clock.at(160)));
    assert_eq!(
        got,
        [
            ("FENCE_ENABLE".to_string(), 1.0),
            ("FENCE_TYPE".to_string(), 6.0)
        ]
    );
    assert_eq!(p.sends(), 3);
    assert!(p.deadline().is_none());
}

#[test]
fn a_wrong_value_is_sent_again_then_believed_naming_what_the_vehicle_holds() {
    let (clock, mut p) = started(fence_on());
    p.on_message(&value("FENCE_ENABLE", 1.0), clock.at(5));
    // An echo of the old value may precede ours: it costs a try (3 retries).
    for t in 1..4 {
        let out = p.on_message(&value("FENCE_TYPE", 7.0), clock.at(10 + t));
        assert_eq!(sets(&out), [("FENCE_TYPE".to_string(), 6.0)], "try {t}");
    }
    let err = failed(p.on_message(&value("FENCE_TYPE", 7.0), clock.at(20)));
    let text = err.to_string();
    assert!(
        text.contains("FENCE_TYPE") && text.contains("holds 7, not 6"),
        "{text}"
    );
}

#[test]
fn a_parameter_the_vehicle_lacks_fails_after_the_retries_naming_it() {
    let (clock, mut p) =
        started(ParamSet::new(&[("FENCE_ENABLX", 1.0)], VEHICLE, timing()).unwrap());
    let mut resent = 0;
    let (t, r) = tick_until_done(&mut p, &clock, (1..100).map(|k| k * 50), |a| {
        resent += sets(a).len()
    })
    .unwrap();
    assert_eq!((t, resent, p.sends()), (400, 3, 4));
    let err = r.unwrap_err();
    let text = err.to_string();
    assert!(
        matches!(&err, LinkError::ParamNotSet { name, .. } if name == "FENCE_ENABLX"),
        "{err:?}"
    );
    assert!(
        text.contains("no parameter of this name") && text.contains("4 PARAM_SETs"),
        "{text}"
    );
}

#[test]
fn param_error_ends_the_set_at_once() {
    let (clock, mut p) = started(fence_on());
    let e = MavMessage::PARAM_ERROR(PARAM_ERROR_DATA {
        param_index: -1,
        target_system: 255,
        target_component: 190,
        param_id: "FENCE_ENABLE".into(),
        error: MavParamError::MAV_PARAM_ERROR_DOES_NOT_EXIST,
    });
    let err = failed(p.on_message(&e, clock.at(3)));
    assert!(err.to_string().contains("FENCE_ENABLE"), "{err}");
}

#[test]
fn bad_names_and_values_are_refused_before_anything_is_sent() {
    assert!(ParamSet::new(&[("", 1.0)], VEHICLE, timing()).is_err());
    assert!(ParamSet::new(&[("A_NAME_OF_17_CHRS", 1.0)], VEHICLE, timing()).is_err());
    assert!(ParamSet::new(&[("FENCE_TYPE", f32::NAN)], VEHICLE, timing()).is_err());
}

#[test]
fn the_sim_vehicle_takes_the_fence_parameters_through_twenty_percent_loss() {
    for seed in 1..=10 {
        let mut sim = Sim::new(Path::radio().lossy(0.2, 0.05), seed);
        sim.vehicle = Server::ardupilot(sim.now)
            .with_param("FENCE_ENABLE", 0.0, true)
            .with_param("FENCE_TYPE", 7.0, true);
        let mut p = ParamSet::new(
            &[("FENCE_ENABLE", 1.0), ("FENCE_TYPE", 4.0)],
            VEHICLE,
            adaptive(),
        )
        .unwrap();
        let (r, _) = sim.run(&mut p, Duration::from_secs(60));
        r.unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_eq!(sim.vehicle.param("FENCE_ENABLE"), Some(1.0));
        assert_eq!(sim.vehicle.param("FENCE_TYPE"), Some(4.0));
    }
    // An integer parameter keeps whole numbers: 4.5 is held as 4, and the set says so.
    let mut sim = Sim::new(Path::loopback(), 1);
    sim.vehicle = Server::ardupilot(sim.now).with_param("FENCE_TYPE", 7.0, true);
    let mut p = ParamSet::new(&[("FENCE_TYPE", 4.5)], VEHICLE, adaptive()).unwrap();
    let err = sim.run(&mut p, Duration::from_secs(60)).0.unwrap_err();
    assert!(err.to_string().contains("holds 4, not 4.5"), "{err}");
    // Newer ArduPilot answers an unknown name with PARAM_ERROR: no waiting out the retries.
    let mut sim = Sim::new(Path::loopback(), 1);
    sim.vehicle = Server::ardupilot(sim.now).param_errors();
    let mut p = ParamSet::new(&[("FENCE_ENABLE", 1.0)], VEHICLE, adaptive()).unwrap();
    let (r, took) = sim.run(&mut p, Duration::from_secs(60));
    assert!(matches!(r, Err(LinkError::ParamNotSet { .. })));
    assert_eq!(sim.vehicle.param_sets, 1, "{took:?}");
}
