//! Atomic output: every file is written to a temporary sibling and renamed into place, and a
//! directory of outputs is staged whole, so a failed command leaves nothing half-written.

use anyhow::{Context, Result};
use std::fs;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    fs::rename(&tmp, path).with_context(|| format!("renaming into {}", path.display()))?;
    Ok(())
}

/// A set of files written together: each is staged in a hidden directory beside `dir` and all are
/// moved into `dir` by [`Staged::commit`]; dropping without committing removes the stage.
pub struct Staged {
    dir: PathBuf,
    stage: PathBuf,
    files: Vec<String>,
}

/// Refuses, as bad input, an output directory that cannot be one: `dir` or its nearest existing
/// ancestor is not a directory. Commands call it before their work, so nothing runs for nothing.
pub fn refuse_unusable_out(dir: &Path) -> Result<()> {
    let existing = dir.ancestors().find(|a| !a.as_os_str().is_empty() && a.exists());
    match existing {
        Some(a) if !a.is_dir() => Err(crate::input_error::InputError(format!(
            "--out {}: {} exists and is not a directory",
            dir.display(),
            a.display()
        ))
        .into()),
        _ => Ok(()),
    }
}

impl Staged {
    /// Starts staging files for `dir` (refused as bad input when it cannot be a directory).
    pub fn new(dir: &Path) -> Result<Self> {
        refuse_unusable_out(dir)?;
        let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
        let base = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let stage = parent.join(format!(".{base}.staging{}", std::process::id()));
        if stage.exists() {
            fs::remove_dir_all(&stage).with_context(|| format!("clearing {}", stage.display()))?;
        }
        fs::create_dir_all(&stage).with_context(|| format!("creating {}", stage.display()))?;
        Ok(Self { dir: dir.to_path_buf(), stage, files: Vec::new() })
    }

    /// Stages `name` with `bytes`.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        let path = self.stage.join(name);
        fs::write(&path, bytes).with_context(|| format!("writing {}", path.display()))?;
        self.files.push(name.to_owned());
        Ok(())
    }

    /// The path a staged file has before commit (for writers that need a path, e.g. PNG backends).
    pub fn path(&mut self, name: &str) -> PathBuf {
        self.files.push(name.to_owned());
        self.stage.join(name)
    }

    /// Moves every staged file into the target directory and returns that directory.
    pub fn commit(self) -> Result<PathBuf> {
        fs::create_dir_all(&self.dir).with_context(|| format!("creating {}", self.dir.display()))?;
        for name in &self.files {
            let to = self.dir.join(name);
            fs::rename(self.stage.join(name), &to)
                .with_context(|| format!("moving into {}", to.display()))?;
        }
        Ok(self.dir.clone())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        // Best effort: a leftover stage is hidden and harmless.
        let _ = fs::remove_dir_all(&self.stage);
    }
}

/// Writes `text` and a newline to stdout (nothing under `--quiet`); a closed pipe
/// (`stringnet … | head`) is not an error and never a panic (unlike `println!`).
pub fn print_stdout(text: &str) -> Result<()> {
    use std::io::Write as _;
    if crate::progress::is_quiet() {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e).context("writing to stdout"),
        _ => Ok(()),
    }
}
