//! A parameter block declared once: each field's type, default value and FMI declaration in
//! one entry, so adding a tunable parameter to a model is one entry here (plus its doc line
//! and the release registry; the modelDescription.xml and the documentation are generated).
//! A field is a Real (`f64`), an Integer (`i32`, `u32`, `usize`), a Boolean (`bool`), or an
//! array of one of them, which declares one variable per element (`k[0]` .. `k[8]` from one
//! entry; FMI 2.0 has no arrays): [`crate::field`].
//!
//! [`parameters!`](macro@crate::parameters) defines a plain struct, its default as an associated
//! constant, and `declared::<M>()`: the [`Variable`]s of the fields that carry a declaration,
//! each with its value reference, for any model `M` that holds the block ([`HasParameters`]).
//! The model's declaration puts them in place with its other variables
//! ([`in_value_reference_order`]): the value reference is stated in the entry because it is
//! part of the interface (appending a parameter must not move the ones before it).
//!
//! # Example
//! ```
//! use legsim_model::{HasParameters, Variable, in_value_reference_order, parameters};
//!
//! parameters! {
//!     /// The gains of a PD law.
//!     #[derive(Debug, Clone, Copy, PartialEq)]
//!     pub struct Gains: DEFAULT {
//!         /// Proportional gain (N.m/rad).
//!         pub kp: f64 = 40.0 => 1, Tunable
//!             .description("proportional gain, > 0").unit("N.m/rad").min(0.0).above(0.0),
//!         /// Derivative gain (N.m.s/rad).
//!         pub kd: f64 = 2.0 => 2, Fixed
//!             .description("derivative gain").unit("N.m.s/rad").min(0.0).max(10.0),
//!         /// Feed-forward torques (N.m), one variable per element from reference 3 on.
//!         pub bias: [f64; 2] = [0.5, -0.5] => 3.., Tunable
//!             .description("feed-forward torque {i}").unit("N.m").min(-10.0).max(10.0),
//!         /// An Integer parameter.
//!         pub order: usize = 2 => 5, Fixed .description("filter order").min(1.0).max(4.0),
//!         /// Not an FMI variable: no declaration after the default.
//!         pub strides: u32 = 0,
//!     }
//! }
//!
//! struct Joint { gains: Gains, angle: f64 }
//!
//! impl HasParameters<Gains> for Joint {
//!     fn parameters(&self) -> &Gains { &self.gains }
//!     fn parameters_mut(&mut self) -> &mut Gains { &mut self.gains }
//! }
//!
//! let angle = Variable::real(
//!     "angle", legsim_model::Causality::Input, legsim_model::Variability::Continuous,
//!     |j: &Joint| j.angle,
//! )
//! .setter(|j, x| { j.angle = x; Ok(()) });
//! let mut placed = vec![(0, angle)];
//! placed.extend(Gains::declared::<Joint>());
//! let variables = in_value_reference_order(placed);
//! assert_eq!(variables[1].name, "kp");
//! assert_eq!(variables[1].start, Some(40.0));
//!
//! assert_eq!(variables[4].name, "bias[1]");
//! assert_eq!(variables[4].description, "feed-forward torque 1");
//! assert_eq!(variables[5].var_type, legsim_model::VarType::Integer);
//!
//! let mut joint = Joint { gains: Gains::DEFAULT, angle: 0.0 };
//! let kp = &variables[1];
//! assert!(kp.write(&mut joint, 0.0).unwrap_err().contains("must be > 0"));
//! kp.write(&mut joint, 55.0).unwrap();
//! assert_eq!(joint.gains.kp, 55.0);
//! variables[4].write(&mut joint, 2.0).unwrap();
//! assert_eq!(joint.gains.bias, [0.5, 2.0]);
//! variables[5].write(&mut joint, 3.0).unwrap();
//! assert_eq!(joint.gains.order, 3);
//! ```

use crate::Variable;

/// A model that holds the parameter block `P` (declared with [`parameters!`](macro@crate::parameters)):
/// the generated getters and setters reach the block through these two accessors.
pub trait HasParameters<P> {
    /// The block, to read a parameter.
    fn parameters(&self) -> &P;
    /// The block, to store a checked parameter value.
    fn parameters_mut(&mut self) -> &mut P;
}

/// Defines a parameter block: a struct whose fields each state their default and, optionally,
/// their FMI declaration.
///
/// ```text
/// parameters! {
///     /// doc
///     #[derive(...)]
///     pub struct Name: DEFAULT_CONST {
///         /// field doc
///         #[field attributes]
///         pub field: f64 = default => value_reference, Tunable|Fixed .builder(args)...,
///         pub array: [f64; N] = default => first_reference.., Tunable|Fixed .builder(args)...,
///         pub plain: Type = default,
///     }
/// }
/// ```
///
/// Generates the struct with its attributes and field documentation, `Name::DEFAULT_CONST`
/// (every field at its default) and `Name::declared::<M>()`, the declared fields as
/// parameters of their type ([`crate::field::FmiValue`]: `f64` Real, `i32`/`u32`/`usize`
/// Integer, `bool` Boolean; the field name is the variable name, the default its start value,
/// the setter a field write), refined by the [`Variable`] builder calls of the entry
/// (`named`, `description`, `unit`, `min`, `max`, `above`): `.named("knee_stiffness")` gives
/// a field that is short in its block (`knee.stiffness`) its full variable name. An array field `[T; N]` placed at
/// `first..` declares `name[i]` at `first + i` for each element, each refined by the same
/// calls, its description the entry's with `{i}` replaced by the index. See the
/// [module documentation](mod@crate::parameters) for an example.
#[macro_export]
macro_rules! parameters {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident : $default:ident {
            $(
                $(#[$fmeta:meta])*
                $fvis:vis $field:ident : $ty:ty = $value:expr
                // `$vr` is a `u32` for a scalar, a `first..` range for an array
                // (`field::Placement`).
                $( => $vr:expr, $variability:ident $( . $method:ident ( $($arg:expr),* ) )* )?
            ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $(
                $(#[$fmeta])*
                $fvis $field: $ty,
            )*
        }

        impl $name {
            /// Every field at its declared default.
            pub const $default: $name = $name { $($field: $value,)* };

            /// The declared fields as FMI parameters of a model that holds this block, each
            /// with its value reference.
            pub fn declared<M: $crate::HasParameters<Self>>() -> ::std::vec::Vec<(u32, $crate::Variable<M>)> {
                #[allow(unused_mut)]
                let mut declared = ::std::vec::Vec::new();
                $($(
                    declared.extend({
                        /// This field's elements, read and written through the block.
                        struct Access;
                        impl<M: $crate::HasParameters<$name>> $crate::field::ElementAccess<M> for Access {
                            fn get<const I: usize>(m: &M) -> f64 {
                                let block = <M as $crate::HasParameters<$name>>::parameters(m);
                                $crate::field::FmiValue::to_fmi($crate::field::Field::element(&block.$field, I))
                            }
                            fn set<const I: usize>(m: &mut M, x: f64) -> ::std::result::Result<(), ::std::string::String> {
                                let block = <M as $crate::HasParameters<$name>>::parameters_mut(m);
                                *$crate::field::Field::element_mut(&mut block.$field, I) =
                                    $crate::field::FmiValue::from_fmi(x);
                                Ok(())
                            }
                        }
                        static TEXTS: ::std::sync::OnceLock<::std::vec::Vec<(&'static str, &'static str)>> =
                            ::std::sync::OnceLock::new();
                        $crate::field::declare::<M, $ty, _, Access>(
                            stringify!($field),
                            $vr,
                            $crate::Variability::$variability,
                            &Self::$default.$field,
                            &TEXTS,
                            |variable: $crate::Variable<M>| variable $( .$method($($arg),*) )*,
                        )
                    });
                )?)*
                declared
            }
        }
    };
}

/// Places variables by their value references: sorted, and each reference must equal its
/// index (none missing, none twice), since the layers address a variable by its index.
///
/// # Panics
/// On a gap or a duplicate, naming the variable: a broken declaration, caught by the first
/// test that builds the model's description.
pub fn in_value_reference_order<M>(mut placed: Vec<(u32, Variable<M>)>) -> Vec<Variable<M>> {
    placed.sort_by_key(|(vr, _)| *vr);
    placed
        .into_iter()
        .enumerate()
        .map(|(index, (vr, variable))| {
            assert!(
                vr as usize == index,
                "value reference {vr} of {} is not the next one, {index}: a reference is \
                 missing or given twice",
                variable.name
            );
            variable
        })
        .collect()
}

/// Value references `first, first + 1, ...` for variables declared in order.
pub fn placed_from<M>(
    first: u32,
    variables: impl IntoIterator<Item = Variable<M>>,
) -> impl Iterator<Item = (u32, Variable<M>)> {
    (first..).zip(variables)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Causality, Variability};

    struct M {
        x: f64,
    }

    fn var(name: &'static str) -> Variable<M> {
        Variable::real(name, Causality::Parameter, Variability::Tunable, |m: &M| {
            m.x
        })
    }

    #[test]
    fn places_by_value_reference() {
        let placed = vec![(1, var("b")), (0, var("a")), (2, var("c"))];
        let names: Vec<_> = in_value_reference_order(placed)
            .iter()
            .map(|v| v.name)
            .collect();
        assert_eq!(names, ["a", "b", "c"]);
    }

    #[test]
    #[should_panic(expected = "value reference 2 of c is not the next one, 1")]
    fn refuses_a_gap() {
        in_value_reference_order(vec![(0, var("a")), (2, var("c"))]);
    }

    #[test]
    #[should_panic(expected = "value reference 0 of")]
    fn refuses_a_duplicate() {
        in_value_reference_order(vec![(0, var("a")), (0, var("b"))]);
    }

    crate::parameters! {
        /// A block whose array is placed as a scalar (never read: the declaration is refused).
        #[allow(dead_code)]
        struct Misplaced: DEFAULT {
            a: [f64; 2] = [0.0, 1.0] => 0, Tunable,
        }
    }

    impl crate::HasParameters<Misplaced> for M {
        fn parameters(&self) -> &Misplaced {
            unreachable!("never read: the declaration is refused")
        }
        fn parameters_mut(&mut self) -> &mut Misplaced {
            unreachable!("never written: the declaration is refused")
        }
    }

    #[test]
    #[should_panic(expected = "parameter a: an array is placed as `=> first..`")]
    fn refuses_an_array_placed_as_a_scalar() {
        Misplaced::declared::<M>();
    }

    #[test]
    fn admits_any_follows_the_builders() {
        let input = || Variable::real("u", Causality::Input, Variability::Continuous, |m: &M| m.x);
        assert!(input().admits_any());
        assert!(input().check(f64::NAN).is_ok());
        assert!(!var("p").admits_any(), "a parameter must be finite");
        assert!(!input().min(0.0).admits_any());
        assert!(!input().above(0.0).admits_any());
        let mut changed = input();
        changed.max = Some(1.0);
        assert_ne!(changed.admits_any(), changed.admits_any_by_its_fields());
        for v in [input(), input().max(1.0), var("p")] {
            assert_eq!(v.admits_any(), v.admits_any_by_its_fields());
        }
    }

    #[test]
    fn an_open_bound_is_checked_after_the_closed_ones() {
        let v = var("x").min(0.0).max(1.0).above(0.0);
        assert!(v.check(-1.0).unwrap_err().ends_with("must be in [0, 1]"));
        assert!(v.check(0.0).unwrap_err().ends_with("must be in (0, 1]"));
        v.check(1.0).unwrap();
        let v = var("x").min(0.0).above(0.0);
        assert!(v.check(0.0).unwrap_err().ends_with("must be > 0"));
        v.check(1e-300).unwrap();
        assert!(v.check(f64::NAN).is_err());
        let v = v.setter(|m, x| {
            m.x = x;
            Ok(())
        });
        let mut m = M { x: 1.0 };
        assert!(v.write(&mut m, 0.0).is_err());
        assert_eq!(m.x, 1.0, "a refused value leaves the model unchanged");
        v.write(&mut m, 0.5).unwrap();
        assert_eq!(m.x, 0.5);
    }
}
