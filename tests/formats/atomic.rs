//! Atomic writes: whole files only, no temporaries left, all-or-nothing for several files.

use std::fs;

use mavplan::formats::{self, FormatError};

use super::*;

#[test]
fn write_atomic_replaces_whole_and_leaves_no_temporary() {
    let dir = tmp();
    let target = dir.path().join("m.waypoints");
    formats::write_atomic(&target, b"first").unwrap();
    formats::write_atomic(&target, b"second, longer").unwrap();
    assert_eq!(fs::read(&target).unwrap(), b"second, longer");
    assert_eq!(names_in(dir.path()), ["m.waypoints"]);

    // The target is a folder: the rename fails, the folder stays, no temporary is left.
    let folder = dir.path().join("taken");
    fs::create_dir(&folder).unwrap();
    fs::write(folder.join("inside"), b"keep").unwrap();
    let e = formats::write_atomic(&folder, b"x").unwrap_err();
    assert!(e.to_string().contains("taken"), "{e}");
    assert_eq!(names_in(dir.path()), ["m.waypoints", "taken"]);
    assert_eq!(fs::read(folder.join("inside")).unwrap(), b"keep");

    // A missing folder: an error naming the file, nothing created.
    let e = formats::write_atomic(&dir.path().join("nope/m.plan"), b"x").unwrap_err();
    assert!(
        matches!(e, FormatError::Io { .. }) && e.to_string().contains("nope/m.plan"),
        "{e}"
    );
}

#[test]
fn a_reader_never_sees_a_partial_file() {
    let dir = tmp();
    let target = dir.path().join("big.plan");
    let a = vec![b'a'; 1 << 20];
    let b = vec![b'b'; (1 << 20) + 4096];
    formats::write_atomic(&target, &a).unwrap();
    let reader_target = target.clone();
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let stop = done.clone();
    let reader = std::thread::spawn(move || {
        let mut reads = 0;
        while !stop.load(std::sync::atomic::Ordering::Relaxed) || reads == 0 {
            let got = fs::read(&reader_target).unwrap();
            let whole_a = got.len() == 1 << 20 && got.iter().all(|&c| c == b'a');
            let whole_b = got.len() == (1 << 20) + 4096 && got.iter().all(|&c| c == b'b');
            assert!(whole_a || whole_b, "partial file of {} bytes", got.len());
            reads += 1;
        }
        reads
    });
    for i in 0..40 {
        formats::write_atomic(&target, if i % 2 == 0 { &b } else { &a }).unwrap();
    }
    done.store(true, std::sync::atomic::Ordering::Relaxed);
    assert!(reader.join().unwrap() > 0);
    assert_eq!(names_in(dir.path()), ["big.plan"]);
}

#[test]
fn write_all_atomic_is_all_or_nothing() {
    let dir = tmp();
    let (w, p) = (dir.path().join("m.waypoints"), dir.path().join("m.plan"));
    fs::write(&w, b"old waypoints").unwrap();
    formats::write_all_atomic(&[(&w, b"new waypoints"), (&p, b"new plan")]).unwrap();
    assert_eq!(fs::read(&w).unwrap(), b"new waypoints");
    assert_eq!(fs::read(&p).unwrap(), b"new plan");

    // The third file cannot be written: neither of the first two changes, no temporaries remain.
    let missing = dir.path().join("missing/m.geojson");
    let e = formats::write_all_atomic(&[(&w, b"newer"), (&p, b"newer"), (&missing, b"{}")])
        .unwrap_err();
    assert!(e.to_string().contains("missing/m.geojson"), "{e}");
    assert_eq!(fs::read(&w).unwrap(), b"new waypoints");
    assert_eq!(fs::read(&p).unwrap(), b"new plan");
    assert_eq!(names_in(dir.path()), ["m.plan", "m.waypoints"]);

    // A rename that fails after another succeeded says which targets were replaced.
    let folder = dir.path().join("taken");
    fs::create_dir(&folder).unwrap();
    let e = formats::write_all_atomic(&[(&w, b"newest"), (&folder, b"x"), (&p, b"newest")])
        .unwrap_err();
    match &e {
        FormatError::PartlyReplaced { replaced, .. } => {
            assert_eq!(replaced, std::slice::from_ref(&w))
        }
        other => panic!("expected PartlyReplaced, got {other}"),
    }
    assert_eq!(
        fs::read(&p).unwrap(),
        b"new plan",
        "the file after the failed rename is untouched"
    );
    assert_eq!(names_in(dir.path()), ["m.plan", "m.waypoints", "taken"]);
}
