//! The last complete stride of a run's results, as the figures draw it: the plant's pose of
//! every row (its own kinematics, [`prosthesis_plant::pose`]), the ankle torque and the phase.

use super::*;

/// The plant outputs a pose needs, then the torque and the phase.
pub(super) const POSE_COLUMNS: [&str; 6] = [
    "plant.hip_x",
    "plant.hip_height",
    "plant.socket_compression",
    "plant.thigh_angle",
    "plant.knee_angle",
    "plant.ankle_angle",
];

pub(super) const TORQUE: &str = "plant.applied_torque";

pub(super) const PHASE: &str = "plant.gait_phase";

/// Optional: the vertical ground reaction force, to label stance and swing.
pub(super) const GRF_Y: &str = "plant.grf_y";

/// One recorded instant of a stride, as drawn.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// Seconds since the stride's heel strike.
    pub time: f64,
    /// `plant.gait_phase` (0..1).
    pub phase: f64,
    /// The prosthetic side's positions at this instant.
    pub pose: Pose,
    /// The whole body's, with the neuromuscular amputee.
    pub body: Option<BodyPose>,
    /// `plant.applied_torque` (N.m, + plantarflexor on the foot).
    pub torque: f64,
    /// `plant.grf_y` (N) when recorded.
    pub grf_y: Option<f64>,
}

/// The last complete stride of one set's results.
#[derive(Debug, Clone)]
pub struct Stride {
    /// The set (or run) the stride belongs to.
    pub set: String,
    /// Every row of the stride, from its heel strike to the row before the next one.
    pub samples: Vec<Sample>,
    /// Heel strike to heel strike (s).
    pub duration: f64,
}

/// The error of a results file that lacks a column (see [`stride_of`]).
#[derive(Debug)]
pub(super) struct MissingColumn(String);

impl std::fmt::Display for MissingColumn {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "results table has no column `{}`", self.0)
    }
}

impl std::error::Error for MissingColumn {}

pub(super) fn is_missing_column(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| cause.is::<MissingColumn>())
}

/// The demo's plant: its protocol's body and subject, then every user `--param
/// plant.NAME=VALUE` that is a plant parameter ([`crate::simulate::plant_config`]).
pub fn configured_plant(params: &[legsim_cosim::params::ParamOverride]) -> Result<Plant> {
    crate::plant_params::configured_plant("plant", &crate::simulate::plant_config(params))
}

/// What a stride's figure is posed with: the plant's prosthetic chain, or the neuromuscular
/// amputee's whole body.
#[derive(Debug, Clone)]
pub enum Figure {
    /// The prosthetic limb (`subject` 0 and 1).
    Limb(ChainGeometry),
    /// The whole body (`subject = 2`).
    WholeBody(neuromuscular_subject::body::Body),
}

impl Figure {
    /// The figure of the configured `plant`.
    pub fn of(plant: &Plant) -> Figure {
        match plant.amputee() {
            Some(a) => Figure::WholeBody(a.walker().subject.body),
            None => Figure::Limb(plant.physics().chain()),
        }
    }

    /// The results columns a pose reads: the limb's, or the whole body's posture outputs
    /// ([`Posture::OUTPUTS`], in its order) of the plant instance.
    fn columns(&self) -> Vec<String> {
        match self {
            Figure::Limb(_) => POSE_COLUMNS.map(str::to_owned).to_vec(),
            Figure::WholeBody(_) => Posture::OUTPUTS.map(|o| format!("plant.{o}")).to_vec(),
        }
    }

    /// The prosthetic side's and (whole body) the body's pose from the row's [`Self::columns`]
    /// values.
    fn pose(&self, v: &[f64]) -> (Pose, Option<BodyPose>) {
        match self {
            Figure::Limb(chain) => (Pose::of(chain, &configuration(v)), None),
            Figure::WholeBody(body) => {
                let whole = BodyPose::of(body, &Posture::from_outputs(v));
                (whole.prosthetic(), Some(whole))
            }
        }
    }
}

/// The last complete stride of the results file at `path`.
pub fn load_last_stride(path: &Path, set: &str, figure: &Figure) -> Result<Stride> {
    let table = Table::read_csv(path)?;
    stride_of(&table, set, figure)
        .with_context(|| format!("stride animation of {}", path.display()))
}

pub(super) fn column<'a>(table: &'a Table, name: &str) -> Result<&'a [f64]> {
    table
        .column(name)
        .ok_or_else(|| MissingColumn(name.to_owned()).into())
}

/// The last complete stride of `table` (strides delimited by the wraps of the gait phase, as
/// the gait-cycle analysis segments them), posed as `figure`.
pub fn stride_of(table: &Table, set: &str, figure: &Figure) -> Result<Stride> {
    let time = column(table, "time")?;
    let phase = column(table, PHASE)?;
    let torque = column(table, TORQUE)?;
    let names = figure.columns();
    let pose_columns = names
        .iter()
        .map(|name| column(table, name))
        .collect::<Result<Vec<_>>>()?;
    let grf_y = table.column(GRF_Y);
    let Some(last) = legsim_gait::complete_strides(phase).pop() else {
        bail!("no complete stride (no wrap of {PHASE} from ~1 back to ~0)");
    };
    let start_time = time[last.start];
    let duration = time[last.end] - start_time;
    let samples = (last.start..last.end)
        .map(|row| {
            let values: Vec<f64> = pose_columns.iter().map(|c| c[row]).collect();
            let (pose, body) = figure.pose(&values);
            Sample {
                time: time[row] - start_time,
                phase: phase[row],
                pose,
                body,
                torque: torque[row],
                grf_y: grf_y.map(|g| g[row]),
            }
        })
        .collect::<Vec<_>>();
    check_finite(&samples, duration)?;
    Ok(Stride {
        set: set.to_owned(),
        samples,
        duration,
    })
}

/// The row's configuration from the [`POSE_COLUMNS`] values, in that order.
pub(super) fn configuration(v: &[f64]) -> Configuration {
    Configuration {
        hip_x: v[0],
        hip_height: v[1],
        socket_compression: v[2],
        thigh_angle: v[3],
        knee_angle: v[4],
        ankle_angle: v[5],
    }
}

/// A NaN or infinity would make the axes meaningless; better an error naming the time.
pub(super) fn check_finite(samples: &[Sample], duration: f64) -> Result<()> {
    if !(duration.is_finite() && duration > 0.0) {
        bail!("the stride's duration {duration} s is not positive");
    }
    for s in samples {
        if !(points(s).iter().flatten().all(|v| v.is_finite()) && s.torque.is_finite()) {
            bail!(
                "a pose or the torque is not finite {:.3} s into the stride",
                s.time
            );
        }
    }
    Ok(())
}

/// Every point a sample draws.
pub(super) fn points(s: &Sample) -> Vec<[f64; 2]> {
    let p = &s.pose;
    let mut all = vec![p.body, p.hip, p.knee, p.ankle, p.heel, p.toe];
    if let Some(b) = &s.body {
        let intact = &b.legs[1];
        all.extend([
            b.trunk_top,
            intact.knee,
            intact.ankle,
            intact.heel,
            intact.toe,
        ]);
    }
    all
}
