//! mavplan: risk-minimal, terrain-following UAV missions, planned with the maximum principle
//! (Andreev, Miller, Miller, Stepanyan 2012) and delivered to autopilots over MAVLink.
//!
//! The modules follow the pipeline, each a function from data to data:
//! [`spec`] → [`risk`] → [`plan`] → [`path3d`] → [`waypoints`] → [`mission`] → [`formats`] | [`link`].
//! Only [`link`] does network I/O; only [`formats`] and the binary touch files.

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
