//! Grid values against exact rational arithmetic: each value of `start:stop:count` is the
//! double nearest to the grid written in decimal (checked by bracketing the exact value
//! between the midpoints to its neighbours, ties to the even one), so the ends are exact,
//! every value between finite ends is finite, the values are monotonic, and a value that
//! is a short decimal prints as one — at every exponent, subnormals and ±f64::MAX included.

use num_bigint::{BigInt, BigUint};
use rand::RngExt;
use stewart_vib::{Grid, Platform};

use crate::common::rng;

/// A rational `n / d`, `d > 0`.
#[derive(Clone, Debug)]
struct Q {
    n: BigInt,
    d: BigUint,
}

impl Q {
    /// The exact value of a finite double.
    fn of_f64(v: f64) -> Q {
        assert!(v.is_finite());
        let bits = v.to_bits();
        let (exp, frac) = (i64::try_from((bits >> 52) & 0x7ff).unwrap(), bits & ((1 << 52) - 1));
        let (m, e) = if exp == 0 { (frac, -1074) } else { (frac | (1 << 52), exp - 1075) };
        let m = if v.is_sign_negative() { -BigInt::from(m) } else { BigInt::from(m) };
        if e >= 0 { Q { n: m << e, d: BigUint::from(1u8) } } else { Q { n: m, d: BigUint::from(1u8) << (-e) } }
    }

    /// The exact value of a decimal as written: `[-]digits[.digits][e[-]digits]`.
    fn of_decimal(text: &str) -> Q {
        let (mantissa, exp) = text.split_once(['e', 'E']).unwrap_or((text, "0"));
        let exp: i64 = exp.parse().unwrap();
        let (negative, mantissa) = mantissa.strip_prefix('-').map_or((false, mantissa), |m| (true, m));
        let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        let digits: BigInt = format!("{int}{frac}").parse().unwrap();
        let digits = if negative { -digits } else { digits };
        let e = exp - i64::try_from(frac.len()).unwrap();
        let ten = |p: i64| BigUint::from(10u8).pow(u32::try_from(p).unwrap());
        if e >= 0 { Q { n: digits * BigInt::from(ten(e)), d: BigUint::from(1u8) } } else { Q { n: digits, d: ten(-e) } }
    }

    fn add(&self, o: &Q) -> Q {
        Q { n: &self.n * BigInt::from(o.d.clone()) + &o.n * BigInt::from(self.d.clone()), d: &self.d * &o.d }
    }

    fn half(&self) -> Q {
        Q { n: self.n.clone(), d: &self.d << 1u8 }
    }

    fn cmp(&self, o: &Q) -> std::cmp::Ordering {
        (&self.n * BigInt::from(o.d.clone())).cmp(&(&o.n * BigInt::from(self.d.clone())))
    }
}

/// The exact value `i` of the decimal grid `a:b:n`: `(a·(n − 1 − i) + b·i) / (n − 1)`.
fn exact(a: &str, b: &str, n: u64, i: u64) -> Q {
    let (a, b) = (Q::of_decimal(a), Q::of_decimal(b));
    let g = n - 1;
    let wa = Q { n: a.n * BigInt::from(g - i), d: a.d };
    let wb = Q { n: b.n * BigInt::from(i), d: b.d };
    let s = wa.add(&wb);
    Q { n: s.n, d: s.d * BigUint::from(g) }
}

/// Whether `v` is the double nearest to `x`, ties to the even one.
fn is_nearest(v: f64, x: &Q) -> bool {
    if !v.is_finite() {
        return false;
    }
    let q = Q::of_f64(v);
    // beyond ±f64::MAX, its unit as below it (what rounds to infinity starts halfway)
    let mirror = |w: &Q| q.add(&q).add(&Q { n: -w.n.clone(), d: w.d.clone() });
    let (below, above) = match (v.next_down().is_finite(), v.next_up().is_finite()) {
        (true, true) => (Q::of_f64(v.next_down()), Q::of_f64(v.next_up())),
        (true, false) => (Q::of_f64(v.next_down()), mirror(&Q::of_f64(v.next_down()))),
        (false, true) => (mirror(&Q::of_f64(v.next_up())), Q::of_f64(v.next_up())),
        (false, false) => unreachable!("a finite double has a finite neighbour"),
    };
    let (lo, hi) = (q.add(&below).half(), q.add(&above).half());
    let even = v.to_bits() & 1 == 0;
    match (x.cmp(&lo), x.cmp(&hi)) {
        (std::cmp::Ordering::Less, _) | (_, std::cmp::Ordering::Greater) => false,
        (std::cmp::Ordering::Equal, _) | (_, std::cmp::Ordering::Equal) => even,
        _ => true,
    }
}

/// The x axis of the grid `x=a:b:n`.
fn axis(a: &str, b: &str, n: u64) -> stewart_vib::Axis {
    let p = Platform::default();
    Grid::parse(&format!("x={a}:{b}:{n}"), p.home()).unwrap_or_else(|e| panic!("x={a}:{b}:{n}: {e}")).axes()[0]
}

/// Every value at `indices` of `a:b:n` (all of them if `None`): the nearest double to the
/// exact decimal value, the ends exact, monotonic. The values.
fn check(a: &str, b: &str, n: u64, indices: Option<&[u64]>) -> Vec<f64> {
    let ax = axis(a, b, n);
    let all: Vec<u64> = if indices.is_none() { (0..n).collect() } else { Vec::new() };
    let ids = indices.unwrap_or(&all);
    let values: Vec<f64> = ids.iter().map(|&i| ax.value(i)).collect();
    for (&i, &v) in ids.iter().zip(&values) {
        assert!(is_nearest(v, &exact(a, b, n, i)), "x={a}:{b}:{n} value {i} = {v:e} is not the nearest double");
    }
    assert_eq!(ax.value(0).to_bits(), ax.start.to_bits(), "x={a}:{b}:{n}: the start");
    assert_eq!(ax.value(n - 1).to_bits(), ax.stop.to_bits(), "x={a}:{b}:{n}: the stop");
    let rising = ax.stop >= ax.start;
    for w in values.windows(2) {
        assert!(if rising { w[0] <= w[1] } else { w[0] >= w[1] }, "x={a}:{b}:{n}: not monotonic at {w:?}");
    }
    values
}

#[test]
fn grid_values_print_as_written() {
    let shown = |a: &str, b: &str, n: u64| -> Vec<String> { check(a, b, n, None).iter().map(f64::to_string).collect() };
    assert_eq!(shown("-0.1", "0.1", 5), ["-0.1", "-0.05", "0", "0.05", "0.1"]);
    assert_eq!(shown("0", "1", 11), ["0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1"]);
    // -0.3 + 3·0.1 is 5.55e-17 by a step; the grid's 0 is 0
    assert_eq!(shown("-0.3", "0.1", 5), ["-0.3", "-0.2", "-0.1", "0", "0.1"]);
    assert_eq!(shown("0", "0.7", 8), ["0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7"]);
    assert_eq!(shown("0.15", "-0.15", 7), ["0.15", "0.1", "0.05", "0", "-0.05", "-0.1", "-0.15"]);
    assert_eq!(shown("1", "2", 11)[1..4], ["1.1", "1.2", "1.3"]);
    assert_eq!(shown("0.5", "0.75", 6), ["0.5", "0.55", "0.6", "0.65", "0.7", "0.75"]);
    let yaw = shown("-10", "10", 21);
    assert!(yaw.iter().zip(-10..=10).all(|(s, k)| *s == k.to_string()), "{yaw:?}");
    // the Dask example's y axis: -0.05 (it printed -0.04999999999999999)
    assert_eq!(shown("-0.15", "0.15", 31)[10], "-0.05");
    // not decimals: the nearest double to a third
    assert_eq!(check("0", "1", 4, None), [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]);
}

#[test]
fn grids_at_the_edge_of_double_precision_are_finite_and_exact() {
    let max = "1.7976931348623157e308";
    let cases: [(&str, &str, u64); 12] = [
        ("0", "1e308", 3), // was inf at pose 2
        ("-1e308", "1e308", 5),
        (max, &format!("-{max}"), 4),
        (&format!("-{max}"), max, 1001),
        (max, max, 3),
        ("0", "5e-324", 3),
        ("5e-324", "1e-323", 5),
        ("-5e-324", "5e-324", 4),
        ("2.2250738585072014e-308", "2.225073858507201e-308", 9), // across the subnormal edge
        ("1e-300", "1e300", 7),
        ("0.30000000000000004", "1", 4), // 17 significant digits
        ("123456789012345.67", "-9.87654321e-5", 13),
    ];
    for (a, b, n) in cases {
        let v = check(a, b, n, None);
        assert!(v.iter().all(|x| x.is_finite()), "x={a}:{b}:{n}: {v:?}");
    }
    assert_eq!(check("0", "1e308", 3, None), [0.0, 5e307, 1e308]);
    assert_eq!(check("-1e308", "1e308", 5, None), [-1e308, -5e307, 0.0, 5e307, 1e308]);
    // a 2^40-value axis, sampled (in order)
    let n = 1u64 << 40;
    let at = [0, 1, 2, 3, 1 << 20, n / 3, n / 2, n - 3, n - 2, n - 1];
    check("-1e308", "1e308", n, Some(&at));
    check("-0.1", "0.1", n, Some(&at));
    check("0", "5e-324", n, Some(&at));
}

#[test]
fn random_grids_are_the_nearest_doubles_to_the_decimal_grid() {
    let mut r = rng(30);
    // doubles of any exponent (random bits), printed as written (shortest), and short
    // decimals as people write them
    let any = |r: &mut rand::rngs::StdRng| loop {
        let v = f64::from_bits(r.random::<u64>());
        if v.is_finite() {
            return format!("{v:e}");
        }
    };
    let short = |r: &mut rand::rngs::StdRng| {
        let digits: i64 = r.random_range(-999_999..=999_999);
        format!("{digits}e{}", r.random_range(-9..=9))
    };
    for k in 0..400 {
        let (a, b) = match k % 4 {
            0 => (any(&mut r), any(&mut r)),
            1 => (short(&mut r), short(&mut r)),
            2 => (short(&mut r), any(&mut r)),
            _ => {
                // near each other: steps of a few units in the last place
                let v: f64 = r.random_range(-1e3..1e3);
                let w = (0..r.random_range(1..40)).fold(v, |w, _| w.next_up());
                (format!("{v:e}"), format!("{w:e}"))
            }
        };
        let n = r.random_range(2..120);
        check(&a, &b, n, None);
    }
}

#[test]
fn coordinates_are_the_axis_values() {
    let p = Platform::default();
    let g = Grid::parse("x=-0.1:0.1:5,y=0:1e308:3,yaw=-10:10:21", p.home()).unwrap();
    for id in g.ids() {
        let c = g.coordinates_deg(id);
        let (ix, iy, iyaw) = (id / 63, (id / 21) % 3, id % 21);
        assert_eq!(c[0], g.axes()[0].value(ix));
        assert_eq!(c[1], g.axes()[1].value(iy));
        assert_eq!(c[5], g.axes()[5].value(iyaw));
        assert!(c.iter().all(|v| v.is_finite()), "pose {id}: {c:?}");
    }
    // an axis whose fields were changed after parsing computes from its fields
    let mut a = g.axes()[0];
    (a.start, a.stop, a.count) = (0.0, 1.0, 11);
    assert_eq!(a.value(3).to_string(), "0.3");
    assert_eq!(a, axis("0", "1", 11));
}
