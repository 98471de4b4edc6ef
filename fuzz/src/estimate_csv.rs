//! Target `estimate_csv`: `legsim_estimate::data::parse_csv` (the reader behind `read_file`) on
//! arbitrary UTF-8 (CSV or OpenSim storage text), under option sets chosen by the first byte. `Ok` data must be usable: every
//! sample finite.
use legsim_estimate::data::{AngleUnit, Joint, ReadOptions, ResultsTorque, parse_csv};

pub fn estimate_csv(data: &[u8]) {
    let Some((&selector, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let opts = ReadOptions {
        joint: if selector & 1 == 0 {
            Joint::Ankle
        } else {
            Joint::Knee
        },
        angle_unit: if selector & 2 == 0 {
            AngleUnit::Rad
        } else {
            AngleUnit::Deg
        },
        stride_period: match (selector >> 2) & 3 {
            0 => None,
            1 => Some(1.3),
            2 => Some(0.01),
            _ => Some(10.0),
        },
        body_mass: if selector & 16 == 0 { None } else { Some(75.0) },
        speed: match (selector >> 5) & 3 {
            0 => None,
            1 => Some("Free".into()),
            2 => Some("VerySlow".into()),
            _ => Some("Nonexistent".into()),
        },
        // OpenSim storage text (an `endheader` line): heel strikes from events or a force column.
        opensim: legsim_estimate::opensim::OpenSimOptions {
            events: (selector & 128 != 0).then(|| vec![0.0, 1.0, 2.0]),
            ..Default::default()
        },
        // legsim results CSVs: every torque source, by the selector's bit count (its bits are
        // all taken above).
        results_torque: match selector.count_ones() % 3 {
            0 => ResultsTorque::Joint,
            1 => ResultsTorque::Applied,
            _ => ResultsTorque::Command,
        },
        reflected_inertia: None,
    };
    if let Ok(d) = parse_csv(text, &opts) {
        for (name, v) in [
            ("t", &d.t),
            ("theta", &d.theta),
            ("theta_dot", &d.theta_dot),
            ("tau", &d.tau),
        ] {
            assert_eq!(v.len(), d.len(), "column {name} has a different length");
            assert!(
                v.iter().all(|x| x.is_finite()),
                "parse_csv returned Ok with a non-finite {name}: {v:?}"
            );
        }
        let _ = d.is_empty();
        let _ = d.truncated(0.5);
    }
}
