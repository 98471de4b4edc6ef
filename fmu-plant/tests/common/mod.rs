//! A minimal master for the plant through the `Model` trait, as the FMI layer drives it.
#![allow(dead_code)]

use legsim_model::{Model, VecLogger};
use prosthesis_plant::Plant;

pub struct Sim {
    pub plant: Plant,
    pub log: VecLogger,
    pub time: f64,
}

fn vr(name: &str) -> usize {
    Plant::info()
        .value_reference(name)
        .unwrap_or_else(|| panic!("no variable {name}")) as usize
}

impl Sim {
    /// Instantiates, applies every start value, then `overrides`, and initialises at t = 0.
    pub fn new(overrides: &[(&str, f64)]) -> Sim {
        let info = Plant::info();
        let mut plant = legsim_model::rules::model_with_start_values::<Plant>(None).unwrap();
        for (name, value) in overrides {
            info.variables[vr(name)].write(&mut plant, *value).unwrap();
        }
        plant.check_parameters().unwrap();
        let mut log = VecLogger::default();
        plant.setup_experiment(0.0, None);
        assert_eq!(
            plant.exit_initialization_mode(&mut log),
            legsim_model::Status::Ok
        );
        Sim {
            plant,
            log,
            time: 0.0,
        }
    }

    /// An independent copy (the FMU state's clone) at the same time.
    pub fn clone_sim(&self) -> Sim {
        Sim {
            plant: self.plant.clone(),
            log: VecLogger::default(),
            time: self.time,
        }
    }

    pub fn get(&self, name: &str) -> f64 {
        (Plant::info().variables[vr(name)].get)(&self.plant)
    }

    pub fn set(&mut self, name: &str, value: f64) {
        Plant::info().variables[vr(name)]
            .write(&mut self.plant, value)
            .unwrap();
        assert_eq!(
            self.plant.calculate_values(&mut self.log),
            legsim_model::Status::Ok
        );
    }

    pub fn step(&mut self, h: f64) {
        let status = self.plant.do_step(self.time, h, &mut self.log);
        assert_eq!(status, legsim_model::Status::Ok, "{:?}", self.log.messages);
        self.time += h;
    }

    /// Stiff-ankle controller of the walking tests: a PD about 0 rad sampled every step.
    pub fn stiff_ankle_step(&mut self, h: f64, stiffness: f64, damping: f64) {
        let torque = stiffness * self.get("ankle_angle") + damping * self.get("ankle_velocity");
        self.set("ankle_torque", torque);
        self.step(h);
    }
}
