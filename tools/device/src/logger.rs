//! Logging that never blocks the loop: fixed-size records go through preallocated lock-free
//! SPSC ring buffers (`rtrb`) to a writer thread, which formats the CSV and prints faults.
//! When a ring is full the record is dropped and counted, never waited for.

use std::io::{BufWriter, Write};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use anyhow::{Result, bail};
use legsim_cosim::output::AtomicOutput;

use crate::safety::FaultCause;

/// One period, as logged.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Record {
    /// Deadline index: `time = period / rate`.
    pub period: u64,
    /// Communication time of the FMUs (s).
    pub time: f64,
    /// Wake-up latency after the deadline (ns; 0 when not sleeping).
    pub wake_latency_ns: i64,
    /// Work of the period, from wake-up to the command sent (ns).
    pub work_ns: i64,
    pub ankle_angle: f64,
    pub ankle_velocity: f64,
    pub heel_force: f64,
    pub fresh: bool,
    /// The controller FMU's outputs (ankle_torque, phase, stiffness, damping, theta_eq).
    pub fmu: [f64; 5],
    /// Torque sent to the actuator after the safety layer (N.m).
    pub torque_command: f64,
    /// 0 normal, 1 safe state latched, 2 stopping (ramp to zero after a signal).
    pub state: u8,
}

/// A fault as logged: when and why.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FaultEvent {
    pub period: u64,
    pub time: f64,
    pub cause: FaultCause,
    /// What triggered it, in words.
    pub detail: &'static str,
}

const HEADER: &str = "time,period,ankle_angle,ankle_velocity,heel_force,fresh,\
controller.ankle_torque,controller.phase,controller.stiffness,controller.damping,\
controller.theta_eq,torque_command,state,wake_latency_us,work_us";

/// The loop's end of the logger.
pub struct LogProducer {
    records: Option<rtrb::Producer<Record>>,
    faults: rtrb::Producer<FaultEvent>,
    dropped_records: u64,
    dropped_faults: u64,
}

impl LogProducer {
    /// Queues a record; never blocks or allocates.
    pub fn record(&mut self, r: Record) {
        if let Some(p) = &mut self.records
            && p.push(r).is_err()
        {
            self.dropped_records += 1;
        }
    }

    pub fn fault(&mut self, f: FaultEvent) {
        if self.faults.push(f).is_err() {
            self.dropped_faults += 1;
        }
    }

    pub fn dropped_records(&self) -> u64 {
        self.dropped_records
    }
}

/// The writer thread.
pub struct LogWriter {
    done: Arc<AtomicBool>,
    handle: Option<JoinHandle<Result<u64>>>,
}

/// The most log records the ring buffer may preallocate (`--log-capacity`): about 470 MB of
/// records, 70 minutes at 1 kHz; checked before anything is allocated.
pub const MAX_LOG_CAPACITY: usize = 1 << 22;

/// The fewest (`--log-capacity`): a ring of fewer records would make the loop drop a row
/// whenever the writer thread is scheduled late by one period.
pub const MIN_LOG_CAPACITY: usize = 16;

/// Refuses a `--log-capacity` outside [`MIN_LOG_CAPACITY`]..=[`MAX_LOG_CAPACITY`], before
/// anything is allocated.
pub fn check_capacity(capacity: usize) -> Result<()> {
    if !(MIN_LOG_CAPACITY..=MAX_LOG_CAPACITY).contains(&capacity) {
        bail!(
            "--log-capacity {capacity}: expected {MIN_LOG_CAPACITY} to {MAX_LOG_CAPACITY} \
             records (at most about 470 MB, 70 minutes at 1 kHz)"
        );
    }
    Ok(())
}

/// Starts the writer thread: CSV rows into `path` (if any), faults to stderr. `capacity`
/// records are preallocated. The log goes through the output rule
/// (`legsim_cosim::output::AtomicOutput`): a temporary file beside `path`, renamed to it when
/// the run ends (an existing log is replaced only then), or written through to a device or
/// FIFO.
pub fn start(path: Option<&Path>, capacity: usize) -> Result<(LogProducer, LogWriter)> {
    check_capacity(capacity)?;
    let output = path.map(AtomicOutput::create).transpose()?;
    let (records, mut record_rx) = if output.is_some() {
        let (tx, rx) = rtrb::RingBuffer::new(capacity);
        (Some(tx), Some(rx))
    } else {
        (None, None)
    };
    let (faults, mut fault_rx) = rtrb::RingBuffer::<FaultEvent>::new(256);
    let done = Arc::new(AtomicBool::new(false));
    let done_w = done.clone();
    let handle = std::thread::Builder::new()
        .name("legsim-log".into())
        .spawn(move || -> Result<u64> {
            let mut file = output
                .as_ref()
                .map(|o| BufWriter::with_capacity(1 << 16, o.file()));
            let written = (|| -> Result<u64> {
                if let Some(f) = &mut file {
                    writeln!(f, "{HEADER}")?;
                }
                let mut rows = 0u64;
                loop {
                    let finishing = done_w.load(Ordering::Acquire);
                    while let Ok(e) = fault_rx.pop() {
                        eprintln!(
                            "legsim device: FAULT at t = {:.6} s (period {}): {} ({}); safe state latched",
                            e.time,
                            e.period,
                            e.cause.describe(),
                            e.detail
                        );
                    }
                    if let (Some(rx), Some(f)) = (&mut record_rx, &mut file) {
                        while let Ok(r) = rx.pop() {
                            write_row(f, &r)?;
                            rows += 1;
                        }
                    }
                    if finishing {
                        break;
                    }
                    std::thread::sleep(Duration::from_millis(5));
                }
                if let Some(f) = &mut file {
                    f.flush()?;
                }
                Ok(rows)
            })();
            drop(file);
            finish_log(output, written)
        })?;
    Ok((
        LogProducer {
            records,
            faults,
            dropped_records: 0,
            dropped_faults: 0,
        },
        LogWriter {
            done,
            handle: Some(handle),
        },
    ))
}

/// Renames a complete log to its target; after a write error keeps the rows so far as any
/// result file does and says where.
fn finish_log(output: Option<AtomicOutput>, written: Result<u64>) -> Result<u64> {
    let Some(output) = output else {
        return written;
    };
    match written {
        Ok(rows) => output.commit().map(|()| rows),
        Err(e) => {
            let e = e.context(format!("writing the log {}", output.target().display()));
            Err(match output.abandon(1) {
                Some(kept) => e.context(format!("the log rows so far are in {}", kept.display())),
                None => e,
            })
        }
    }
}

/// One log line. Numbers print in Rust's shortest round-trip form with an exponent where it is
/// shorter (`{:?}`): the plain form (`{}`) printed a denormal sensor value as 300 digits.
fn write_row<W: Write>(f: &mut W, r: &Record) -> std::io::Result<()> {
    writeln!(
        f,
        "{:?},{},{:?},{:?},{:?},{},{:?},{:?},{:?},{:?},{:?},{:?},{},{:.3},{:.3}",
        r.time,
        r.period,
        r.ankle_angle,
        r.ankle_velocity,
        r.heel_force,
        u8::from(r.fresh),
        r.fmu[0],
        r.fmu[1],
        r.fmu[2],
        r.fmu[3],
        r.fmu[4],
        r.torque_command,
        r.state,
        r.wake_latency_ns as f64 / 1e3,
        r.work_ns as f64 / 1e3,
    )
}

impl LogWriter {
    /// Drains what is queued, flushes, and returns the number of rows written.
    pub fn finish(mut self) -> Result<u64> {
        self.done.store(true, Ordering::Release);
        match self.handle.take() {
            Some(h) => h
                .join()
                .map_err(|_| anyhow::anyhow!("the log writer thread panicked"))?,
            None => Ok(0),
        }
    }
}

impl Drop for LogWriter {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Release);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_denormal_is_logged_short_and_exact() {
        let r = Record {
            time: 0.001,
            heel_force: 1e-310,
            ankle_angle: -0.25,
            torque_command: 12.0,
            ..Record::default()
        };
        let mut line = Vec::new();
        write_row(&mut line, &r).unwrap();
        let line = String::from_utf8(line).unwrap();
        assert!(line.len() < 120, "{line}");
        let fields: Vec<&str> = line.trim_end().split(',').collect();
        assert_eq!(fields[4].parse::<f64>().unwrap(), 1e-310);
        assert_eq!(fields[2].parse::<f64>().unwrap(), -0.25);
        assert_eq!(fields[11].parse::<f64>().unwrap(), 12.0);
    }
}
