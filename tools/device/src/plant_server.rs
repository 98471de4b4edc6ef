//! `legsim plant-server`: the plant FMU served over UDP (the protocol of [`crate::protocol`]),
//! so that the device runtime and the plant run in separate processes. The server steps the
//! plant by one period for each command that answers its current frame, then sends the next
//! frame; a `HELLO` or any other sequence number makes it re-send the current frame.

use legsim_import::Component;
use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use legsim_model::Causality;

use crate::controller::{
    ParamAssignment, open_and_initialize, override_assignment, real_vrs, ssv_assignments,
};
use crate::protocol::{COMMAND_FRAME_LEN, CommandFrame, HELLO, SensorFrame};
use crate::transport::require_loopback;

/// `legsim plant-server`: serve the plant FMU over UDP on loopback.
#[derive(Debug, Clone, clap::Args)]
pub struct PlantServerArgs {
    /// The plant FMU (ProsthesisPlant.fmu).
    #[arg(long, value_name = "FMU")]
    pub plant: PathBuf,
    /// Loopback address to listen on, e.g. 127.0.0.1:47000 (port 0: any; the chosen address is
    /// printed on stdout).
    #[arg(long, value_name = "ADDR")]
    pub bind: SocketAddr,
    /// The device's loop rate in Hz; the plant steps 1/rate per command.
    #[arg(long, default_value_t = 1000.0, value_name = "HZ")]
    pub rate: f64,
    /// Plant parameters from an .ssv file.
    #[arg(long, value_name = "FILE.ssv")]
    pub plant_parameters: Option<PathBuf>,
    /// A plant parameter NAME=VALUE (or plant.NAME=VALUE; repeatable), typed by the variable's
    /// declared type as `legsim run --param` types it.
    #[arg(long = "plant-param", value_name = "NAME=VALUE")]
    pub plant_param: Vec<legsim_cosim::params::ParamOverride>,
    /// Stop answering after this many steps (the process stays; for watchdog tests).
    #[arg(long, value_name = "N")]
    pub stop_after: Option<u64>,
    /// Exit after this many seconds without a datagram (once a client was seen).
    #[arg(long, value_name = "S")]
    pub idle_exit: Option<f64>,
    /// Print the FMU's log lines to stderr.
    #[arg(long)]
    pub echo_log: bool,
}

pub fn run(args: PlantServerArgs) -> Result<()> {
    require_loopback(&args.bind)?;
    if !(args.rate.is_finite() && args.rate > 0.0) {
        bail!("--rate {}: must be positive", args.rate);
    }
    let mut assignments: Vec<ParamAssignment> = Vec::new();
    if let Some(p) = &args.plant_parameters {
        assignments.extend(ssv_assignments(p, "plant")?);
    }
    for p in &args.plant_param {
        assignments.push(override_assignment(p, "plant", "--plant-param"));
    }
    let (fmu, mut plant) = open_and_initialize(&args.plant, "plant", &assignments, args.echo_log)?;
    let outputs = real_vrs(&fmu, crate::controller::INPUTS, Causality::Output)?;
    let input = real_vrs(&fmu, ["ankle_torque"], Causality::Input)?;
    let h = 1.0 / args.rate;

    let socket = UdpSocket::bind(args.bind).with_context(|| format!("binding {}", args.bind))?;
    socket.set_read_timeout(Some(Duration::from_millis(50)))?;
    let local = socket.local_addr()?;
    println!("legsim plant-server: listening on {local}");
    use std::io::Write;
    std::io::stdout().flush()?;

    let (stop, _reset) = crate::device::signal_flags()?;
    let mut values = [0.0; 3];
    plant.get_real(&outputs, &mut values)?;
    let mut seq: u32 = 0;
    let mut steps: u64 = 0;
    let mut malformed: u64 = 0;
    let mut last_seen: Option<Instant> = None;
    let mut buffer = [0u8; 64];
    let frame = |seq: u32, steps: u64, v: &[f64; 3]| SensorFrame {
        seq,
        time: steps as f64 * h,
        ankle_angle: v[0],
        ankle_velocity: v[1],
        heel_force: v[2],
    };
    while !stop.load(Ordering::Relaxed) {
        let (len, peer) = match socket.recv_from(&mut buffer) {
            Ok(x) => x,
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock
                        | std::io::ErrorKind::TimedOut
                        | std::io::ErrorKind::Interrupted
                ) =>
            {
                if let (Some(idle), Some(seen)) = (args.idle_exit, last_seen)
                    && seen.elapsed().as_secs_f64() > idle
                {
                    break;
                }
                continue;
            }
            Err(e) => return Err(e).context("receiving"),
        };
        last_seen = Some(Instant::now());
        let Some(command) = CommandFrame::decode(&buffer[..len.min(COMMAND_FRAME_LEN + 1)])
            .filter(|c| len == COMMAND_FRAME_LEN && c.torque.is_finite())
        else {
            malformed += 1;
            continue;
        };
        if args.stop_after.is_some_and(|n| steps >= n) {
            continue; // silent from now on
        }
        if command.seq == seq && command.seq != HELLO {
            plant.set_real(&input, &[command.torque])?;
            plant.do_step(steps as f64 * h, h)?;
            steps += 1;
            seq = seq.wrapping_add(1);
            plant.get_real(&outputs, &mut values)?;
        }
        let _ = socket.send_to(&frame(seq, steps, &values).encode(), peer);
    }
    eprintln!(
        "legsim plant-server: {steps} steps ({:.3} s of plant time), {malformed} malformed commands",
        steps as f64 * h
    );
    let _ = plant.terminate();
    Ok(())
}
