//! No stale references: every repository path that a doc comment, a README or a manifest names
//! (`robots/talos/talos.json`, `wbc/src/lab/trial.rs`, …) exists.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The workspace's source, docs and manifests (not `target/`, not fuzzing artefacts).
fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if path.is_dir() {
            if !name.starts_with('.') && !["target", "artifacts", "corpus"].contains(&name.as_str())
            {
                files(&path, out);
            }
        } else if ["rs", "md", "toml"]
            .iter()
            .any(|e| name.ends_with(&format!(".{e}")))
        {
            out.push(path);
        }
    }
}

const EXTENSIONS: [&str; 9] = [
    "rs", "toml", "json", "urdf", "md", "tsv", "png", "py", "ttf",
];

/// Path-like tokens: at least one `/`, a known extension, no URL scheme.
fn path_tokens(text: &str) -> Vec<String> {
    text.split(|c: char| c.is_whitespace() || "`'\"()[]<>,;|*".contains(c))
        .map(|t| t.trim_end_matches(['.', ':', '!', '?']))
        .filter(|t| t.contains('/') && !t.contains("://") && !t.contains('{'))
        .filter(|t| {
            let ext = t.rsplit('.').next().unwrap_or("");
            EXTENSIONS.contains(&ext) && t.len() > ext.len() + 2
        })
        .map(str::to_string)
        .collect()
}

#[test]
fn every_path_the_docs_name_exists() {
    let root = root();
    let mut all = Vec::new();
    files(&root, &mut all);
    assert!(all.len() > 50, "found {} files", all.len());
    let mut missing = Vec::new();
    for file in &all {
        let text = std::fs::read_to_string(file).unwrap();
        let dir = file.parent().unwrap();
        let rel = file.strip_prefix(&root).unwrap();
        let krate = root.join(rel.components().next().unwrap());
        for token in path_tokens(&text) {
            // Outside the repository: the shared steering folder, a user's files, Python packages;
            // placeholders (`DIR/sweep.json`, `OUT/recordings`).
            if token.starts_with(|c: char| c.is_uppercase())
                || token.starts_with("../shared")
                || token.starts_with("shared/")
                || token.starts_with('/')
                || token.starts_with("~")
                || token.starts_with("package:")
                || token.contains("site-packages")
            {
                continue;
            }
            let t = token.trim_start_matches("./");
            let found = [root.join(t), dir.join(t), krate.join(t)]
                .iter()
                .any(|p| p.exists());
            if !found {
                missing.push(format!("{}: {token}", rel.display()));
            }
        }
    }
    assert!(missing.is_empty(), "stale paths:\n{}", missing.join("\n"));
}
