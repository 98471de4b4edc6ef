//! How a field of a parameter block becomes FMI variables: its value type ([`FmiValue`]: f64
//! is a Real, the integer types an Integer, `bool` a Boolean), its elements ([`Field`]: a
//! scalar is one variable, an array `[T; N]` is `N` variables `name[0]` .. `name[N-1]`, FMI's
//! structured names, since FMI 2.0 has no arrays), and the plain function pointers that read
//! and write element `I` ([`ElementAccess`], [`element_accessors`]).
//!
//! The getters and setters of a [`Variable`] are `fn` pointers, which a
//! closure over a runtime index cannot be; so an element's accessor is a function generic
//! over its index, `get::<I>`, instantiated once per element from a table of indices written
//! here once ([`MAX_ELEMENTS`] of them) for every model's arrays.

use std::sync::OnceLock;

use crate::{Causality, Getter, Setter, VarType, Variability, Variable};

/// A value a parameter field holds, as the FMI layer carries it (every numeric type travels
/// as f64: Integers whole, Booleans 0.0 and 1.0).
pub trait FmiValue: Copy {
    /// The FMI type of a variable holding it.
    const TYPE: VarType;
    /// The value as the layer carries it.
    fn to_fmi(self) -> f64;
    /// The value from a number the layer has checked against the declaration (whole for an
    /// Integer or Boolean, within the declared bounds).
    fn from_fmi(x: f64) -> Self;
}

impl FmiValue for f64 {
    const TYPE: VarType = VarType::Real;
    fn to_fmi(self) -> f64 {
        self
    }
    fn from_fmi(x: f64) -> Self {
        x
    }
}

impl FmiValue for bool {
    const TYPE: VarType = VarType::Boolean;
    fn to_fmi(self) -> f64 {
        if self { 1.0 } else { 0.0 }
    }
    fn from_fmi(x: f64) -> Self {
        x != 0.0
    }
}

/// Integer fields: the layer passes only whole values within the declared bounds, so the
/// conversion is exact once a declaration bounds the value to the type's range (the `as`
/// cast saturates beyond it).
macro_rules! integer_value {
    ($($t:ty)*) => {$(
        impl FmiValue for $t {
            const TYPE: VarType = VarType::Integer;
            fn to_fmi(self) -> f64 {
                self as f64
            }
            fn from_fmi(x: f64) -> Self {
                x as $t
            }
        }
    )*};
}
integer_value!(i32 u32 usize);

/// A declared field: one value, or an array of values, each one FMI variable.
pub trait Field {
    /// The type of each element.
    type Element: FmiValue;
    /// How many variables the field declares: 1 for a scalar.
    const LEN: usize;
    /// Whether the field is an array (its variables are named `name[i]`).
    const IS_ARRAY: bool;
    /// Element `i` (`i < LEN`; a scalar is its own element 0).
    fn element(&self, i: usize) -> Self::Element;
    /// Element `i`, to store a checked value.
    fn element_mut(&mut self, i: usize) -> &mut Self::Element;
}

impl<T: FmiValue> Field for T {
    type Element = T;
    const LEN: usize = 1;
    const IS_ARRAY: bool = false;
    fn element(&self, _: usize) -> T {
        *self
    }
    fn element_mut(&mut self, _: usize) -> &mut T {
        self
    }
}

impl<T: FmiValue, const N: usize> Field for [T; N] {
    type Element = T;
    const LEN: usize = N;
    const IS_ARRAY: bool = true;
    fn element(&self, i: usize) -> T {
        self[i]
    }
    fn element_mut(&mut self, i: usize) -> &mut T {
        &mut self[i]
    }
}

/// Where a field's variables go: a scalar at its value reference (`=> 29`), an array's
/// elements from its first one on (`=> 11..`: `k[i]` at `11 + i`), so an entry shows which it
/// declares.
pub trait Placement {
    /// The value reference of the first (or only) variable.
    fn first(&self) -> u32;
    /// Whether the placement is an array's (`first..`).
    const IS_ARRAY: bool;
}

impl Placement for u32 {
    fn first(&self) -> u32 {
        *self
    }
    const IS_ARRAY: bool = false;
}

impl Placement for std::ops::RangeFrom<u32> {
    fn first(&self) -> u32 {
        self.start
    }
    const IS_ARRAY: bool = true;
}

/// Reads and writes element `I` of one field of a model, as plain functions: what
/// [`element_accessors`] makes `fn` pointers of. [`parameters!`](macro@crate::parameters)
/// implements it for each declared field; a model implements it for values it computes
/// (the plant's subject gains).
pub trait ElementAccess<M> {
    /// Element `I`'s value as the layer carries it.
    fn get<const I: usize>(m: &M) -> f64;
    /// Stores a checked value in element `I`; `Err` names the problem and changes nothing.
    fn set<const I: usize>(m: &mut M, x: f64) -> Result<(), String>;
}

/// The most elements an array field may have: the length of the table of indices below
/// (the plant's 28 subject gains are the longest array today).
pub const MAX_ELEMENTS: usize = 32;

/// The getter and setter of each of the first `len` elements of `A`.
///
/// # Panics
/// If `len > MAX_ELEMENTS`, naming the bound: a declaration error, caught by the first test
/// that builds the model's description.
pub fn element_accessors<M, A: ElementAccess<M>>(len: usize) -> Vec<(Getter<M>, Setter<M>)> {
    macro_rules! each_index {
        ($($i:literal)*) => {
            [$((A::get::<$i> as Getter<M>, A::set::<$i> as Setter<M>)),*]
        };
    }
    let table = each_index!(
        0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31
    );
    const { assert!(MAX_ELEMENTS == 32) };
    assert!(
        len <= MAX_ELEMENTS,
        "an array of {len} elements: at most {MAX_ELEMENTS} (legsim_model::field::MAX_ELEMENTS)"
    );
    table[..len].to_vec()
}

/// The variables of one declared field of a parameter block, each with its value reference:
/// what [`parameters!`](macro@crate::parameters) calls for every entry with a declaration.
/// Each is a parameter of the field's element type named after the field (or as the entry's
/// `named` says), its start value the default, its accessors `A`'s, refined by the entry's
/// builder calls (`refine`); an array's elements are named `name[i]` and described by the
/// entry's description with `{i}` replaced by the index (`texts` keeps them, made on the
/// first call).
///
/// # Panics
/// If the placement and the field disagree (`=> 11..` on a scalar, `=> 11` on an array) or
/// the array is longer than [`MAX_ELEMENTS`]: a declaration error, caught by the first test
/// that builds the model's description.
pub fn declare<M, F: Field, P: Placement, A: ElementAccess<M>>(
    name: &'static str,
    placement: P,
    variability: Variability,
    default: &F,
    texts: &'static OnceLock<Vec<(&'static str, &'static str)>>,
    refine: impl Fn(Variable<M>) -> Variable<M>,
) -> Vec<(u32, Variable<M>)> {
    assert!(
        P::IS_ARRAY == F::IS_ARRAY,
        "parameter {name}: an array is placed as `=> first..`, a scalar as `=> reference`"
    );
    let first = placement.first();
    let declared = (0u32..)
        .zip(element_accessors::<M, A>(F::LEN))
        .map(|(i, (get, set))| {
            let start = default.element(i as usize).to_fmi();
            let variable = parameter::<M>(F::Element::TYPE, name, variability, get);
            (first + i, refine(variable.start(start).setter(set)))
        });
    if !F::IS_ARRAY {
        return declared.collect();
    }
    let mut declared: Vec<_> = declared.collect();
    // The entry's refinements hold for every element: its name (`named`) and description
    // are the elements' templates.
    let (base, template) = declared
        .first()
        .map_or((name, ""), |(_, v)| (v.name, v.description));
    let texts = texts.get_or_init(|| element_texts(base, template, F::LEN));
    for ((_, variable), &(name, description)) in declared.iter_mut().zip(texts) {
        variable.name = name;
        variable.description = description;
    }
    declared
}

fn parameter<M>(
    var_type: VarType,
    name: &'static str,
    variability: Variability,
    get: Getter<M>,
) -> Variable<M> {
    let causality = Causality::Parameter;
    match var_type {
        VarType::Real => Variable::real(name, causality, variability, get),
        VarType::Integer => Variable::integer(name, causality, variability, get),
        VarType::Boolean => Variable::boolean(name, causality, variability, get),
        VarType::String => unreachable!("no FmiValue is a String"),
    }
}

/// The names and descriptions of an array field's elements, `name[i]` and the entry's
/// description with each `{i}` replaced by the index: made once per field and process (the
/// declaration is built once, in the model's `LazyLock`), and kept for the process's life as
/// a [`Variable`]'s `&'static str` names are.
pub fn element_texts(
    name: &str,
    description: &str,
    len: usize,
) -> Vec<(&'static str, &'static str)> {
    (0..len)
        .map(|i| {
            let index = i.to_string();
            let name = format!("{name}[{index}]");
            let description = description.replace("{i}", &index);
            (leak(name), leak(description))
        })
        .collect()
}

fn leak(text: String) -> &'static str {
    Box::leak(text.into_boxed_str())
}

#[cfg(test)]
mod tests {
    use super::*;

    struct M([f64; 3]);
    struct Access;
    impl ElementAccess<M> for Access {
        fn get<const I: usize>(m: &M) -> f64 {
            m.0[I]
        }
        fn set<const I: usize>(m: &mut M, x: f64) -> Result<(), String> {
            m.0[I] = x;
            Ok(())
        }
    }

    #[test]
    fn each_accessor_reaches_its_own_element() {
        let accessors = element_accessors::<M, Access>(3);
        let mut m = M([1.0, 2.0, 3.0]);
        let read: Vec<f64> = accessors.iter().map(|(get, _)| get(&m)).collect();
        assert_eq!(read, [1.0, 2.0, 3.0]);
        (accessors[1].1)(&mut m, 20.0).unwrap();
        assert_eq!(m.0, [1.0, 20.0, 3.0]);
    }

    #[test]
    #[should_panic(expected = "an array of 33 elements: at most 32")]
    fn refuses_an_array_beyond_the_table() {
        element_accessors::<M, Access>(33);
    }

    #[test]
    fn element_texts_name_and_describe_each_index() {
        let texts = element_texts("k", "coefficient of s^{i}; k[0] also in swing", 2);
        assert_eq!(
            texts,
            [
                ("k[0]", "coefficient of s^0; k[0] also in swing"),
                ("k[1]", "coefficient of s^1; k[0] also in swing")
            ]
        );
    }

    #[test]
    fn values_travel_as_the_layer_carries_them() {
        assert_eq!(<usize as FmiValue>::from_fmi(3.0), 3);
        assert_eq!(3usize.to_fmi(), 3.0);
        assert!(<bool as FmiValue>::from_fmi(1.0));
        assert_eq!(false.to_fmi(), 0.0);
        assert_eq!(<[f64; 4] as Field>::LEN, 4);
        assert_eq!(<u32 as Field>::LEN, 1);
    }
}
