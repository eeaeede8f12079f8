//! How a long operation says how far it has got. The V̄ sweep and the mission transfers report
//! through [`Progress`]; the library draws nothing itself, so the binary decides whether a
//! progress bar appears (only on a terminal) and a library user can route it anywhere.

/// A listener for the progress of long operations.
///
/// Any `Fn(&str, usize, usize) + Sync` closure is one; [`Silent`] listens to nothing.
pub trait Progress: Sync {
    /// `done` of `total` steps of `task` ("sweeping V̄", "upload", "read-back") are finished.
    /// `total` may grow while a task runs (a download learns its count from the vehicle).
    fn update(&self, task: &str, done: usize, total: usize);

    /// `task` is over, however it ended: a bar for it should go away.
    fn finish(&self, _task: &str) {}

    /// A one-line account of where `task` stands now, replacing the previous one (a flight's
    /// item, distance to go and time against the plan).
    fn status(&self, _task: &str, _text: &str) {}

    /// Something the operator should read now and that stays (a mode change, the vehicle's
    /// own messages, a refusal).
    fn note(&self, _task: &str, _text: &str) {}
}

impl<F: Fn(&str, usize, usize) + Sync> Progress for F {
    fn update(&self, task: &str, done: usize, total: usize) {
        self(task, done, total)
    }
}

/// Progress that goes nowhere: for tests, benches and callers that do not show it.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {
    fn update(&self, _task: &str, _done: usize, _total: usize) {}
}
