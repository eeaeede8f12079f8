//! Models of how ground stations read mission files, each written from the station's own reader
//! and the number parser under it, so that a test can show that a file mavplan writes loads
//! whole in each of them (and can fail when it would not):
//!
//! - [`mission_planner`]: Mission Planner's `.waypoints` reader and `.plan` import, on
//!   [`dotnet`] (.NET Framework's invariant-culture parsing);
//! - [`qgroundcontrol`]: QGroundControl's `.waypoints` (text) loader, on [`qt`] (Qt's
//!   `toDouble` / `toInt`).
//!
//! What each rule rests on is in docs/formats.md ("Checked against the ground stations").

pub mod dotnet;
pub mod mission_planner;
pub mod qgroundcontrol;
pub mod qt;
