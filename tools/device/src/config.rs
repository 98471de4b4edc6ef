//! The command line of `legsim device` and its TOML config file: every option has a key of
//! the same name (kebab-case) in the file; an option given on the command line wins.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Deserialize;

use crate::controller::{ParamAssignment, override_assignment, ssv_assignments};
use crate::mapping::NameMapping;
use crate::runtime::{Coupling, DEFAULT_COUPLING, OverrunPolicy};
use crate::safety::{SafeMode, SafetyConfig, SensorRanges};
use legsim_cosim::params::{Given, ParamOverride};

/// Most periods a run with a `--duration` may take: 116 days at 1 kHz, so that a typo or a
/// huge value cannot make an as-fast-as-possible run that never ends.
const MAX_PERIODS: f64 = 1e10;

/// Longest `--udp-timeout`, s.
const MAX_UDP_TIMEOUT: f64 = 3600.0;

/// Most missed periods `--on-overrun catch-up` runs late (`--max-catch-up`).
const MAX_CATCH_UP: u64 = 1_000_000;

/// `LO:HI` as two numbers (the sensor ranges).
fn parse_range(s: &str) -> std::result::Result<(f64, f64), String> {
    let (lo, hi) = s
        .split_once(':')
        .ok_or_else(|| format!("{s}: expected LO:HI"))?;
    let num = |v: &str| {
        v.trim()
            .parse::<f64>()
            .map_err(|e| format!("{s}: `{v}` is not a number ({e})"))
    };
    Ok((num(lo)?, num(hi)?))
}

/// `legsim device`: the controller FMU in a fixed-rate control loop.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct DeviceArgs {
    /// TOML config file; its keys are the option names below (command-line options win).
    #[arg(long, value_name = "FILE.toml")]
    pub config: Option<PathBuf>,
    /// The controller FMU (ImpedanceController.fmu), run unchanged.
    #[arg(long, value_name = "FMU")]
    pub controller: Option<PathBuf>,
    /// Software in the loop: the plant FMU stepped in lock-step with the loop.
    #[arg(long, value_name = "PLANT.fmu")]
    pub sil: Option<PathBuf>,
    /// UDP transport: the plant server (`legsim plant-server`) at this loopback address.
    #[arg(long, value_name = "ADDR")]
    pub udp: Option<SocketAddr>,
    /// Replay recorded sensor data (CSV: time, ankle_angle, ankle_velocity, heel_force).
    #[arg(long, value_name = "FILE.csv")]
    pub replay: Option<PathBuf>,
    /// Controller parameters from an .ssv file (applied before --param).
    #[arg(long, value_name = "FILE.ssv")]
    pub parameters: Option<PathBuf>,
    /// A controller parameter NAME=VALUE (or controller.NAME=VALUE, as `legsim run` names it;
    /// repeatable), typed by the variable's declared type as `legsim run --param` types it.
    #[arg(long = "param", value_name = "NAME=VALUE")]
    pub param: Vec<ParamOverride>,
    /// Another lab's controller: a TOML file of `contract_name = "FMU_NAME"` lines naming its
    /// variables for the contract's signals and parameters (README, "Another lab's controller").
    #[arg(long, value_name = "FILE.toml")]
    pub mapping: Option<PathBuf>,
    /// One entry of the name mapping, CONTRACT_NAME=FMU_NAME (repeatable; wins over --mapping).
    #[arg(long = "map", value_name = "CONTRACT=FMU_NAME")]
    pub map: Vec<String>,
    /// SIL plant parameters from an .ssv file.
    #[arg(long, value_name = "FILE.ssv")]
    pub plant_parameters: Option<PathBuf>,
    /// A SIL plant parameter NAME=VALUE (or plant.NAME=VALUE; repeatable), typed as --param.
    #[arg(long = "plant-param", value_name = "NAME=VALUE")]
    pub plant_param: Vec<ParamOverride>,
    /// Loop rate in Hz [default: 1000]; the FMUs' communication step is 1/rate.
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// Run time in seconds (rate * duration periods) [default: until SIGINT/SIGTERM or the end
    /// of the replay].
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Run the same loop without sleeping (deterministic; no real-time timing).
    #[arg(long)]
    pub as_fast_as_possible: bool,
    /// SCHED_FIFO priority (1-99) of the loop thread, when permitted.
    #[arg(long, value_name = "N")]
    pub rt_priority: Option<u8>,
    /// Pin the loop thread to this CPU, when permitted.
    #[arg(long, value_name = "N")]
    pub cpu: Option<usize>,
    /// mlockall(MCL_CURRENT | MCL_FUTURE) before the loop [default: true in real time].
    #[arg(long, value_name = "BOOL")]
    pub mlockall: Option<bool>,
    /// Torque limit of the safety layer in N.m [default: 150].
    #[arg(long, value_name = "N.m")]
    pub torque_limit: Option<f64>,
    /// Torque-rate limit of the safety layer in N.m/s [default: inf, none].
    #[arg(long, value_name = "N.m/s")]
    pub torque_rate_limit: Option<f64>,
    /// Periods without a fresh sensor frame that latch the safe state [default: 3; 0: off].
    #[arg(long, value_name = "N")]
    pub watchdog_periods: Option<u32>,
    /// The safe state: zero torque or damping only [default: zero].
    #[arg(long, value_enum)]
    pub safe_mode: Option<SafeMode>,
    /// Damping of the damping-only safe state in N.m.s/rad [default: 2].
    #[arg(long, value_name = "N.m.s/rad")]
    pub safe_damping: Option<f64>,
    /// Physically possible ankle angle in rad; a reading outside latches the safe state
    /// [default: -0.7:0.7].
    #[arg(long, value_name = "LO:HI", value_parser = parse_range, allow_hyphen_values = true)]
    pub ankle_angle_range: Option<(f64, f64)>,
    /// Physically possible ankle velocity in rad/s [default: -20:20].
    #[arg(long, value_name = "LO:HI", value_parser = parse_range, allow_hyphen_values = true)]
    pub ankle_velocity_range: Option<(f64, f64)>,
    /// Physically possible heel force in N [default: -500:5000].
    #[arg(long, value_name = "LO:HI", value_parser = parse_range, allow_hyphen_values = true)]
    pub heel_force_range: Option<(f64, f64)>,
    /// Ramp from the current torque to zero after SIGINT/SIGTERM, in s [default: 0.05].
    #[arg(long, value_name = "S")]
    pub stop_ramp: Option<f64>,
    /// Coupling within a period, as `legsim run --coupling` [default: gauss-seidel].
    #[arg(long, value_enum)]
    pub coupling: Option<Coupling>,
    /// After an overrun: skip to the next future deadline, or run the missed periods late,
    /// back to back [default: skip].
    #[arg(long, value_enum)]
    pub on_overrun: Option<OverrunPolicy>,
    /// With `--on-overrun catch-up`: the most missed periods run late; a longer stall skips
    /// [default: 100; at most 1000000].
    #[arg(long, value_name = "N")]
    pub max_catch_up: Option<u64>,
    /// Log every period to this CSV (written by a separate thread).
    #[arg(long, value_name = "FILE.csv")]
    pub log: Option<PathBuf>,
    /// Ring-buffer capacity of the log in periods [default: 65536; 16 to 4194304].
    #[arg(long, value_name = "N")]
    pub log_capacity: Option<usize>,
    /// Write the run report (timing, overruns, faults) as JSON.
    #[arg(long, value_name = "FILE.json")]
    pub report: Option<PathBuf>,
    /// UDP with --as-fast-as-possible: how long to wait for each frame, in s [default: 1; at
    /// most 3600].
    #[arg(long, value_name = "S")]
    pub udp_timeout: Option<f64>,
    /// Print the FMUs' log lines to stderr.
    #[arg(long)]
    pub echo_log: bool,
}

/// The TOML config file: the same keys as the options; `[param]` and `[plant-param]` tables
/// of `NAME = VALUE`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct FileConfig {
    pub controller: Option<PathBuf>,
    pub sil: Option<PathBuf>,
    pub udp: Option<SocketAddr>,
    pub replay: Option<PathBuf>,
    pub parameters: Option<PathBuf>,
    #[serde(default)]
    pub param: toml::Table,
    pub mapping: Option<PathBuf>,
    #[serde(default)]
    pub map: toml::Table,
    pub plant_parameters: Option<PathBuf>,
    #[serde(default)]
    pub plant_param: toml::Table,
    pub rate: Option<f64>,
    pub duration: Option<f64>,
    pub as_fast_as_possible: Option<bool>,
    pub rt_priority: Option<u8>,
    pub cpu: Option<usize>,
    pub mlockall: Option<bool>,
    pub torque_limit: Option<f64>,
    pub torque_rate_limit: Option<f64>,
    pub watchdog_periods: Option<u32>,
    pub safe_mode: Option<SafeMode>,
    pub safe_damping: Option<f64>,
    pub ankle_angle_range: Option<[f64; 2]>,
    pub ankle_velocity_range: Option<[f64; 2]>,
    pub heel_force_range: Option<[f64; 2]>,
    pub stop_ramp: Option<f64>,
    #[serde(default)]
    pub coupling: Option<Coupling>,
    pub on_overrun: Option<OverrunPolicy>,
    pub max_catch_up: Option<u64>,
    pub log: Option<PathBuf>,
    pub log_capacity: Option<usize>,
    pub report: Option<PathBuf>,
    pub udp_timeout: Option<f64>,
    pub echo_log: Option<bool>,
}

/// Where sensor frames come from.
#[derive(Debug, Clone, PartialEq)]
pub enum TransportConfig {
    Sil(PathBuf),
    Udp(SocketAddr),
    Replay(PathBuf),
}

/// Everything resolved: the config file, the command line and the defaults.
#[derive(Debug, Clone)]
pub struct Settings {
    pub controller: PathBuf,
    pub transport: TransportConfig,
    pub params: Vec<ParamAssignment>,
    /// The controller's names for the contract's (empty: the contract's own).
    pub mapping: NameMapping,
    pub plant_params: Vec<ParamAssignment>,
    pub rate: f64,
    pub duration: Option<f64>,
    pub as_fast_as_possible: bool,
    pub rt_priority: Option<u8>,
    pub cpu: Option<usize>,
    pub mlockall: bool,
    pub safety: SafetyConfig,
    pub stop_ramp: f64,
    pub coupling: Coupling,
    pub on_overrun: OverrunPolicy,
    pub max_catch_up: u64,
    pub log: Option<PathBuf>,
    pub log_capacity: usize,
    pub report: Option<PathBuf>,
    pub udp_timeout: f64,
    pub echo_log: bool,
    /// Every file the run reads, with the option that named it (the config file, the
    /// controller, the plant or replay CSV, the parameter and mapping files): no output may be
    /// one of them (`legsim_cosim::output::Paths`).
    pub inputs: Vec<(String, PathBuf)>,
}

fn table_assignments(table: &toml::Table, origin: &str) -> Result<Vec<ParamAssignment>> {
    use legsim_cosim::ssp::ParameterValue;
    table
        .iter()
        .map(|(name, v)| {
            let value = match v {
                toml::Value::Float(f) => ParameterValue::Real(*f),
                toml::Value::Integer(i) => ParameterValue::Integer(*i),
                toml::Value::Boolean(b) => ParameterValue::Boolean(*b),
                other => bail!("{origin}: {name} = {other}: expected a number or a boolean"),
            };
            Ok(ParamAssignment {
                name: name.clone(),
                value: Given::Binding(value),
                origin: origin.to_string(),
            })
        })
        .collect()
}

impl Settings {
    /// Resolves `args` over the config file (if any) over the defaults.
    pub fn resolve(args: &DeviceArgs) -> Result<Settings> {
        let (file, base) = match &args.config {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read {}", path.display()))?;
                let file: FileConfig =
                    toml::from_str(&text).with_context(|| path.display().to_string())?;
                let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
                (file, base)
            }
            None => (FileConfig::default(), PathBuf::new()),
        };
        // Paths in the file are relative to the file's directory.
        let rel = |p: Option<PathBuf>| p.map(|p| if p.is_relative() { base.join(p) } else { p });
        let origin = args
            .config
            .as_ref()
            .map_or_else(String::new, |p| p.display().to_string());

        let controller = args
            .controller
            .clone()
            .or_else(|| rel(file.controller.clone()))
            .context(
                "no controller FMU: pass --controller FILE.fmu (or `controller` in --config)",
            )?;

        let sil = args.sil.clone().or_else(|| rel(file.sil.clone()));
        let udp = args.udp.or(file.udp);
        let replay = args.replay.clone().or_else(|| rel(file.replay.clone()));
        // A transport on the command line replaces the file's.
        let cli_transport = [
            args.sil.is_some(),
            args.udp.is_some(),
            args.replay.is_some(),
        ];
        let chosen: Vec<TransportConfig> = if cli_transport.iter().any(|b| *b) {
            let mut v = Vec::new();
            if let Some(p) = &args.sil {
                v.push(TransportConfig::Sil(p.clone()));
            }
            if let Some(a) = args.udp {
                v.push(TransportConfig::Udp(a));
            }
            if let Some(p) = &args.replay {
                v.push(TransportConfig::Replay(p.clone()));
            }
            v
        } else {
            let mut v = Vec::new();
            if let Some(p) = sil {
                v.push(TransportConfig::Sil(p));
            }
            if let Some(a) = udp {
                v.push(TransportConfig::Udp(a));
            }
            if let Some(p) = replay {
                v.push(TransportConfig::Replay(p));
            }
            v
        };
        let transport = match chosen.len() {
            1 => chosen.into_iter().next().unwrap_or_else(|| unreachable!()),
            0 => bail!("no transport: pass one of --sil PLANT.fmu, --udp ADDR, --replay FILE.csv"),
            _ => bail!("choose one transport of --sil, --udp and --replay"),
        };
        if let TransportConfig::Udp(a) = &transport {
            crate::transport::require_loopback(a)?;
        }

        let mut inputs: Vec<(String, PathBuf)> = Vec::new();
        if let Some(config) = &args.config {
            inputs.push(("--config".into(), config.clone()));
        }
        inputs.push(("--controller".into(), controller.clone()));
        match &transport {
            TransportConfig::Sil(p) => inputs.push(("--sil".into(), p.clone())),
            TransportConfig::Replay(p) => inputs.push(("--replay".into(), p.clone())),
            TransportConfig::Udp(_) => {}
        }
        let mut params = Vec::new();
        if let Some(p) = args
            .parameters
            .clone()
            .or_else(|| rel(file.parameters.clone()))
        {
            params.extend(ssv_assignments(&p, "controller")?);
            inputs.push(("--parameters".into(), p));
        }
        if let Some(p) = args.mapping.clone().or_else(|| rel(file.mapping.clone())) {
            inputs.push(("--mapping".into(), p));
        }
        params.extend(table_assignments(
            &file.param,
            &format!("{origin} [param]"),
        )?);
        for p in &args.param {
            params.push(override_assignment(p, "controller", "--param"));
        }
        let mapping = Self::mapping(args, &file, &origin, rel(file.mapping.clone()))?;
        let mut plant_params = Vec::new();
        if let Some(p) = args
            .plant_parameters
            .clone()
            .or_else(|| rel(file.plant_parameters.clone()))
        {
            plant_params.extend(ssv_assignments(&p, "plant")?);
            inputs.push(("--plant-parameters".into(), p));
        }
        plant_params.extend(table_assignments(
            &file.plant_param,
            &format!("{origin} [plant-param]"),
        )?);
        for p in &args.plant_param {
            plant_params.push(override_assignment(p, "plant", "--plant-param"));
        }

        let as_fast_as_possible =
            args.as_fast_as_possible || file.as_fast_as_possible.unwrap_or(false);
        let defaults = SafetyConfig::default();
        let safety = SafetyConfig {
            torque_limit: args
                .torque_limit
                .or(file.torque_limit)
                .unwrap_or(defaults.torque_limit),
            torque_rate_limit: args
                .torque_rate_limit
                .or(file.torque_rate_limit)
                .unwrap_or(defaults.torque_rate_limit),
            watchdog_periods: args
                .watchdog_periods
                .or(file.watchdog_periods)
                .unwrap_or(defaults.watchdog_periods),
            safe_mode: args
                .safe_mode
                .or(file.safe_mode)
                .unwrap_or(defaults.safe_mode),
            safe_damping: args
                .safe_damping
                .or(file.safe_damping)
                .unwrap_or(defaults.safe_damping),
            sensor_ranges: SensorRanges {
                ankle_angle: args
                    .ankle_angle_range
                    .or(file.ankle_angle_range.map(|[a, b]| (a, b)))
                    .unwrap_or(defaults.sensor_ranges.ankle_angle),
                ankle_velocity: args
                    .ankle_velocity_range
                    .or(file.ankle_velocity_range.map(|[a, b]| (a, b)))
                    .unwrap_or(defaults.sensor_ranges.ankle_velocity),
                heel_force: args
                    .heel_force_range
                    .or(file.heel_force_range.map(|[a, b]| (a, b)))
                    .unwrap_or(defaults.sensor_ranges.heel_force),
            },
        };
        let settings = Settings {
            controller,
            transport,
            params,
            mapping,
            plant_params,
            rate: args.rate.or(file.rate).unwrap_or(1000.0),
            duration: args.duration.or(file.duration),
            as_fast_as_possible,
            rt_priority: args.rt_priority.or(file.rt_priority),
            cpu: args.cpu.or(file.cpu),
            mlockall: args
                .mlockall
                .or(file.mlockall)
                .unwrap_or(!as_fast_as_possible),
            safety,
            stop_ramp: args.stop_ramp.or(file.stop_ramp).unwrap_or(0.05),
            coupling: args.coupling.or(file.coupling).unwrap_or(DEFAULT_COUPLING),
            on_overrun: args.on_overrun.or(file.on_overrun).unwrap_or_default(),
            max_catch_up: args.max_catch_up.or(file.max_catch_up).unwrap_or(100),
            log: args.log.clone().or_else(|| rel(file.log.clone())),
            log_capacity: args.log_capacity.or(file.log_capacity).unwrap_or(1 << 16),
            report: args.report.clone().or_else(|| rel(file.report.clone())),
            udp_timeout: args.udp_timeout.or(file.udp_timeout).unwrap_or(1.0),
            echo_log: args.echo_log || file.echo_log.unwrap_or(false),
            inputs,
        };
        settings.check()?;
        Ok(settings)
    }

    /// The name mapping: the mapping file (`--mapping`, else the config's `mapping`), then the
    /// config's `[map]` table, then `--map` (a later entry for a name wins).
    fn mapping(
        args: &DeviceArgs,
        file: &FileConfig,
        origin: &str,
        file_mapping: Option<PathBuf>,
    ) -> Result<NameMapping> {
        let mut mapping = NameMapping::default();
        if let Some(path) = args.mapping.clone().or(file_mapping) {
            mapping.insert_file(&path)?;
        }
        mapping.insert_table(&file.map, &format!("{origin} [map]"))?;
        for entry in &args.map {
            mapping.insert_option(entry)?;
        }
        Ok(mapping)
    }

    fn check(&self) -> Result<()> {
        if !(self.rate.is_finite() && self.rate > 0.0 && self.rate <= 100_000.0) {
            bail!("--rate {}: expected 0 < rate <= 100000 Hz", self.rate);
        }
        if let Some(d) = self.duration
            && !(d.is_finite() && d > 0.0)
        {
            bail!("--duration {d}: expected a positive number of seconds");
        }
        if let Some(d) = self.duration
            && d * self.rate > MAX_PERIODS
        {
            bail!(
                "--duration {d:e} at --rate {}: {:e} periods, more than the {MAX_PERIODS:e} a run \
                 may take (116 days at 1 kHz); leave --duration out to run until stopped",
                self.rate,
                d * self.rate
            );
        }
        if let Some(p) = self.rt_priority
            && !(1..=99).contains(&p)
        {
            bail!("--rt-priority {p}: SCHED_FIFO priorities are 1..99");
        }
        let s = &self.safety;
        let ranges = s.sensor_ranges;
        for (name, (lo, hi)) in [
            ("--ankle-angle-range", ranges.ankle_angle),
            ("--ankle-velocity-range", ranges.ankle_velocity),
            ("--heel-force-range", ranges.heel_force),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                bail!("{name} {lo}:{hi}: expected finite LO < HI");
            }
        }
        if s.torque_limit.is_nan() || s.torque_limit <= 0.0 {
            bail!("--torque-limit {}: must be positive", s.torque_limit);
        }
        if s.torque_rate_limit.is_nan() || s.torque_rate_limit <= 0.0 {
            bail!(
                "--torque-rate-limit {}: must be positive",
                s.torque_rate_limit
            );
        }
        if !(s.safe_damping.is_finite() && s.safe_damping >= 0.0) {
            bail!("--safe-damping {}: must be >= 0", s.safe_damping);
        }
        if !(self.stop_ramp.is_finite() && self.stop_ramp >= 0.0) {
            bail!("--stop-ramp {}: must be >= 0", self.stop_ramp);
        }
        // An hour bounds a wait a test bench means; beyond it `Duration` would overflow (a
        // panic, not a message, at 1e300).
        if !(self.udp_timeout > 0.0 && self.udp_timeout <= MAX_UDP_TIMEOUT) {
            bail!(
                "--udp-timeout {}: expected 0 < S <= {MAX_UDP_TIMEOUT} s",
                self.udp_timeout
            );
        }
        if self.max_catch_up > MAX_CATCH_UP {
            bail!(
                "--max-catch-up {}: at most {MAX_CATCH_UP} periods (a stall that long is skipped: \
                 17 minutes at 1 kHz run back to back would be no real-time loop)",
                self.max_catch_up
            );
        }
        crate::logger::check_capacity(self.log_capacity)?;
        self.paths().check()
    }

    /// The run's inputs and outputs under the output rule: `--log` and `--report` are neither
    /// an input nor one file.
    pub fn paths(&self) -> legsim_cosim::output::Paths {
        let mut paths = legsim_cosim::output::Paths::new();
        for (what, path) in &self.inputs {
            paths.input(what.clone(), path);
        }
        if let Some(log) = &self.log {
            paths.output("--log", log);
        }
        if let Some(report) = &self.report {
            paths.output("--report", report);
        }
        paths
    }

    /// Deadlines to run: `floor(duration * rate)` (within 1e-9 of a period).
    pub fn periods(&self) -> Option<u64> {
        self.duration
            .map(|d| ((d * self.rate + 1e-9).floor() as u64).max(1))
    }
}
