//! What a long command shows on stderr: a bar with rate and ETA for a stage of
//! known size, a spinner with the elapsed time otherwise, each replaced by a
//! one-line summary when the stage ends. Drawn only when stderr is a terminal
//! (never into a pipe or a log), unless `--quiet`; `--verbose` prints the
//! summaries even when stderr is not a terminal.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How much to say.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verbosity {
    /// Nothing but errors (and the notes of readers are dropped too).
    Quiet,
    /// Bars on a terminal, nothing on a pipe.
    Normal,
    /// Bars on a terminal, and a summary line per stage everywhere.
    Verbose,
}

/// The progress display of one command.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    verbosity: Verbosity,
    tty: bool,
}

impl Progress {
    pub fn new(verbosity: Verbosity) -> Progress {
        Progress {
            verbosity,
            tty: std::io::stderr().is_terminal(),
        }
    }

    /// Whether readers' notes are printed.
    pub fn notes(&self) -> bool {
        self.verbosity != Verbosity::Quiet
    }

    fn drawn(&self) -> bool {
        self.tty && self.verbosity != Verbosity::Quiet
    }

    /// A stage: `what` ("reading points"), of `len` units (`None`: unknown).
    pub fn stage(&self, what: &str, len: Option<u64>) -> Stage {
        let bar = if self.drawn() {
            let bar = match len {
                Some(n) => ProgressBar::with_draw_target(Some(n), ProgressDrawTarget::stderr()).with_style(
                    ProgressStyle::with_template(
                        "{msg:>16} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} {per_sec} ETA {eta}",
                    )
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
                ),
                None => ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr()).with_style(
                    ProgressStyle::with_template("{msg:>16} [{elapsed_precise}] {spinner}")
                        .unwrap_or_else(|_| ProgressStyle::default_spinner()),
                ),
            };
            bar.set_message(what.to_string());
            bar.enable_steady_tick(Duration::from_millis(100));
            Some(bar)
        } else {
            None
        };
        Stage {
            bar,
            what: what.to_string(),
            start: Instant::now(),
            verbose: self.verbosity == Verbosity::Verbose,
        }
    }

    /// Run `work` as a stage whose progress `work` counts in the shared counter it is
    /// given (for the core's insertion loop, which counts points inserted); `len`
    /// `None`: a spinner (the counter is not read).
    pub fn counted<T>(&self, what: &str, len: Option<u64>, work: impl FnOnce(Arc<AtomicU64>) -> T) -> (T, Stage) {
        let stage = self.stage(what, len);
        let len = len.unwrap_or(u64::MAX);
        let counter = Arc::new(AtomicU64::new(0));
        let result = std::thread::scope(|s| {
            let done = Arc::new(std::sync::atomic::AtomicBool::new(false));
            if let Some(bar) = stage.bar.clone() {
                let (c, d) = (counter.clone(), done.clone());
                s.spawn(move || {
                    while !d.load(Ordering::Relaxed) {
                        bar.set_position(c.load(Ordering::Relaxed).min(len));
                        std::thread::sleep(Duration::from_millis(50));
                    }
                });
            }
            let r = work(counter.clone());
            done.store(true, Ordering::Relaxed);
            r
        });
        if let (Some(bar), Some(n)) = (&stage.bar, bar_len(&stage)) {
            bar.set_position(n);
        }
        (result, stage)
    }
}

fn bar_len(stage: &Stage) -> Option<u64> {
    stage.bar.as_ref().and_then(|b| b.length())
}

static GLOBAL: std::sync::OnceLock<Progress> = std::sync::OnceLock::new();

/// Set the command's display once, from `--quiet` / `--verbose`.
pub fn init(verbosity: Verbosity) {
    let _ = GLOBAL.set(Progress::new(verbosity));
}

/// The command's display ([`init`]; normal if it was not called).
pub fn get() -> Progress {
    *GLOBAL.get_or_init(|| Progress::new(Verbosity::Normal))
}

/// A stage in progress; [`Stage::finish`] replaces its bar by a summary.
pub struct Stage {
    bar: Option<ProgressBar>,
    what: String,
    start: Instant,
    verbose: bool,
}

impl Stage {
    /// End the stage with `summary` ("10,000,000 points").
    pub fn finish(self, summary: &str) {
        let secs = self.start.elapsed().as_secs_f64();
        let line = format!("{}: {summary} in {secs:.2} s", self.what);
        match &self.bar {
            Some(bar) => {
                bar.finish_and_clear();
                if self.verbose {
                    eprintln!("tetflip: {line}");
                }
            }
            None if self.verbose => eprintln!("tetflip: {line}"),
            None => {}
        }
    }
}

impl Drop for Stage {
    fn drop(&mut self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
