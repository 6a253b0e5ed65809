//! Progress per stage: bars on a terminal; where standard error is not a terminal (batch queues,
//! log files), a line when a stage starts (what it does) and ends and, for long stages, a line at
//! most every ten seconds with done/total, rate and ETA; nothing with `--quiet`.
//!
//! The ETA is the steps left at the stage's mean rate since it started (steps read back from a
//! checkpoint, the cache or another run left out): the pairs of a stage are of one kind, so the
//! mean of many is a better guide than the last few (`scripts/eta_check.py` measures it on a
//! log).

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{MultiProgress, ProgressBar, ProgressState, ProgressStyle};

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

    /// The display for a stage of `len` steps (the length may be set later) that does `what`.
    pub fn stage(&self, name: &str, what: &str, len: usize) -> Stage {
        match self.mode {
            Mode::Quiet => Stage::Hidden,
            Mode::Bars => {
                let bar = self.multi.add(ProgressBar::new(len as u64));
                // Steps done before the stage started here (set by `set_length`).
                let first = Arc::new(std::sync::atomic::AtomicU64::new(0));
                let first_here = first.clone();
                bar.set_style(
                    ProgressStyle::with_template(
                        "{prefix:>18} [{bar:30}] {pos}/{len} {elapsed} (eta {mean_eta}) {msg}",
                    )
                    .expect("valid template")
                    .with_key(
                        "mean_eta",
                        move |state: &ProgressState, out: &mut dyn std::fmt::Write| {
                            let first = first_here.load(std::sync::atomic::Ordering::Relaxed);
                            let eta = mean_eta(
                                state.elapsed().as_secs_f64(),
                                state.pos().saturating_sub(first),
                                state.len().unwrap_or(0).saturating_sub(state.pos()),
                            );
                            let _ = out.write_str(&eta);
                        },
                    )
                    .progress_chars("=> "),
                );
                bar.set_prefix(name.to_string());
                bar.set_message(what.to_string());
                Stage::Bar(bar, first)
            }
            Mode::Lines => {
                eprintln!("{name}: started: {what}");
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
    /// A bar on the terminal, and the steps done before it started.
    Bar(ProgressBar, Arc<std::sync::atomic::AtomicU64>),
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
        let eta = mean_eta(elapsed, done_here, self.len.saturating_sub(self.position));
        format!(
            "{}: {}/{} after {elapsed:.0} s ({rate:.1}/s, eta {eta})",
            self.name, self.position, self.len
        )
    }
}

/// The time `left` more steps take at the mean rate of the `done` steps of `elapsed` seconds.
fn mean_eta(elapsed: f64, done: u64, left: u64) -> String {
    if done == 0 {
        return "unknown".into();
    }
    let seconds = left as f64 * elapsed / done as f64;
    if seconds < 120.0 {
        format!("{seconds:.0} s")
    } else {
        format!("{:.0} min", seconds / 60.0)
    }
}

impl Stage {
    /// `n` more steps done.
    pub fn inc(&self, n: u64) {
        match self {
            Stage::Hidden => {}
            Stage::Bar(bar, _) => bar.inc(n),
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

    /// `n` more steps done by reading back what an earlier run computed (a cache hit found
    /// only when the step is taken): counted as done, but left out of the rate and the ETA, as
    /// the steps of `set_length` are.
    pub fn inc_read_back(&self, n: u64) {
        match self {
            Stage::Hidden => {}
            Stage::Bar(bar, first) => {
                first.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
                bar.inc(n);
            }
            Stage::Lines(state) => {
                let mut s = state.lock().expect("not poisoned");
                s.start_position += n;
                s.position += n;
            }
        }
    }

    /// The number of steps, and how many of them were done before (a resumed stage).
    pub fn set_length(&self, len: u64, done: u64) {
        match self {
            Stage::Hidden => {}
            Stage::Bar(bar, first) => {
                bar.set_length(len);
                bar.set_position(done);
                first.store(done, std::sync::atomic::Ordering::Relaxed);
                if done > 0 {
                    bar.set_message(format!("{} ({done} done before)", bar.message()));
                }
            }
            Stage::Lines(state) => {
                let mut s = state.lock().expect("not poisoned");
                s.len = len;
                s.position = done;
                s.start_position = done;
                if done > 0 {
                    eprintln!(
                        "{}: {done} of {len} done before (read back from a checkpoint, the cache or other runs), {} to go",
                        s.name,
                        len - done.min(len)
                    );
                }
            }
        }
    }

    /// The stage is over.
    pub fn finish(&self) {
        match self {
            Stage::Hidden => {}
            Stage::Bar(bar, _) => bar.finish(),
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

#[cfg(test)]
mod tests {
    #[test]
    fn the_eta_is_the_steps_left_at_the_mean_rate() {
        assert_eq!(super::mean_eta(10.0, 0, 5), "unknown");
        assert_eq!(super::mean_eta(10.0, 5, 5), "10 s");
        assert_eq!(super::mean_eta(30.0, 10, 90), "4 min");
    }

    #[test]
    fn steps_read_back_are_done_but_not_in_the_rate() {
        use super::{LineState, Stage};
        use std::time::{Duration, Instant};
        let started = Instant::now();
        let state = std::sync::Arc::new(std::sync::Mutex::new(LineState {
            name: "load".into(),
            started,
            last_line: started,
            start_position: 0,
            position: 0,
            len: 20,
            finished: false,
        }));
        let stage = Stage::Lines(state.clone());
        stage.inc_read_back(5);
        stage.inc(5);
        stage.inc_read_back(5);
        let line = state
            .lock()
            .unwrap()
            .line(started + Duration::from_secs(10));
        // 5 computed in 10 s: 0.5 a second, and the 5 left take 10 s more.
        assert_eq!(line, "load: 15/20 after 10 s (0.5/s, eta 10 s)");
    }
}
