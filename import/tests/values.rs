//! `Values`, `Value` and the hex form of Binary values, through the public API.

use legsim_import::ScalarType;
use legsim_import::values::{Value, Values, from_hex, to_hex};

#[test]
fn hex_round_trips_and_bad_hex_is_refused() {
    assert_eq!(to_hex(b"foo\x00\xff"), "666f6f00ff");
    assert_eq!(from_hex("666F6f00ff").unwrap(), b"foo\x00\xff");
    assert_eq!(from_hex("0x01").unwrap(), [1]);
    assert!(from_hex("abc").unwrap_err().contains("even number"));
    assert!(from_hex("zz").is_err());
}

#[test]
fn values_parse_in_their_types_range() {
    let mut v = Values::new(ScalarType::Int8, 2).unwrap();
    v.parse_into(0, "-128").unwrap();
    v.parse_into(1, "3.0").unwrap();
    assert_eq!(v, Values::Int8(vec![-128, 3]));
    assert!(v.parse_into(0, "128").unwrap_err().contains("Int8"));
    let mut u = Values::new(ScalarType::UInt64, 1).unwrap();
    u.parse_into(0, "18446744073709551615").unwrap();
    assert_eq!(u.get(0), Value::UInt(u64::MAX));
    assert!(u.parse_into(0, "-1").is_err());
    let mut e = Values::new(ScalarType::Enumeration, 1).unwrap();
    e.parse_into(0, "2").unwrap();
    assert_eq!(e.get(0), Value::Int(2));
    let mut b = Values::new(ScalarType::Boolean, 1).unwrap();
    assert!(b.parse_into(0, "yes").is_err());
    b.parse_into(0, "true").unwrap();
    assert_eq!(b.get(0), Value::Number(1.0));
    let mut f = Values::new(ScalarType::Float32, 1).unwrap();
    f.parse_into(0, "0.1").unwrap();
    assert_eq!(f.get(0), Value::Number(f64::from(0.1f32)));
    assert!(Values::new(ScalarType::Clock, 1).is_none());
}

#[test]
fn copies_move_runs_of_one_type_only() {
    let mut d = Values::new(ScalarType::Real, 4).unwrap();
    let s = Values::Float64(vec![1.0, 2.0, 3.0]);
    assert!(d.copy_from(1, &s, 0, 3));
    assert_eq!(d, Values::Float64(vec![0.0, 1.0, 2.0, 3.0]));
    assert!(!d.copy_from(0, &Values::Float32(vec![1.0]), 0, 1));
    let mut g = Values::new(ScalarType::Binary, 0).unwrap();
    g.grow(2);
    assert_eq!(g.len(), 2);
}
