//! The hardware abstraction: where sensor frames come from and where torque commands go.

use legsim_import::Component;
use std::io::ErrorKind;
use std::net::{SocketAddr, UdpSocket};
use std::path::Path;
use std::time::Duration;

use anyhow::{Context, Result, anyhow, bail};
use legsim_import::fmi2::Instance;
use legsim_import::fmu::Fmu;
use legsim_model::Causality;

use crate::controller::{ParamAssignment, open_and_initialize, real_vrs};
use crate::protocol::{CommandFrame, HELLO, SENSOR_FRAME_LEN, SensorFrame, is_newer};

/// One period's sensor read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Read {
    /// A new frame; the values were updated.
    Fresh,
    /// No new frame this period; the values are the last ones.
    Stale,
}

/// Counters of a transport, for the report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct TransportCounters {
    /// Frames of the wrong size.
    pub malformed_frames: u64,
    /// Frames older than the last accepted one.
    pub out_of_order_frames: u64,
    /// Frames repeating the last accepted sequence number.
    pub duplicate_frames: u64,
    /// Accepted frames replaced by a newer one before the loop used them.
    pub superseded_frames: u64,
    /// Sends that failed (the peer is gone).
    pub send_errors: u64,
}

/// The transport failed in a way that ends the run (the plant FMU of SIL failed, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TransportFailure(pub &'static str);

/// A sensor/actuator link. The loop calls, each period at time `t`: [`Transport::advance`]
/// (from the previous period; not in the first), [`Transport::read`], then
/// [`Transport::command`]. No method may allocate on the normal path.
pub trait Transport {
    /// Called once before the first period (handshake).
    fn start(&mut self) -> Result<()> {
        Ok(())
    }
    /// The world moves from `t_prev` by `dt` (the SIL plant steps; hardware does nothing).
    fn advance(&mut self, _t_prev: f64, _dt: f64) -> Result<(), TransportFailure> {
        Ok(())
    }
    /// Fills `values` (ankle_angle, ankle_velocity, heel_force) if a fresh frame is there.
    fn read(&mut self, t: f64, values: &mut [f64; 3]) -> Result<Read, TransportFailure>;
    /// Sends the torque command (N.m).
    fn command(&mut self, t: f64, torque: f64) -> Result<(), TransportFailure>;
    /// The source has ended (a replay file is exhausted).
    fn finished(&self) -> bool {
        false
    }
    fn counters(&self) -> TransportCounters {
        TransportCounters::default()
    }
    /// A name for logs and the report.
    fn kind(&self) -> &'static str;
}

/// Software in the loop: the plant FMU stepped in lock-step with the loop.
pub struct Sil {
    // The instance is dropped before the FMU.
    instance: Instance,
    _fmu: Fmu,
    outputs: [u32; 3],
    input: [u32; 1],
}

impl Sil {
    pub fn open(path: &Path, assignments: &[ParamAssignment], echo_log: bool) -> Result<Sil> {
        let (fmu, instance) = open_and_initialize(path, "plant", assignments, echo_log)?;
        let outputs = real_vrs(&fmu, crate::controller::INPUTS, Causality::Output)?;
        let input = real_vrs(&fmu, ["ankle_torque"], Causality::Input)?;
        Ok(Sil {
            instance,
            _fmu: fmu,
            outputs,
            input,
        })
    }
}

impl Transport for Sil {
    fn advance(&mut self, t_prev: f64, dt: f64) -> Result<(), TransportFailure> {
        self.instance
            .do_step(t_prev, dt)
            .map(|_| ())
            .map_err(|_| TransportFailure("plant fmi2DoStep failed"))
    }

    fn read(&mut self, _t: f64, values: &mut [f64; 3]) -> Result<Read, TransportFailure> {
        self.instance
            .get_real(&self.outputs, values)
            .map_err(|_| TransportFailure("plant fmi2GetReal failed"))?;
        Ok(Read::Fresh)
    }

    fn command(&mut self, _t: f64, torque: f64) -> Result<(), TransportFailure> {
        self.instance
            .set_real(&self.input, &[torque])
            .map_err(|_| TransportFailure("plant fmi2SetReal failed"))
    }

    fn kind(&self) -> &'static str {
        "sil"
    }
}

/// Checks that `addr` is a loopback address (the protocol has no authentication).
pub fn require_loopback(addr: &SocketAddr) -> Result<()> {
    if !addr.ip().is_loopback() {
        bail!("{addr}: the UDP transport is for loopback only (127.0.0.1 or ::1)");
    }
    Ok(())
}

/// The UDP transport of the frame protocol in [`crate::protocol`].
pub struct Udp {
    socket: UdpSocket,
    /// In as-fast-as-possible mode: wait up to this long for each frame.
    blocking: Option<Duration>,
    last_seq: Option<u32>,
    counters: TransportCounters,
    buffer: [u8; 64],
}

impl Udp {
    /// Binds an ephemeral loopback port and connects it to the server at `server`.
    pub fn connect(server: SocketAddr, blocking: Option<Duration>) -> Result<Udp> {
        require_loopback(&server)?;
        let local: SocketAddr = if server.is_ipv4() {
            "127.0.0.1:0".parse()?
        } else {
            "[::1]:0".parse()?
        };
        let socket = UdpSocket::bind(local).context("binding the UDP socket")?;
        socket
            .connect(server)
            .with_context(|| format!("connecting the UDP socket to {server}"))?;
        match blocking {
            Some(timeout) => {
                socket.set_nonblocking(false)?;
                socket.set_read_timeout(Some(timeout.max(Duration::from_micros(1))))?;
            }
            None => socket.set_nonblocking(true)?,
        }
        Ok(Udp {
            socket,
            blocking,
            last_seq: None,
            counters: TransportCounters::default(),
            buffer: [0; 64],
        })
    }

    fn send(&mut self, frame: CommandFrame) {
        if self.socket.send(&frame.encode()).is_err() {
            self.counters.send_errors += 1;
        }
    }

    /// Classifies one received datagram; `Some` if accepted.
    fn accept(&mut self, len: usize) -> Option<SensorFrame> {
        let Some(frame) = SensorFrame::decode(&self.buffer[..len.min(self.buffer.len())])
            .filter(|_| len == SENSOR_FRAME_LEN)
        else {
            self.counters.malformed_frames += 1;
            return None;
        };
        match self.last_seq {
            Some(last) if frame.seq == last => {
                self.counters.duplicate_frames += 1;
                None
            }
            Some(last) if !is_newer(frame.seq, last) => {
                self.counters.out_of_order_frames += 1;
                None
            }
            _ => Some(frame),
        }
    }
}

impl Transport for Udp {
    fn start(&mut self) -> Result<()> {
        self.send(CommandFrame {
            seq: HELLO,
            torque: 0.0,
        });
        Ok(())
    }

    fn read(&mut self, _t: f64, values: &mut [f64; 3]) -> Result<Read, TransportFailure> {
        let mut got: Option<SensorFrame> = None;
        loop {
            // A datagram longer than the buffer is truncated: its length is then the buffer's
            // and it is counted as malformed.
            let len = match self.socket.recv(&mut self.buffer) {
                Ok(len) => len,
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                    ) =>
                {
                    break;
                }
                // ECONNREFUSED: the server's port is closed (it stopped); the watchdog acts.
                Err(_) => break,
            };
            if let Some(frame) = self.accept(len) {
                if got.is_some() {
                    self.counters.superseded_frames += 1;
                }
                self.last_seq = Some(frame.seq);
                got = Some(frame);
                if self.blocking.is_some() {
                    break; // lock-step: one frame per period
                }
            }
        }
        Ok(match got {
            Some(f) => {
                *values = [f.ankle_angle, f.ankle_velocity, f.heel_force];
                Read::Fresh
            }
            None => Read::Stale,
        })
    }

    fn command(&mut self, _t: f64, torque: f64) -> Result<(), TransportFailure> {
        // The command answers the last accepted frame; repeated while no new frame comes (the
        // server then re-sends its current frame, so a lost datagram does not stall the link).
        let seq = self.last_seq.unwrap_or(HELLO);
        self.send(CommandFrame { seq, torque });
        Ok(())
    }

    fn counters(&self) -> TransportCounters {
        self.counters
    }

    fn kind(&self) -> &'static str {
        "udp"
    }
}

/// The largest gap between consecutive replay rows, s: the loop would otherwise replay
/// stale readings for as long as the gap (a jump to 1e6 s runs for days).
pub const MAX_REPLAY_GAP: f64 = 1.0;

/// The replay's time column: every time finite, strictly increasing, no gap above
/// [`MAX_REPLAY_GAP`]. Rows are numbered as in the file (the header is row 1).
fn check_replay_times(rows: &[[f64; 4]]) -> Result<()> {
    let num = |v: f64| {
        if v.is_finite() && v.abs() >= 1e6 {
            format!("{v:e}")
        } else {
            format!("{v}")
        }
    };
    for (i, row) in rows.iter().enumerate() {
        let t = row[0];
        if !t.is_finite() {
            bail!("row {}: time {t} is not finite", i + 2);
        }
        if i > 0 {
            let prev = rows[i - 1][0];
            if t <= prev {
                bail!(
                    "row {}: time {} is not after {} (row {}): times must increase",
                    i + 2,
                    num(t),
                    num(prev),
                    i + 1
                );
            }
            if t - prev > MAX_REPLAY_GAP {
                bail!(
                    "row {}: time {} jumps {:e} s after {} (row {}), more than the limit of \
                     {MAX_REPLAY_GAP} s between rows",
                    i + 2,
                    num(t),
                    t - prev,
                    num(prev),
                    i + 1
                );
            }
        }
    }
    Ok(())
}

/// Recorded sensor data: CSV with columns `time`, `ankle_angle`, `ankle_velocity`,
/// `heel_force` (or `<instance>.ankle_angle`, ..., as `legsim run` writes them).
pub struct Replay {
    rows: Vec<[f64; 4]>,
    next: usize,
}

impl Replay {
    pub fn open(path: &Path) -> Result<Replay> {
        let mut reader = csv::Reader::from_path(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let headers = reader.headers()?.clone();
        let find = |name: &str| {
            headers
                .iter()
                .position(|h| h == name)
                .or_else(|| {
                    headers
                        .iter()
                        .position(|h| h.rsplit_once('.').is_some_and(|(_, n)| n == name))
                })
                .ok_or_else(|| anyhow!("{}: no column {name:?}", path.display()))
        };
        let columns = [
            find("time")?,
            find("ankle_angle")?,
            find("ankle_velocity")?,
            find("heel_force")?,
        ];
        let mut rows = Vec::new();
        for (i, record) in reader.records().enumerate() {
            let record = record.with_context(|| format!("{}: row {}", path.display(), i + 2))?;
            let mut row = [0.0; 4];
            for (value, &c) in row.iter_mut().zip(&columns) {
                let text = record.get(c).unwrap_or("");
                *value = text.trim().parse().with_context(|| {
                    format!(
                        "{}: row {}: {text:?} is not a number",
                        path.display(),
                        i + 2
                    )
                })?;
            }
            rows.push(row);
        }
        if rows.is_empty() {
            bail!("{}: no data rows", path.display());
        }
        check_replay_times(&rows).with_context(|| format!("{}: time column", path.display()))?;
        Ok(Replay { rows, next: 0 })
    }

    /// Time of the first row (the loop's time 0 is this row).
    fn t0(&self) -> f64 {
        self.rows[0][0]
    }
}

impl Transport for Replay {
    fn read(&mut self, t: f64, values: &mut [f64; 3]) -> Result<Read, TransportFailure> {
        // The newest row at or before t (relative to the first row); fresh if it is new.
        let t = t + self.t0() + 1e-9;
        let mut fresh = None;
        while self.next < self.rows.len() && self.rows[self.next][0] <= t {
            fresh = Some(self.next);
            self.next += 1;
        }
        Ok(match fresh {
            Some(i) => {
                let r = self.rows[i];
                *values = [r[1], r[2], r[3]];
                Read::Fresh
            }
            None => Read::Stale,
        })
    }

    fn command(&mut self, _t: f64, _torque: f64) -> Result<(), TransportFailure> {
        Ok(()) // commands are only logged
    }

    fn finished(&self) -> bool {
        self.next >= self.rows.len()
    }

    fn kind(&self) -> &'static str {
        "replay"
    }
}
