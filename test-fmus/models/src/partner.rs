//! [`PartnerController`]: our controller law under another lab's names and angle unit, as a
//! controller built elsewhere would come (tools/device, the name mapping; issue 17). It
//! wraps `impedance_controller::Controller` unchanged; only its interface differs: inputs
//! `AnkleAngle` (deg), `AnkleVelocity` (deg/s), `HeelLoad` (N); outputs `MotorTorque` (N.m),
//! `GaitPhase`, `Stiffness` (N.m/deg), `Damping` (N.m.s/deg), `EqAngle` (deg); parameters
//! `StridePeriod` (s), `ThetaEq1` (deg, our `theta_eq[1]`), `TorqueLimit` (N.m).

use std::sync::LazyLock;

use impedance_controller::Controller;
use legsim_model::{Causality, Logger, Model, ModelInfo, Status, Variability, Variable};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PartnerController(Controller);

/// The wrapped controller's variable called `name`.
fn inner(name: &str) -> Option<&'static Variable<Controller>> {
    Controller::info().variables.iter().find(|v| v.name == name)
}

fn get(m: &PartnerController, name: &str) -> f64 {
    inner(name).map_or(f64::NAN, |v| (v.get)(&m.0))
}

fn set(m: &mut PartnerController, name: &str, x: f64) -> Result<(), String> {
    let setter = inner(name).and_then(|v| v.set);
    setter.ok_or_else(|| format!("{name} cannot be set"))?(&mut m.0, x)
}

/// The wrapped controller's start value of `name` (its Set B).
fn start(name: &str) -> f64 {
    inner(name).and_then(|v| v.start).unwrap_or(f64::NAN)
}

fn inputs() -> [Variable<PartnerController>; 3] {
    use Causality::Input;
    use Variability::Continuous;
    [
        Variable::real("AnkleAngle", Input, Continuous, |m: &PartnerController| {
            get(m, "ankle_angle").to_degrees()
        })
        .unit("deg")
        .start(0.0)
        .setter(|m, x| set(m, "ankle_angle", x.to_radians())),
        Variable::real(
            "AnkleVelocity",
            Input,
            Continuous,
            |m: &PartnerController| get(m, "ankle_velocity").to_degrees(),
        )
        .unit("deg/s")
        .start(0.0)
        .setter(|m, x| set(m, "ankle_velocity", x.to_radians())),
        Variable::real("HeelLoad", Input, Continuous, |m: &PartnerController| {
            get(m, "heel_force")
        })
        .unit("N")
        .start(0.0)
        .setter(|m, x| set(m, "heel_force", x)),
    ]
}

const ALL: &[&str] = &["AnkleAngle", "AnkleVelocity", "HeelLoad"];
const HEEL: &[&str] = &["HeelLoad"];

fn outputs() -> [Variable<PartnerController>; 5] {
    use Causality::Output;
    use Variability::Continuous;
    [
        Variable::real(
            "MotorTorque",
            Output,
            Continuous,
            |m: &PartnerController| get(m, "ankle_torque"),
        )
        .unit("N.m")
        .depends_on(ALL),
        Variable::real("GaitPhase", Output, Continuous, |m: &PartnerController| {
            get(m, "phase")
        })
        .depends_on(HEEL),
        // Per degree: K [N.m/rad] * pi/180.
        Variable::real("Stiffness", Output, Continuous, |m: &PartnerController| {
            get(m, "stiffness").to_radians()
        })
        .unit("N.m/deg")
        .depends_on(HEEL),
        Variable::real("Damping", Output, Continuous, |m: &PartnerController| {
            get(m, "damping").to_radians()
        })
        .unit("N.m.s/deg")
        .depends_on(HEEL),
        Variable::real("EqAngle", Output, Continuous, |m: &PartnerController| {
            get(m, "theta_eq").to_degrees()
        })
        .unit("deg")
        .depends_on(HEEL),
    ]
}

fn parameters() -> [Variable<PartnerController>; 3] {
    use Causality::Parameter;
    use Variability::Tunable;
    [
        Variable::real(
            "StridePeriod",
            Parameter,
            Tunable,
            |m: &PartnerController| get(m, "stride_period"),
        )
        .unit("s")
        .start(start("stride_period"))
        .setter(|m, x| set(m, "stride_period", x)),
        Variable::real("ThetaEq1", Parameter, Tunable, |m: &PartnerController| {
            get(m, "theta_eq[1]").to_degrees()
        })
        .unit("deg")
        .start(start("theta_eq[1]").to_degrees())
        .setter(|m, x| set(m, "theta_eq[1]", x.to_radians())),
        Variable::real(
            "TorqueLimit",
            Parameter,
            Tunable,
            |m: &PartnerController| get(m, "torque_limit"),
        )
        .unit("N.m")
        .start(start("torque_limit"))
        .setter(|m, x| set(m, "torque_limit", x)),
    ]
}

static PARTNER: LazyLock<ModelInfo<PartnerController>> = LazyLock::new(|| {
    let ours = Controller::info();
    let mut info = crate::info_base(
        "PartnerController",
        "the legsim impedance law under another lab's variable names, angles in degrees",
        inputs()
            .into_iter()
            .chain(outputs())
            .chain(parameters())
            .collect(),
    );
    info.log_categories = ours.log_categories;
    info.default_experiment = ours.default_experiment;
    info
});

impl Model for PartnerController {
    fn info() -> &'static ModelInfo<Self> {
        &PARTNER
    }

    fn new(resource_location: Option<&std::path::Path>) -> Self {
        // Our controller with its own start values (Set B), before the partner's are applied.
        let inner = legsim_model::rules::model_with_start_values::<Controller>(resource_location)
            .unwrap_or_else(|_| Controller::new(resource_location));
        PartnerController(inner)
    }

    fn check_parameters(&self) -> Result<(), String> {
        self.0.check_parameters()
    }

    fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) {
        self.0.setup_experiment(start_time, stop_time);
    }

    fn exit_initialization_mode(&mut self, log: &mut dyn Logger) -> Status {
        self.0.exit_initialization_mode(log)
    }

    fn calculate_values(&mut self, log: &mut dyn Logger) -> Status {
        self.0.calculate_values(log)
    }

    fn calculate_values_inputs_only(&mut self, log: &mut dyn Logger) -> Status {
        self.0.calculate_values_inputs_only(log)
    }

    fn do_step(&mut self, current_time: f64, step_size: f64, log: &mut dyn Logger) -> Status {
        self.0.do_step(current_time, step_size, log)
    }
}
