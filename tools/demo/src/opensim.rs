//! OpenSim files of a run: the plant as a model (`.osim`), its motion (`_motion.mot`) and its
//! ground reaction as external loads on the feet (`_grf.mot` with `_grf.xml`), written from a
//! results CSV by `legsim run --opensim DIR` and the demo. The model is the run's plant's:
//! the prosthetic limb (`subject` 0 and 1; `prosthesis_plant::opensim::limb`) or the whole body
//! of the neuromuscular amputee (`subject = 2`; `prosthesis_plant::opensim::whole_body`).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use legsim_estimate::storage::Storage;
use legsim_gait::{Columns as _, Table};
use neuromuscular_subject::body::Body as Segments;
use prosthesis_plant::opensim::{self as osim, whole_body};
use prosthesis_plant::pose::Configuration;
use prosthesis_plant::system::Physics;

/// The plant outputs the limb's export reads from the results. The heel's vertical force is the
/// contact's, `grf_y - toe_force`, not `heel_force`: that is the load cell's reading, with its
/// noise when `variability = 1` (down to -6 N in swing; on the demo's run of set A the
/// inverse-dynamics check's RMS falls from 0.196 to 0.140 N.m with the contact's, as issue 29
/// measured; tests/python/test_opensim.py's run, without the noise, 0.117 N.m).
const LIMB_COLUMNS: [&str; 9] = [
    "hip_x",
    "hip_height",
    "socket_compression",
    "thigh_angle",
    "knee_angle",
    "ankle_angle",
    "grf_y",
    "toe_force",
    "grf_x",
];

/// The plant outputs the whole body's export reads: the posture
/// ([`whole_body::Posture::OUTPUTS`], in its order), then the feet's loads (the prosthetic
/// heel's as the limb's).
const BODY_COLUMNS: [&str; 15] = [
    whole_body::Posture::OUTPUTS[0],
    whole_body::Posture::OUTPUTS[1],
    whole_body::Posture::OUTPUTS[2],
    whole_body::Posture::OUTPUTS[3],
    whole_body::Posture::OUTPUTS[4],
    whole_body::Posture::OUTPUTS[5],
    whole_body::Posture::OUTPUTS[6],
    whole_body::Posture::OUTPUTS[7],
    whole_body::Posture::OUTPUTS[8],
    "grf_y",
    "toe_force",
    "grf_x",
    "intact_heel_force",
    "intact_ball_force",
    "intact_grf_x",
];

/// The model a run's plant is exported as.
enum Exported {
    /// The prosthetic limb of the plant configured as this.
    Limb(Box<Physics>),
    /// The neuromuscular amputee's whole body.
    WholeBody(Box<Segments>),
}

impl Exported {
    fn of(instance: &str, params: &[legsim_cosim::params::ParamOverride]) -> Result<Exported> {
        let plant = crate::plant_params::configured_plant(instance, params)?;
        Ok(match plant.amputee() {
            Some(a) => Exported::WholeBody(Box::new(a.walker().subject.body)),
            None => Exported::Limb(Box::new(*plant.physics())),
        })
    }

    fn columns(&self) -> &'static [&'static str] {
        match self {
            Exported::Limb(_) => &LIMB_COLUMNS,
            Exported::WholeBody(_) => &BODY_COLUMNS,
        }
    }
}

/// The files one export wrote.
#[derive(Debug, Clone)]
pub struct Written {
    /// The model, `STEM.osim`.
    pub model: PathBuf,
    /// The coordinates over time, `STEM_motion.mot`.
    pub motion: PathBuf,
    /// The ground reaction over time, `STEM_grf.mot`.
    pub loads: PathBuf,
    /// The external loads that apply it to the feet, `STEM_grf.xml`.
    pub loads_description: PathBuf,
}

impl Written {
    /// The files an export of `stem` into `dir` writes (for the output rule before it runs).
    pub fn in_dir(dir: &Path, stem: &str) -> Written {
        Written {
            model: dir.join(format!("{stem}.osim")),
            motion: dir.join(format!("{stem}_motion.mot")),
            loads: dir.join(format!("{stem}_grf.mot")),
            loads_description: dir.join(format!("{stem}_grf.xml")),
        }
    }

    /// Every file, with what it is.
    pub fn files(&self) -> [(&'static str, &Path); 4] {
        [
            ("the OpenSim model", &self.model),
            ("the OpenSim motion", &self.motion),
            ("the OpenSim ground reaction", &self.loads),
            ("the OpenSim external loads", &self.loads_description),
        ]
    }
}

/// Writes `DIR/STEM.osim`, `STEM_motion.mot`, `STEM_grf.mot` and `STEM_grf.xml` from the
/// results CSV `results`. The plant instance is the one whose outputs the CSV holds
/// (`INSTANCE.socket_compression`); `params` are the run's `INSTANCE.NAME=VALUE` overrides, of
/// which the plant's configure the model (the subject, body mass and height, segment
/// overrides).
pub fn export_run(
    results: &Path,
    params: &[legsim_cosim::params::ParamOverride],
    dir: &Path,
    stem: &str,
) -> Result<Written> {
    export_table(&Table::read_csv(results)?, results, params, dir, stem)
}

/// [`export_run`] of the results `table` read from (or written to) `results`.
pub fn export_table(
    table: &Table,
    results: &Path,
    params: &[legsim_cosim::params::ParamOverride],
    dir: &Path,
    stem: &str,
) -> Result<Written> {
    let instance = plant_instance(table)
        .with_context(|| format!("{}: no plant outputs to export", results.display()))?;
    let exported = Exported::of(&instance, params)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let written = Written::in_dir(dir, stem);
    let columns = read_columns(table, &instance, exported.columns(), results)?;
    let loads_name = written
        .loads
        .file_name()
        .and_then(|n| n.to_str())
        .context("external-loads file name")?
        .to_owned();
    let name = format!("legsim_{stem}");
    let (model, motion, loads, description) = match &exported {
        Exported::Limb(physics) => (
            osim::model_xml(physics, &name),
            limb_motion(&columns),
            limb_loads(&columns, physics),
            osim::external_loads_xml(&loads_name),
        ),
        Exported::WholeBody(body) => (
            whole_body::model_xml(body, &name),
            body_motion(&columns),
            body_loads(&columns, body),
            whole_body::external_loads_xml(&loads_name),
        ),
    };
    write(&written.model, &model)?;
    write(&written.motion, &motion.to_text())?;
    write(&written.loads, &loads.to_text())?;
    write(&written.loads_description, &description)?;
    Ok(written)
}

/// The first plant output the export of a run with `params` needs that a results table with
/// the columns `header` lacks, `None` if it has them all: the demo skips the export
/// of results without them (a foreign or older CSV with `--from-csv`), as it skips their
/// animations.
pub fn missing_output(
    header: &[String],
    params: &[legsim_cosim::params::ParamOverride],
) -> Result<Option<String>> {
    let Some(instance) = plant_instances(header).next() else {
        return Ok(Some("INSTANCE.socket_compression".into()));
    };
    Ok(Exported::of(instance, params)?
        .columns()
        .iter()
        .map(|c| format!("{instance}.{c}"))
        .find(|c| !header.contains(c)))
}

/// The instances whose plant outputs the column names `names` record
/// (`INSTANCE.socket_compression`, an output only the plant has).
fn plant_instances(names: &[String]) -> impl Iterator<Item = &str> {
    names
        .iter()
        .filter_map(|n| n.strip_suffix(".socket_compression"))
}

/// The instance prefix whose plant outputs the table records.
fn plant_instance(table: &Table) -> Result<String> {
    let found: Vec<&str> = plant_instances(table.names()).collect();
    match found.as_slice() {
        [one] => Ok((*one).to_owned()),
        [] => bail!("no column `INSTANCE.socket_compression`: record the plant's outputs"),
        many => bail!(
            "several plant instances ({}): export one run per plant",
            many.join(", ")
        ),
    }
}

/// The recorded columns the export needs, `time` first, in the model's column order.
struct Columns<'a> {
    time: &'a [f64],
    values: Vec<&'a [f64]>,
}

fn read_columns<'a>(
    table: &'a Table,
    instance: &str,
    names: &[&str],
    results: &Path,
) -> Result<Columns<'a>> {
    let time = table.require("time")?;
    let values = names
        .iter()
        .map(|c| table.require(&format!("{instance}.{c}")))
        .collect::<Result<Vec<_>>>()
        .with_context(|| format!("{}: the OpenSim export needs it", results.display()))?;
    Ok(Columns { time, values })
}

/// A storage of `labels` (after `time`) with a row per sample from `row`.
fn storage<I: IntoIterator<Item = f64>>(
    name: &str,
    in_degrees: bool,
    labels: impl IntoIterator<Item = String>,
    c: &Columns,
    row: impl Fn(usize) -> I,
) -> Storage {
    Storage {
        name: name.into(),
        in_degrees,
        labels: std::iter::once("time".to_owned()).chain(labels).collect(),
        rows: (0..c.time.len())
            .map(|i| std::iter::once(c.time[i]).chain(row(i)).collect())
            .collect(),
    }
}

fn configuration(c: &Columns, row: usize) -> Configuration {
    Configuration {
        hip_x: c.values[0][row],
        hip_height: c.values[1][row],
        socket_compression: c.values[2][row],
        thigh_angle: c.values[3][row],
        knee_angle: c.values[4][row],
        ankle_angle: c.values[5][row],
    }
}

/// The limb's coordinates over time, rotations in degrees (`inDegrees=yes`).
fn limb_motion(c: &Columns) -> Storage {
    let labels = osim::COORDINATES.map(str::to_owned);
    storage("Coordinates", true, labels, c, |i| {
        osim::coordinates(&configuration(c, i))
    })
}

/// The ground reaction on the foot's heel and toe points over time.
fn limb_loads(c: &Columns, physics: &Physics) -> Storage {
    storage(
        "ground_reaction",
        false,
        osim::ground_reaction_labels(),
        c,
        |i| {
            let v = |k: usize| c.values[k][i];
            osim::ground_reaction(physics, v(6) - v(7), v(7), v(8))
        },
    )
}

fn posture(c: &Columns, row: usize) -> whole_body::Posture {
    let values: Vec<f64> = c.values[..9].iter().map(|column| column[row]).collect();
    whole_body::Posture::from_outputs(&values)
}

/// The whole body's coordinates over time, rotations in degrees (`inDegrees=yes`).
fn body_motion(c: &Columns) -> Storage {
    let labels = whole_body::COORDINATES.map(str::to_owned);
    storage("Coordinates", true, labels, c, |i| {
        whole_body::coordinates(&posture(c, i))
    })
}

/// The ground reaction on both feet's contact points over time.
fn body_loads(c: &Columns, body: &Segments) -> Storage {
    let labels = whole_body::ground_reaction_labels();
    storage("ground_reaction", false, labels, c, |i| {
        let v = |k: usize| c.values[k][i];
        let feet = [
            whole_body::FootLoad {
                vertical: [v(9) - v(10), v(10)],
                horizontal: v(11),
            },
            whole_body::FootLoad {
                vertical: [v(12), v(13)],
                horizontal: v(14),
            },
        ];
        whole_body::ground_reaction(body, feet)
    })
}

fn write(path: &Path, text: &str) -> Result<()> {
    legsim_cosim::output::write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn results_csv(dir: &Path) -> PathBuf {
        let mut text = String::from("time");
        for c in LIMB_COLUMNS {
            text.push_str(&format!(",plant.{c}"));
        }
        text.push_str(",controller.ankle_torque\n");
        for i in 0..3 {
            let t = i as f64 * 0.001;
            text.push_str(&format!(
                // grf_y 400 N of which the toe carries 100: the heel's contact force 300 N.
                "{t},0.0,0.9,0.005,{},0.1,-0.05,400,100,-40,12\n",
                std::f64::consts::FRAC_PI_2 + 0.2
            ));
        }
        let path = dir.join("results.csv");
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn writes_the_model_the_motion_in_degrees_and_the_loads() {
        let dir = tempfile::tempdir().unwrap();
        let csv = results_csv(dir.path());
        let w = export_run(
            &csv,
            &["plant.body_mass=80".parse().unwrap()],
            dir.path(),
            "A",
        )
        .unwrap();
        let motion = Storage::parse(&std::fs::read_to_string(&w.motion).unwrap()).unwrap();
        assert!(motion.in_degrees);
        let hip = motion.column("hip_flexion_r").unwrap();
        assert!((hip[0] - 0.2f64.to_degrees()).abs() < 1e-9);
        assert!((motion.column("ankle_angle_r").unwrap()[1] + 0.05f64.to_degrees()).abs() < 1e-9);
        let loads = Storage::parse(&std::fs::read_to_string(&w.loads).unwrap()).unwrap();
        assert_eq!(loads.column("heel_r_force_vy").unwrap()[0], 300.0);
        assert_eq!(loads.column("toe_r_force_vx").unwrap()[0], -10.0);
        let xml = std::fs::read_to_string(&w.loads_description).unwrap();
        assert!(xml.contains("<datafile>A_grf.mot</datafile>"));
        // The body mass override reaches the model: 80 kg in all.
        let model = std::fs::read_to_string(&w.model).unwrap();
        let total: f64 = model
            .split("<mass>")
            .skip(1)
            .map(|r| r[..r.find('<').unwrap()].parse::<f64>().unwrap())
            .sum();
        assert!((total - 80.0).abs() < 1e-9, "{total}");
    }

    #[test]
    fn the_amputee_is_exported_whole() {
        let dir = tempfile::tempdir().unwrap();
        let mut text = String::from("time");
        for c in BODY_COLUMNS.iter().chain(["socket_compression"].iter()) {
            text.push_str(&format!(",plant.{c}"));
        }
        text.push('\n');
        for i in 0..3 {
            // The intact foot on its ball (200 N), the prosthetic foot in the air.
            let t = i as f64 * 0.001;
            text.push_str(&format!(
                "{t},0.1,0.9,0.15,0.3,0.2,-0.1,-0.2,0.05,0.1,0,0,0,0,200,20,0\n"
            ));
        }
        let csv = dir.path().join("results.csv");
        std::fs::write(&csv, text).unwrap();
        let params = ["plant.subject=2".parse().unwrap()];
        assert_eq!(missing_output(&header(&csv), &params).unwrap(), None);
        let w = export_run(&csv, &params, dir.path(), "A").unwrap();
        let motion = Storage::parse(&std::fs::read_to_string(&w.motion).unwrap()).unwrap();
        assert!((motion.column("pelvis_tilt").unwrap()[0] + 0.15f64.to_degrees()).abs() < 1e-9);
        assert!((motion.column("hip_flexion_l").unwrap()[2] + 0.2f64.to_degrees()).abs() < 1e-9);
        let loads = Storage::parse(&std::fs::read_to_string(&w.loads).unwrap()).unwrap();
        assert_eq!(loads.column("ball_l_force_vy").unwrap()[0], 200.0);
        assert_eq!(loads.column("ball_l_force_vx").unwrap()[0], 20.0);
        assert_eq!(loads.column("heel_r_force_vy").unwrap()[0], 0.0);
        let xml = std::fs::read_to_string(&w.loads_description).unwrap();
        assert!(xml.contains("<applied_to_body>foot_l</applied_to_body>"));
        // Without the whole body's outputs (a prescribed-limb file) the export says which.
        let limb = results_csv(dir.path());
        assert_eq!(
            missing_output(&header(&limb), &params).unwrap().as_deref(),
            Some("plant.trunk_pitch")
        );
    }

    fn header(results: &Path) -> Vec<String> {
        Table::read_csv(results).unwrap().names().to_vec()
    }

    #[test]
    fn a_results_file_without_the_pose_is_found_from_its_header() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(
            missing_output(&header(&results_csv(dir.path())), &[]).unwrap(),
            None
        );
        let path = dir.path().join("other.csv");
        std::fs::write(&path, "time,plant.socket_compression,plant.hip_x\n0,0,0\n").unwrap();
        assert_eq!(
            missing_output(&header(&path), &[]).unwrap().as_deref(),
            Some("plant.hip_height")
        );
    }

    #[test]
    fn a_missing_output_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("results.csv");
        std::fs::write(&path, "time,plant.socket_compression\n0,0\n").unwrap();
        let e = export_run(&path, &[], dir.path(), "A").unwrap_err();
        assert!(format!("{e:#}").contains("plant.hip_x"), "{e:#}");
        std::fs::write(&path, "time,plant.ankle_angle\n0,0\n").unwrap();
        let e = export_run(&path, &[], dir.path(), "A").unwrap_err();
        assert!(format!("{e:#}").contains("socket_compression"), "{e:#}");
    }
}
