//! mavplan: risk-minimal, terrain-following UAV missions, planned with the maximum principle
//! (Andreev, Miller, Miller, Stepanyan 2012) and delivered to autopilots over MAVLink.
//!
//! The data flows one way: mission file → [`spec`] → [`plan`] (over the [`risk`] field) →
//! [`path3d`] (over the [`terrain`]) → [`waypoints`] (and the [`fence`]) → [`mission`] →
//! [`formats`] | [`link`].
//! Each stage is a function from data to data and owns its options; [`spec`] is the one
//! translator from the mission file's keys to them, and [`pipeline`] hands each stage's output
//! to the next (docs/architecture.md tells the story).
//!
//! The modules and the only edges allowed between them (a module may `use crate::X` for the X
//! in its row, nothing else); `tests/architecture.rs` reads this table and fails on any other
//! edge, and on input or output outside the column that allows it:
//!
//! | module      | what it is                                        | may use                                                              | I/O            |
//! |-------------|---------------------------------------------------|----------------------------------------------------------------------|----------------|
//! | `geo`       | WGS-84 ↔ local east/north/up, the map frame       |                                                                      |                |
//! | `progress`  | how long operations report how far they are       |                                                                      |                |
//! | `risk`      | the hazard field f, its gradient and Hessian      |                                                                      |                |
//! | `terrain`   | height models behind one trait, the DEM readers   | geo, risk                                                            | files          |
//! | `plan`      | the 2D planner (maximum principle, V̄ sweep)       | risk, progress                                                       |                |
//! | `path3d`    | altitude profile, smooth 3D curve, constant speed | geo, risk, terrain                                                   |                |
//! | `waypoints` | legs within tolerance, their clearance, a landing | geo, path3d, risk, terrain                                           |                |
//! | `fence`     | geofence zones and rally points, the legs checked | geo, risk, terrain                                                   |                |
//! | `mission`   | MAVLink mission items, ArduPilot's conventions    | geo, waypoints, fence                                                |                |
//! | `flight`    | what a vehicle flew: track, events, modes         | mission                                                              |                |
//! | `fidelity`  | how faithfully a flight followed its plan         | geo, risk, terrain, flight                                           |                |
//! | `formats`   | the files: .waypoints, .plan, GeoJSON, SVG, CSV   | geo, risk, plan, fence, mission, flight                              | files          |
//! | `link`      | MAVLink transfers: sans-IO machines, the driver   | geo, terrain, fence, mission, flight, progress                       | files, network |
//! | `spec`      | the mission file, checked, into stage options     | geo, risk, terrain, plan, path3d, waypoints, fence, mission          | files          |
//! | `pipeline`  | runs the stages in order, renders the outputs     | geo, risk, terrain, plan, path3d, waypoints, fence, mission, formats, spec, progress, flight, fidelity, link |   |
//! | `summary`   | the JSON summary and the table a person reads     | plan, path3d, waypoints, fence, mission, pipeline, flight, fidelity  |                |
//!
//! I/O: `files` reads or writes files (the mission file, DEMs, the outputs, a signing key);
//! `network` opens connections. The binary (`src/main.rs`) may use everything.

pub mod fence;
pub mod fidelity;
pub mod flight;
pub mod formats;
pub mod geo;
pub mod link;
pub mod mission;
pub mod path3d;
pub mod pipeline;
pub mod plan;
pub mod progress;
pub mod risk;
pub mod spec;
pub mod summary;
pub mod terrain;
pub mod waypoints;
