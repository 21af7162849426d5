//! Fixed-point decimal text of an `f64`, byte for byte what `format!("{x:.P$}")` writes, without
//! going through `core::fmt` (`docs/paper_map.md`, "Outputs and performance (issue 14)").
//!
//! A finite `x = m · 2^e` (`m < 2^53`) rounded to `P` decimals is `q = round(m · 10^P / 2^(-e))`,
//! computed exactly in `u128` with ties to even, as the standard library rounds the exact binary
//! value. Magnitudes whose integer part does not fit (`|x| ≥ 2^64`) and non-finite values take the
//! standard library's path, so every input gives the standard text.

/// Largest `P` this module handles exactly (`10^P · 2^53` must fit in `u128`).
const MAX_PLACES: u32 = 18;

/// `x` rounded to `P` decimals as `(negative, q)` with `|x| ≈ q / 10^P`, when the fast path
/// applies (finite `x`, `q < 2^64`).
#[inline]
fn scaled<const P: u32>(x: f64) -> Option<(bool, u64)> {
    const { assert!(P <= MAX_PLACES) };
    if !x.is_finite() {
        return None;
    }
    let bits = x.to_bits();
    let negative = bits >> 63 == 1;
    let exponent_bits = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    let (mantissa, exponent) =
        if exponent_bits == 0 { (fraction, -1074) } else { (fraction | (1u64 << 52), exponent_bits - 1075) };
    let pow = 10u128.pow(P);
    let q: u128 = if exponent >= 0 {
        if exponent > 11 {
            return None;
        }
        (u128::from(mantissa) << exponent) * pow
    } else {
        let shift = exponent.unsigned_abs();
        if shift >= 127 {
            // m · 10^P < 2^113 < 2^(shift - 1): below one half, rounds to 0.
            0
        } else {
            let product = u128::from(mantissa) * pow;
            let q = product >> shift;
            let remainder = product & ((1u128 << shift) - 1);
            let half = 1u128 << (shift - 1);
            if remainder > half || (remainder == half && q & 1 == 1) { q + 1 } else { q }
        }
    };
    u64::try_from(q).ok().map(|q| (negative, q))
}

/// Appends the decimal digits of `n`.
#[inline]
pub fn push_u64(out: &mut Vec<u8>, mut n: u64) {
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[i..]);
}

/// Appends `x` with `P` decimals: the bytes of `format!("{x:.P$}")` (a `-` for every negative
/// value, `-0` included; ties of the exact binary value to even).
#[inline]
pub fn push_fixed<const P: u32>(out: &mut Vec<u8>, x: f64) {
    let Some((negative, q)) = scaled::<P>(x) else {
        use std::io::Write as _;
        // Writing into a Vec cannot fail.
        let _ = write!(out, "{x:.prec$}", prec = P as usize);
        return;
    };
    if negative {
        out.push(b'-');
    }
    let pow = 10u64.pow(P);
    push_u64(out, q / pow);
    if P > 0 {
        out.push(b'.');
        let mut frac = q % pow;
        let start = out.len();
        out.resize(start + P as usize, b'0');
        for slot in out[start..].iter_mut().rev() {
            *slot = b'0' + (frac % 10) as u8;
            frac /= 10;
        }
    }
}

/// `x` rounded to `P` decimals: exactly the value that parsing `format!("{x:.P$}")` gives (the
/// numbers a reader of `trajectory.csv` sees).
pub fn quantise<const P: u32>(x: f64) -> f64 {
    match scaled::<P>(x) {
        Some((negative, q)) if q < 1u64 << 53 => {
            // q and 10^P are exact in f64, so the one division is correctly rounded: the
            // nearest f64 to q / 10^P, which is what parsing the decimal text gives.
            let magnitude = q as f64 / 10u64.pow(P) as f64;
            if negative { -magnitude } else { magnitude }
        }
        _ => format!("{x:.prec$}", prec = P as usize).parse().unwrap_or(x),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The standard library's text, the oracle the fast path must reproduce.
    fn oracle<const P: u32>(x: f64) -> String {
        format!("{x:.prec$}", prec = P as usize)
    }

    fn fast<const P: u32>(x: f64) -> String {
        let mut out = Vec::new();
        push_fixed::<P>(&mut out, x);
        String::from_utf8(out).unwrap_or_default()
    }

    fn check(x: f64) {
        assert_eq!(fast::<2>(x), oracle::<2>(x), "{x:e} at 2 places");
        assert_eq!(fast::<4>(x), oracle::<4>(x), "{x:e} at 4 places");
        assert_eq!(fast::<6>(x), oracle::<6>(x), "{x:e} at 6 places");
        assert_eq!(fast::<0>(x), oracle::<0>(x), "{x:e} at 0 places");
        let parsed: f64 = oracle::<4>(x).parse().unwrap_or(f64::NAN);
        assert_eq!(quantise::<4>(x).to_bits(), parsed.to_bits(), "{x:e} quantised");
    }

    #[test]
    fn edge_values_match_the_standard_text() {
        let mut edges = vec![
            0.0,
            -0.0,
            1e-9,
            -1e-9,
            1e21,
            -1e21,
            0.5,
            1.5,
            2.5,
            0.125,
            0.375,
            0.00005,
            0.00015,
            0.00025,
            -0.00004,
            0.005,
            0.015,
            0.0000005,
            123456789012.34567,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            9007199254740993.0,
            18446744073709551615.0,
            18446744073709549568.0,
            1844674407370955.0,
            184467440737.0955,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        // Exact ties at every place: k / 2^j for small j.
        for k in 0..2000 {
            edges.push(f64::from(k) / 64.0);
            edges.push(-f64::from(k) / 1024.0);
        }
        for p in -30..30 {
            let v = 10f64.powi(p);
            edges.extend([v, -v, v * 1.5, v * 0.999_999_9, v + 0.5]);
        }
        for x in edges {
            check(x);
        }
        assert_eq!(fast::<4>(-0.0), "-0.0000");
        assert_eq!(fast::<2>(0.125), "0.12");
    }

    proptest! {
        #[test]
        fn any_bit_pattern_matches_the_standard_text(bits in any::<u64>()) {
            let x = f64::from_bits(bits);
            prop_assume!(!x.is_nan());
            check(x);
        }

        #[test]
        fn simulation_sized_values_match_the_standard_text(x in -1e4f64..1e4) {
            check(x);
            check(x * 1e-5);
        }

        #[test]
        fn integers_match(n in any::<u64>()) {
            let mut out = Vec::new();
            push_u64(&mut out, n);
            prop_assert_eq!(String::from_utf8(out).unwrap_or_default(), n.to_string());
        }
    }
}
