//! Progress of a build on stderr: one line per stage, so that no stage sits silent.
//!
//! # Design
//!
//! One [`indicatif::MultiProgress`] per build. Stages whose work is counted (meshing: the
//! plate's rows, once per mesh writer and once for the validator) get a bar; stages whose
//! work is not counted (the STEP solid, GDSII/GWL, the LC film, the camera, the report,
//! renaming files into place) get a spinner line with its elapsed time, ticking on its own
//! every 100 ms, so the terminal shows that the stage is alive even while its code cannot
//! report. Every line is cleared when its stage ends; what was written is listed by the
//! command afterwards.
//!
//! Progress is drawn only when asked for and stderr is a terminal (the CLI decides:
//! `--quiet`, or stderr piped or redirected, gives a hidden target), so logs and pipes never
//! see control sequences.
//!
//! [`Progress::recording`] keeps the names of the stages it was asked to show, without
//! drawing: the tests use it to prove that every stage of a build announces itself.
//!
//! With the environment variable [`LINES_ENV`] set (the studio sets it for the builds it
//! runs as child processes), every stage is also printed on stderr as one plain line
//! `progress: <stage>`, which the studio turns into its progress events.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

/// The environment variable that makes every stage print `progress: <stage>` on stderr.
pub const LINES_ENV: &str = "SOLLER_PROGRESS_LINES";

/// The prefix of a stage line printed under [`LINES_ENV`].
pub const LINE_PREFIX: &str = "progress: ";

/// How often a spinner redraws itself.
const TICK: Duration = Duration::from_millis(100);

/// The progress display of one build.
#[derive(Clone)]
pub struct Progress {
    multi: Option<MultiProgress>,
    log: Option<Arc<Mutex<Vec<String>>>>,
}

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Progress")
            .field("drawn", &self.multi.is_some())
            .finish()
    }
}

impl Progress {
    /// Progress drawn on stderr when `enabled` (the caller checks that stderr is a
    /// terminal), otherwise nothing.
    pub fn new(enabled: bool) -> Progress {
        Progress {
            multi: enabled.then(|| MultiProgress::with_draw_target(ProgressDrawTarget::stderr())),
            log: None,
        }
    }

    /// Progress drawn when stderr is a terminal (what the commands use).
    pub fn on_terminal() -> Progress {
        use std::io::IsTerminal;
        Progress::new(std::io::stderr().is_terminal())
    }

    /// No drawing; the names of the stages are kept for [`Progress::stages`].
    pub fn recording() -> Progress {
        Progress {
            multi: None,
            log: Some(Arc::new(Mutex::new(Vec::new()))),
        }
    }

    /// The stages announced so far, in order (empty unless [`Progress::recording`]).
    pub fn stages(&self) -> Vec<String> {
        self.log
            .as_ref()
            .and_then(|l| l.lock().ok().map(|v| v.clone()))
            .unwrap_or_default()
    }

    fn record(&self, label: &str) {
        if std::env::var_os(LINES_ENV).is_some() {
            eprintln!("{LINE_PREFIX}{}", crate::units::one_line(label));
        }
        if let Some(l) = &self.log
            && let Ok(mut v) = l.lock()
        {
            v.push(label.to_string());
        }
    }

    /// A bar over `len` rows of the plate for one pass (`label`: "meshing collimator.stl").
    pub fn rows(&self, label: &str, len: u64) -> Line {
        self.record(label);
        let Some(m) = &self.multi else {
            return Line(ProgressBar::hidden());
        };
        let bar = m.add(ProgressBar::new(len));
        if let Ok(style) = ProgressStyle::with_template(
            "{spinner} {msg:28} {bar:30} {pos}/{len} rows, {elapsed_precise} (eta {eta})",
        ) {
            bar.set_style(style);
        }
        bar.set_message(label.to_string());
        bar.enable_steady_tick(TICK);
        Line(bar)
    }

    /// A spinner line for a stage whose work is not counted.
    pub fn stage(&self, label: &str) -> Line {
        self.record(label);
        let Some(m) = &self.multi else {
            return Line(ProgressBar::hidden());
        };
        let bar = m.add(ProgressBar::new_spinner());
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} {elapsed_precise}") {
            bar.set_style(style);
        }
        bar.set_message(label.to_string());
        bar.enable_steady_tick(TICK);
        Line(bar)
    }
}

/// One line of the display; cleared when dropped (the stage ended, or failed).
pub struct Line(ProgressBar);

impl Line {
    /// Sets the number of rows done.
    pub fn set(&self, done: u64) {
        self.0.set_position(done);
    }
}

impl Drop for Line {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recording_keeps_the_stage_names_in_order() {
        let p = Progress::recording();
        {
            let a = p.rows("meshing collimator.stl", 10);
            a.set(5);
            let _b = p.stage("writing collimator.step");
        }
        assert_eq!(
            p.stages(),
            vec!["meshing collimator.stl", "writing collimator.step"]
        );
    }

    #[test]
    fn a_disabled_display_records_nothing() {
        let p = Progress::new(false);
        let _l = p.stage("report");
        assert!(p.stages().is_empty());
    }
}
