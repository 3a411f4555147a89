//! Progress of a run on stderr: a live bar when stderr is a terminal, a plain line every
//! couple of seconds when it is not (logs, CI), nothing when quiet.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How often the plain log prints a line.
const LOG_INTERVAL: Duration = Duration::from_secs(2);
/// How often the bar's text is refreshed (formatting every step would cost more than a step
/// of a small case).
const BAR_INTERVAL: Duration = Duration::from_millis(100);
/// Bar positions per unit of simulated time fraction.
const BAR_LENGTH: u64 = 10_000;

/// Where the progress of one run goes.
enum Sink {
    Bar(ProgressBar),
    Log,
    Silent,
}

/// Reports a run's progress: call [`Progress::step`] after every step. Dropping it removes
/// the bar, however the run ends, so that what follows starts on a clean line.
pub struct Progress {
    sink: Sink,
    end_time: f64,
    particles: usize,
    /// The step and time this process started from (a resumed run's checkpoint): the rate
    /// and the time left count this process's steps only.
    first_step: u64,
    start_time: f64,
    started: Instant,
    last: Instant,
}

/// The state of a run at one step, as reported.
#[derive(Debug, Clone, Copy)]
pub struct StepState {
    pub step: u64,
    pub time: f64,
    pub dt: f64,
    /// The steady-state residual (NaN when the case does not track one).
    pub residual: f64,
}

impl Progress {
    /// A bar if stderr is a terminal, plain lines otherwise, nothing when `quiet`; the run
    /// starts at `first_step` and `start_time` (0 and 0 unless resumed).
    pub fn new(
        end_time: f64,
        particles: usize,
        quiet: bool,
        first_step: u64,
        start_time: f64,
    ) -> Self {
        let sink = if quiet {
            Sink::Silent
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::with_draw_target(
                Some(BAR_LENGTH),
                ProgressDrawTarget::stderr_with_hz(10),
            );
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:20.cyan/blue} {percent:>3}% ETA {eta:<4} {wide_msg}",
                )
                .expect("the progress template is valid")
                .progress_chars("=> "),
            );
            Sink::Bar(bar)
        } else {
            Sink::Log
        };
        let now = Instant::now();
        Progress {
            sink,
            end_time,
            particles,
            first_step,
            start_time,
            started: now,
            last: now,
        }
    }

    pub fn step(&mut self, s: StepState) {
        let interval = match self.sink {
            Sink::Silent => return,
            Sink::Bar(_) => BAR_INTERVAL,
            Sink::Log => LOG_INTERVAL,
        };
        let now = Instant::now();
        if now.duration_since(self.last) < interval {
            return;
        }
        self.last = now;
        let elapsed = now.duration_since(self.started).as_secs_f64();
        let rate = self.particles as f64 * s.step.saturating_sub(self.first_step) as f64 / elapsed;
        match &self.sink {
            Sink::Bar(bar) => {
                let done = (s.time / self.end_time).clamp(0.0, 1.0);
                bar.set_position((done * BAR_LENGTH as f64) as u64);
                bar.set_message(self.status(s, rate));
            }
            Sink::Log => eprintln!(
                "{}  ETA {}",
                self.status(s, rate),
                eta_text(elapsed, self.fraction(s.time))
            ),
            Sink::Silent => {}
        }
    }

    /// The fraction of this process's stretch of time done.
    fn fraction(&self, time: f64) -> f64 {
        let stretch = self.end_time - self.start_time;
        if stretch <= 0.0 {
            return 1.0;
        }
        ((time - self.start_time) / stretch).clamp(0.0, 1.0)
    }

    fn status(&self, s: StepState, rate: f64) -> String {
        let mut line = format!(
            "step {}  t {:.3e} / {:.3e} s  dt {:.2e} s  {:.2e} particle-steps/s",
            s.step, s.time, self.end_time, s.dt, rate
        );
        if s.residual.is_finite() {
            line += &format!("  residual {:.1e}", s.residual);
        }
        line
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Sink::Bar(bar) = &self.sink {
            bar.finish_and_clear();
        }
    }
}

/// Time left at the current pace, assuming the run goes to the end time (a steady case may
/// stop earlier).
fn eta_text(elapsed: f64, fraction: f64) -> String {
    if fraction <= 0.0 {
        return "unknown".to_string();
    }
    let left = elapsed * (1.0 - fraction) / fraction;
    if left < 60.0 {
        format!("{left:.0} s")
    } else if left < 3600.0 {
        format!("{:.0} min {:02.0} s", (left / 60.0).floor(), left % 60.0)
    } else {
        format!(
            "{:.0} h {:02.0} min",
            (left / 3600.0).floor(),
            (left % 3600.0) / 60.0
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eta_scales_the_elapsed_time_by_what_is_left() {
        assert_eq!(eta_text(10.0, 0.5), "10 s");
        assert_eq!(eta_text(30.0, 0.25), "1 min 30 s");
        assert_eq!(eta_text(3600.0, 0.5), "1 h 00 min");
        assert_eq!(eta_text(1.0, 0.0), "unknown");
    }

    #[test]
    fn a_resumed_run_counts_what_is_left_from_its_checkpoint() {
        let p = Progress::new(2.0, 100, true, 1000, 1.0);
        assert_eq!(p.fraction(1.5), 0.5);
        assert_eq!(p.fraction(0.5), 0.0);
        assert_eq!(Progress::new(1.0, 100, true, 10, 1.0).fraction(1.0), 1.0);
    }

    #[test]
    fn the_status_line_names_step_time_dt_and_rate() {
        let p = Progress::new(2.0, 100, true, 0, 0.0);
        let s = StepState {
            step: 7,
            time: 0.5,
            dt: 1e-3,
            residual: f64::NAN,
        };
        let line = p.status(s, 1.5e6);
        assert_eq!(
            line,
            "step 7  t 5.000e-1 / 2.000e0 s  dt 1.00e-3 s  1.50e6 particle-steps/s"
        );
        let steady = p.status(
            StepState {
                residual: 3e-5,
                ..s
            },
            1.5e6,
        );
        assert!(steady.ends_with("residual 3.0e-5"), "{steady}");
    }
}
