//! The values of a grid axis `start:stop:count`, each the double nearest to the exact value
//! of the grid written in decimal.
//!
//! `start` and `stop` are taken as the decimals they print as (the shortest that give the
//! same double: what was written, unless it had more digits than a double holds), `S·10^a`
//! and `T·10^b`. Value `i` of `n = count` is the double nearest to
//! `x_i = (S·10^a·(n − 1 − i) + T·10^b·i) / (n − 1)`, ties to even. So
//!
//! - the ends are `start` and `stop` exactly (the nearest double to the decimal a double
//!   prints as is that double);
//! - every value between finite ends is finite (`x_i` lies between the ends, and rounding
//!   is monotonic), and the values are monotonic in `i` (`x_i` is linear in `i`);
//! - a value that is a short decimal prints as one: `-0.1:0.1:5` gives `-0.05` and `0`,
//!   `0:1:11` gives `0.1, 0.2, 0.3, …` — never `-0.04999999999999999` or
//!   `0.30000000000000004`, which `start + (stop − start)·i/(n − 1)` gives, and which
//!   overflows to `inf` in `0:1e308:3`.
//!
//! The value is the same whichever way it is computed: exact integer arithmetic and one
//! correctly rounded floating-point operation for the grids people write, big integers for
//! the rest (extreme exponents, 17 significant digits).

use num_bigint::{BigInt, BigUint, Sign};

/// The largest integer below which every integer is a double.
const EXACT: u128 = 1 << 53;

/// `10^0 … 10^22`, each a double exactly (`5^22 < 2^53`).
const POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20,
    1e21, 1e22,
];

/// An axis's values, prepared from `start`, `stop` and `count`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Plan {
    start: f64,
    stop: f64,
    count: u64,
    /// `start` as `digits · 10^exponent`.
    s: (i64, i32),
    /// `stop` likewise.
    t: (i64, i32),
    /// `start` and `stop` at the common exponent `q`, `s·10^q` and `t·10^q`, when they fit
    /// the integer path (`|s|, |t| < 2^62`).
    common: Option<(i128, i128, i32)>,
    /// The common case of [`Plan::common`] in 64 bits and one division.
    fast: Option<Fast>,
}

/// Value `i` of `g + 1` as `(s·(g − i) + t·i)·mul / den`, when the numerator is an integer
/// below 2^53 and `den` a double exactly: one correctly rounded division.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Fast {
    s: i64,
    t: i64,
    /// `10^q` for `q ≥ 0`, else 1.
    mul: i64,
    /// `g·10^−q` for `q < 0`, else `g`, below 2^53.
    den: f64,
}

impl Fast {
    fn new(s: i128, t: i128, q: i32, g: u64) -> Option<Fast> {
        let (s, t) = (i64::try_from(s).ok()?, i64::try_from(t).ok()?);
        let p = q.unsigned_abs();
        let (mul, den) = if q >= 0 { (10i64.checked_pow(p)?, g) } else { (1, 10u64.checked_pow(p)?.checked_mul(g)?) };
        (den < 1 << 53).then_some(Fast { s, t, mul, den: den as f64 })
    }

    /// Value `i` (`0 < i < g`), or `None` where the numerator is too large.
    #[inline]
    fn value(&self, i: u64, g: u64) -> Option<f64> {
        let (gi, ii) = (i64::try_from(g - i).ok()?, i64::try_from(i).ok()?);
        let n = self.s.checked_mul(gi)?.checked_add(self.t.checked_mul(ii)?)?.checked_mul(self.mul)?;
        (n.unsigned_abs() < 1 << 53).then(|| n as f64 / self.den)
    }
}

impl Plan {
    /// The plan of `count` values from `start` to `stop` (finite).
    pub(crate) fn new(start: f64, stop: f64, count: u64) -> Plan {
        let (s, t) = (shortest_decimal(start), shortest_decimal(stop));
        let q = match (s.0, t.0) {
            (0, _) => t.1,
            (_, 0) => s.1,
            _ => s.1.min(t.1),
        };
        let scaled = |(d, e): (i64, i32)| -> Option<i128> {
            let p = u32::try_from(e - q).ok().filter(|&p| p <= 38)?;
            let v = i128::from(d).checked_mul(10i128.checked_pow(p)?)?;
            (v.unsigned_abs() < 1 << 62).then_some(v)
        };
        let common = match (scaled(s), scaled(t)) {
            (Some(a), Some(b)) if count < 1 << 63 => Some((a, b, q)),
            _ => None,
        };
        let fast = common.and_then(|(a, b, q)| Fast::new(a, b, q, count.saturating_sub(1)));
        Plan { start, stop, count, s, t, common, fast }
    }

    /// Whether this is the plan of `start`, `stop`, `count` (bit for bit).
    pub(crate) fn is_for(&self, start: f64, stop: f64, count: u64) -> bool {
        self.start.to_bits() == start.to_bits() && self.stop.to_bits() == stop.to_bits() && self.count == count
    }

    /// Value `i`: `start` at 0, `stop` at `count − 1`, the nearest double to the decimal
    /// grid's value between (and beyond, for `i ≥ count`).
    pub(crate) fn value(&self, i: u64) -> f64 {
        if self.count <= 1 || i == 0 || self.start == self.stop {
            return self.start;
        }
        let g = self.count - 1;
        if i == g {
            return self.stop;
        }
        if i < g
            && let Some(v) = self.fast.and_then(|f| f.value(i, g))
        {
            return v;
        }
        if let Some((s, t, q)) = self.common {
            // |s|, |t| < 2^62 and |g − i|, i < 2^64: the sum is below 2^127
            let n = s * (i128::from(g) - i128::from(i)) + t * i128::from(i);
            if let Some(v) = quotient_fast(n, q, g) {
                return v;
            }
        }
        self.exact(i, g)
    }

    /// Value `i` by big integers.
    fn exact(&self, i: u64, g: u64) -> f64 {
        let (s, a) = self.s;
        let (t, b) = self.t;
        let q = match (s, t) {
            (0, _) => b,
            (_, 0) => a,
            _ => a.min(b),
        };
        let ten = |p: i32| BigInt::from(10u8).pow(p.unsigned_abs());
        let n = BigInt::from(s) * ten(a - q) * (BigInt::from(g) - BigInt::from(i)) + BigInt::from(t) * ten(b - q) * i;
        let (sign, n) = n.into_parts();
        let (num, den) = if q >= 0 {
            (n * BigUint::from(10u8).pow(q.unsigned_abs()), BigUint::from(g))
        } else {
            (n, BigUint::from(g) * BigUint::from(10u8).pow(q.unsigned_abs()))
        };
        let v = nearest(&num, &den);
        if sign == Sign::Minus { -v } else { v }
    }
}

/// The decimal `v` prints as (the shortest that reads back as `v`): `(digits, exponent)`
/// with `v = digits · 10^exponent` (`(0, 0)` for zero).
pub(crate) fn shortest_decimal(v: f64) -> (i64, i32) {
    let text = format!("{v:e}"); // e.g. "-1.2345e-3": the shortest digits, as Display's
    let (mantissa, exponent) = text.split_once('e').expect("LowerExp writes an exponent");
    let exponent: i32 = exponent.parse().expect("LowerExp writes an integer exponent");
    let (negative, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => (true, m),
        None => (false, mantissa),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let digits: i64 = format!("{int}{frac}").parse().expect("at most 17 digits");
    if digits == 0 {
        return (0, 0);
    }
    let frac_len = i32::try_from(frac.len()).expect("at most 17 digits");
    (if negative { -digits } else { digits }, exponent - frac_len)
}

/// `n·10^q / g` correctly rounded when one floating-point operation on exact operands (or
/// a terminating decimal of at most 53 bits and a power of ten up to 10^22) gives it;
/// `None` otherwise.
fn quotient_fast(n: i128, q: i32, g: u64) -> Option<f64> {
    if n == 0 {
        return Some(0.0);
    }
    let negative = n < 0;
    let a = n.unsigned_abs();
    let g = u128::from(g);
    let p = q.unsigned_abs();
    let sign = |v: f64| if negative { -v } else { v };
    // one division of two integers below 2^53
    let (num, den) = if q >= 0 {
        (10u128.checked_pow(p).and_then(|t| a.checked_mul(t)), Some(g))
    } else {
        (Some(a), 10u128.checked_pow(p).and_then(|t| g.checked_mul(t)))
    };
    if let (Some(num), Some(den)) = (num, den)
        && num < EXACT
        && den < EXACT
    {
        return Some(sign(num as f64 / den as f64));
    }
    // a terminating decimal m·10^e (the fraction a/g reduced to a power of two and five),
    // then one multiplication or division by an exact power of ten
    let r = gcd(a, g);
    let (a, mut g) = (a / r, g / r);
    let (mut twos, mut fives) = (0u32, 0u32);
    while g % 2 == 0 {
        g /= 2;
        twos += 1;
    }
    while g % 5 == 0 {
        g /= 5;
        fives += 1;
    }
    if g != 1 {
        return None;
    }
    let k = twos.max(fives);
    let m = a.checked_mul(5u128.checked_pow(k - fives)?)?.checked_mul(2u128.checked_pow(k - twos)?)?;
    let e = i64::from(q) - i64::from(k);
    if m >= EXACT || e.unsigned_abs() > 22 {
        return None;
    }
    let ten = POWERS_OF_TEN[e.unsigned_abs() as usize];
    Some(sign(if e >= 0 { m as f64 * ten } else { m as f64 / ten }))
}

fn gcd(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// `num / den` (both positive) rounded to the nearest double, ties to even; subnormal
/// results rounded at their fixed unit, results beyond the largest double infinite.
pub(crate) fn nearest(num: &BigUint, den: &BigUint) -> f64 {
    if num.bits() == 0 {
        return 0.0;
    }
    let nb = i64::try_from(num.bits()).expect("fewer than 2^63 bits");
    let db = i64::try_from(den.bits()).expect("fewer than 2^63 bits");
    // num / (den·2^e) in [2^54, 2^56): 55 or 56 bits, of which 53 are kept
    let mut e = (nb - db - 55).max(-1074);
    if e > 1023 {
        return f64::INFINITY;
    }
    let (quotient, remainder, divisor) = if e >= 0 {
        let d = den << e.unsigned_abs();
        (num / &d, num % &d, d)
    } else {
        let n = num << e.unsigned_abs();
        (&n / den, &n % den, den.clone())
    };
    let mut m = quotient.iter_u64_digits().next().unwrap_or(0);
    let shift = (64u32 - m.leading_zeros()).saturating_sub(53);
    let up = if shift > 0 {
        let low = m & ((1 << shift) - 1);
        let half = 1 << (shift - 1);
        m >>= shift;
        e += i64::from(shift);
        low > half || (low == half && (remainder.bits() > 0 || m & 1 == 1))
    } else {
        // subnormal (e = −1074): the remainder against half the divisor
        match (remainder << 1u8).cmp(&divisor) {
            std::cmp::Ordering::Greater => true,
            std::cmp::Ordering::Equal => m & 1 == 1,
            std::cmp::Ordering::Less => false,
        }
    };
    if up {
        m += 1;
    }
    // m ≤ 2^53 and e ≥ −1074: m·2^e is a double unless it reaches 2^1024, one exact product
    if e + i64::from(64 - m.leading_zeros()) > 1024 {
        return f64::INFINITY;
    }
    (m as f64) * power_of_two(e)
}

/// `2^e` for `e` in `−1074..=1023`.
fn power_of_two(e: i64) -> f64 {
    if e >= -1022 {
        f64::from_bits(u64::try_from(e + 1023).expect("e >= -1022") << 52)
    } else {
        f64::from_bits(1u64 << (e + 1074))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_decimals() {
        assert_eq!(shortest_decimal(0.1), (1, -1));
        assert_eq!(shortest_decimal(-0.1), (-1, -1));
        assert_eq!(shortest_decimal(-0.0), (0, 0));
        assert_eq!(shortest_decimal(10.0), (1, 1));
        assert_eq!(shortest_decimal(-12.5), (-125, -1));
        assert_eq!(shortest_decimal(1e308), (1, 308));
        assert_eq!(shortest_decimal(5e-324), (5, -324));
        assert_eq!(shortest_decimal(0.30000000000000004), (30000000000000004, -17));
        assert_eq!(shortest_decimal(f64::MAX), (17976931348623157, 292));
    }

    #[test]
    fn nearest_rounds_to_even_and_at_the_subnormal_unit() {
        let big = |v: u128| BigUint::from(v);
        assert_eq!(nearest(&big(1), &big(3)), 1.0 / 3.0);
        assert_eq!(nearest(&big(2), &big(3)), 2.0 / 3.0);
        // 2^53 + 1 is halfway between 2^53 and 2^53 + 2: to the even one, 2^53
        assert_eq!(nearest(&big((1 << 53) + 1), &big(1)), 9007199254740992.0);
        // 2^53 + 3: halfway between 2^53 + 2 and 2^53 + 4, to the even one, 2^53 + 4
        assert_eq!(nearest(&big((1 << 53) + 3), &big(1)), 9007199254740996.0);
        // and just above halfway, up
        assert_eq!(nearest(&big((1 << 54) + 3), &big(2)), 9007199254740994.0);
        // the least subnormal, half of it (a tie, to even: 0) and just above half of it
        let tiny = BigUint::from(1u8) << 1074u32;
        assert_eq!(nearest(&big(1), &tiny), 5e-324);
        assert_eq!(nearest(&big(1), &(&tiny << 1u8)), 0.0);
        assert_eq!(nearest(&big(3), &(&tiny << 2u8)), 5e-324);
        assert_eq!(nearest(&big(3), &(&tiny << 1u8)), 1e-323); // 1.5 units: to the even 2
        // the largest double, and beyond it by more than half a unit
        let max = BigUint::from(0x1f_ffff_ffff_ffffu64) << 971u32;
        assert_eq!(nearest(&max, &big(1)), f64::MAX);
        assert_eq!(nearest(&(BigUint::from(1u8) << 1024u32), &big(1)), f64::INFINITY);
    }

    #[test]
    fn fast_and_exact_paths_agree() {
        // every value of these axes by both paths (where the fast one applies)
        for (start, stop, count) in [
            (-0.1, 0.1, 41),
            (-10.0, 10.0, 5),
            (0.5, 0.7, 1013),
            (-2.0, 2.0, 65537),
            (0.0, 1.0, 7),
            (-0.123456789, 0.3, 1000),
            (0.0, 0.7, 8),
            (1e-5, 3e4, 17),
        ] {
            let p = Plan::new(start, stop, count);
            let (s, t, q) = p.common.unwrap();
            let mut fast = 0;
            for i in 1..count - 1 {
                let n = s * i128::from(count - 1 - i) + t * i128::from(i);
                if let Some(v) = quotient_fast(n, q, count - 1) {
                    fast += 1;
                    assert_eq!(v.to_bits(), p.exact(i, count - 1).to_bits(), "{start}:{stop}:{count} at {i}");
                }
            }
            assert!(fast == count - 2, "{start}:{stop}:{count}: the fast path took {fast}");
            // and the 64-bit path, where it applies (all of these)
            let f = p.fast.unwrap();
            for i in 1..count - 1 {
                let v = f.value(i, count - 1).unwrap();
                assert_eq!(v.to_bits(), p.exact(i, count - 1).to_bits(), "{start}:{stop}:{count} at {i}");
            }
        }
    }
}
