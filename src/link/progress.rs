//! A progress bar for transfers: drawn on stderr only when it is a terminal and the caller
//! asked for it, so piped output stays clean.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};

use super::error::Operation;

/// A progress bar that may be absent (then every call does nothing).
pub(crate) struct Progress {
    bar: Option<ProgressBar>,
}

impl Progress {
    /// A bar labelled with `operation` when `wanted` and stderr is a terminal, else nothing.
    pub(crate) fn new(wanted: bool, operation: Operation) -> Progress {
        let bar = (wanted && std::io::stderr().is_terminal()).then(|| {
            let style =
                ProgressStyle::with_template("{msg:>9} [{bar:40}] {pos}/{len} items {elapsed}")
                    .expect("the template is valid")
                    .progress_chars("=> ");
            ProgressBar::new(0)
                .with_style(style)
                .with_message(operation.to_string())
        });
        Progress { bar }
    }

    /// `done` of `total` items are through.
    pub(crate) fn set(&self, done: usize, total: usize) {
        if let Some(bar) = &self.bar {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
    }
}

impl Drop for Progress {
    /// The transfer is over, however it ended: remove the bar.
    fn drop(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
