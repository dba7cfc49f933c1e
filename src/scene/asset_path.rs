//! Finding the files an MTL library names as archives made on other systems write them:
//! backslashes as separators, another letter case than the files on disk (`PROZOR1.JPG` for
//! `prozor1.JPG`), or an extension of which only another image format ships (`wood.tga` where
//! `wood.png` is what exists).

use std::path::{Component, Path, PathBuf};

/// Image extensions the texture loader decodes, in the order a same-stem file is preferred.
const IMAGE_EXTENSIONS: [&str; 5] = ["png", "jpg", "jpeg", "tga", "bmp"];

/// The file `written` names relative to `dir`: the path as written (with `\` read as `/`) when
/// it exists; else the same path with each component matched to the directory's entries
/// regardless of letter case; else, in the folder so found, a file of the same stem (any case)
/// with an image extension, the first of `IMAGE_EXTENSIONS` (png, jpg, jpeg, tga, bmp).  The second value is a warning
/// naming the file used when it is not the one written; when nothing matches, the path as
/// written comes back (so that opening it reports it missing) with no warning.
///
/// ```
/// # let dir = std::env::temp_dir().join(format!("fiatlux-asset-doc-{}", std::process::id()));
/// # std::fs::create_dir_all(dir.join("Maps")).unwrap();
/// # std::fs::write(dir.join("Maps/wood.png"), b"").unwrap();
/// use fiatlux::scene::asset_path::find;
/// let (path, note) = find(&dir, "maps\\WOOD.tga");
/// assert_eq!(path, dir.join("Maps/wood.png"));
/// assert!(note.unwrap().contains("Maps/wood.png"));
/// assert_eq!(find(&dir, "Maps/wood.png"), (dir.join("Maps/wood.png"), None));
/// # std::fs::remove_dir_all(&dir).ok();
/// ```
pub fn find(dir: &Path, written: &str) -> (PathBuf, Option<String>) {
    let text = written.replace('\\', "/");
    let exact = dir.join(&text);
    if exact.exists() {
        return (exact, None);
    }
    let relative = Path::new(&text);
    let mut found = dir.to_path_buf();
    let mut parts: Vec<Component> = relative.components().collect();
    let Some(last) = parts.pop() else {
        return (exact, None);
    };
    for part in parts {
        match part {
            Component::Normal(name) => match entry_ignoring_case(&found, name, true) {
                Some(entry) => found.push(entry),
                None => return (exact, None),
            },
            other => found.push(other.as_os_str()),
        }
    }
    let Component::Normal(file) = last else {
        return (exact, None);
    };
    let used = entry_ignoring_case(&found, file, false)
        .map(|entry| (found.join(entry), "in another letter case"))
        .or_else(|| {
            same_stem_image(&found, Path::new(file)).map(|p| (p, "with another extension"))
        });
    match used {
        Some((path, how)) => {
            let shown = path
                .strip_prefix(dir)
                .unwrap_or(&path)
                .display()
                .to_string();
            let note = format!("`{written}` not found; using `{shown}`, {how}");
            (path, Some(note))
        }
        None => (exact, None),
    }
}

/// The entry of `dir` whose name equals `name` but for letter case (a directory when
/// `directory`, else a file); the first in name order when several do.
fn entry_ignoring_case(dir: &Path, name: &std::ffi::OsStr, directory: bool) -> Option<PathBuf> {
    let wanted = name.to_str()?.to_lowercase();
    let mut matches: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .flatten()
        .filter(|e| e.file_name().to_str().map(str::to_lowercase) == Some(wanted.clone()))
        .filter(|e| e.path().is_dir() == directory)
        .map(|e| PathBuf::from(e.file_name()))
        .collect();
    matches.sort();
    matches.into_iter().next()
}

/// A file of `dir` with the stem of `file` (any letter case) and an image extension, the
/// first of [`IMAGE_EXTENSIONS`] that exists.
fn same_stem_image(dir: &Path, file: &Path) -> Option<PathBuf> {
    let stem = file.file_stem()?.to_str()?.to_lowercase();
    let mut best: Option<(usize, PathBuf)> = None;
    for entry in std::fs::read_dir(dir).ok()?.flatten() {
        let path = entry.path();
        if !path.is_file() {
            continue;
        }
        let (Some(s), Some(e)) = (path.file_stem(), path.extension()) else {
            continue;
        };
        let (Some(s), Some(e)) = (s.to_str(), e.to_str()) else {
            continue;
        };
        let Some(rank) = IMAGE_EXTENSIONS
            .iter()
            .position(|x| x.eq_ignore_ascii_case(e))
        else {
            continue;
        };
        if s.to_lowercase() == stem && best.as_ref().is_none_or(|(r, p)| (rank, &path) < (*r, p)) {
            best = Some((rank, path));
        }
    }
    best.map(|(_, p)| p)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Dir(PathBuf);
    impl Drop for Dir {
        fn drop(&mut self) {
            std::fs::remove_dir_all(&self.0).ok();
        }
    }

    fn dir(name: &str, files: &[&str]) -> Dir {
        let d = std::env::temp_dir().join(format!("fiatlux-asset-{name}-{}", std::process::id()));
        std::fs::remove_dir_all(&d).ok();
        for f in files {
            let p = d.join(f);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, b"x").unwrap();
        }
        Dir(d)
    }

    #[test]
    fn finds_files_as_other_systems_name_them() {
        let d = dir(
            "wild",
            &["tex/prozor1.JPG", "tex/wood.png", "tex/wood.bmp", "a.txt"],
        );
        let p = &d.0;
        // As written, and with backslashes: no warning.
        assert_eq!(find(p, "tex/wood.png"), (p.join("tex/wood.png"), None));
        assert_eq!(find(p, "tex\\wood.png"), (p.join("tex/wood.png"), None));
        // Another letter case, in the file and in the folder.
        let (path, note) = find(p, "TEX\\PROZOR1.JPG");
        assert_eq!(path, p.join("tex/prozor1.JPG"));
        let note = note.unwrap();
        assert!(
            note.contains("PROZOR1.JPG") && note.contains("tex/prozor1.JPG"),
            "{note}"
        );
        assert!(note.contains("letter case"), "{note}");
        // Another extension: png before bmp.
        let (path, note) = find(p, "tex/Wood.tga");
        assert_eq!(path, p.join("tex/wood.png"));
        assert!(note.unwrap().contains("another extension"));
        // Nothing like it: the path as written, to be reported missing.
        assert_eq!(find(p, "tex/none.png"), (p.join("tex/none.png"), None));
        assert_eq!(
            find(p, "nowhere/wood.png"),
            (p.join("nowhere/wood.png"), None)
        );
        // A non-image of the same stem is not taken.
        assert_eq!(find(p, "a.png"), (p.join("a.png"), None));
        assert_eq!(find(p, ""), (p.join(""), None));
    }
}
