//! `legsim device`: set up (FMUs, transport, logger, signals, real-time), run, report.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::{Context, Result};
use serde::Serialize;

use crate::config::{DeviceArgs, Settings, TransportConfig};
use crate::controller::Controller;
use crate::logger::{self, FaultEvent};
use crate::runtime::{Coupling, LoopOptions, OverrunPolicy, Runtime, StopReason, run_loop};
use crate::safety::SafeMode;
use crate::timing::Histogram;
use crate::transport::{Replay, Sil, Transport, TransportCounters, Udp};

/// Percentiles of a histogram in microseconds.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Percentiles {
    pub p50: f64,
    pub p99: f64,
    pub p999: f64,
    pub max: f64,
    pub mean: f64,
    pub samples: u64,
}

impl Percentiles {
    pub fn of(h: &Histogram) -> Percentiles {
        let us = |ns: i64| ns as f64 / 1e3;
        Percentiles {
            p50: us(h.quantile_ns(0.5)),
            p99: us(h.quantile_ns(0.99)),
            p999: us(h.quantile_ns(0.999)),
            max: us(h.max_ns()),
            mean: h.mean_ns() / 1e3,
            samples: h.count(),
        }
    }
}

/// What a real-time setting asked for and what it got.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RtSetting {
    pub requested: bool,
    pub applied: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RealTime {
    pub sched_fifo: RtSetting,
    pub rt_priority: Option<u8>,
    pub cpu_affinity: RtSetting,
    pub cpu: Option<usize>,
    pub mlockall: RtSetting,
}

/// The run report (`--report`); all times in microseconds unless named otherwise.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub mode: &'static str,
    pub transport: &'static str,
    pub coupling: Coupling,
    pub rate_hz: f64,
    pub period_us: f64,
    pub requested_duration_s: Option<f64>,
    pub iterations: u64,
    pub elapsed_s: f64,
    pub achieved_rate_hz: f64,
    pub on_overrun: OverrunPolicy,
    pub overruns: u64,
    pub deadline_misses: u64,
    /// Wake-up latency after each absolute deadline (empty in as-fast-as-possible mode).
    pub wake_jitter_us: Percentiles,
    /// `fmi2DoStep` of the controller.
    pub fmu_step_us: Percentiles,
    /// One period's work, from wake-up to the command sent and logged.
    pub work_us: Percentiles,
    /// All controller FMU calls of a period (fmi2DoStep, fmi2SetReal, fmi2GetReal).
    pub fmu_calls_us: Percentiles,
    /// The transport's calls of a period (SIL: the plant FMU's calls; UDP: the socket).
    pub transport_us: Percentiles,
    /// The loop's own work beyond the FMU and transport calls (safety layer, checks, log
    /// record, clock reads).
    pub overhead_us: Percentiles,
    pub fresh_frames: u64,
    pub stale_periods: u64,
    pub transport_counters: TransportCounters,
    pub faults: Vec<FaultEvent>,
    pub fault_count: u64,
    pub safe_state_latched: bool,
    pub safe_mode: SafeMode,
    pub stop_reason: StopReason,
    /// The loop's last torque command (N.m); a zero command is sent after it.
    pub last_command: f64,
    pub log_rows_written: u64,
    pub log_rows_dropped: u64,
    pub realtime: RealTime,
    /// The contract's signals as the controller FMU carries them: the mapping applied (each
    /// its own name and scale 1 without one).
    pub controller_signals: Vec<crate::controller::MappedSignal>,
}

fn setting(requested: bool, result: std::result::Result<(), String>, what: &str) -> RtSetting {
    match (requested, result) {
        (false, _) => RtSetting {
            requested: false,
            applied: false,
            warning: None,
        },
        (true, Ok(())) => RtSetting {
            requested: true,
            applied: true,
            warning: None,
        },
        (true, Err(e)) => {
            let warning = format!("{what} not applied: {e}");
            eprintln!("legsim device: warning: {warning}; timing may suffer");
            RtSetting {
                requested: true,
                applied: false,
                warning: Some(warning),
            }
        }
    }
}

/// SCHED_FIFO, CPU pinning and mlockall for the calling (loop) thread, each when asked for
/// and permitted; a refusal is a warning, not an error.
pub fn setup_realtime(rt_priority: Option<u8>, cpu: Option<usize>, lock: bool) -> RealTime {
    let fifo = rt_priority.map(|p| {
        use thread_priority::{
            RealtimeThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue,
            ThreadSchedulePolicy, set_thread_priority_and_policy, thread_native_id,
        };
        let value = ThreadPriorityValue::try_from(p).map_err(|e| format!("{e:?}"))?;
        set_thread_priority_and_policy(
            thread_native_id(),
            ThreadPriority::Crossplatform(value),
            ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
        )
        .map_err(|e| format!("{e:?} (needs CAP_SYS_NICE or an rtprio limit)"))
    });
    let pin = cpu.map(|c| {
        use nix::sched::{CpuSet, sched_setaffinity};
        use nix::unistd::Pid;
        let mut set = CpuSet::new();
        set.set(c).map_err(|e| format!("cpu {c}: {e}"))?;
        sched_setaffinity(Pid::from_raw(0), &set).map_err(|e| format!("cpu {c}: {e}"))
    });
    let locked = lock.then(|| {
        use nix::sys::mman::{MlockAllFlags, mlockall};
        mlockall(MlockAllFlags::MCL_CURRENT | MlockAllFlags::MCL_FUTURE)
            .map_err(|e| format!("{e} (needs CAP_IPC_LOCK or a large enough memlock limit)"))
    });
    RealTime {
        sched_fifo: setting(
            fifo.is_some(),
            fifo.unwrap_or(Ok(())),
            "SCHED_FIFO priority",
        ),
        rt_priority,
        cpu_affinity: setting(pin.is_some(), pin.unwrap_or(Ok(())), "CPU pinning"),
        cpu,
        mlockall: setting(locked.is_some(), locked.unwrap_or(Ok(())), "mlockall"),
    }
}

/// The stop (SIGINT, SIGTERM) and reset (SIGUSR1) flags, registered with signal-hook.
pub fn signal_flags() -> Result<(Arc<AtomicBool>, Arc<AtomicBool>)> {
    let stop = Arc::new(AtomicBool::new(false));
    let reset = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone()).context("registering a signal handler")?;
    }
    signal_hook::flag::register(signal_hook::consts::SIGUSR1, reset.clone())
        .context("registering a signal handler")?;
    Ok((stop, reset))
}

/// `legsim device` from its command line.
pub fn run(args: DeviceArgs) -> Result<()> {
    let settings = Settings::resolve(&args)?;
    let (stop, reset) = signal_flags()?;
    let report = run_with(&settings, stop, reset)?;
    eprintln!(
        "legsim device: {} iterations at {:.1} Hz ({}), {} overruns, {} deadline misses, \
         wake jitter p50 {:.1} us p99 {:.1} us max {:.1} us, loop overhead p50 {:.2} us, \
         {} faults, stopped: {:?}",
        report.iterations,
        report.achieved_rate_hz,
        report.mode,
        report.overruns,
        report.deadline_misses,
        report.wake_jitter_us.p50,
        report.wake_jitter_us.p99,
        report.wake_jitter_us.max,
        report.overhead_us.p50,
        report.fault_count,
        report.stop_reason
    );
    Ok(())
}

/// Runs the device with resolved settings and the given stop/reset flags; writes the log and
/// the report as configured and returns the report.
pub fn run_with(
    settings: &Settings,
    stop: Arc<AtomicBool>,
    reset: Arc<AtomicBool>,
) -> Result<Report> {
    let controller = Controller::open(
        &settings.controller,
        &settings.params,
        &settings.mapping,
        settings.echo_log,
    )?;
    match &settings.transport {
        TransportConfig::Sil(plant) => {
            let t = Sil::open(plant, &settings.plant_params, settings.echo_log)?;
            go(settings, controller, t, stop, reset)
        }
        TransportConfig::Udp(addr) => {
            let blocking = settings
                .as_fast_as_possible
                .then(|| Duration::from_secs_f64(settings.udp_timeout));
            let t = Udp::connect(*addr, blocking)?;
            go(settings, controller, t, stop, reset)
        }
        TransportConfig::Replay(path) => {
            let t = Replay::open(path)?;
            go(settings, controller, t, stop, reset)
        }
    }
}

fn go<T: Transport>(
    settings: &Settings,
    controller: Controller,
    mut transport: T,
    stop: Arc<AtomicBool>,
    reset: Arc<AtomicBool>,
) -> Result<Report> {
    // The writer thread first, so that it inherits none of the loop's real-time settings.
    let (producer, writer) = logger::start(settings.log.as_deref(), settings.log_capacity)?;
    transport.start()?;
    let realtime = setup_realtime(settings.rt_priority, settings.cpu, settings.mlockall);
    let controller_signals = controller.signals.clone();
    let mut rt = Runtime::new(
        controller,
        transport,
        settings.safety,
        settings.rate,
        settings.coupling,
        producer,
    );
    let options = LoopOptions {
        rate: settings.rate,
        periods: settings.periods(),
        as_fast_as_possible: settings.as_fast_as_possible,
        on_overrun: settings.on_overrun,
        max_catch_up: settings.max_catch_up,
        ramp_periods: (settings.stop_ramp * settings.rate).round() as u64,
        stop,
        reset,
    };
    eprintln!(
        "legsim device: running {} at {} Hz ({}){}",
        rt.transport.kind(),
        settings.rate,
        if settings.as_fast_as_possible {
            "as fast as possible"
        } else {
            "real time"
        },
        match settings.duration {
            Some(d) => format!(" for {d} s"),
            None => " until SIGINT/SIGTERM".to_string(),
        }
    );
    let outcome = run_loop(&mut rt, &options);
    rt.finish();
    let dropped = rt.log().dropped_records();
    let kind = rt.transport.kind();
    let counters = rt.transport.counters();
    let last_command = rt.last_sent();
    let faults = rt.faults().to_vec();
    let fault_count = rt.fault_count();
    let latched = rt.safety.latched().is_some();
    let stats = rt.stats.clone();
    drop(rt);
    let rows = writer.finish()?;
    let elapsed_s = outcome.elapsed_ns as f64 / 1e9;
    let report = Report {
        mode: if settings.as_fast_as_possible {
            "as-fast-as-possible"
        } else {
            "real-time"
        },
        transport: kind,
        coupling: settings.coupling,
        rate_hz: settings.rate,
        period_us: 1e6 / settings.rate,
        requested_duration_s: settings.duration,
        iterations: stats.iterations,
        elapsed_s,
        achieved_rate_hz: if elapsed_s > 0.0 {
            // Periods are counted at their start: n periods span n - 1 intervals plus the last
            // period's work, so (n - 1) / elapsed is the rate.
            stats.iterations.saturating_sub(1) as f64 / elapsed_s
        } else {
            0.0
        },
        on_overrun: settings.on_overrun,
        overruns: stats.overruns,
        deadline_misses: stats.deadline_misses,
        wake_jitter_us: Percentiles::of(&stats.wake_latency),
        fmu_step_us: Percentiles::of(&stats.fmu_step),
        work_us: Percentiles::of(&stats.work),
        fmu_calls_us: Percentiles::of(&stats.fmu_calls),
        transport_us: Percentiles::of(&stats.transport),
        overhead_us: Percentiles::of(&stats.overhead),
        fresh_frames: stats.fresh_frames,
        stale_periods: stats.stale_periods,
        transport_counters: counters,
        faults,
        fault_count,
        safe_state_latched: latched,
        safe_mode: settings.safety.safe_mode,
        stop_reason: outcome.stop_reason,
        last_command,
        log_rows_written: rows,
        log_rows_dropped: dropped,
        realtime,
        controller_signals,
    };
    if let Some(path) = &settings.report {
        let text = serde_json::to_string_pretty(&report)?;
        legsim_cosim::output::write_atomic(path, (text + "\n").as_bytes())?;
    }
    Ok(report)
}
