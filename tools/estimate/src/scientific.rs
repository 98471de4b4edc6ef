//! A number in scientific notation with a fixed count of digits, as `format!("{v:.10e}")`
//! writes it (`-1.2345678901e-3`, `0.0000000000e0`), without the formatting machinery: the
//! OpenSim storage files of a demo run hold millions of them, and `write!` spent most of the
//! export's time around the digits.
//!
//! For `v = d.ddd * 10^E` the digits are `N = round(|v| * 10^(10 - E))`, an integer of
//! [`SIGNIFICANT`] digits, computed in one floating-point operation with an exact power of ten
//! (a product for `E <= 10`, a quotient above): one rounding, so the computed `|v| 10^(10-E)`
//! is within `2^-53 * 1e11 < 1.2e-5` of the exact one. std rounds the exact value (half to
//! even); the two agree unless the fraction is within that distance of one half. Where it is
//! within `1e-4` of it (about two values in 10^4), or the power of ten is not exact (`|10 - E|
//! > 22`), or `v` is subnormal or not finite, std writes the number.

use std::fmt::Write as _;

/// Significant digits written: one before the point, ten after it.
pub const SIGNIFICANT: usize = 11;

/// The powers of ten a double holds exactly.
const EXACT_POWERS: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Appends `v` to `out` exactly as `write!(out, "{v:.10e}")`.
pub fn push(out: &mut String, v: f64) {
    // Most of a ground-reaction file: the forces of the points off the belt.
    if v == 0.0 {
        out.push_str(if v.is_sign_negative() {
            "-0.0000000000e0"
        } else {
            "0.0000000000e0"
        });
        return;
    }
    let Some((digits, exponent)) = v.is_normal().then(|| rounded(v.abs())).flatten() else {
        let _ = write!(out, "{v:.10e}");
        return;
    };
    // `-d.dddddddddde-ddd`: at most 18 bytes.
    let mut text = [0u8; 24];
    let mut n = 0;
    let mut put = |b: u8| {
        text[n] = b;
        n += 1;
    };
    if v < 0.0 {
        put(b'-');
    }
    let mut place = [0u8; SIGNIFICANT];
    let mut rest = digits;
    for d in place.iter_mut().rev() {
        *d = b'0' + (rest % 10) as u8;
        rest /= 10;
    }
    put(place[0]);
    put(b'.');
    for &d in &place[1..] {
        put(d);
    }
    put(b'e');
    if exponent < 0 {
        put(b'-');
    }
    let e = exponent.unsigned_abs();
    for (divisor, always) in [(100, false), (10, e >= 100), (1, true)] {
        if always || e >= divisor {
            put(b'0' + (e / divisor % 10) as u8);
        }
    }
    // ASCII only, so the check cannot fail.
    out.push_str(std::str::from_utf8(&text[..n]).unwrap_or_default());
}

/// `(N, E)` of the module docs for a positive normal `a`; `None` where std must decide.
fn rounded(a: f64) -> Option<(u64, i32)> {
    const LOW: f64 = 9_999_999_999.5;
    const HIGH: f64 = 99_999_999_999.5;
    // The binary exponent times log10(2) is E or E + 1; the loop settles it.
    let binary = ((a.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    let mut exponent = (f64::from(binary) * std::f64::consts::LOG10_2).floor() as i32;
    for _ in 0..3 {
        let shift = 10 - exponent;
        let power = *EXACT_POWERS.get(shift.unsigned_abs() as usize)?;
        let scaled = if shift >= 0 { a * power } else { a / power };
        if scaled < LOW {
            exponent -= 1;
        } else if scaled >= HIGH {
            exponent += 1;
        } else {
            let fraction = scaled - scaled.floor();
            if (fraction - 0.5).abs() < 1e-4 {
                return None;
            }
            return Some((scaled.round() as u64, exponent));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn std_text(v: f64) -> String {
        format!("{v:.10e}")
    }

    fn ours(v: f64) -> String {
        let mut s = String::new();
        push(&mut s, v);
        s
    }

    #[test]
    fn equals_std_on_edge_values() {
        for v in [
            1.0,
            -1.0,
            0.5,
            0.1,
            1e-5,
            1.5e-5,
            9.99999999995,
            9.999999999949999,
            99999999999.5,
            0.000_123_456_789_012_345,
            123_456.789_012_345_67,
            1e22,
            1.7976931348623157e308,
            5e-324,
            2.2250738585072014e-308,
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            12345678901.0,
            1234567890.5,
            0.3,
            2.0 / 3.0,
        ] {
            assert_eq!(ours(v), std_text(v), "{v:?}");
        }
    }

    #[test]
    fn equals_std_on_random_bits_and_on_signal_like_values() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            seed
        };
        for _ in 0..300_000 {
            // Any bit pattern (every exponent), and values of the size a walk's signals have.
            let bits = f64::from_bits(next());
            let unit = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let signal = (unit - 0.5) * 10f64.powi((next() % 9) as i32 - 4);
            for v in [bits, signal] {
                assert_eq!(ours(v), std_text(v), "{v:?}");
            }
        }
    }

    #[test]
    fn the_undecided_halves_are_rare() {
        let undecided = (0..100_000)
            .filter(|&k| rounded(0.001 * f64::from(k) + 1e-7).is_none())
            .count();
        assert!(undecided < 100, "{undecided} of 100000 left to std");
    }
}
