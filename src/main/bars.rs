//! The progress of the library's long operations, drawn on stderr.

/// The library's progress drawn as one bar per task on stderr, only when it is a terminal:
/// piped output stays clean.
pub struct Bars {
    on_terminal: bool,
    bar: std::sync::Mutex<Option<(String, indicatif::ProgressBar)>>,
}

impl Bars {
    pub fn new() -> Bars {
        use std::io::IsTerminal;
        Bars {
            on_terminal: std::io::stderr().is_terminal(),
            bar: std::sync::Mutex::new(None),
        }
    }
}

impl mavplan::progress::Progress for Bars {
    fn update(&self, task: &str, done: usize, total: usize) {
        if !self.on_terminal {
            return;
        }
        let mut slot = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        if slot.as_ref().is_none_or(|(t, _)| t != task) {
            let style = indicatif::ProgressStyle::with_template(
                "{msg:>11} [{bar:40}] {pos}/{len} {elapsed}",
            )
            .expect("the template is valid")
            .progress_chars("=> ");
            if let Some((_, old)) = slot.take() {
                old.finish_and_clear();
            }
            let bar = indicatif::ProgressBar::new(total as u64)
                .with_style(style)
                .with_message(task.to_string());
            *slot = Some((task.to_string(), bar));
        }
        if let Some((_, bar)) = slot.as_ref() {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        }
    }

    fn finish(&self, task: &str) {
        let mut slot = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        if slot.as_ref().is_some_and(|(t, _)| t == task) {
            if let Some((_, bar)) = slot.take() {
                bar.finish_and_clear();
            }
        }
    }

    /// On a terminal, the status replaces the bar's message; elsewhere it is dropped (the
    /// notes and the final report say what matters).
    fn status(&self, task: &str, text: &str) {
        if !self.on_terminal {
            return;
        }
        let mut slot = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        if slot.as_ref().is_none_or(|(t, _)| t != task) {
            let style = indicatif::ProgressStyle::with_template("{spinner} {elapsed} {msg}")
                .expect("the template is valid");
            if let Some((_, old)) = slot.take() {
                old.finish_and_clear();
            }
            let bar = indicatif::ProgressBar::new_spinner().with_style(style);
            *slot = Some((task.to_string(), bar));
        }
        if let Some((_, bar)) = slot.as_ref() {
            bar.set_message(text.to_string());
            bar.tick();
        }
    }

    /// Notes always go to stderr, above the bar when there is one.
    fn note(&self, task: &str, text: &str) {
        let slot = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        match slot.as_ref() {
            Some((_, bar)) if self.on_terminal => bar.println(format!("mavplan: {task}: {text}")),
            _ => eprintln!("mavplan: {task}: {text}"),
        }
    }
}
