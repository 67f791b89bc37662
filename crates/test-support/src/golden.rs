//! Golden outputs: a test compares what a command prints with a committed file; setting
//! `RETROANIM_BLESS=1` rewrites the files instead (then review the diff before committing).

use std::path::Path;

/// Whether this run rewrites golden files.
pub fn blessing() -> bool {
    std::env::var_os("RETROANIM_BLESS").is_some_and(|v| v == "1")
}

/// Compares `actual` with the golden file at `path` (or writes it when blessing). Returns a
/// description of the difference, so that a test can report every mismatch at once.
pub fn check(path: &Path, actual: &str) -> Result<(), String> {
    if blessing() {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        return std::fs::write(path, actual).map_err(|e| format!("{}: {e}", path.display()));
    }
    let want = std::fs::read_to_string(path).map_err(|e| {
        format!(
            "{}: {e} (run with RETROANIM_BLESS=1 to create it)",
            path.display()
        )
    })?;
    if want == actual {
        return Ok(());
    }
    let line = want
        .lines()
        .zip(actual.lines())
        .position(|(a, b)| a != b)
        .unwrap_or_else(|| want.lines().count().min(actual.lines().count()));
    Err(format!(
        "{}: differs from line {}:\n  golden: {:?}\n  actual: {:?}",
        path.display(),
        line + 1,
        want.lines().nth(line).unwrap_or("<end>"),
        actual.lines().nth(line).unwrap_or("<end>")
    ))
}

/// [`check`] for binary files: equal bytes, or (when blessing) rewritten.
pub fn check_bytes(path: &Path, actual: &[u8]) -> Result<(), String> {
    if blessing() {
        return std::fs::write(path, actual).map_err(|e| format!("{}: {e}", path.display()));
    }
    let want = std::fs::read(path).map_err(|e| {
        format!(
            "{}: {e} (run with RETROANIM_BLESS=1 to create it)",
            path.display()
        )
    })?;
    if want == actual {
        Ok(())
    } else {
        Err(format!(
            "{}: {} bytes differ from the {} built now (RETROANIM_BLESS=1 rewrites it)",
            path.display(),
            want.len(),
            actual.len()
        ))
    }
}
