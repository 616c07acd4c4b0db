//! Embeds the SQL migrations of `migrations/{sqlite,postgres}` in the binary, as sqlx's
//! `migrate!` macro would, without its macro crates (which build SQLite's C code and sqlx's
//! drivers a second time, for the compiler's host: minutes of CI's 25).
//!
//! Writes `$OUT_DIR/migrations.rs`: for each backend a `&[(version, description, sql)]`, the
//! files `NNNN_description.sql` in version order, the description with `_` read as a space
//! (sqlx's own naming, so a database migrated by either agrees).
//!
//! Writes `$OUT_DIR/docs.rs`: the pages of `docs/` as `&[(file name, text)]` in name order, which
//! the dashboard serves beside its own files (so a page added to `docs/` is served unedited).

use std::fmt::Write;
use std::path::Path;

fn main() {
    let mut out = String::new();
    for backend in ["sqlite", "postgres"] {
        let dir = Path::new("migrations").join(backend);
        println!("cargo:rerun-if-changed={}", dir.display());
        let mut files: Vec<(i64, String, String)> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
            .map(|entry| {
                let path = entry.expect("a directory entry").path();
                let name = path.file_name().and_then(|n| n.to_str()).expect("a UTF-8 file name").to_string();
                let (version, description) = name
                    .strip_suffix(".sql")
                    .and_then(|stem| stem.split_once('_'))
                    .unwrap_or_else(|| panic!("{}: not NNNN_description.sql", path.display()));
                let version = version.parse().unwrap_or_else(|_| panic!("{}: no version number", path.display()));
                let absolute = std::fs::canonicalize(&path).expect("the migration's path");
                (version, description.replace('_', " "), absolute.display().to_string())
            })
            .collect();
        files.sort();
        writeln!(out, "pub const {}: &[(i64, &str, &str)] = &[", backend.to_uppercase()).unwrap();
        for (version, description, path) in files {
            writeln!(out, "    ({version}, {description:?}, include_str!({path:?})),").unwrap();
        }
        writeln!(out, "];").unwrap();
    }
    let out_dir = std::env::var("OUT_DIR").expect("OUT_DIR");
    std::fs::write(Path::new(&out_dir).join("migrations.rs"), out).expect("writing migrations.rs");

    println!("cargo:rerun-if-changed=docs");
    let mut pages: Vec<(String, String)> = std::fs::read_dir("docs")
        .expect("reading docs")
        .map(|entry| entry.expect("a directory entry").path())
        .filter(|path| path.extension().is_some_and(|e| e == "md"))
        .map(|path| {
            let name = path.file_name().and_then(|n| n.to_str()).expect("a UTF-8 file name").to_string();
            (name, std::fs::canonicalize(&path).expect("the page's path").display().to_string())
        })
        .collect();
    pages.sort();
    let mut docs = String::from("pub const DOCS: &[(&str, &str)] = &[\n");
    for (name, path) in pages {
        writeln!(docs, "    ({name:?}, include_str!({path:?})),").unwrap();
    }
    docs.push_str("];\n");
    std::fs::write(Path::new(&out_dir).join("docs.rs"), docs).expect("writing docs.rs");
}
