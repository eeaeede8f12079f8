//! The testkit's fixtures are what the bundled missions say, so that tests built on them test
//! the example a user runs.

use std::path::Path;

use mavplan::spec;
use mavplan_testkit::paper::{self, HAZARDS, TOTAL_A};
use mavplan_testkit::{origin_toml, repo, ZURICH};

#[test]
fn zurich_is_the_origin_of_the_bundled_missions() {
    for name in ["paper-fig2.toml", "zurich-dem.toml"] {
        let text = std::fs::read_to_string(repo().join("missions").join(name)).unwrap();
        assert!(text.contains(&origin_toml(ZURICH)), "{name}");
    }
}

#[test]
fn the_papers_constants_are_the_bundled_mission() {
    let text = paper::route_toml() + &HAZARDS.iter().map(paper::hazard_toml).collect::<String>();
    let written = spec::parse(&text, Path::new("paper.toml")).unwrap();
    let bundled = paper::spec();
    assert_eq!(written.plan.field, paper::field());
    assert_eq!(bundled.plan.field, paper::field());
    assert_eq!(written.plan.chord(), bundled.plan.chord());
    assert_eq!(TOTAL_A, 8.0);
}
