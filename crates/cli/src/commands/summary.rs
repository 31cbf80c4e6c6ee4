//! `stewart-sweep summary`: the sweep's summary of map files — the shards of one sweep, or
//! a whole one — as the sweep prints it (without its timing line), or as one JSON object.
//! The files are read with [`crate::maps`] (checked to be of one sweep and to cover its
//! grid exactly once), each file's rows summarised by the core's [`Summary`] on a worker
//! thread and the files' summaries merged in pose-id order: the same as one pass.

use anyhow::Result;
use arrow_array::{Array, BooleanArray};
use rayon::prelude::*;
use serde_json::json;
use stewart_vib::{Column, DampingBasis, Summary};

use super::print;
use crate::cli::SummaryArgs;
use crate::maps::{MapFile, Maps};

/// `summary`: the report, or the JSON object, on stdout.
pub(crate) fn run(args: &SummaryArgs) -> Result<()> {
    print(&text(args)?)
}

/// What `summary` prints: the report, or the JSON object.
pub(crate) fn text(args: &SummaryArgs) -> Result<String> {
    let maps = Maps::open(&args.maps)?;
    maps.check_complete()?;
    let summary = summarise(&maps)?;
    let basis = DampingBasis::of(maps.platform());
    let text = if args.json {
        let mut j = summary.to_json(&basis);
        j["grid"] = json!(maps.grid().to_string());
        j["frame"] = json!(maps.frame().name());
        j["platform"] = json!(maps.platform().name());
        j["files"] = maps
            .files()
            .iter()
            .map(|f| {
                let ids = f.pose_ids();
                json!({"path": f.path().display().to_string(), "shard": f.shard().to_string(), "pose_ids": [ids.start, ids.end]})
            })
            .collect();
        let mut t = serde_json::to_string_pretty(&j)?;
        t.push('\n');
        t
    } else {
        summary.report(&basis, None)
    };
    Ok(text)
}

/// The summary of every row of `maps` (in pose-id order): an error naming the columns the
/// summary needs that the maps lack.
pub(crate) fn summarise(maps: &Maps) -> Result<Summary> {
    maps.require(&Summary::columns(), "the summary")?;
    let parts = maps.files().par_iter().map(summarise_file).collect::<Result<Vec<Summary>>>()?;
    let mut whole = Summary::default();
    for p in &parts {
        whole.merge(p);
    }
    Ok(whole)
}

/// The summary of one file's rows, read in batches of [`Summary::columns`].
fn summarise_file(file: &MapFile) -> Result<Summary> {
    let mut s = Summary::default();
    let axes: Vec<Column> = (0..6).filter_map(Column::coordinate).collect();
    let has = |c: Column| file.columns().contains(&c);
    let design = has(Column::DAMPING_SCALE_REQ);
    // a loaded platform's map: `stable`, `overloaded` and the leg forces, where written
    let (stable, overloaded) = (has(Column::STABLE), has(Column::OVERLOADED));
    let forces: Vec<Column> = Column::all().into_iter().filter(|c| c.is_leg_force()).collect();
    let forces = if forces.iter().all(|&c| has(c)) { forces } else { Vec::new() };
    let mut wanted = Summary::columns();
    if design {
        wanted.push(Column::DAMPING_SCALE_REQ);
    }
    wanted.extend([Column::STABLE, Column::OVERLOADED].into_iter().filter(|&c| has(c)));
    wanted.extend(&forces);
    for batch in file.batches(&wanted)? {
        let b = batch?;
        let scale = if design { Some(b.float64(Column::DAMPING_SCALE_REQ)?) } else { None };
        let stable_cells = if stable { Some(b.boolean(Column::STABLE)?) } else { None };
        let overloaded_cells = if overloaded { Some(b.boolean(Column::OVERLOADED)?) } else { None };
        let force_cells = forces.iter().map(|&f| b.float64(f)).collect::<Result<Vec<_>>>()?;
        let c = axes.iter().map(|&a| b.float64(a)).collect::<Result<Vec<_>>>()?;
        let reachable = b.boolean(Column::REACHABLE)?;
        let singular = b.boolean(Column::SINGULAR)?;
        let overdamped = b.boolean(Column::OVERDAMPED)?;
        let margin = b.float64(Column::MARGIN)?;
        let xi_req = b.float64(Column::XI_REQ)?;
        let flag = |a: &BooleanArray, k: usize| a.is_valid(k).then(|| a.value(k));
        for (k, id) in b.pose_ids().enumerate() {
            if let Some(x) = scale
                && flag(reachable, k) == Some(true)
                && x.is_valid(k)
            {
                s.add_damping_scale(id, std::array::from_fn(|i| c[i].value(k)), x.value(k));
            }
            let coordinates = std::array::from_fn(|i| c[i].value(k));
            let is_stable = stable_cells.and_then(|a| flag(a, k));
            if stable || overloaded {
                let leg_forces = (force_cells.len() == 6 && force_cells.iter().all(|f| f.is_valid(k)))
                    .then(|| std::array::from_fn(|i| force_cells[i].value(k)));
                let over = overloaded_cells.and_then(|a| flag(a, k)) == Some(true);
                s.add_load(id, coordinates, flag(reachable, k) == Some(true), over, leg_forces);
            }
            s.add_cells(
                id,
                coordinates,
                flag(reachable, k) == Some(true),
                flag(singular, k),
                flag(overdamped, k),
                margin.is_valid(k).then(|| margin.value(k)),
                xi_req.is_valid(k).then(|| xi_req.value(k)),
                is_stable,
            );
        }
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use stewart_vib::{Column, Platform, Shard};

    use super::*;
    use crate::maps::tests::{GRID, write_map};

    #[test]
    fn maps_without_the_summarys_columns_are_named() {
        // a map of only its pose columns and `reachable` (as a tool that selects columns
        // might write), its column list saying so
        let dir = tempfile::tempdir().unwrap();
        let keep = ["pose_id", "x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg", "reachable"];
        let keep: Vec<Column> = keep.iter().map(|n| Column::named(n).unwrap()).collect();
        let thin =
            write_map(dir.path(), "thin.parquet", &Platform::default(), GRID, Shard::new(1, 1).unwrap(), &keep, |_| {});
        let maps = Maps::open(&[thin]).unwrap();
        let e = summarise(&maps).unwrap_err();
        assert!(e.downcast_ref::<crate::InputError>().is_none(), "exit status 1, not 2");
        let text = format!("{e:#}");
        assert!(
            text.contains("the summary needs the columns singular, overdamped, margin, xi_req_s, which the maps lack"),
            "{text}"
        );
    }
}
