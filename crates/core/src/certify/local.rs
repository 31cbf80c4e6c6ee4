//! The attained value: `μ_min` minimised over the reachable poses of the box from many
//! starts (a pattern search with an extreme barrier at the stroke limits), and a
//! singular pose found where `det J` changes sign.

use super::bound::Cell;
use super::model::{Model, PoseValue};

/// A deterministic xorshift generator (no dependency; reproducible runs).
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Self {
        Rng(seed | 1)
    }
    pub(crate) fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        x
    }
    /// Uniform in `[−1, 1)`.
    pub(crate) fn sym(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// The search space: the box's free axes (m, deg), scaled to `[−1, 1]`.
pub(crate) struct Space<'a> {
    pub(crate) model: &'a Model,
    centre: [f64; 6],
    half: [f64; 6],
    lo: [f64; 6],
    hi: [f64; 6],
    free: Vec<usize>,
    /// Poses evaluated.
    pub(crate) evaluations: u64,
}

/// A pose and its value.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Point {
    pub(crate) q: [f64; 6],
    pub(crate) value: PoseValue,
}

impl Point {
    /// `μ_min` if reachable, `+∞` otherwise (the extreme barrier).
    pub(crate) fn objective(&self) -> f64 {
        if self.value.reachable { self.value.mu_min } else { f64::INFINITY }
    }
}

impl<'a> Space<'a> {
    pub(crate) fn new(model: &'a Model, cell: &Cell) -> Self {
        let mut centre = [0.0; 6];
        let mut half = [0.0; 6];
        for j in 0..6 {
            centre[j] = 0.5 * (cell.lo[j] + cell.hi[j]);
            half[j] = 0.5 * (cell.hi[j] - cell.lo[j]);
        }
        let free = (0..6).filter(|&j| cell.hi[j] > cell.lo[j]).collect();
        Space { model, centre, half, lo: cell.lo, hi: cell.hi, free, evaluations: 0 }
    }

    pub(crate) fn dim(&self) -> usize {
        self.free.len()
    }

    /// The pose coordinates (m, deg) at scaled coordinates `u` (clamped into the box).
    pub(crate) fn pose(&self, u: &[f64]) -> [f64; 6] {
        let mut q = self.centre;
        for (k, &j) in self.free.iter().enumerate() {
            q[j] = self.centre[j] + u[k].clamp(-1.0, 1.0) * self.half[j];
            // never outside the box by rounding
            q[j] = q[j].clamp(self.lo[j], self.hi[j]);
        }
        q
    }

    /// Evaluate at coordinates `q` (m, deg), clamped into the box (a cell centre converted
    /// back from radians may be an ulp outside a pinned axis).
    pub(crate) fn eval_q(&mut self, mut q: [f64; 6]) -> Point {
        for j in 0..6 {
            q[j] = q[j].clamp(self.lo[j], self.hi[j]);
        }
        self.evaluations += 1;
        Point { q, value: self.model.mu_at_deg(&q) }
    }

    pub(crate) fn eval(&mut self, u: &[f64]) -> Point {
        let q = self.pose(u);
        self.eval_q(q)
    }

    /// Scaled coordinates of a pose of the box.
    pub(crate) fn coords(&self, q: &[f64; 6]) -> Vec<f64> {
        self.free.iter().map(|&j| (q[j] - self.centre[j]) / self.half[j]).collect()
    }

    /// A pattern search from `start`: the coordinate directions and as many random ones,
    /// both signs; a success keeps the step, a failure halves it, down to `min_step` (in
    /// the box's scaled units). Unreachable poses count as `+∞`.
    pub(crate) fn descend(&mut self, start: &Point, rng: &mut Rng, min_step: f64, max_evals: u64) -> Point {
        let n = self.dim();
        let mut best = *start;
        if n == 0 || !best.value.reachable {
            return best;
        }
        let mut u = self.coords(&best.q);
        let mut step = 0.25;
        let stop_at = self.evaluations + max_evals;
        while step > min_step && self.evaluations < stop_at {
            let mut improved = false;
            let mut dirs: Vec<Vec<f64>> = (0..n)
                .map(|k| {
                    let mut d = vec![0.0; n];
                    d[k] = 1.0;
                    d
                })
                .collect();
            for _ in 0..n {
                let mut d: Vec<f64> = (0..n).map(|_| rng.sym()).collect();
                let norm = d.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
                for x in &mut d {
                    *x /= norm;
                }
                dirs.push(d);
            }
            'dirs: for d in &dirs {
                for sign in [1.0, -1.0] {
                    let trial: Vec<f64> =
                        u.iter().zip(d).map(|(a, b)| (a + sign * step * b).clamp(-1.0, 1.0)).collect();
                    let p = self.eval(&trial);
                    if p.objective() < best.objective() {
                        best = p;
                        u = trial;
                        improved = true;
                        break 'dirs;
                    }
                }
            }
            if !improved {
                step *= 0.5;
            }
        }
        best
    }

    /// Bisect the segment between two reachable poses whose `det J` have opposite signs
    /// for a singular pose (`μ_max/μ_min` above the singular rule). `None` when a
    /// midpoint is unreachable or no singular pose is reached.
    pub(crate) fn bisect_singular(&mut self, a: &Point, b: &Point) -> Option<Point> {
        let (mut a, mut b) = (*a, *b);
        for _ in 0..200 {
            if crate::analysis::is_singular(a.value.mu_min * a.value.mu_min, a.value.mu_max * a.value.mu_max) {
                return Some(a);
            }
            let q: [f64; 6] = std::array::from_fn(|j| 0.5 * (a.q[j] + b.q[j]));
            let m = self.eval_q(q);
            if !m.value.reachable {
                return None;
            }
            if (m.value.det > 0.0) == (a.value.det > 0.0) {
                a = m;
            } else {
                b = m;
            }
            if a.q == b.q {
                break;
            }
        }
        let s =
            |p: &Point| crate::analysis::is_singular(p.value.mu_min * p.value.mu_min, p.value.mu_max * p.value.mu_max);
        if s(&a) {
            Some(a)
        } else if s(&b) {
            Some(b)
        } else {
            None
        }
    }
}
