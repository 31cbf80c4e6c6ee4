//! Where the sweep goes: stdout, or a temporary file in the destination's folder that is
//! renamed over the destination only once the writer has finished. Dropping an unfinished
//! [`TempOutput`] (error, Ctrl-C) deletes the temporary file, so a failed sweep never leaves
//! a file that looks complete.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::cli::Format;
use crate::input_error;

/// The format of `--out`: `--format`, else the extension; `-` is CSV unless `--format`.
pub(crate) fn resolve_format(out: &Path, format: Option<Format>) -> Result<Format> {
    if let Some(f) = format {
        return Ok(f);
    }
    if out == Path::new("-") {
        return Ok(Format::Csv);
    }
    match out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("parquet" | "pq") => Ok(Format::Parquet),
        Some("csv") => Ok(Format::Csv),
        _ => Err(input_error(format!(
            "--out {:?}: cannot tell the format from the extension; name the file .parquet or .csv, or give --format",
            out.display().to_string()
        ))),
    }
}

/// A temporary output file, renamed to its destination by [`TempOutput::commit`].
#[derive(Debug)]
pub(crate) struct TempOutput {
    tmp: PathBuf,
    dest: PathBuf,
    committed: bool,
}

impl TempOutput {
    /// Create `.<name>.tmp-<pid>` beside `dest` (failing fast, with `--out` in the
    /// message, when the folder does not exist or is not writable).
    pub(crate) fn create(dest: &Path) -> Result<(Self, BufWriter<File>)> {
        let shown = dest.display().to_string();
        let name = dest
            .file_name()
            .ok_or_else(|| input_error(format!("--out {shown:?}: not a file name")))?
            .to_string_lossy()
            .into_owned();
        let folder = match dest.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !folder.is_dir() {
            return Err(input_error(format!(
                "--out {shown:?}: the folder {:?} does not exist",
                folder.display().to_string()
            )));
        }
        if dest.is_dir() {
            return Err(input_error(format!("--out {shown:?}: is a folder, not a file")));
        }
        let tmp = folder.join(format!(".{name}.tmp-{}", std::process::id()));
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| input_error(format!("--out {shown:?}: could not create {}: {e}", tmp.display())))?;
        Ok((TempOutput { tmp, dest: dest.to_path_buf(), committed: false }, BufWriter::with_capacity(1 << 20, file)))
    }

    /// The temporary path.
    pub(crate) fn path(&self) -> &Path {
        &self.tmp
    }

    /// Move the finished temporary file over the destination.
    pub(crate) fn commit(mut self) -> Result<()> {
        std::fs::rename(&self.tmp, &self.dest)
            .with_context(|| format!("could not rename {} to {}", self.tmp.display(), self.dest.display()))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for TempOutput {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Stdout, buffered (`Stdout` is `Send`, its lock is not).
pub(crate) fn stdout() -> impl Write + Send {
    BufWriter::with_capacity(1 << 16, std::io::stdout())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_from_extension_or_flag() {
        assert_eq!(resolve_format(Path::new("a/map.parquet"), None).unwrap(), Format::Parquet);
        assert_eq!(resolve_format(Path::new("map.CSV"), None).unwrap(), Format::Csv);
        assert_eq!(resolve_format(Path::new("-"), None).unwrap(), Format::Csv);
        assert_eq!(resolve_format(Path::new("map.dat"), Some(Format::Parquet)).unwrap(), Format::Parquet);
        let e = resolve_format(Path::new("map.dat"), None).unwrap_err().to_string();
        assert!(e.contains("--out") && e.contains("map.dat"), "{e}");
    }

    #[test]
    fn temp_file_is_removed_unless_committed() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("m.csv");
        let (t, mut w) = TempOutput::create(&dest).unwrap();
        w.write_all(b"x\n").unwrap();
        drop(w);
        let tmp = t.path().to_path_buf();
        assert!(tmp.exists());
        drop(t);
        assert!(!tmp.exists() && !dest.exists());
        let (t, mut w) = TempOutput::create(&dest).unwrap();
        w.write_all(b"x\n").unwrap();
        drop(w);
        t.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&dest).unwrap(), "x\n");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn missing_folder_fails_fast() {
        let dir = tempfile::tempdir().unwrap();
        let e = TempOutput::create(&dir.path().join("nope/m.csv")).unwrap_err().to_string();
        assert!(e.contains("--out") && e.contains("does not exist"), "{e}");
    }
}
