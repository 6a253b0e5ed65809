//! Progress per stage: bars on a terminal; where standard error is not a terminal (batch queues,
//! log files), a line when a stage starts and ends and, for long stages, a line at most every
//! ten seconds with done/total, rate and ETA; nothing with `--quiet`.

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

/// How often a stage prints a line when nobody watches a terminal.
const LINE_INTERVAL: Duration = Duration::from_secs(10);

/// The run's progress display.
#[derive(Clone)]
pub struct Progress {
    multi: MultiProgress,
    mode: Mode,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    Bars,
    Lines,
    Quiet,
}

impl Progress {
    /// A display: bars when standard error is a terminal, log lines when it is not, nothing
    /// when `quiet`.
    pub fn new(quiet: bool) -> Self {
        let mode = if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            Mode::Bars
        } else {
            Mode::Lines
        };
        Self {
            multi: MultiProgress::new(),
            mode,
        }
    }

    /// The display for a stage of `len` steps (the length may be set later).
    pub fn stage(&self, name: &str, len: usize) -> Stage {
        match self.mode {
            Mode::Quiet => Stage::Hidden,
            Mode::Bars => {
                let bar = self.multi.add(ProgressBar::new(len as u64));
                bar.set_style(
                    ProgressStyle::with_template(
                        "{prefix:>18} [{bar:30}] {pos}/{len} {elapsed} (eta {eta})",
                    )
                    .expect("valid template")
                    .progress_chars("=> "),
                );
                bar.set_prefix(name.to_string());
                Stage::Bar(bar)
            }
            Mode::Lines => {
                eprintln!("{name}: started");
                let now = Instant::now();
                Stage::Lines(Arc::new(Mutex::new(LineState {
                    name: name.to_string(),
                    started: now,
                    last_line: now,
                    start_position: 0,
                    position: 0,
                    len: len as u64,
                    finished: false,
                })))
            }
        }
    }
}

/// One stage's progress.
#[derive(Clone)]
pub enum Stage {
    /// Nothing shown.
    Hidden,
    /// A bar on the terminal.
    Bar(ProgressBar),
    /// Log lines.
    Lines(Arc<Mutex<LineState>>),
}

/// The state of a stage that reports by lines.
pub struct LineState {
    name: String,
    started: Instant,
    last_line: Instant,
    /// Steps done before this process started on the stage (resumed): not in the rate.
    start_position: u64,
    position: u64,
    len: u64,
    finished: bool,
}

impl LineState {
    fn line(&self, now: Instant) -> String {
        let elapsed = now.duration_since(self.started).as_secs_f64();
        let done_here = self.position.saturating_sub(self.start_position);
        let rate = done_here as f64 / elapsed.max(1e-9);
        let left = self.len.saturating_sub(self.position) as f64;
        let eta = if rate > 0.0 {
            format!("{:.0} s", left / rate)
        } else {
            "unknown".into()
        };
        format!(
            "{}: {}/{} after {elapsed:.0} s ({rate:.1}/s, eta {eta})",
            self.name, self.position, self.len
        )
    }
}

impl Stage {
    /// `n` more steps done.
    pub fn inc(&self, n: u64) {
        match self {
            Stage::Hidden => {}
            Stage::Bar(bar) => bar.inc(n),
            Stage::Lines(state) => {
                let mut s = state.lock().expect("not poisoned");
                s.position += n;
                let now = Instant::now();
                if now.duration_since(s.last_line) >= LINE_INTERVAL && s.position < s.len {
                    s.last_line = now;
                    eprintln!("{}", s.line(now));
                }
            }
        }
    }

    /// The number of steps, and how many of them were done before (a resumed stage).
    pub fn set_length(&self, len: u64, done: u64) {
        match self {
            Stage::Hidden => {}
            Stage::Bar(bar) => {
                bar.set_length(len);
                bar.set_position(done);
            }
            Stage::Lines(state) => {
                let mut s = state.lock().expect("not poisoned");
                s.len = len;
                s.position = done;
                s.start_position = done;
                if done > 0 {
                    eprintln!("{}: resuming at {done}/{len}", s.name);
                }
            }
        }
    }

    /// The stage is over.
    pub fn finish(&self) {
        match self {
            Stage::Hidden => {}
            Stage::Bar(bar) => bar.finish(),
            Stage::Lines(state) => {
                let mut s = state.lock().expect("not poisoned");
                if !s.finished {
                    s.finished = true;
                    let elapsed = s.started.elapsed().as_secs_f64();
                    eprintln!(
                        "{}: done, {}/{} in {elapsed:.1} s",
                        s.name, s.position, s.len
                    );
                }
            }
        }
    }
}
