//! Running a load: a worker thread, panic capture, time limit.

use crate::TIME_LIMIT;
use std::backtrace::Backtrace;
use std::cell::{Cell, RefCell};
use std::panic::AssertUnwindSafe;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// What a load and the checks of its result came to.
#[derive(Debug)]
pub enum Verdict {
    /// Loaded, and the result is renderable.
    Loaded,
    /// Refused with a proper error.
    Refused,
    /// Broke a promise of the loader: the result is not renderable or the error is unusable.
    Violation(String),
}

/// A load's outcome as the worker sends it back.
pub struct Outcome {
    /// `Err`: the load panicked, with the panic message and, if asked for, the backtrace.
    pub verdict: Result<Verdict, String>,
    pub elapsed: Duration,
    /// Panics inside the load that the loader caught itself (tobj under its `catch_unwind`).
    pub caught_inside: usize,
}

/// A load and the checks of its result, run on the worker.
pub type Job = Box<dyn FnOnce() -> Verdict + Send>;

thread_local! {
    /// Set on fuzz worker threads: their panics are recorded, not printed.
    static IN_WORKER: Cell<bool> = const { Cell::new(false) };
    /// The last panic on this thread (message with location, backtrace) and how many there
    /// were since the job started.
    static LAST_PANIC: RefCell<(Option<(String, Backtrace)>, usize)> = const { RefCell::new((None, 0)) };
}

/// Installs, once per process, a panic hook that records panics of the worker threads (a
/// mutant that panics a thousand times would otherwise flood the output, and the report wants
/// the backtrace) and hands every other panic, such as a failing assertion of a test, to the
/// default hook.
fn install_panic_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if IN_WORKER.get() {
                LAST_PANIC.with_borrow_mut(|(last, count)| {
                    *last = Some((info.to_string(), Backtrace::force_capture()));
                    *count += 1;
                });
            } else {
                previous(info);
            }
        }));
    });
}

/// A thread that runs loads one at a time.  A separate thread lets the fuzzer give up on a
/// load that does not return: the fuzzer cannot stop it, but it can report it.
pub struct Worker {
    jobs: mpsc::Sender<(Job, bool)>,
    outcomes: mpsc::Receiver<Outcome>,
}

impl Worker {
    pub fn new(name: &str) -> Worker {
        install_panic_hook();
        let (jobs, job_rx) = mpsc::channel::<(Job, bool)>();
        let (outcome_tx, outcomes) = mpsc::channel();
        std::thread::Builder::new()
            .name(format!("fuzz-{name}"))
            .spawn(move || {
                IN_WORKER.set(true);
                for (job, want_backtrace) in job_rx {
                    LAST_PANIC.set((None, 0));
                    let start = Instant::now();
                    let result = std::panic::catch_unwind(AssertUnwindSafe(job));
                    let elapsed = start.elapsed();
                    let (last, count) = LAST_PANIC.take();
                    let outcome = match result {
                        Ok(verdict) => Outcome {
                            verdict: Ok(verdict),
                            elapsed,
                            caught_inside: count,
                        },
                        Err(_) => {
                            let (message, backtrace) = describe_panic(last);
                            let report = if want_backtrace {
                                format!("{message}\nbacktrace:\n{backtrace}")
                            } else {
                                message
                            };
                            Outcome {
                                verdict: Err(report),
                                elapsed,
                                caught_inside: count.saturating_sub(1),
                            }
                        }
                    };
                    if outcome_tx.send(outcome).is_err() {
                        break;
                    }
                }
            })
            .expect("spawn the fuzz worker");
        Worker { jobs, outcomes }
    }

    /// Runs `job`; `None` if it did not finish within [`TIME_LIMIT`].
    pub fn run(&self, job: Job, want_backtrace: bool) -> Option<Outcome> {
        self.jobs
            .send((job, want_backtrace))
            .expect("fuzz worker alive");
        match self.outcomes.recv_timeout(TIME_LIMIT) {
            Ok(outcome) => Some(outcome),
            Err(mpsc::RecvTimeoutError::Timeout) => None,
            Err(mpsc::RecvTimeoutError::Disconnected) => panic!("fuzz worker died"),
        }
    }
}

/// The message and the backtrace the hook recorded for the panic that ended a job.
fn describe_panic(recorded: Option<(String, Backtrace)>) -> (String, String) {
    match recorded {
        Some((message, backtrace)) => (message, backtrace.to_string()),
        // Cannot happen while the hook is installed, but the report should say something.
        None => ("a panic the hook did not record".into(), String::new()),
    }
}
