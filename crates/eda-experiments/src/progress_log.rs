//! The log of a run: lines printed above the progress bars when they are drawn (a terminal),
//! to stderr otherwise, and the bars themselves (rate and ETA).

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

/// Logging that goes above the progress bars when they are drawn, to stderr otherwise.
#[derive(Clone)]
pub struct Log {
    bars: MultiProgress,
}

impl Default for Log {
    fn default() -> Self {
        Self { bars: MultiProgress::new() }
    }
}

impl Log {
    /// Prints one line.
    pub fn line(&self, text: impl AsRef<str>) {
        if self.bars.is_hidden() {
            eprintln!("{}", text.as_ref());
        } else {
            let _ = self.bars.println(text.as_ref());
        }
    }

    pub(crate) fn bar(&self, prefix: String, steps: usize) -> ProgressBar {
        let bar = self.bars.add(ProgressBar::new(steps as u64));
        let style = ProgressStyle::with_template("{prefix:>28} [{bar:30}] {pos}/{len} {per_sec} ETA {eta} loss {msg}")
            .expect("a valid template")
            .progress_chars("=> ");
        bar.set_style(style);
        bar.set_prefix(prefix);
        bar
    }
}

