//! One walk of the subject on the belt, sampled every millisecond.

use neuromuscular_subject::body::{Joint, PITCH, Side, X};
use neuromuscular_subject::reflex::Gains;
use neuromuscular_subject::walker::{Start, Subject};
use serde::{Deserialize, Serialize};

/// Who walks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Walker {
    /// Both legs biological.
    #[default]
    AbleBodied,
    /// The plant's transfemoral amputee (`subject = 2`) with the ideal biological ankle of
    /// [`ideal_ankle`].
    Amputee,
    /// The amputee with the paper's controller (`impedance-controller`, one of its tuned sets,
    /// its `stride_period` the walk's) in the loop, Jacobi at 1 ms as `legsim run` couples them.
    Paper(PaperSet),
}

/// The paper's tuned parameter sets (data/paper_parameter_sets.json).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PaperSet {
    /// Set A, tuned.
    A,
    /// Set B, tuned.
    B,
    /// Set C, tuned.
    C,
    /// Set D, tuned.
    D,
}

impl std::str::FromStr for PaperSet {
    type Err = String;

    /// `A`, `B`, `C` or `D`.
    fn from_str(letter: &str) -> Result<PaperSet, String> {
        [PaperSet::A, PaperSet::B, PaperSet::C, PaperSet::D]
            .into_iter()
            .find(|set| set.name().starts_with(letter) && letter.len() == 1)
            .ok_or_else(|| format!("a paper set is A, B, C or D, not {letter:?}"))
    }
}

impl PaperSet {
    /// The set's name in the controller's registry.
    pub fn name(self) -> &'static str {
        match self {
            PaperSet::A => "A_tuned",
            PaperSet::B => "B_tuned",
            PaperSet::C => "C_tuned",
            PaperSet::D => "D_tuned",
        }
    }
}

/// What a walk is: the subject, the belt and how long.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkOptions {
    /// Who walks.
    #[serde(default)]
    pub walker: Walker,
    /// Body mass (kg).
    pub body_mass: f64,
    /// Body height (m).
    pub body_height: f64,
    /// Belt speed (m/s).
    pub belt_speed: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// The body's substep (s); the trace is sampled every millisecond, so 1 ms must be a whole
    /// number of substeps.
    pub substep: f64,
    /// The amputee's first stride estimate (the plant's `stride_period`, s): the prosthetic
    /// knee's and the ideal ankle's phase runs at it until the first stride is measured.
    #[serde(default = "default_stride_period")]
    pub stride_period: f64,
    /// With the paper's controller: synchronise its phase with the subject's stride as the demo
    /// does ([`synchronised_stride`]): a warm-up walk at `stride_period`, then the walk at the
    /// warm-up's stride (at `stride_period` if the subject fell in the warm-up).
    #[serde(default)]
    pub synchronise: bool,
    /// With the paper's controller: added to its set's `theta_eq[0..4]` (rad), as a
    /// responsiveness test changes an equilibrium ([`crate::response`]); zero in every search.
    #[serde(default, skip_serializing_if = "all_zero")]
    pub equilibrium_change: [f64; 4],
    /// With the paper's controller: its features beyond the paper (the demo's variants); off
    /// in the paper's sets.
    #[serde(default, skip_serializing_if = "Features::is_off")]
    pub features: Features,
}

fn all_zero(v: &[f64; 4]) -> bool {
    v.iter().all(|x| *x == 0.0)
}

/// The controller's features beyond the paper that the demo's variants switch on
/// (fmu-controller/README.md): smooth equilibrium transitions and the state-based phase.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Features {
    /// The controller's `eq_blend` (0: the paper's switched equilibria).
    #[serde(default)]
    pub eq_blend: f64,
    /// The controller's `phase_mode` (0: the paper's time-based phase; 1: state-based).
    #[serde(default)]
    pub phase_mode: i64,
}

impl Features {
    /// The paper's controller: both off.
    pub fn is_off(&self) -> bool {
        *self == Features::default()
    }
}

/// The range the plant declares for its parameter `name` (the walks set the plant's body,
/// belt, stride estimate and substep through them); `None` for a name it does not have.
pub fn plant_range(name: &str) -> Option<(f64, f64)> {
    use legsim_model::Model;
    let info = prosthesis_plant::Plant::info();
    let v = info.variable(info.value_reference(name)?)?;
    Some((v.min.unwrap_or(f64::MIN), v.max.unwrap_or(f64::MAX)))
}

/// Strides of the synchronising warm-up walk.
pub const WARM_UP_STRIDES: usize = 6;

/// Complete strides of the warm-up left out of its mean stride: the start's transient.
pub const SETTLING_STRIDES: usize = 2;

/// The controller's and the plant's `stride_period` for a synchronised walk: the mean duration
/// of the warm-up's prosthetic strides after the first [`SETTLING_STRIDES`] (heel strike to
/// heel strike: the plant's `gait_phase` wraps at `time`), `None` if it has none.
pub fn synchronised_stride(time: &[f64], phase: &[f64]) -> Option<f64> {
    let durations: Vec<f64> = stride_rows(phase)
        .into_iter()
        .map(|(start, end)| time[end] - time[start])
        .collect();
    let used = durations.get(SETTLING_STRIDES..)?;
    (!used.is_empty()).then(|| used.iter().sum::<f64>() / used.len() as f64)
}

/// The strides of a walk, from one prosthetic heel strike to the next (rows `start..end`):
/// legsim-gait's wraps of the plant's gait phase, as the demo's analysis cuts strides, without
/// its first boundary, the record's start.
pub fn stride_rows(phase: &[f64]) -> Vec<(usize, usize)> {
    let strikes: Vec<usize> = legsim_gait::heel_strikes(phase)
        .into_iter()
        .skip(1)
        .collect();
    strikes.windows(2).map(|w| (w[0], w[1])).collect()
}

fn default_stride_period() -> f64 {
    1.3
}

impl WalkOptions {
    /// The paper's subject (68 kg, 1.70 m) at 0.7 m/s for `duration`, 0.25 ms substeps.
    pub fn paper(duration: f64) -> WalkOptions {
        WalkOptions {
            walker: Walker::AbleBodied,
            body_mass: 68.0,
            body_height: 1.70,
            belt_speed: 0.7,
            duration,
            substep: 2.5e-4,
            stride_period: default_stride_period(),
            synchronise: false,
            equilibrium_change: [0.0; 4],
            features: Features::default(),
        }
    }
}

/// Sample interval of the trace (s).
pub const SAMPLE: f64 = 1e-3;

pub use neuromuscular_subject::walker::OFF_THE_BELT;

/// A walk's samples (SI units; angles in degrees in the conventions of the plant: hip and knee
/// flexion, ankle dorsiflexion positive).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Sample times (s).
    pub time: Vec<f64>,
    /// `[side][joint]` angles (deg), joints hip, knee, ankle; sides right, left.
    pub angle: [[Vec<f64>; 3]; 2],
    /// Vertical ground reaction per side (N).
    pub grf_y: [Vec<f64>; 2],
    /// Horizontal ground reaction per side (N).
    pub grf_x: [Vec<f64>; 2],
    /// Hip position in the lab (m).
    pub position: Vec<f64>,
    /// Hip speed over the belt surface (m/s).
    pub speed: Vec<f64>,
    /// Trunk pitch (deg, forward).
    pub pitch: Vec<f64>,
    /// Mean over the walk of the squared activation of every unit (effort; Wang et al. 2012's
    /// activation-squared measure without the muscle-volume weights).
    pub effort: f64,
    /// When the body fell or stepped off the belt ([`OFF_THE_BELT`]), if it did (s).
    pub fell_at: Option<f64>,
    /// Body weight (N).
    pub weight: f64,
    /// The plant's gait phase (the amputee; empty for the able-bodied walker).
    pub phase: Vec<f64>,
    /// The prosthetic foot's sole angle to the belt, toe up positive (deg; the amputee, the
    /// plant's `foot_angle`).
    pub foot_angle: Vec<f64>,
    /// The stride period of the walk's controller and plant (s; the amputee).
    pub stride_period: f64,
}

/// Walks `gains` under `options`.
pub fn walk(gains: &Gains, options: &WalkOptions) -> Trace {
    match options.walker {
        Walker::AbleBodied => walk_able_bodied(gains, options),
        Walker::Amputee => walk_amputee(gains, options, None),
        Walker::Paper(set) if options.synchronise => walk_amputee(
            gains,
            &WalkOptions {
                stride_period: synchronised_period(gains, options, set),
                ..*options
            },
            Some(set),
        ),
        Walker::Paper(set) => walk_amputee(gains, options, Some(set)),
    }
}

/// The stride period a synchronised walk of `options` with `set` runs at: a warm-up walk of
/// [`WARM_UP_STRIDES`] at `options.stride_period`, then [`synchronised_stride`] of it, or
/// `options.stride_period` if the subject fell in the warm-up (a warm-up the subject did not
/// finish says nothing about its stride).
pub fn synchronised_period(gains: &Gains, options: &WalkOptions, set: PaperSet) -> f64 {
    let warm_up = WalkOptions {
        duration: WARM_UP_STRIDES as f64 * options.stride_period,
        ..*options
    };
    let t = walk_amputee(gains, &warm_up, Some(set));
    t.fell_at
        .is_none()
        .then(|| synchronised_stride(&t.time, &t.phase))
        .flatten()
        .unwrap_or(options.stride_period)
}

/// The ideal biological ankle's torque (N m, plantarflexor positive) at the plant's gait phase
/// `phase`, ankle angle and velocity: the plant's nominal biological ankle on Schwartz Slow (its
/// ankle moment times `body_mass` plus a stiff PD, 600 N m/rad and 6 N m s/rad, on its ankle
/// angle). A test harness, not a mode of the paper's controller.
pub fn ideal_ankle(body_mass: f64, phase: f64, angle: f64, velocity: f64) -> f64 {
    use prosthesis_plant::gait_reference::Pattern;
    prosthesis_plant::walker::nominal_ankle_torque(
        Pattern::SchwartzSlow,
        body_mass,
        phase,
        angle,
        velocity,
    )
}

/// The paper's controller with `set` (its `theta_eq[i]` changed by `equilibrium_change[i]`),
/// initialised, its stride period `stride_period`, its `features` switched as given.
fn paper_controller(
    set: PaperSet,
    stride_period: f64,
    equilibrium_change: [f64; 4],
    features: Features,
) -> Option<impedance_controller::Controller> {
    use impedance_controller::Controller;
    use legsim_model::{Model, Status};
    let info = Controller::info();
    let mut c = legsim_model::rules::model_with_start_values::<Controller>(None).ok()?;
    impedance_controller::paper_set(set.name())?
        .apply_to(&mut c)
        .ok()?;
    let var = |name: &str| Some(&info.variables[info.value_reference(name)? as usize]);
    var("stride_period")?.write(&mut c, stride_period).ok()?;
    for (i, change) in equilibrium_change.iter().enumerate() {
        let v = var(&format!("theta_eq[{i}]"))?;
        let value = (v.get)(&c) + change;
        v.write(&mut c, value).ok()?;
    }
    var("eq_blend")?.write(&mut c, features.eq_blend).ok()?;
    var("phase_mode")?
        .write(&mut c, features.phase_mode as f64)
        .ok()?;
    c.check_parameters().ok()?;
    c.setup_experiment(0.0, None);
    (c.exit_initialization_mode(&mut Quiet) != Status::Error).then_some(c)
}

/// A logger that drops every message (a walk's outcome is its trace).
struct Quiet;

impl legsim_model::Logger for Quiet {
    fn log(
        &mut self,
        _status: legsim_model::Status,
        _category: &'static str,
        _message: std::fmt::Arguments<'_>,
    ) {
    }
}

/// The plant's amputee, stepped every millisecond through the model's own interface (the
/// variables as a master sets and reads them), with the ideal ankle or the paper's controller.
fn walk_amputee(gains: &Gains, options: &WalkOptions, paper: Option<PaperSet>) -> Trace {
    use legsim_model::{Model, Status};
    use prosthesis_plant::Plant;
    let info = Plant::info();
    let vr = |name: &str| info.value_reference(name).expect("a plant variable") as usize;
    let mut t = Trace {
        weight: options.body_mass * neuromuscular_subject::body::GRAVITY,
        stride_period: options.stride_period,
        ..Trace::default()
    };
    let Ok(mut plant) = legsim_model::rules::model_with_start_values::<Plant>(None) else {
        t.fell_at = Some(0.0);
        return t;
    };
    for (name, value) in [
        ("subject", 2.0),
        ("body_mass", options.body_mass),
        ("body_height", options.body_height),
        ("belt_speed", options.belt_speed),
        ("max_substep", options.substep),
        ("stride_period", options.stride_period),
        // The heel load cell's noise, as in the demo (the controller's heel strike sees it).
        ("variability", 1.0),
    ] {
        if info.variables[vr(name)].write(&mut plant, value).is_err() {
            t.fell_at = Some(0.0);
            return t;
        }
    }
    plant.set_subject_gains(Some(*gains));
    let mut log = Quiet;
    plant.setup_experiment(0.0, None);
    if plant.exit_initialization_mode(&mut log) != Status::Ok {
        t.fell_at = Some(0.0);
        return t;
    }
    let get = |p: &Plant, name: &str| (info.variables[vr(name)].get)(p);
    let names = [
        ["hip_angle", "knee_angle", "ankle_angle"],
        [
            "intact_hip_angle",
            "intact_knee_angle",
            "intact_ankle_angle",
        ],
    ];
    let torque = vr("ankle_torque");
    let mut controller = match paper {
        Some(set) => match paper_controller(
            set,
            options.stride_period,
            options.equilibrium_change,
            options.features,
        ) {
            Some(c) => Some(c),
            None => {
                t.fell_at = Some(0.0);
                return t;
            }
        },
        None => None,
    };
    let cinfo = impedance_controller::Controller::info();
    let cvr = |name: &str| cinfo.value_reference(name).expect("a controller variable") as usize;
    let controller_inputs =
        ["ankle_angle", "ankle_velocity", "heel_force", "thigh_angle"].map(|n| (n, cvr(n)));
    let controller_torque = cvr("ankle_torque");
    let samples = (options.duration / SAMPLE).round() as usize;
    let deg = 180.0 / std::f64::consts::PI;
    let mut effort = 0.0;
    for k in 0..samples {
        let now = k as f64 * SAMPLE;
        let tau = match &mut controller {
            None => ideal_ankle(
                options.body_mass,
                get(&plant, "gait_phase"),
                get(&plant, "ankle_angle"),
                get(&plant, "ankle_velocity"),
            ),
            Some(c) => {
                // Jacobi: the torque of this communication point, then both advance.
                let tau = (cinfo.variables[controller_torque].get)(c);
                for (name, vr) in controller_inputs {
                    let _ = cinfo.variables[vr].write(c, get(&plant, name));
                }
                c.calculate_values_inputs_only(&mut log);
                if c.do_step(now, SAMPLE, &mut log) == Status::Error {
                    t.fell_at = Some(now);
                    break;
                }
                tau
            }
        };
        // The plant ends the experiment (Discard) when the subject falls, which ends the walk
        // before this sample, or steps off the belt, which the check below ends after it.
        let stepped = info.variables[torque].write(&mut plant, tau).is_ok()
            && match plant.do_step(now, SAMPLE, &mut log) {
                Status::Ok => true,
                Status::Discard => plant.amputee().is_some_and(|a| !a.walker().fallen()),
                _ => false,
            };
        if !stepped {
            t.fell_at = Some(k as f64 * SAMPLE);
            break;
        }
        t.time.push((k + 1) as f64 * SAMPLE);
        for (s, joint_names) in names.iter().enumerate() {
            for (j, name) in joint_names.iter().enumerate() {
                t.angle[s][j].push(get(&plant, name) * deg);
            }
        }
        t.grf_x[0].push(get(&plant, "grf_x"));
        t.grf_y[0].push(get(&plant, "grf_y"));
        t.grf_x[1].push(get(&plant, "intact_grf_x"));
        t.grf_y[1].push(get(&plant, "intact_grf_y"));
        let x = get(&plant, "hip_x");
        t.position.push(x);
        t.speed.push(get(&plant, "walking_speed"));
        t.pitch.push(get(&plant, "trunk_pitch") * deg);
        t.phase.push(get(&plant, "gait_phase"));
        t.foot_angle.push(get(&plant, "foot_angle") * deg);
        if x.abs() > OFF_THE_BELT {
            t.fell_at = Some((k + 1) as f64 * SAMPLE);
            break;
        }
        if let Some(a) = plant.amputee() {
            effort += a.walker().mean_squared_activation();
        }
    }
    t.effort = effort / samples.max(1) as f64;
    t
}

/// GH2010's walker with both legs biological, stepped on its own.
fn walk_able_bodied(gains: &Gains, options: &WalkOptions) -> Trace {
    let subject = Subject::scaled(options.body_mass, options.body_height, *gains);
    let mut w = neuromuscular_subject::walker::Walker::new(
        subject,
        &Start::published(options.belt_speed),
        options.belt_speed,
    );
    let per_sample = (SAMPLE / options.substep).round().max(1.0) as usize;
    let h = SAMPLE / per_sample as f64;
    let samples = (options.duration / SAMPLE).round() as usize;
    let mut t = Trace {
        weight: subject.body.mass() * neuromuscular_subject::body::GRAVITY,
        ..Trace::default()
    };
    let deg = 180.0 / std::f64::consts::PI;
    let mut effort = 0.0;
    for _ in 0..samples {
        for _ in 0..per_sample {
            if w.step(h).is_err() || w.fallen() {
                t.fell_at = Some(w.time());
                break;
            }
        }
        if t.fell_at.is_some() {
            break;
        }
        let q = w.q();
        t.time.push(w.time());
        for side in Side::BOTH {
            let s = side as usize;
            for joint in Joint::ALL {
                t.angle[s][joint as usize].push(q[joint.index(side)] * deg);
            }
            t.grf_x[s].push(w.grf()[s][0]);
            t.grf_y[s].push(w.grf()[s][1]);
        }
        t.position.push(q[X]);
        t.speed.push(w.u()[X] + options.belt_speed);
        t.pitch.push(q[PITCH] * deg);
        if q[X].abs() > OFF_THE_BELT {
            t.fell_at = Some(w.time());
            break;
        }
        effort += w.mean_squared_activation();
    }
    t.effort = effort / samples.max(1) as f64;
    t
}
