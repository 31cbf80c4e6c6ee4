//! Where the sweep goes: stdout, or a file that appears under its name only once it is
//! complete and on disk. On Linux the data goes into an unnamed file in the destination's
//! folder (`O_TMPFILE`), which is given its name (`linkat`) when the writer has finished:
//! until then nothing is visible, and a crash, `SIGKILL` or an OOM kill leaves nothing
//! behind. Where the file system refuses unnamed files (and off Linux) it is a hidden
//! temporary file beside the destination, `.<name>.tmp-<pid>`, renamed over the
//! destination when complete and deleted on an error or an interruption. Either way the
//! file is `fsync`ed before its name appears and the folder after, so a map reported as
//! written survives a power cut.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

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

/// An output file not yet under its name, given it by [`TempOutput::commit`].
#[derive(Debug)]
pub(crate) struct TempOutput {
    /// The unnamed file, or the hidden temporary path.
    pending: Pending,
    dest: PathBuf,
    folder: PathBuf,
    committed: bool,
}

#[derive(Debug)]
enum Pending {
    /// An `O_TMPFILE` file: a handle of its own (the writer closes its one), the path that
    /// names it in `/proc/self/fd`.
    #[cfg(target_os = "linux")]
    Unnamed { file: File, proc_path: PathBuf },
    /// A hidden file beside the destination.
    Named { file: File, tmp: PathBuf },
}

/// The path of the hidden temporary file being written, if any: what a second
/// interruption deletes before exiting at once (an unnamed file needs nothing).
static NAMED_TEMP: Mutex<Option<PathBuf>> = Mutex::new(None);

/// Delete the hidden temporary file being written, if any (for an exit without unwinding).
pub(crate) fn remove_named_temp() {
    if let Ok(mut t) = NAMED_TEMP.lock()
        && let Some(p) = t.take()
    {
        let _ = std::fs::remove_file(p);
    }
}

impl TempOutput {
    /// Start the output for `dest` (failing fast, with `--out` in the message, when the
    /// folder does not exist or is not writable).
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
        #[cfg(target_os = "linux")]
        if let Some((file, proc_path)) = unnamed_file(&folder) {
            let writer = file.try_clone().with_context(|| format!("--out {shown:?}: could not open the output"))?;
            let pending = Pending::Unnamed { file, proc_path };
            return Ok((TempOutput { pending, dest: dest.to_path_buf(), folder, committed: false }, buffered(writer)));
        }
        let tmp = folder.join(hidden_name(&name));
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(|e| input_error(format!("--out {shown:?}: could not create {}: {e}", tmp.display())))?;
        if let Ok(mut t) = NAMED_TEMP.lock() {
            *t = Some(tmp.clone());
        }
        let writer = file.try_clone().with_context(|| format!("could not open {}", tmp.display()))?;
        let pending = Pending::Named { file, tmp };
        Ok((TempOutput { pending, dest: dest.to_path_buf(), folder, committed: false }, buffered(writer)))
    }

    /// Whether the output is an unnamed file (nothing visible until [`Self::commit`]).
    #[cfg(test)]
    fn is_unnamed(&self) -> bool {
        #[cfg(target_os = "linux")]
        if matches!(self.pending, Pending::Unnamed { .. }) {
            return true;
        }
        false
    }

    /// Give the finished file its name: `fsync` it, link or rename it to the destination
    /// (replacing a file already there), `fsync` the folder. Call it after the writer has
    /// flushed its buffer.
    pub(crate) fn commit(self) -> Result<()> {
        self.finish(true).map(|_| ())
    }

    /// [`Self::commit`], unless the destination exists: then nothing is written and the
    /// existing file is kept (`Ok(false)`). The check and the naming are one step (a link
    /// fails when the name exists), so a file that appeared after [`Self::create`] is kept too.
    pub(crate) fn commit_new(self) -> Result<bool> {
        self.finish(false)
    }

    /// Name the file (replacing the destination, or `Ok(false)` when it exists and not
    /// `replace`) and `fsync` the folder.
    fn finish(mut self, replace: bool) -> Result<bool> {
        let dest = self.dest.clone();
        let sync = |file: &File| file.sync_all().with_context(|| format!("could not write {} to disk", dest.display()));
        match &self.pending {
            #[cfg(target_os = "linux")]
            Pending::Unnamed { file, proc_path } => {
                sync(file)?;
                if !link_unnamed(proc_path, &self.dest, &self.folder, replace)? {
                    return Ok(false);
                }
            }
            Pending::Named { file, tmp } => {
                sync(file)?;
                if replace {
                    std::fs::rename(tmp, &self.dest)
                        .with_context(|| format!("could not rename {} to {}", tmp.display(), self.dest.display()))?;
                } else {
                    match std::fs::hard_link(tmp, &self.dest) {
                        Ok(()) => {
                            let _ = std::fs::remove_file(tmp);
                        }
                        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => return Ok(false),
                        // no hard links on this file system: check, then rename
                        Err(_) if std::fs::symlink_metadata(&self.dest).is_ok() => return Ok(false),
                        Err(_) => std::fs::rename(tmp, &self.dest).with_context(|| {
                            format!("could not rename {} to {}", tmp.display(), self.dest.display())
                        })?,
                    }
                }
            }
        }
        self.committed = true;
        if let Ok(mut t) = NAMED_TEMP.lock() {
            *t = None;
        }
        File::open(&self.folder)
            .and_then(|f| f.sync_all())
            .with_context(|| format!("could not write the folder of {} to disk", self.dest.display()))?;
        Ok(true)
    }
}

impl Drop for TempOutput {
    fn drop(&mut self) {
        // an unnamed file vanishes with its last handle
        if let Pending::Named { tmp, .. } = &self.pending
            && !self.committed
        {
            let _ = std::fs::remove_file(tmp);
            if let Ok(mut t) = NAMED_TEMP.lock() {
                *t = None;
            }
        }
    }
}

fn buffered(file: File) -> BufWriter<File> {
    BufWriter::with_capacity(1 << 20, file)
}

/// `.<name>.tmp-<pid>`.
fn hidden_name(name: &str) -> String {
    format!(".{name}.tmp-{}", std::process::id())
}

/// An unnamed file in `folder` and its `/proc/self/fd` path, or `None` where the file
/// system (or the kernel) has no `O_TMPFILE`, or `/proc` is not mounted to name it by.
#[cfg(target_os = "linux")]
fn unnamed_file(folder: &Path) -> Option<(File, PathBuf)> {
    use rustix::fs::{CWD, Mode, OFlags};
    use std::os::fd::AsRawFd;
    let fd =
        rustix::fs::openat(CWD, folder, OFlags::TMPFILE | OFlags::WRONLY | OFlags::CLOEXEC, Mode::from_raw_mode(0o666))
            .ok()?;
    let file = File::from(fd);
    let proc_path = PathBuf::from(format!("/proc/self/fd/{}", file.as_raw_fd()));
    proc_path.exists().then_some((file, proc_path))
}

/// Name the unnamed file behind `proc_path` `dest`; a file already at `dest` is replaced
/// atomically (linked under a hidden name, then renamed over it) if `replace`, kept
/// otherwise (`Ok(false)`, nothing named).
#[cfg(target_os = "linux")]
fn link_unnamed(proc_path: &Path, dest: &Path, folder: &Path, replace: bool) -> Result<bool> {
    use rustix::fs::{AtFlags, CWD};
    let link = |to: &Path| rustix::fs::linkat(CWD, proc_path, CWD, to, AtFlags::SYMLINK_FOLLOW);
    match link(dest) {
        Ok(()) => Ok(true),
        Err(rustix::io::Errno::EXIST) if !replace => Ok(false),
        Err(rustix::io::Errno::EXIST) => {
            let name = dest.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let tmp = folder.join(hidden_name(&name));
            let _ = std::fs::remove_file(&tmp);
            link(&tmp).with_context(|| format!("could not name the output {}", tmp.display()))?;
            std::fs::rename(&tmp, dest).map(|()| true).map_err(|e| {
                let _ = std::fs::remove_file(&tmp);
                anyhow::Error::from(e).context(format!("could not rename {} to {}", tmp.display(), dest.display()))
            })
        }
        Err(e) => Err(anyhow::Error::from(std::io::Error::from(e)))
            .with_context(|| format!("could not name the output {}", dest.display())),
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

    /// Every entry of `dir`, hidden ones included.
    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }

    #[test]
    fn nothing_is_visible_until_committed_and_nothing_stays_unless_committed() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("m.csv");
        let (t, mut w) = TempOutput::create(&dest).unwrap();
        #[cfg(target_os = "linux")]
        assert!(t.is_unnamed(), "a Linux temporary folder takes O_TMPFILE");
        w.write_all(b"x\n").unwrap();
        drop(w);
        if t.is_unnamed() {
            assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
        }
        drop(t);
        assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
        let (t, mut w) = TempOutput::create(&dest).unwrap();
        w.write_all(b"x\n").unwrap();
        drop(w);
        t.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&dest).unwrap(), "x\n");
        assert_eq!(entries(dir.path()), ["m.csv"]);
        // an existing destination is replaced, with nothing else left
        let (t, mut w) = TempOutput::create(&dest).unwrap();
        w.write_all(b"y\n").unwrap();
        drop(w);
        assert_eq!(std::fs::read_to_string(&dest).unwrap(), "x\n", "the old file stays until the commit");
        t.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&dest).unwrap(), "y\n");
        assert_eq!(entries(dir.path()), ["m.csv"]);
    }

    #[test]
    fn the_named_fallback_is_removed_unless_committed() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("m.csv");
        let tmp = dir.path().join(hidden_name("m.csv"));
        let file = OpenOptions::new().write(true).create_new(true).open(&tmp).unwrap();
        let writer = file.try_clone().unwrap();
        let folder = dir.path().to_path_buf();
        let mk = |file, folder| TempOutput {
            pending: Pending::Named { file, tmp: tmp.clone() },
            dest: dest.clone(),
            folder,
            committed: false,
        };
        let t = mk(file, folder.clone());
        drop(writer);
        assert!(tmp.exists());
        drop(t);
        assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
        let file = OpenOptions::new().write(true).create_new(true).open(&tmp).unwrap();
        let mut w = buffered(file.try_clone().unwrap());
        w.write_all(b"z\n").unwrap();
        drop(w);
        mk(file, folder).commit().unwrap();
        assert_eq!(std::fs::read_to_string(&dest).unwrap(), "z\n");
        assert_eq!(entries(dir.path()), ["m.csv"]);
    }

    #[test]
    fn commit_new_keeps_a_file_that_appeared_meanwhile() {
        let dir = tempfile::tempdir().unwrap();
        let dest = dir.path().join("p.toml");
        let write = |text: &[u8]| {
            let (t, mut w) = TempOutput::create(&dest).unwrap();
            w.write_all(text).unwrap();
            drop(w);
            t
        };
        assert!(write(b"a\n").commit_new().unwrap());
        assert_eq!(std::fs::read_to_string(&dest).unwrap(), "a\n");
        let t = write(b"b\n");
        assert!(!t.commit_new().unwrap(), "the file exists");
        assert_eq!(std::fs::read_to_string(&dest).unwrap(), "a\n");
        assert_eq!(entries(dir.path()), ["p.toml"]);
        // the file appears after the output was started
        std::fs::remove_file(&dest).unwrap();
        let t = write(b"c\n");
        std::fs::write(&dest, "someone else's\n").unwrap();
        assert!(!t.commit_new().unwrap());
        assert_eq!(std::fs::read_to_string(&dest).unwrap(), "someone else's\n");
        assert_eq!(entries(dir.path()), ["p.toml"]);
        // the named fallback too
        let tmp = dir.path().join(hidden_name("p.toml"));
        let named = |text: &[u8]| {
            let file = OpenOptions::new().write(true).create_new(true).open(&tmp).unwrap();
            let mut w = buffered(file.try_clone().unwrap());
            w.write_all(text).unwrap();
            drop(w);
            let pending = Pending::Named { file, tmp: tmp.clone() };
            TempOutput { pending, dest: dest.clone(), folder: dir.path().to_path_buf(), committed: false }
        };
        assert!(!named(b"d\n").commit_new().unwrap());
        assert_eq!(std::fs::read_to_string(&dest).unwrap(), "someone else's\n");
        assert_eq!(entries(dir.path()), ["p.toml"]);
        std::fs::remove_file(&dest).unwrap();
        assert!(named(b"e\n").commit_new().unwrap());
        assert_eq!(std::fs::read_to_string(&dest).unwrap(), "e\n");
        assert_eq!(entries(dir.path()), ["p.toml"]);
    }

    #[test]
    fn missing_folder_fails_fast() {
        let dir = tempfile::tempdir().unwrap();
        let e = TempOutput::create(&dir.path().join("nope/m.csv")).unwrap_err().to_string();
        assert!(e.contains("--out") && e.contains("does not exist"), "{e}");
    }
}
