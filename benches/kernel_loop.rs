//! Runs the default-column kernel over a grid: a fixed workload for profilers
//! (`valgrind --tool=callgrind`, `perf`). `kernel_loop [GRID] [fast|modes|cold|poses|full] [PLATFORM]`
//! (`PLATFORM` a platform file, the default platform when omitted):
//! `fast` (default) is the fast kernel through `Evaluator::evaluate_ids` (warm-started
//! chains), `modes` the same with every column (all six modes too), `cold` the fast kernel pose by pose through `Evaluator::evaluate_id`, `poses` the
//! same poses cold but in lanes through `Evaluator::evaluate_table_deg` (what Python's
//! `evaluate` runs), `full` the full analysis. Prints the poses per second, and in builds with debug assertions the
//! extreme-eigenvalue iteration counts.
use std::time::Instant;

use stewart_vib::internals::{WARM_BLOCK, iteration_stats};
use stewart_vib::{DEFAULT_COLUMNS, Evaluator, FrameChoice, Grid, Platform};

fn main() -> Result<(), stewart_vib::Error> {
    let mut args = std::env::args().skip(1);
    let spec = args.next().unwrap_or_else(|| "x=-0.1:0.1:20,y=-0.1:0.1:20,yaw=-10:10:25".into());
    let mode = args.next().unwrap_or_else(|| "fast".into());
    let p = match args.next() {
        Some(path) => Platform::from_path(path)?,
        None => Platform::default(),
    };
    let g = Grid::parse(&spec, p.home())?;
    let ev = match mode.as_str() {
        "fast" | "cold" | "poses" => Evaluator::new(p, FrameChoice::Com, &DEFAULT_COLUMNS),
        "modes" => Evaluator::new(p, FrameChoice::Com, &stewart_vib::parse_columns("all")?),
        "full" => Evaluator::reference(p, FrameChoice::Com),
        other => {
            return Err(stewart_vib::Error::invalid(
                "mode",
                format!("{other:?}"),
                "must be fast, modes, cold, poses or full",
            ));
        }
    };
    let mut acc = 0.0;
    let mut add = |row: &stewart_vib::Row| {
        if let Some(v) = &row.values {
            acc += v.f_min_hz.unwrap_or(0.0) + v.min_eig.unwrap_or(0.0);
        }
    };
    let t = Instant::now();
    if mode == "cold" {
        for id in 0..g.pose_count() {
            add(&ev.evaluate_id(&g, id)?);
        }
    } else if mode == "poses" {
        let mut rows = Vec::new();
        let mut lo = 0;
        while lo < g.pose_count() {
            let hi = g.pose_count().min(lo + 1024);
            let coordinates: Vec<[f64; 6]> = (lo..hi).map(|id| g.coordinates_deg(id)).collect();
            rows.clear();
            ev.evaluate_table_deg(lo, &coordinates, &mut rows)?;
            rows.iter().for_each(&mut add);
            lo = hi;
        }
    } else {
        // in windows, as a sweep would: a bounded buffer, aligned on the warm-start blocks
        let mut rows = Vec::new();
        let window = 64 * WARM_BLOCK;
        let mut lo = 0;
        while lo < g.pose_count() {
            let hi = g.pose_count().min(lo + window);
            rows.clear();
            ev.evaluate_ids(&g, lo..hi, &mut rows)?;
            rows.iter().for_each(&mut add);
            lo = hi;
        }
    }
    let secs = t.elapsed().as_secs_f64();
    println!(
        "{} poses ({mode}), checksum {acc}, {secs:.3} s, {:.0} poses/s",
        g.pose_count(),
        g.pose_count() as f64 / secs
    );
    let s = iteration_stats();
    if s.eigenvalues > 0 {
        let per = |n: u64| n as f64 / s.eigenvalues as f64;
        println!(
            "{} eigenvalues: {:.2} pivot evaluations each, {:.2} lockstep rounds per kernel call, warm starts {} \
             accepted / {} rejected, {} unsettled",
            s.eigenvalues,
            per(s.evaluations),
            3.0 * per(s.lockstep_rounds),
            s.warm_accepted,
            s.warm_rejected,
            s.unsettled
        );
    }
    Ok(())
}
