//! Level sets of a field on a grid by marching squares, the segments joined into polylines.
//!
//! The field is given at the nodes `(i, j)`, `i < nx`, `j < ny`, stored `i + nx·j`; `NaN`
//! marks a node without a value, and no segment is drawn in a cell that touches one. A
//! node is *above* the level when its value is `> level`. Every cell whose corners are not
//! all on one side has the level crossing two or four of its edges, each crossing placed
//! by linear interpolation along the edge; a saddle cell (two opposite corners above, two
//! below) is resolved by the mean of its corners: when the mean is above, the corners above
//! are joined through the cell and the segments cut off the corners below, and the other
//! way round. Points are in index coordinates (`x = i + t` on an edge along `i`), which
//! map to data coordinates by each axis's linear map.

use std::collections::BTreeMap;

/// One connected piece of the level set.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Polyline {
    /// The points in order, in index coordinates `[i, j]`.
    pub(crate) points: Vec<[f64; 2]>,
    /// Whether the last point joins the first (a closed curve; the first point is not
    /// repeated).
    pub(crate) closed: bool,
}

/// An edge of the grid: along `i` from node `(i, j)` to `(i + 1, j)`, or along `j` from
/// `(i, j)` to `(i, j + 1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Edge {
    AlongI(usize, usize),
    AlongJ(usize, usize),
}

/// The level set `field = level` of a field of `nx × ny` nodes (`field[i + nx·j]`), as
/// polylines. Open polylines end on the grid's border or beside a missing node.
pub(crate) fn contour(field: &[f64], nx: usize, ny: usize, level: f64) -> Vec<Polyline> {
    assert_eq!(field.len(), nx * ny, "a field of {nx} × {ny} nodes");
    let at = |i: usize, j: usize| field[i + nx * j];
    let mut segments: Vec<[Edge; 2]> = Vec::new();
    for j in 0..ny.saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            // corners counter-clockwise from (i, j); edges: bottom, right, top, left
            let v = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
            if v.iter().any(|x| x.is_nan()) {
                continue;
            }
            let above = v.map(|x| x > level);
            let (bottom, right, top, left) =
                (Edge::AlongI(i, j), Edge::AlongJ(i + 1, j), Edge::AlongI(i, j + 1), Edge::AlongJ(i, j));
            // the edges that cross, in the order bottom, right, top, left
            let crossed: Vec<Edge> = [(0, 1, bottom), (1, 2, right), (3, 2, top), (0, 3, left)]
                .into_iter()
                .filter(|&(a, b, _)| above[a] != above[b])
                .map(|(_, _, e)| e)
                .collect();
            match crossed.as_slice() {
                [] => {}
                &[a, b] => segments.push([a, b]),
                _ => {
                    // a saddle: corners 0 and 2 on one side, 1 and 3 on the other
                    let centre_above = (v[0] + v[1] + v[2] + v[3]) / 4.0 > level;
                    // cut off the corners on the side the centre is not on
                    if above[0] == centre_above {
                        // corners 0 and 2 join through the centre: cut off 1 and 3
                        segments.push([bottom, right]);
                        segments.push([top, left]);
                    } else {
                        // corners 1 and 3 join through the centre: cut off 0 and 2
                        segments.push([left, bottom]);
                        segments.push([right, top]);
                    }
                }
            }
        }
    }
    join(&segments, |e| crossing(e, &at, level))
}

/// Where the level crosses edge `e`, in index coordinates.
fn crossing(e: Edge, at: &impl Fn(usize, usize) -> f64, level: f64) -> [f64; 2] {
    let (i, j, a, b) = match e {
        Edge::AlongI(i, j) => (i, j, at(i, j), at(i + 1, j)),
        Edge::AlongJ(i, j) => (i, j, at(i, j), at(i, j + 1)),
    };
    // a and b are on either side of the level, so b ≠ a and 0 ≤ t ≤ 1
    let t = ((level - a) / (b - a)).clamp(0.0, 1.0);
    match e {
        Edge::AlongI(..) => [i as f64 + t, j as f64],
        Edge::AlongJ(..) => [i as f64, j as f64 + t],
    }
}

/// Join segments sharing an edge into polylines: an edge lies in at most two segments (the
/// two cells beside it), so the segments form chains and cycles. Chains first (from their
/// ends, in edge order), then cycles; deterministic.
fn join(segments: &[[Edge; 2]], point: impl Fn(Edge) -> [f64; 2]) -> Vec<Polyline> {
    let mut by_edge: BTreeMap<Edge, Vec<usize>> = BTreeMap::new();
    for (s, seg) in segments.iter().enumerate() {
        for &e in seg {
            by_edge.entry(e).or_default().push(s);
        }
    }
    let mut used = vec![false; segments.len()];
    let mut out = Vec::new();
    let ends: Vec<Edge> = by_edge.iter().filter(|(_, s)| s.len() == 1).map(|(&e, _)| e).collect();
    let walk = |start: Edge, used: &mut Vec<bool>| -> Option<Polyline> {
        let mut s = *by_edge[&start].iter().find(|&&s| !used[s])?;
        let mut points = vec![point(start)];
        let mut at = start;
        loop {
            used[s] = true;
            let [a, b] = segments[s];
            at = if a == at { b } else { a };
            if at == start {
                return Some(Polyline { points, closed: true });
            }
            points.push(point(at));
            match by_edge[&at].iter().find(|&&t| !used[t]) {
                Some(&t) => s = t,
                None => return Some(Polyline { points, closed: false }),
            }
        }
    };
    for e in ends {
        if let Some(p) = walk(e, &mut used) {
            out.push(p);
        }
    }
    for s in 0..segments.len() {
        if !used[s]
            && let Some(p) = walk(segments[s][0], &mut used)
        {
            out.push(p);
        }
    }
    out
}

/// The field at fractional index `q` by bilinear interpolation of its cell's corners (NaN
/// outside the grid or beside a missing node).
pub(crate) fn bilinear(field: &[f64], nx: usize, ny: usize, q: [f64; 2]) -> f64 {
    let inside = |v: f64, n: usize| v >= 0.0 && v <= (n - 1) as f64;
    if nx < 2 || ny < 2 || !inside(q[0], nx) || !inside(q[1], ny) {
        return f64::NAN;
    }
    let (i, j) = ((q[0].floor() as usize).min(nx - 2), (q[1].floor() as usize).min(ny - 2));
    let (s, t) = (q[0] - i as f64, q[1] - j as f64);
    let at = |i: usize, j: usize| field[i + nx * j];
    let bottom = at(i, j) + (at(i + 1, j) - at(i, j)) * s;
    let top = at(i, j + 1) + (at(i + 1, j + 1) - at(i, j + 1)) * s;
    bottom + (top - bottom) * t
}

/// Which way from `q` (on the level set) along `d` (index units) the field is at or below
/// the level: `Some(1.0)` along `d`, `Some(-1.0)` against it, `None` when the field does
/// not tell (both sides alike, or a missing node).
pub(crate) fn side_below(field: &[f64], nx: usize, ny: usize, level: f64, q: [f64; 2], d: [f64; 2]) -> Option<f64> {
    let f = |k: f64| bilinear(field, nx, ny, [q[0] + k * d[0], q[1] + k * d[1]]);
    let (ahead, behind) = (f(1.0), f(-1.0));
    if ahead.is_nan() || behind.is_nan() {
        return None;
    }
    match (ahead <= level, behind <= level) {
        (true, false) => Some(1.0),
        (false, true) => Some(-1.0),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A field sampled on `[lo, hi]²` with `n` nodes per side, and the map from index to
    /// data coordinates.
    fn sample(n: usize, lo: f64, hi: f64, f: impl Fn(f64, f64) -> f64) -> (Vec<f64>, impl Fn(f64) -> f64) {
        let x = move |i: f64| lo + (hi - lo) * i / (n - 1) as f64;
        let mut v = Vec::with_capacity(n * n);
        for j in 0..n {
            for i in 0..n {
                v.push(f(x(i as f64), x(j as f64)));
            }
        }
        (v, x)
    }

    fn data(p: [f64; 2], x: &impl Fn(f64) -> f64) -> (f64, f64) {
        (x(p[0]), x(p[1]))
    }

    /// Shoelace area of a closed polygon.
    fn area(points: &[(f64, f64)]) -> f64 {
        let n = points.len();
        (0..n).map(|k| points[k].0 * points[(k + 1) % n].1 - points[(k + 1) % n].0 * points[k].1).sum::<f64>() / 2.0
    }

    #[test]
    fn a_circle_is_one_closed_curve_on_the_circle() {
        let (n, r) = (101, 0.6);
        let (field, x) = sample(n, -1.0, 1.0, |a, b| a * a + b * b - r * r);
        let lines = contour(&field, n, n, 0.0);
        assert_eq!(lines.len(), 1, "{lines:?}");
        let l = &lines[0];
        assert!(l.closed);
        let pts: Vec<(f64, f64)> = l.points.iter().map(|&p| data(p, &x)).collect();
        // linear interpolation of a quadratic along an edge of length h = 0.02: the radius
        // is off by at most h²/(8r)·(a few)
        for &(a, b) in &pts {
            assert!(((a * a + b * b).sqrt() - r).abs() < 2e-4, "({a}, {b}) at radius {}", (a * a + b * b).sqrt());
        }
        // the curve goes once around: its area is the disc's, its length the circle's
        let len: f64 = (0..pts.len())
            .map(|k| {
                let (p, q) = (pts[k], pts[(k + 1) % pts.len()]);
                (q.0 - p.0).hypot(q.1 - p.1)
            })
            .sum();
        let tau = std::f64::consts::TAU;
        assert!((area(&pts).abs() / (tau / 2.0 * r * r) - 1.0).abs() < 1e-3, "area {}", area(&pts));
        assert!((len / (tau * r) - 1.0).abs() < 1e-3, "length {len}");
        // consecutive points are neighbours: no jump across the circle
        for k in 0..pts.len() {
            let (p, q) = (l.points[k], l.points[(k + 1) % pts.len()]);
            assert!((q[0] - p[0]).abs() <= 1.0 && (q[1] - p[1]).abs() <= 1.0, "{p:?} → {q:?}");
        }
    }

    #[test]
    fn a_plane_is_one_open_line_across_the_grid() {
        let n = 11;
        let c = 0.3137;
        let (field, x) = sample(n, -1.0, 1.0, |a, b| a - c + 0.0 * b);
        let lines = contour(&field, n, n, 0.0);
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        assert!(!l.closed);
        // a linear field is interpolated exactly
        for &p in &l.points {
            assert!((data(p, &x).0 - c).abs() < 1e-12, "{p:?}");
        }
        // from one border to the other, one point per row of nodes
        let ys: Vec<f64> = l.points.iter().map(|p| p[1]).collect();
        assert_eq!(l.points.len(), n);
        let (first, last) = (ys[0], ys[n - 1]);
        assert!((first == 0.0 && last == (n - 1) as f64) || (last == 0.0 && first == (n - 1) as f64), "{ys:?}");
    }

    #[test]
    fn hyperbola_branches_stay_apart_through_the_saddle() {
        // x·y = ±c: two branches in opposite quadrants; the origin is the centre of a cell
        // (n even) whose four corners are two above and two below the level
        let n = 20;
        for level in [0.002_f64, -0.002] {
            let (field, x) = sample(n, -1.0, 1.0, |a, b| a * b);
            let h = 2.0 / (n - 1) as f64;
            assert!((h / 2.0).powi(2) > level.abs(), "the centre cell must be a saddle");
            let lines = contour(&field, n, n, level);
            assert_eq!(lines.len(), 2, "level {level}: {lines:?}");
            for l in &lines {
                assert!(!l.closed);
                let pts: Vec<(f64, f64)> = l.points.iter().map(|&p| data(p, &x)).collect();
                // along an edge one coordinate is fixed and x·y is linear in the other: exact
                for &(a, b) in &pts {
                    assert!((a * b - level).abs() < 1e-12, "({a}, {b})");
                }
                // one branch, one quadrant: the sign of x never changes along it
                let sx = pts[0].0.signum();
                assert!(pts.iter().all(|p| p.0.signum() == sx), "level {level}: a branch crosses the saddle");
            }
        }
    }

    #[test]
    fn saddle_cell_resolved_by_its_centre() {
        // corners 0 (0,0) and 2 (1,1) above 0, corners 1 and 3 below
        // (a mean exactly on the level counts as below, as a node does)
        for (v, joined) in
            [([1.0, -1.0, 1.0, -1.0], false), ([3.0, -1.0, 3.0, -1.0], true), ([1.0, -3.0, 1.0, -3.0], false)]
        {
            let field = [v[0], v[1], v[3], v[2]]; // (0,0), (1,0), (0,1), (1,1)
            let lines = contour(&field, 2, 2, 0.0);
            assert_eq!(lines.len(), 2);
            // when the centre (mean) is above, corners 0 and 2 join: each segment cuts off a
            // corner below, i.e. its two points are near corner 1 = (1, 0) or corner 3 = (0, 1)
            for l in &lines {
                let [p, q] = [l.points[0], l.points[1]];
                let mid = [f64::midpoint(p[0], q[0]), f64::midpoint(p[1], q[1])];
                let cut_off_below = (mid[0] > 0.5) != (mid[1] > 0.5);
                assert_eq!(cut_off_below, joined, "{v:?}: {lines:?}");
            }
        }
    }

    #[test]
    fn no_segment_beside_a_missing_node() {
        let (n, r) = (41, 0.5);
        let (mut field, _) = sample(n, -1.0, 1.0, |a, b| a * a + b * b - r * r);
        // a node on the circle's right-hand side has no value
        let (mi, mj) = (30, 20);
        field[mi + n * mj] = f64::NAN;
        let lines = contour(&field, n, n, 0.0);
        assert_eq!(lines.len(), 1);
        assert!(!lines[0].closed, "the curve is cut at the missing node");
        for p in &lines[0].points {
            // every point lies on an edge of a cell without the missing node
            let touches = |c: f64, m: usize| c > m as f64 - 1.0 && c < m as f64 + 1.0;
            assert!(!(touches(p[0], mi) && touches(p[1], mj)), "{p:?} beside the missing node");
        }
        // all missing: nothing
        assert!(contour(&[f64::NAN; 4], 2, 2, 0.0).is_empty());
        // one row or one column of nodes has no cells
        assert!(contour(&[1.0, -1.0, 1.0], 3, 1, 0.0).is_empty());
    }

    #[test]
    fn bilinear_is_exact_on_bilinear_fields_and_the_side_below_points_inwards() {
        let (n, r) = (21, 0.5);
        let (field, x) = sample(n, -1.0, 1.0, |a, b| 0.3 + 2.0 * a - b + 0.5 * a * b);
        for q in [[0.0, 0.0], [3.25, 7.5], [19.9, 0.1], [20.0, 20.0]] {
            let (a, b) = (x(q[0]), x(q[1]));
            assert!((bilinear(&field, n, n, q) - (0.3 + 2.0 * a - b + 0.5 * a * b)).abs() < 1e-12, "{q:?}");
        }
        assert!(bilinear(&field, n, n, [-0.1, 3.0]).is_nan() && bilinear(&field, n, n, [3.0, 20.5]).is_nan());
        // the disc x² + y² < r² is below the level: from every point of the circle the side
        // below is towards the centre
        let (field, _) = sample(n, -1.0, 1.0, |a, b| a * a + b * b - r * r);
        let lines = contour(&field, n, n, 0.0);
        let c = (n - 1) as f64 / 2.0;
        for p in &lines[0].points {
            let out = [p[0] - c, p[1] - c];
            let norm = out[0].hypot(out[1]);
            let d = [0.3 * out[0] / norm, 0.3 * out[1] / norm];
            assert_eq!(side_below(&field, n, n, 0.0, *p, d), Some(-1.0), "{p:?}");
            assert_eq!(side_below(&field, n, n, 0.0, *p, [-d[0], -d[1]]), Some(1.0), "{p:?}");
        }
        // along the curve the field does not change sides
        let p = lines[0].points[0];
        let along = [-(p[1] - c) * 0.01, (p[0] - c) * 0.01];
        assert_eq!(side_below(&field, n, n, 0.0, p, along), None);
    }

    #[test]
    fn a_node_on_the_level_counts_as_below() {
        // corner (0,0) exactly on the level: the crossings on its two edges are at the corner
        let field = [0.0, 1.0, 1.0, 1.0];
        let lines = contour(&field, 2, 2, 0.0);
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].points, vec![[0.0, 0.0], [0.0, 0.0]]);
    }
}
