//! Embeds the web viewer (`crates/skyscatter-web/dist`, made by `scripts/build-web.sh`) for
//! `skyscatter view`: `$OUT_DIR/viewer_files.rs` lists every file with `include_bytes!`. Without
//! a built viewer the list is empty and `skyscatter view` says how to build it.

use std::path::{Path, PathBuf};

fn collect(root: &Path, dir: &Path, out: &mut Vec<(String, PathBuf)>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut entries: Vec<_> = entries.flatten().collect();
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let path = e.path();
        if path.is_dir() {
            collect(root, &path, out);
        } else if let Ok(rel) = path.strip_prefix(root) {
            let url = rel.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/");
            out.push((url, path));
        }
    }
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let web = manifest.join("../skyscatter-web");
    let dist = web.join("dist");
    let mut files = Vec::new();
    if dist.join("index.html").is_file() {
        collect(&dist, &dist, &mut files);
        println!("cargo:rerun-if-changed={}", dist.display());
    } else if web.is_dir() {
        // Rerun when dist/ appears inside the crate's directory.
        println!("cargo:rerun-if-changed={}", web.display());
    }
    let mut code = String::from(
        "/// (URL path, contents) of every embedded viewer file.\npub static FILES: &[(&str, &[u8])] = &[\n",
    );
    for (url, path) in &files {
        code.push_str(&format!("    ({url:?}, include_bytes!({:?})),\n", path.canonicalize().expect("listed above")));
    }
    code.push_str("];\n");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it")).join("viewer_files.rs");
    std::fs::write(out, code).expect("write viewer_files.rs");
}
