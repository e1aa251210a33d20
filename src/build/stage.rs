//! The one atomic staging step every file soller writes goes through.
//!
//! # Design
//!
//! A [`Stage`] is a transaction on an output folder. Each file is written to a temporary file
//! (`.soller-*.part`) beside its target, hashed (on the way out when written front to back,
//! read back otherwise), and listed with its size and SHA-256 as a [`FileEntry`] before
//! anything is renamed. [`Stage::commit`] renames every staged file onto its target, in the
//! order they were staged; dropping a stage without committing deletes every temporary file
//! and leaves the previous outputs as they were. So an interrupted or failed run never leaves
//! a half-written file and never destroys the previous one, and the summary can list every
//! file's digest before the first rename.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;
use sha2::{Digest, Sha256};

pub use crate::io::hash::{HashingWriter, hex};
use thiserror::Error;

/// Errors while writing output files.
#[derive(Debug, Error)]
pub enum StageError {
    /// An I/O operation failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder concerned.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> StageError + '_ {
    move |source| StageError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// A file being written: a temporary file beside `target`, renamed onto it by [`AtomicFile::commit`].
/// Dropping it without committing deletes the temporary file and leaves `target` untouched.
pub struct AtomicFile {
    target: PathBuf,
    tmp: tempfile::NamedTempFile,
    _live: Live,
}

/// Every temporary file this process has open, for the interrupt handler to remove.
static LIVE: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());
/// Held while a stage renames its files, so that an interrupt waits for a commit to finish.
static COMMITTING: std::sync::Mutex<()> = std::sync::Mutex::new(());
/// Held from creating a temporary file until it is in [`LIVE`], so that an interrupt never
/// sees a file that exists on disk but is not listed yet.
static CREATING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A temporary file's entry in [`LIVE`], removed when the file is committed or dropped.
struct Live(PathBuf);

impl Live {
    fn new(path: &Path) -> Live {
        if let Ok(mut v) = LIVE.lock() {
            v.push(path.to_path_buf());
        }
        Live(path.to_path_buf())
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        if let Ok(mut v) = LIVE.lock()
            && let Some(i) = v.iter().position(|p| *p == self.0)
        {
            v.swap_remove(i);
        }
    }
}

/// The prefix of every temporary file: `.soller-<pid>-`, so that a later build can tell a
/// file left by a killed process from one a running build is writing.
fn temp_prefix() -> String {
    format!(".soller-{}-", std::process::id())
}

/// Removes every temporary file this process has open; returns how many. For the interrupt
/// handler: waits for a commit under way to finish first.
pub fn remove_live_temporaries() -> usize {
    let _commit = COMMITTING.lock();
    let _create = CREATING.lock();
    let Ok(v) = LIVE.lock() else { return 0 };
    v.iter().filter(|p| std::fs::remove_file(p).is_ok()).count()
}

/// The soller child processes (the studio's jobs) that an interrupt must stop first.
static CHILDREN: std::sync::Mutex<Vec<u32>> = std::sync::Mutex::new(Vec::new());

/// How long an interrupt waits for the child processes to remove their temporary files.
const CHILD_GRACE: std::time::Duration = std::time::Duration::from_secs(5);

/// A running soller child process (a build the studio runs), registered so that an
/// interrupt of this process sends it SIGTERM and waits for it: its own handler then removes
/// its temporary files. Dropping the guard unregisters it.
pub struct ChildGuard(u32);

impl ChildGuard {
    /// Registers the child process `pid`.
    pub fn new(pid: u32) -> ChildGuard {
        if let Ok(mut v) = CHILDREN.lock() {
            v.push(pid);
        }
        ChildGuard(pid)
    }
}

impl Drop for ChildGuard {
    fn drop(&mut self) {
        if let Ok(mut v) = CHILDREN.lock()
            && let Some(i) = v.iter().position(|p| *p == self.0)
        {
            v.swap_remove(i);
        }
    }
}

/// Sends SIGTERM to every registered child and waits (at most 5 s) until each
/// has exited; returns how many were signalled.
pub fn stop_children() -> usize {
    let pids: Vec<u32> = CHILDREN.lock().map(|v| v.clone()).unwrap_or_default();
    let mut live: Vec<libc::pid_t> = pids
        .iter()
        .filter_map(|p| libc::pid_t::try_from(*p).ok())
        .collect();
    for &pid in &live {
        // SAFETY: sends SIGTERM to a process this one spawned and still holds.
        unsafe {
            libc::kill(pid, libc::SIGTERM);
        }
    }
    let n = live.len();
    let start = std::time::Instant::now();
    while !live.is_empty() && start.elapsed() < CHILD_GRACE {
        live.retain(|&pid| {
            let mut status = 0;
            // SAFETY: a non-blocking wait on our own child: 0 while it runs, its pid once it
            // exited (reaped now), -1 when another waiter reaped it already.
            let r = unsafe { libc::waitpid(pid, &mut status, libc::WNOHANG) };
            r == 0
        });
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    n
}

/// Installs the SIGINT/SIGTERM handler: it stops the registered child processes
/// ([`ChildGuard`]), removes this process's temporary files, prints one line and exits with
/// 130 (SIGINT) or 143 (SIGTERM). Previous outputs stay as they were, since nothing is renamed
/// into place before a stage commits.
pub fn install_interrupt_handler() -> Result<(), StageError> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]).map_err(|source| {
        StageError::Io {
            path: "<signal handler>".into(),
            source,
        }
    })?;
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            stop_children();
            remove_live_temporaries();
            eprintln!("interrupted; previous files kept");
            std::process::exit(128 + sig);
        }
    });
    Ok(())
}

/// Whether process `pid` is a running soller (a pid reused by another program does not count).
fn soller_running(pid: u32) -> bool {
    let proc_dir = Path::new("/proc").join(pid.to_string());
    if Path::new("/proc/self").exists() {
        return match std::fs::read_to_string(proc_dir.join("comm")) {
            Ok(comm) => comm.trim().starts_with("soller"),
            Err(_) => false,
        };
    }
    // No /proc: signal 0 asks whether the process exists.
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    // SAFETY: kill with signal 0 sends nothing; it only checks that the process exists.
    unsafe { libc::kill(pid, 0) == 0 }
}

/// Removes the temporary files in `dir` that a soller process left when it was killed
/// (SIGKILL, power loss): `.soller-<pid>-*.part` whose process is no longer running. Files
/// of running builds, and anything not named so, are left alone. Says so on stderr.
pub fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let me = std::process::id();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix(".soller-") else {
            continue;
        };
        if !name.ends_with(".part") {
            continue;
        }
        let Some(pid) = rest.split('-').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid == me || soller_running(pid) {
            continue;
        }
        if std::fs::remove_file(e.path()).is_ok() {
            eprintln!(
                "note: removed {}, a temporary file left by soller process {pid}, which is no longer running",
                e.path().display()
            );
        }
    }
}

impl AtomicFile {
    /// Creates the temporary file in `target`'s folder (the folder must exist).
    pub fn create(target: &Path) -> Result<Self, StageError> {
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let mut builder = tempfile::Builder::new();
        let prefix = temp_prefix();
        builder.prefix(&prefix).suffix(".part");
        // Outputs are ordinary files (rw-r--r--), not the temporary file's private 0600.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o644));
        }
        let creating = CREATING.lock();
        let tmp = builder.tempfile_in(dir).map_err(io_err(target))?;
        let live = Live::new(tmp.path());
        drop(creating);
        Ok(AtomicFile {
            target: target.to_path_buf(),
            tmp,
            _live: live,
        })
    }

    /// The open temporary file.
    pub fn file(&self) -> &File {
        self.tmp.as_file()
    }

    /// A second handle on the temporary file (for writers that fill two regions at once).
    pub fn reopen(&self) -> Result<File, StageError> {
        self.tmp.reopen().map_err(io_err(&self.target))
    }

    /// The final path.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Size and SHA-256 of what has been written to the temporary file so far.
    pub fn digest(&self) -> Result<(u64, String), StageError> {
        file_digest(self.tmp.path()).map_err(|e| match e {
            StageError::Io { source, .. } => StageError::Io {
                path: self.target.display().to_string(),
                source,
            },
        })
    }

    /// Flushes to disk and renames the temporary file onto the target.
    pub fn commit(self) -> Result<(), StageError> {
        let AtomicFile { target, tmp, _live } = self;
        tmp.as_file().sync_all().map_err(io_err(&target))?;
        tmp.persist(&target).map_err(|e| io_err(&target)(e.error))?;
        Ok(())
    }
}

/// Writes `bytes` to `target` atomically (a one-file [`Stage`]).
pub fn write_atomic(target: &Path, bytes: &[u8]) -> Result<(), StageError> {
    let f = AtomicFile::create(target)?;
    {
        let mut w = BufWriter::new(f.file());
        w.write_all(bytes).map_err(io_err(target))?;
        w.flush().map_err(io_err(target))?;
    }
    f.commit()
}

/// Creates a folder and its parents.
pub fn create_dir(dir: &Path) -> Result<(), StageError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))
}

/// Size in bytes and SHA-256 (lower-case hex) of a file.
pub fn file_digest(path: &Path) -> Result<(u64, String), StageError> {
    let mut f = File::open(path).map_err(io_err(path))?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut n = 0u64;
    loop {
        let k = std::io::Read::read(&mut f, &mut buf).map_err(io_err(path))?;
        if k == 0 {
            break;
        }
        n += k as u64;
        h.update(&buf[..k]);
    }
    Ok((n, hex(&h.finalize())))
}

/// One written file, as listed in `summary.json`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FileEntry {
    /// Path relative to the output folder (the summary does not depend on where it is).
    pub path: String,
    /// Size in bytes.
    pub bytes: u64,
    /// SHA-256, lower-case hex.
    pub sha256: String,
    /// File format.
    pub format: &'static str,
    /// Unit of lengths in the file.
    pub unit: &'static str,
}

pub use crate::evaluate::format::Kind;

/// A transaction on an output folder: files are staged (written to temporary files and
/// hashed), then renamed into place together by [`Stage::commit`].
pub struct Stage {
    dir: PathBuf,
    staged: Vec<(AtomicFile, FileEntry)>,
}

impl Stage {
    /// A stage on `dir`, creating the folder and its parents.
    /// Temporary files that killed soller processes left in the folder are removed first.
    pub fn new(dir: &Path) -> Result<Self, StageError> {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        remove_stale_temporaries(dir);
        Ok(Stage {
            dir: dir.to_path_buf(),
            staged: Vec::new(),
        })
    }

    /// The output folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Opens a temporary file for `rel` (a path relative to the folder, whose parent folders
    /// are created), for writers that need the file itself (two handles, threads). Hand it
    /// back with [`Stage::add`].
    pub fn open(&self, rel: &str) -> Result<AtomicFile, StageError> {
        let target = self.dir.join(rel);
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(io_err(parent))?;
        }
        AtomicFile::create(&target)
    }

    /// Stages a file opened by [`Stage::open`]; `digest` is its size and SHA-256 when the
    /// writer computed them, otherwise the file is read back. Returns its entry.
    pub fn add(
        &mut self,
        rel: &str,
        file: AtomicFile,
        digest: Option<(u64, String)>,
        kind: Kind,
    ) -> Result<FileEntry, StageError> {
        let (bytes, sha256) = match digest {
            Some(d) => d,
            None => file.digest()?,
        };
        let entry = FileEntry {
            path: rel.to_string(),
            bytes,
            sha256,
            format: kind.format,
            unit: kind.unit,
        };
        self.staged.push((file, entry.clone()));
        Ok(entry)
    }

    /// Stages a file written front to back by `write`, hashed on the way out.
    pub fn write_with<E, F>(&mut self, rel: &str, kind: Kind, write: F) -> Result<FileEntry, E>
    where
        E: From<StageError>,
        F: FnOnce(&mut HashingWriter<BufWriter<&File>>) -> Result<(), E>,
    {
        let file = self.open(rel)?;
        let digest = {
            let mut w = HashingWriter::new(BufWriter::with_capacity(1 << 20, file.file()));
            write(&mut w)?;
            w.flush().map_err(io_err(file.target()))?;
            let (_, bytes, sha) = w.finish();
            (bytes, sha)
        };
        Ok(self.add(rel, file, Some(digest), kind)?)
    }

    /// Stages a file whose bytes are in memory.
    pub fn write_bytes(
        &mut self,
        rel: &str,
        kind: Kind,
        bytes: &[u8],
    ) -> Result<FileEntry, StageError> {
        self.write_with(rel, kind, |w| {
            w.write_all(bytes).map_err(io_err(Path::new(rel)))
        })
    }

    /// The entries staged so far, in order.
    pub fn entries(&self) -> impl Iterator<Item = &FileEntry> {
        self.staged.iter().map(|(_, e)| e)
    }

    /// Renames every staged file onto its target, in the order staged; returns their entries.
    ///
    /// The folder is locked (`flock`) while the files are renamed, so that two builds
    /// committing into one folder at once each rename their whole set in turn: the folder
    /// ends with one complete set, the one committed last.
    pub fn commit(self) -> Result<Vec<FileEntry>, StageError> {
        let _commit = COMMITTING.lock();
        let lock = File::open(&self.dir).map_err(io_err(&self.dir))?;
        lock.lock().map_err(io_err(&self.dir))?;
        let mut entries = Vec::with_capacity(self.staged.len());
        for (file, entry) in self.staged {
            file.commit()?;
            entries.push(entry);
        }
        Ok(entries)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncommitted_file_leaves_previous_intact() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"old").unwrap();
        {
            let f = AtomicFile::create(&p).unwrap();
            let mut w = f.file();
            w.write_all(b"half-written").unwrap();
            // dropped without commit
        }
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(leftovers.len(), 1, "temporary file not cleaned up");
    }

    #[test]
    fn digest_of_known_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("abc");
        write_atomic(&p, b"abc").unwrap();
        let (n, h) = file_digest(&p).unwrap();
        assert_eq!(n, 3);
        // SHA-256("abc") from FIPS 180-2, appendix B.1.
        assert_eq!(
            h,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        let mut w = HashingWriter::new(Vec::new());
        w.write_all(b"ab").unwrap();
        w.write_all(b"c").unwrap();
        let (v, n2, h2) = w.finish();
        assert_eq!((v.as_slice(), n2, h2), (&b"abc"[..], 3, h));
    }
}

#[cfg(test)]
mod stage_tests {
    use super::*;

    #[test]
    fn a_stage_commits_all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let kind = Kind {
            format: "text",
            unit: "none",
        };
        std::fs::write(dir.path().join("a.txt"), b"old").unwrap();
        {
            let mut s = Stage::new(dir.path()).unwrap();
            s.write_bytes("a.txt", kind, b"new").unwrap();
            s.write_bytes("sub/b.txt", kind, b"b").unwrap();
            // dropped without commit
        }
        assert_eq!(std::fs::read(dir.path().join("a.txt")).unwrap(), b"old");
        assert!(!dir.path().join("sub/b.txt").exists());
        let parts = std::fs::read_dir(dir.path())
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .ends_with(".part")
            })
            .count();
        assert_eq!(parts, 0, "temporary files left behind");

        let mut s = Stage::new(dir.path()).unwrap();
        let e = s.write_bytes("a.txt", kind, b"abc").unwrap();
        // SHA-256("abc") from FIPS 180-2, appendix B.1.
        assert_eq!(
            e.sha256,
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        let f = s.open("c.bin").unwrap();
        let mut w = f.file();
        w.write_all(b"abc").unwrap();
        let e2 = s.add("c.bin", f, None, kind).unwrap();
        assert_eq!((e2.bytes, e2.sha256.as_str()), (3, e.sha256.as_str()));
        let all = s.commit().unwrap();
        assert_eq!(all.len(), 2);
        assert_eq!(std::fs::read(dir.path().join("a.txt")).unwrap(), b"abc");
        assert_eq!(std::fs::read(dir.path().join("c.bin")).unwrap(), b"abc");
    }
}
