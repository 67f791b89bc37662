//! Writing output files safely: to a temporary name in the target directory, then renamed, and
//! never over an input file unless the user asks.

use anyhow::{bail, Context, Result};
use std::io::Write;
use std::path::Path;

/// Whether two paths name the same existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Refuses to write `out` over any of `inputs` unless `force`.
pub fn check_not_input(out: &Path, inputs: &[&Path], force: bool) -> Result<()> {
    if !force {
        if let Some(i) = inputs.iter().find(|i| same_file(out, i)) {
            bail!(
                "{} is also an input; refusing to overwrite it (pass --force to allow)",
                i.display()
            );
        }
    }
    Ok(())
}

/// Writes `bytes` to `out` atomically: a temporary file beside it, flushed, then renamed.
pub fn write_atomic(out: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| -> Result<()> {
        let mut f = std::fs::File::create(&tmp)
            .with_context(|| format!("{}: cannot create", tmp.display()))?;
        f.write_all(bytes)
            .and_then(|_| f.sync_all())
            .with_context(|| format!("{}: cannot write", tmp.display()))?;
        std::fs::rename(&tmp, out)
            .with_context(|| format!("{}: cannot rename to {}", tmp.display(), out.display()))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
