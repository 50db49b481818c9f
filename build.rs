//! Embeds the git commit and a hash of the sources into the binary, so stored simulations are
//! keyed by the code that made them (a changed solver, committed or not, never reuses an old
//! result) and every summary says which code ran.

use std::path::{Path, PathBuf};
use std::process::Command;

#[allow(dead_code)]
#[path = "src/fnv.rs"]
mod fnv;

/// The files whose content makes the binary: `src/` (recursively), `build.rs`, `Cargo.toml`,
/// `Cargo.lock`, sorted by path.
fn sources(root: &Path) -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(&root.join("src"), &mut out);
    for f in ["build.rs", "Cargo.toml", "Cargo.lock"] {
        out.push(root.join(f));
    }
    out.sort();
    out
}

/// FNV-1a (64 bit) over each source's path relative to the root and its bytes.
fn source_hash(root: &Path) -> u64 {
    let mut h = fnv::Fnv1a::new();
    let mut eat = |bytes: &[u8]| h.eat(bytes);
    for p in sources(root) {
        let rel = p
            .strip_prefix(root)
            .unwrap_or(&p)
            .to_string_lossy()
            .replace('\\', "/");
        eat(rel.as_bytes());
        eat(&[0]);
        eat(&std::fs::read(&p).unwrap_or_default());
        eat(&[0]);
    }
    h.finish()
}

fn main() {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = git(&["rev-parse", "--short=12", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty =
        git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    println!(
        "cargo:rustc-env=DROPCAL_COMMIT={commit}{}",
        if dirty { "-dirty" } else { "" }
    );
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    println!("cargo:rustc-env=DROPCAL_SOURCE={:016x}", source_hash(&root));
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=Cargo.toml");
    println!("cargo:rerun-if-changed=Cargo.lock");
    if let Some(dir) = git(&["rev-parse", "--git-dir"]) {
        println!("cargo:rerun-if-changed={dir}/HEAD");
        println!("cargo:rerun-if-changed={dir}/refs/heads");
        println!("cargo:rerun-if-changed={dir}/index");
    }
}
