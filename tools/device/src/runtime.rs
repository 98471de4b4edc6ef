//! The control loop: one period = (advance from the previous period) -> read sensors ->
//! fmi2SetReal -> fmi2GetReal -> safety layer -> command the actuator -> log. Everything is
//! resolved and allocated before the first period; a period does not allocate.

use legsim_import::Component;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use serde::{Deserialize, Serialize};

use crate::controller::Controller;
use crate::logger::{FaultEvent, LogProducer, Record};
use crate::safety::{FaultCause, Safety, SafetyConfig};
use crate::timing::{Histogram, now_ns, sleep_until};
use crate::transport::{Read, Transport};

/// How sensor values reach the controller and its torque the plant within one period: the
/// co-simulation master's two schemes (`legsim run --coupling`). Gauss-Seidel sets the sensors
/// first, then reads the torque, which already answers this period's sensors (the controller
/// has direct feedthrough); Jacobi reads the torque before this period's sensors are set (one
/// period of delay). Named on the command line, in the config file and in the report by its own
/// names, `gauss-seidel` and `jacobi`.
pub use legsim_cosim::Coupling;

/// The device's coupling unless one is configured: Gauss-Seidel, where the master defaults to
/// Jacobi. The master's Jacobi runs any system, algebraic loops included; the device has one
/// controller fed by sensors, no loop, and a period's delay of the torque would be a phase lag
/// on the hardware.
pub const DEFAULT_COUPLING: Coupling = Coupling::GaussSeidel;

/// What the loop does after a period's work ran past the next deadline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum OverrunPolicy {
    /// Skip to the first deadline still in the future; the FMUs step over the skipped time
    /// in one larger step. The safe default on hardware: no burst of periods on stale
    /// sensor frames.
    #[default]
    Skip,
    /// Run the missed deadlines back to back until the loop is on schedule again (at most
    /// `max_catch_up` of them, then skip as above), so every period of the schedule runs and
    /// the FMUs always step by 1/rate. Suits SIL and replay; on UDP a burst may read stale
    /// frames (the watchdog counts them).
    CatchUp,
}

/// Why the loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// `--duration` reached.
    Duration,
    /// SIGINT/SIGTERM: the torque was ramped to zero.
    Signal,
    /// The replay file ended.
    ReplayEnd,
    /// The transport failed (e.g. the SIL plant FMU returned an error).
    TransportFailure,
}

/// Loop counters and timing statistics; all storage is allocated up front.
#[derive(Debug, Clone, Default)]
pub struct Stats {
    pub iterations: u64,
    pub overruns: u64,
    pub deadline_misses: u64,
    pub fresh_frames: u64,
    pub stale_periods: u64,
    pub wake_latency: Histogram,
    pub work: Histogram,
    pub fmu_step: Histogram,
    /// All controller FMU calls of a period (fmi2DoStep, fmi2SetReal, fmi2GetReal).
    pub fmu_calls: Histogram,
    /// The transport's calls of a period (for SIL: the plant FMU's calls).
    pub transport: Histogram,
    /// The loop's own work in a period: `work - fmu_calls - transport` (safety layer,
    /// checks, log record, clock reads).
    pub overhead: Histogram,
}

/// Faults kept for the report (more than this are counted, not kept).
pub const FAULT_CAPACITY: usize = 64;

/// The controller, the transport and the safety layer, wired for one run.
pub struct Runtime<T: Transport> {
    pub controller: Controller,
    pub transport: T,
    pub safety: Safety,
    pub stats: Stats,
    log: LogProducer,
    h: f64,
    coupling: Coupling,
    sensors: [f64; 3],
    previous: Option<u64>,
    controller_ok: bool,
    faults: Vec<FaultEvent>,
    fault_count: u64,
    /// Causes already logged during the current latch (bit per cause).
    logged_causes: u8,
    transport_failure: Option<&'static str>,
    last_sent: f64,
}

impl<T: Transport> Runtime<T> {
    pub fn new(
        controller: Controller,
        transport: T,
        safety: SafetyConfig,
        rate: f64,
        coupling: Coupling,
        log: LogProducer,
    ) -> Runtime<T> {
        Runtime {
            controller,
            transport,
            safety: Safety::new(safety),
            stats: Stats::default(),
            log,
            h: 1.0 / rate,
            coupling,
            sensors: [0.0; 3],
            previous: None,
            controller_ok: true,
            faults: Vec::with_capacity(FAULT_CAPACITY),
            fault_count: 0,
            logged_causes: 0,
            transport_failure: None,
            last_sent: 0.0,
        }
    }

    pub fn faults(&self) -> &[FaultEvent] {
        &self.faults
    }

    pub fn fault_count(&self) -> u64 {
        self.fault_count
    }

    pub fn transport_failure(&self) -> Option<&'static str> {
        self.transport_failure
    }

    /// The last command the loop sent to the actuator (N.m).
    pub fn last_sent(&self) -> f64 {
        self.last_sent
    }

    pub fn log(&self) -> &LogProducer {
        &self.log
    }

    /// The communication step of the FMUs (1 / rate).
    pub fn step(&self) -> f64 {
        self.h
    }

    fn fault(&mut self, period: u64, time: f64, cause: FaultCause, detail: &'static str) {
        let newly = self.safety.latch(cause);
        if newly {
            self.logged_causes = 0;
        }
        let bit = 1u8 << (cause as u8);
        if self.logged_causes & bit != 0 {
            return;
        }
        self.logged_causes |= bit;
        self.fault_count += 1;
        let event = FaultEvent {
            period,
            time,
            cause,
            detail,
        };
        if self.faults.len() < self.faults.capacity() {
            self.faults.push(event);
        }
        self.log.fault(event);
    }

    /// Requests leaving the safe state (see [`Safety::reset`]).
    pub fn reset_safe_state(&mut self) -> bool {
        let ok = self.safety.reset();
        if ok {
            self.logged_causes = 0;
        }
        ok
    }

    /// One period at deadline index `period` (time `period / rate`); `wake_ns` is when it
    /// started on CLOCK_MONOTONIC, `wake_latency_ns` how late that was; the command is scaled
    /// by `scale` (1, or the ramp to zero when stopping). Returns the command sent.
    pub fn period(&mut self, period: u64, wake_ns: i64, wake_latency_ns: i64, scale: f64) -> f64 {
        let t = period as f64 * self.h;
        let mut dt = self.h;
        let mut fmu_ns = 0;
        let mut io_ns = 0;
        if let Some(p) = self.previous {
            let t_prev = p as f64 * self.h;
            dt = (period - p) as f64 * self.h;
            if self.controller_ok {
                let s = now_ns();
                let r = self.controller.instance.do_step(t_prev, dt);
                let step_ns = now_ns() - s;
                self.stats.fmu_step.record(step_ns);
                fmu_ns += step_ns;
                if r.is_err() {
                    self.controller_ok = false;
                    self.fault(period, t, FaultCause::FmuError, "fmi2DoStep");
                }
            }
            let s = now_ns();
            let advanced = self.transport.advance(t_prev, dt);
            io_ns += now_ns() - s;
            if let Err(e) = advanced {
                self.transport_failure = Some(e.0);
                self.fault(period, t, FaultCause::TransportError, e.0);
            }
        }
        let s = now_ns();
        let read = self.transport.read(t, &mut self.sensors);
        io_ns += now_ns() - s;
        let fresh = match read {
            Ok(Read::Fresh) => true,
            Ok(Read::Stale) => false,
            Err(e) => {
                self.transport_failure = Some(e.0);
                self.fault(period, t, FaultCause::TransportError, e.0);
                false
            }
        };
        if fresh {
            self.stats.fresh_frames += 1;
        } else {
            self.stats.stale_periods += 1;
        }
        if let Some(cause) = self.safety.sensors(fresh, &self.sensors) {
            let detail = match cause {
                FaultCause::Watchdog => "watchdog_periods without a fresh frame",
                FaultCause::ImplausibleSensor => {
                    "sensor frame outside the physically possible ranges (sensor ranges)"
                }
                _ => "sensor frame with NaN or infinity",
            };
            self.fault(period, t, cause, detail);
        }
        // An impossible reading is treated like a missing one: the controller keeps the last
        // plausible inputs.
        let finite = self.safety.config().sensor_ranges.contain(&self.sensors);
        if self.controller_ok {
            let s = now_ns();
            let r = match self.coupling {
                Coupling::GaussSeidel => {
                    let set = if finite {
                        self.controller.set_inputs(&self.sensors)
                    } else {
                        Ok(())
                    };
                    set.and_then(|()| self.controller.read_outputs())
                }
                Coupling::Jacobi => self.controller.read_outputs().and_then(|()| {
                    if finite {
                        self.controller.set_inputs(&self.sensors)
                    } else {
                        Ok(())
                    }
                }),
            };
            fmu_ns += now_ns() - s;
            if r.is_err() {
                self.controller_ok = false;
                self.fault(period, t, FaultCause::FmuError, "fmi2SetReal/fmi2GetReal");
            } else if self.controller.values.iter().any(|v| !v.is_finite()) {
                self.fault(
                    period,
                    t,
                    FaultCause::NonFiniteOutput,
                    "controller output NaN or infinite",
                );
            }
        }
        let torque = self
            .safety
            .command(self.controller.values[0], self.sensors[1], dt)
            * scale;
        let s = now_ns();
        let commanded = self.transport.command(t, torque);
        io_ns += now_ns() - s;
        if let Err(e) = commanded {
            self.transport_failure = Some(e.0);
            self.fault(period, t, FaultCause::TransportError, e.0);
        }
        let work_ns = now_ns() - wake_ns;
        self.stats.work.record(work_ns);
        self.stats.fmu_calls.record(fmu_ns);
        self.stats.transport.record(io_ns);
        self.log.record(Record {
            period,
            time: t,
            wake_latency_ns,
            work_ns,
            ankle_angle: self.sensors[0],
            ankle_velocity: self.sensors[1],
            heel_force: self.sensors[2],
            fresh,
            fmu: self.controller.values,
            torque_command: torque,
            state: if scale < 1.0 {
                2
            } else {
                u8::from(self.safety.latched().is_some())
            },
        });
        self.previous = Some(period);
        self.last_sent = torque;
        self.stats.iterations += 1;
        // Measured after the log record so that the overhead includes it.
        let overhead_ns = now_ns() - wake_ns - fmu_ns - io_ns;
        self.stats.overhead.record(overhead_ns.max(0));
        torque
    }

    /// Ends the run: a last zero command and fmi2Terminate of the controller.
    pub fn finish(&mut self) {
        let t = self.previous.map_or(0.0, |p| p as f64 * self.h);
        let _ = self.transport.command(t, 0.0);
        if self.controller_ok {
            let _ = self.controller.instance.terminate();
        }
    }
}

/// How to run the loop.
#[derive(Debug, Clone)]
pub struct LoopOptions {
    pub rate: f64,
    /// Deadlines to run (`None`: until a signal or the end of the replay).
    pub periods: Option<u64>,
    pub as_fast_as_possible: bool,
    pub on_overrun: OverrunPolicy,
    /// With [`OverrunPolicy::CatchUp`]: the most missed deadlines run late before skipping.
    pub max_catch_up: u64,
    /// Periods of the ramp to zero after a stop request.
    pub ramp_periods: u64,
    /// Set (by SIGINT/SIGTERM) to stop with the ramp.
    pub stop: Arc<AtomicBool>,
    /// Set (by SIGUSR1) to request leaving the safe state.
    pub reset: Arc<AtomicBool>,
}

/// What the loop did, besides [`Stats`].
#[derive(Debug, Clone, Copy)]
pub struct LoopOutcome {
    pub stop_reason: StopReason,
    /// CLOCK_MONOTONIC ns from the first deadline to the end of the last period.
    pub elapsed_ns: i64,
}

/// Runs periods on absolute deadlines `start + n * period` (clock_nanosleep TIMER_ABSTIME on
/// CLOCK_MONOTONIC), or back to back when `as_fast_as_possible`. A period whose work ends
/// after the next deadline is an overrun. Then, by `options.on_overrun`, the loop either skips
/// to the first future deadline, counting the skipped ones as deadline misses (the FMUs step
/// over the skipped time), or runs the missed deadlines late, back to back (each counted as a
/// deadline miss), until it is on schedule again.
pub fn run_loop<T: Transport>(rt: &mut Runtime<T>, options: &LoopOptions) -> LoopOutcome {
    let period_ns = ((1e9 / options.rate).round() as i64).max(1);
    let afap = options.as_fast_as_possible;
    let start = now_ns() + if afap { 0 } else { period_ns.max(5_000_000) };
    let mut d: u64 = 0;
    let mut ramp: Option<u64> = None;
    let ramp_periods = options.ramp_periods.max(1);
    let mut end: i64;
    // With catch-up: the first deadline not yet counted as missed.
    let mut caught_up_at: u64 = 0;
    let stop_reason = loop {
        let deadline = start + d as i64 * period_ns;
        let (wake, latency) = if afap {
            (now_ns(), 0)
        } else {
            sleep_until(deadline);
            let w = now_ns();
            (w, w - deadline)
        };
        if !afap {
            rt.stats.wake_latency.record(latency);
        }
        if ramp.is_none() && options.stop.load(Ordering::Relaxed) {
            ramp = Some(0);
        }
        if options.reset.swap(false, Ordering::Relaxed) {
            rt.reset_safe_state();
        }
        let scale = match ramp {
            Some(k) => 1.0 - (k + 1) as f64 / ramp_periods as f64,
            None => 1.0,
        };
        rt.period(d, wake, latency, scale.max(0.0));
        end = now_ns();
        if let Some(k) = &mut ramp {
            *k += 1;
            if *k >= ramp_periods {
                break StopReason::Signal;
            }
        }
        if rt.transport_failure().is_some() {
            break StopReason::TransportFailure;
        }
        if rt.transport.finished() {
            break StopReason::ReplayEnd;
        }
        let mut next = d + 1;
        if !afap && end > start + next as i64 * period_ns {
            let limit = options.periods.unwrap_or(u64::MAX).max(next);
            let first_future = (((end - start) / period_ns + 1) as u64).min(limit);
            // Deadlines already counted as missed by an overrun being caught up are not
            // counted again; only a period that falls further behind is a new overrun.
            let counted = caught_up_at.max(next);
            if first_future > counted {
                rt.stats.overruns += 1;
                rt.stats.deadline_misses += first_future - counted;
            }
            let catch_up = options.on_overrun == OverrunPolicy::CatchUp
                && first_future - next <= options.max_catch_up;
            if catch_up {
                caught_up_at = caught_up_at.max(first_future);
            } else {
                next = first_future;
            }
        }
        if ramp.is_none() && options.periods.is_some_and(|n| next >= n) {
            break StopReason::Duration;
        }
        d = next;
    };
    LoopOutcome {
        stop_reason,
        elapsed_ns: end - start,
    }
}
