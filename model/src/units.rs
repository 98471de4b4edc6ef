//! The SI exponents of every unit name the models may use (`<UnitDefinitions>`).

/// Exponents of kg, m, s, A, K, mol, cd, rad (the `BaseUnit` attributes), and the factor to
/// the base unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseUnit {
    /// The exponents, in the order of [`BASE_NAMES`].
    pub exponents: [i8; 8],
    /// Value in the base unit = factor * value in this unit.
    pub factor: f64,
}

/// The attribute names of the base units, in the order of [`BaseUnit::exponents`].
pub const BASE_NAMES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

const fn si(kg: i8, m: i8, s: i8, rad: i8) -> BaseUnit {
    BaseUnit {
        exponents: [kg, m, s, 0, 0, 0, 0, rad],
        factor: 1.0,
    }
}

/// A unit with degrees in place of radians: exponents as `si`, the factor pi/180 to the
/// power of the angle exponent.
const fn degrees(kg: i8, m: i8, s: i8, rad: i8) -> BaseUnit {
    let factor = std::f64::consts::PI / 180.0;
    BaseUnit {
        exponents: [kg, m, s, 0, 0, 0, 0, rad],
        factor: if rad < 0 { 1.0 / factor } else { factor },
    }
}

/// An electrical unit: exponents of kg, m, s and A.
const fn si_electric(kg: i8, m: i8, s: i8, a: i8) -> BaseUnit {
    BaseUnit {
        exponents: [kg, m, s, a, 0, 0, 0, 0],
        factor: 1.0,
    }
}

/// The built-in table. A unit outside it is a programming error of the model declaration.
const TABLE: &[(&str, BaseUnit)] = &[
    ("1", si(0, 0, 0, 0)),
    ("rad", si(0, 0, 0, 1)),
    ("rad/s", si(0, 0, -1, 1)),
    ("rad/s2", si(0, 0, -2, 1)),
    (
        "deg",
        BaseUnit {
            exponents: [0, 0, 0, 0, 0, 0, 0, 1],
            factor: std::f64::consts::PI / 180.0,
        },
    ),
    // Degrees, for other labs' controllers (tools/device, the name mapping).
    ("deg/s", degrees(0, 0, -1, 1)),
    ("N.m/deg", degrees(1, 2, -2, -1)),
    ("N.m.s/deg", degrees(1, 2, -1, -1)),
    ("s", si(0, 0, 1, 0)),
    ("Hz", si(0, 0, -1, 0)),
    ("m", si(0, 1, 0, 0)),
    ("m/s", si(0, 1, -1, 0)),
    ("m/s2", si(0, 1, -2, 0)),
    ("kg", si(1, 0, 0, 0)),
    ("kg.m2", si(1, 2, 0, 0)),
    ("N", si(1, 1, -2, 0)),
    ("N/m", si(1, 0, -2, 0)),
    ("N.s/m", si(1, 0, -1, 0)),
    ("N/m3", si(1, -2, -2, 0)),
    ("s/m", si(0, -1, 1, 0)),
    ("1/s", si(0, 0, -1, 0)),
    ("N.m", si(1, 2, -2, 0)),
    ("N.m/rad", si(1, 2, -2, -1)),
    ("N.m.s/rad", si(1, 2, -1, -1)),
    ("N.m/s", si(1, 2, -3, 0)),
    ("J", si(1, 2, -2, 0)),
    ("W", si(1, 2, -3, 0)),
    ("Pa", si(1, -1, -2, 0)),
    ("A", si_electric(0, 0, 0, 1)),
    ("V", si_electric(1, 2, -3, -1)),
    ("Ohm", si_electric(1, 2, -3, -2)),
    ("N.m/A", si_electric(1, 2, -2, -1)),
];

/// The base unit of a unit name of the table; `None` for a name not in it.
pub fn base_unit(name: &str) -> Option<BaseUnit> {
    TABLE.iter().find(|(n, _)| *n == name).map(|(_, u)| *u)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contract_units_are_known() {
        for unit in [
            "rad",
            "rad/s",
            "N",
            "N.m",
            "W",
            "m",
            "m/s",
            "kg",
            "s",
            "N.m/rad",
            "N.m.s/rad",
            "1",
        ] {
            assert!(base_unit(unit).is_some(), "{unit}");
        }
        assert_eq!(
            base_unit("N.m").unwrap().exponents,
            [1, 2, -2, 0, 0, 0, 0, 0]
        );
        // V * A = W and V / A = Ohm.
        let (v, a) = (base_unit("V").unwrap(), base_unit("A").unwrap());
        let sum: Vec<i8> = (0..8).map(|i| v.exponents[i] + a.exponents[i]).collect();
        assert_eq!(sum, base_unit("W").unwrap().exponents);
        let diff: Vec<i8> = (0..8).map(|i| v.exponents[i] - a.exponents[i]).collect();
        assert_eq!(diff, base_unit("Ohm").unwrap().exponents);
    }
}
