//! Runs the default-column kernel over a grid: a fixed workload for profilers
//! (`valgrind --tool=callgrind`, `perf`). `kernel_loop [GRID] [fast|full]`.
use stewart_vib::{DEFAULT_COLUMNS, Evaluator, FrameChoice, Grid, Platform};

fn main() -> Result<(), stewart_vib::Error> {
    let mut args = std::env::args().skip(1);
    let spec = args.next().unwrap_or_else(|| "x=-0.1:0.1:20,y=-0.1:0.1:20,yaw=-10:10:25".into());
    let fast = args.next().as_deref() != Some("full");
    let p = Platform::default_platform();
    let g = Grid::parse(&spec, &p.home)?;
    let ev = if fast {
        Evaluator::for_columns(p, FrameChoice::Com, &DEFAULT_COLUMNS)
    } else {
        Evaluator::new(p, FrameChoice::Com)
    };
    let mut acc = 0.0;
    for id in 0..g.len() {
        if let Some(v) = ev.evaluate(id, g.coordinates(id))?.values {
            acc += v.f_min_hz + v.min_eig.unwrap_or(0.0);
        }
    }
    println!("{} poses, checksum {acc}", g.len());
    Ok(())
}
