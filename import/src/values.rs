//! [`Values`]: the values of one FMI 3.0 get or set call of any type, for the calls the
//! scalar `f64`/`i32`/String API of [`crate::Component`] does not cover (the FMI 3.0 types
//! FMI 2.0 lacks, and arrays of every type: an array's elements follow each other, row-major,
//! as FMI 3.0 serialises them).

use crate::ScalarType;

/// The values of one call, in the C type of the FMI 3.0 function it goes to.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// `fmi3Float32`.
    Float32(Vec<f32>),
    /// `fmi3Float64`.
    Float64(Vec<f64>),
    /// `fmi3Int8`.
    Int8(Vec<i8>),
    /// `fmi3UInt8`.
    UInt8(Vec<u8>),
    /// `fmi3Int16`.
    Int16(Vec<i16>),
    /// `fmi3UInt16`.
    UInt16(Vec<u16>),
    /// `fmi3Int32`.
    Int32(Vec<i32>),
    /// `fmi3UInt32`.
    UInt32(Vec<u32>),
    /// `fmi3Int64` (also FMI 3.0's Enumeration values).
    Int64(Vec<i64>),
    /// `fmi3UInt64`.
    UInt64(Vec<u64>),
    /// `fmi3Boolean`.
    Boolean(Vec<bool>),
    /// `fmi3String`.
    String(Vec<String>),
    /// `fmi3Binary`: each value its bytes.
    Binary(Vec<Vec<u8>>),
}

/// One value of [`Values`] as a master records it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value<'a> {
    /// A float, or an integer or Boolean (0/1) that an `f64` holds exactly.
    Number(f64),
    /// An `Int64` (or Enumeration) value, exactly.
    Int(i64),
    /// A `UInt64` value, exactly.
    UInt(u64),
    /// A String's text.
    Text(&'a str),
    /// A Binary's bytes.
    Bytes(&'a [u8]),
}

macro_rules! each {
    ($values:expr, $v:ident => $e:expr) => {
        match $values {
            Values::Float32($v) => $e,
            Values::Float64($v) => $e,
            Values::Int8($v) => $e,
            Values::UInt8($v) => $e,
            Values::Int16($v) => $e,
            Values::UInt16($v) => $e,
            Values::Int32($v) => $e,
            Values::UInt32($v) => $e,
            Values::Int64($v) => $e,
            Values::UInt64($v) => $e,
            Values::Boolean($v) => $e,
            Values::String($v) => $e,
            Values::Binary($v) => $e,
        }
    };
}

impl Values {
    /// `len` default values (0, false, empty) for variables of FMI 3.0 type `ty`; `None` for
    /// a Clock (no value a master gets or sets).
    pub fn new(ty: ScalarType, len: usize) -> Option<Values> {
        Some(match ty {
            ScalarType::Float32 => Values::Float32(vec![0.0; len]),
            ScalarType::Real => Values::Float64(vec![0.0; len]),
            ScalarType::Int8 => Values::Int8(vec![0; len]),
            ScalarType::UInt8 => Values::UInt8(vec![0; len]),
            ScalarType::Int16 => Values::Int16(vec![0; len]),
            ScalarType::UInt16 => Values::UInt16(vec![0; len]),
            ScalarType::Integer => Values::Int32(vec![0; len]),
            ScalarType::UInt32 => Values::UInt32(vec![0; len]),
            ScalarType::Int64 | ScalarType::Enumeration => Values::Int64(vec![0; len]),
            ScalarType::UInt64 => Values::UInt64(vec![0; len]),
            ScalarType::Boolean => Values::Boolean(vec![false; len]),
            ScalarType::String => Values::String(vec![String::new(); len]),
            ScalarType::Binary => Values::Binary(vec![Vec::new(); len]),
            ScalarType::Clock => return None,
        })
    }

    /// The number of values.
    pub fn len(&self) -> usize {
        each!(self, v => v.len())
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Appends `n` default values.
    pub fn grow(&mut self, n: usize) {
        each!(self, v => v.resize(v.len() + n, Default::default()))
    }

    /// Value `i`.
    pub fn get(&self, i: usize) -> Value<'_> {
        match self {
            Values::Float32(v) => Value::Number(f64::from(v[i])),
            Values::Float64(v) => Value::Number(v[i]),
            Values::Int8(v) => Value::Number(f64::from(v[i])),
            Values::UInt8(v) => Value::Number(f64::from(v[i])),
            Values::Int16(v) => Value::Number(f64::from(v[i])),
            Values::UInt16(v) => Value::Number(f64::from(v[i])),
            Values::Int32(v) => Value::Number(f64::from(v[i])),
            Values::UInt32(v) => Value::Number(f64::from(v[i])),
            Values::Int64(v) => Value::Int(v[i]),
            Values::UInt64(v) => Value::UInt(v[i]),
            Values::Boolean(v) => Value::Number(f64::from(u8::from(v[i]))),
            Values::String(v) => Value::Text(&v[i]),
            Values::Binary(v) => Value::Bytes(&v[i]),
        }
    }

    /// Copies `n` values from `source` (of the same variant) at `from` to `to`; false, copying
    /// nothing, if the variants differ.
    pub fn copy_from(&mut self, to: usize, source: &Values, from: usize, n: usize) -> bool {
        macro_rules! copy {
            ($($variant:ident),*) => {
                match (self, source) {
                    $((Values::$variant(d), Values::$variant(s)) => {
                        d[to..to + n].clone_from_slice(&s[from..from + n]);
                        true
                    })*
                    _ => false,
                }
            };
        }
        copy!(
            Float32, Float64, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Boolean,
            String, Binary
        )
    }

    /// Sets value `i` from `text` as FMI 3.0 writes a start value: a number in the type's
    /// range, `true`/`false` (or 1/0) for a Boolean, hex digits for a Binary, a String as it
    /// is. The error says what `text` is not.
    pub fn parse_into(&mut self, i: usize, text: &str) -> Result<(), String> {
        fn number<T: std::str::FromStr>(text: &str, ty: &str) -> Result<T, String> {
            // A whole number written as a float (`3.0`, as an .ssv may) is taken as it is.
            let t = text.trim();
            let t = t
                .strip_suffix(".0")
                .filter(|_| !ty.starts_with("Float"))
                .unwrap_or(t);
            t.parse()
                .map_err(|_| format!("{text:?} is not a value of type {ty}"))
        }
        match self {
            Values::Float32(v) => v[i] = number(text, "Float32")?,
            Values::Float64(v) => v[i] = number(text, "Float64")?,
            Values::Int8(v) => v[i] = number(text, "Int8")?,
            Values::UInt8(v) => v[i] = number(text, "UInt8")?,
            Values::Int16(v) => v[i] = number(text, "Int16")?,
            Values::UInt16(v) => v[i] = number(text, "UInt16")?,
            Values::Int32(v) => v[i] = number(text, "Int32")?,
            Values::UInt32(v) => v[i] = number(text, "UInt32")?,
            Values::Int64(v) => v[i] = number(text, "Int64 (or Enumeration)")?,
            Values::UInt64(v) => v[i] = number(text, "UInt64")?,
            Values::Boolean(v) => {
                v[i] = match text.trim() {
                    "true" | "1" => true,
                    "false" | "0" => false,
                    _ => return Err(format!("{text:?} is not a Boolean (true or false)")),
                }
            }
            Values::String(v) => v[i] = text.to_owned(),
            Values::Binary(v) => v[i] = from_hex(text)?,
        }
        Ok(())
    }
}

/// `bytes` as lowercase hex digits, two per byte (how a master records a Binary value, and
/// how FMI 3.0 writes a Binary start value).
pub fn to_hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut text = String::with_capacity(2 * bytes.len());
    for b in bytes {
        text.push(char::from(DIGITS[usize::from(b >> 4)]));
        text.push(char::from(DIGITS[usize::from(b & 15)]));
    }
    text
}

/// The bytes of hex digits (either case, an optional `0x`), or what is wrong with them.
pub fn from_hex(text: &str) -> Result<Vec<u8>, String> {
    let t = text.trim();
    let t = t.strip_prefix("0x").unwrap_or(t);
    if !t.len().is_multiple_of(2) || !t.bytes().all(|c| c.is_ascii_hexdigit()) {
        return Err(format!(
            "{text:?} is not a Binary value (an even number of hex digits)"
        ));
    }
    (0..t.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&t[i..i + 2], 16).map_err(|e| e.to_string()))
        .collect()
}
