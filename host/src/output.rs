//! Outputs checked writable before a long run starts, so that a run never
//! ends, after its trials, on "cannot write" with its results lost.
//!
//! The checks leave nothing behind: an existing file is opened without
//! being truncated, a file or folder entry made for the check is removed.

use std::fs::OpenOptions;
use std::path::Path;

/// `Ok` if `path` can be written as a file; otherwise a message naming
/// `flag` (`--json`) and the path.
pub fn check_file(flag: &str, path: &Path) -> Result<(), String> {
    let error = |e: std::io::Error| format!("{flag} {}: cannot write there: {e}", path.display());
    if path.is_dir() {
        return Err(format!(
            "{flag} {}: is a folder, expected a file",
            path.display()
        ));
    }
    let existed = path.exists();
    OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .map_err(error)?;
    if !existed {
        std::fs::remove_file(path).map_err(error)?;
    }
    Ok(())
}

/// `Ok` if files can be written in the folder `path` (created if missing);
/// otherwise a message naming `flag` (`--out`) and the path.
pub fn check_dir(flag: &str, path: &Path) -> Result<(), String> {
    let error = |e: std::io::Error| format!("{flag} {}: cannot write there: {e}", path.display());
    std::fs::create_dir_all(path).map_err(error)?;
    let probe = path.join(format!(".bodyschema-write-check-{}", std::process::id()));
    check_file(flag, &probe)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writable_places_pass_and_leave_nothing_behind() {
        let dir = std::env::temp_dir().join(format!("bodyschema-output-{}", std::process::id()));
        // The folder of an earlier process with this id, if one is left.
        let _ = std::fs::remove_dir_all(&dir);
        let file = dir.join("new.json");
        check_dir("--out", &dir).unwrap();
        check_file("--json", &file).unwrap();
        assert!(!file.exists(), "the check made no file");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::write(&file, "kept").unwrap();
        check_file("--json", &file).unwrap();
        assert_eq!(
            std::fs::read_to_string(&file).unwrap(),
            "kept",
            "not truncated"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unwritable_places_name_the_flag_and_the_path() {
        let missing = Path::new("/nonexistent-bodyschema/out.json");
        let message = check_file("--json", missing).unwrap_err();
        assert!(
            message.starts_with("--json /nonexistent-bodyschema/out.json: cannot write there"),
            "{message}"
        );
        let dir = std::env::temp_dir();
        let message = check_file("--json", &dir).unwrap_err();
        assert!(message.contains("is a folder"), "{message}");
        // A folder where a file is: the --out folder cannot be made.
        let file = dir.join(format!("bodyschema-output-file-{}", std::process::id()));
        std::fs::write(&file, "").unwrap();
        let message = check_dir("--out", &file.join("table2")).unwrap_err();
        assert!(message.starts_with("--out "), "{message}");
        std::fs::remove_file(&file).unwrap();
    }
}
