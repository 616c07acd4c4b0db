//! Every file a comment names is in the repository, every link of the Markdown pages leads to
//! a file and heading that exist, and every function the README's equation table names exists.
//!
//! The comments of `src/` and `tests/` (Rust `//` and `/* */` comments, `#` lines of LAMMPS
//! inputs and Python, `//` lines of JavaScript, Python docstrings) and the Markdown of `src/`,
//! `tests/` and `docs/` are scanned for file names: words ending in an extension that some
//! file of the repository has (`.md`, `.rs`, `.json`, `.sql`, `.in`, `.lmp`, `.yaml`, …); so
//! is the README's text. A
//! name with a `/` must be a file relative to the repository root or to the citing file's
//! folder; a bare name must be the name of some file of the repository, or of a file the
//! program writes (a string literal of `src/`, such as `report.json`). A name starting with
//! `/` is a URL path: the API's (`/api/…`) or a dashboard page in `web/`. Patterns
//! (`parity_<variant>.json`, `{site}/run.html`) and URLs are not names.

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

/// Folders that hold no file of the project's own.
const SKIP_DIRS: &[&str] = &[".git", "target", "node_modules"];

/// Endings of folders that tools build and git ignores: a package's metadata and caches
/// (whose `.txt` files would make every `.txt` a prose names a file to check).
const SKIP_DIR_ENDINGS: &[&str] = &[".egg-info", "__pycache__", ".pytest_cache", ".venv"];

/// Words that end like a file name but name none: the command line's placeholders
/// (`rheolab run SPEC.json`) and the user's own files in examples.
const NOT_FILES: &[&str] = &[
    "Node.js",
    "SPEC.json",
    "SWEEP.json",
    "NAME.json",
    "REPORT.json",
    "TABLE.csv",
    "MEASURED.csv",
    "FILE.lock",
    "gel.txt",
    "moduli.svg",
    "workers.sh",
];

/// Characters of a file name or path in running text.
fn name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '/' | '-')
}

/// The repository as seen by the scan: its files (paths relative to the root, `/`-separated)
/// and the extensions they have.
struct Repo {
    files: BTreeSet<String>,
    names: BTreeSet<String>,
    extensions: BTreeSet<String>,
    /// String literals of `src/`: names of files the program writes.
    written: BTreeSet<String>,
}

impl Repo {
    fn new(files: BTreeSet<String>, written: BTreeSet<String>) -> Repo {
        let names: BTreeSet<String> = files.iter().map(|f| f.rsplit('/').next().unwrap().to_string()).collect();
        let extensions = names
            .iter()
            .filter(|n| !n.starts_with('.'))
            .filter_map(|n| n.rsplit_once('.').map(|(_, e)| e.to_string()))
            .collect();
        Repo { files, names, extensions, written }
    }

    /// Whether `name`, read in a comment of the file `from` (relative path), resolves.
    fn resolves(&self, name: &str, from: &str) -> bool {
        if NOT_FILES.contains(&name) {
            return true;
        }
        if let Some(url) = name.strip_prefix('/') {
            return url.starts_with("api/") || self.files.contains(&format!("web/{url}"));
        }
        if !name.contains('/') {
            return self.names.contains(name) || self.written.contains(name);
        }
        let dir = Path::new(from).parent().unwrap_or(Path::new(""));
        [normalise(Path::new(name)), normalise(&dir.join(name))].into_iter().flatten().any(|p| self.files.contains(&p))
    }

    /// The file names in `text` (comment or prose) that do not resolve, read in `from`.
    fn unresolved(&self, text: &str, from: &str) -> Vec<String> {
        let chars: Vec<char> = text.chars().collect();
        let mut out = Vec::new();
        let mut i = 0;
        while i < chars.len() {
            if !name_char(chars[i]) {
                i += 1;
                continue;
            }
            let start = i;
            while i < chars.len() && name_char(chars[i]) {
                i += 1;
            }
            let before = start.checked_sub(1).map(|k| chars[k]);
            let after = chars.get(i).copied();
            // Neither a URL (scheme://…) nor a pattern with a placeholder next to it is a name.
            let placeholder = |c: Option<char>| matches!(c, Some('*' | '{' | '}' | '<' | '>' | '$' | '%'));
            if before == Some(':') || placeholder(before) || placeholder(after) {
                continue;
            }
            let word: String = chars[start..i].iter().collect();
            let word = word.trim_end_matches(['.', '-', '/']);
            let word = word.strip_prefix("./").unwrap_or(word);
            let file = word.rsplit('/').next().unwrap_or(word);
            let Some((stem, ext)) = file.rsplit_once('.') else { continue };
            if stem.is_empty() || !self.extensions.contains(ext) {
                continue;
            }
            if before == Some('~') {
                out.push(format!("~{word}"));
            } else if !self.resolves(word, from) {
                out.push(word.to_string());
            }
        }
        out
    }
}

/// `path` with `.` and `..` resolved lexically, `/`-separated; None if it leaves the root.
fn normalise(path: &Path) -> Option<String> {
    let mut parts: Vec<String> = Vec::new();
    for c in path.components() {
        match c {
            Component::Normal(s) => parts.push(s.to_str()?.to_string()),
            Component::ParentDir => {
                parts.pop()?;
            }
            Component::CurDir => {}
            Component::RootDir | Component::Prefix(_) => return None,
        }
    }
    Some(parts.join("/"))
}

/// The comments of Rust source, each with the line it starts on, and its string literals.
fn rust_comments(text: &str) -> (Vec<(usize, String)>, Vec<String>) {
    let c: Vec<char> = text.chars().collect();
    let (mut comments, mut strings) = (Vec::new(), Vec::new());
    let (mut i, mut line) = (0, 1);
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    // Reads a literal whose body starts at `from` and ends before `close` (which follows
    // `hashes` '#'), with escapes unless raw; returns the body and the index after the end.
    let literal = |from: usize, hashes: usize, raw: bool, line: &mut usize| -> (String, usize) {
        let mut j = from;
        while j < c.len() {
            if c[j] == '\n' {
                *line += 1;
            }
            if !raw && c[j] == '\\' {
                *line += usize::from(c.get(j + 1) == Some(&'\n'));
                j += 2;
                continue;
            }
            if c[j] == '"' && (0..hashes).all(|k| c.get(j + 1 + k) == Some(&'#')) {
                return (c[from..j].iter().collect(), j + 1 + hashes);
            }
            j += 1;
        }
        (c[from..].iter().collect(), c.len())
    };
    while i < c.len() {
        let next = c.get(i + 1).copied();
        match c[i] {
            '\n' => {
                line += 1;
                i += 1;
            }
            '/' if next == Some('/') => {
                let start = i;
                while i < c.len() && c[i] != '\n' {
                    i += 1;
                }
                comments.push((line, c[start..i].iter().collect()));
            }
            '/' if next == Some('*') => {
                let (start, first) = (i, line);
                let mut depth = 0;
                while i < c.len() {
                    if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                        depth += 1;
                        i += 2;
                    } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        line += usize::from(c[i] == '\n');
                        i += 1;
                    }
                }
                comments.push((first, c[start..i].iter().collect()));
            }
            '"' => {
                let (s, end) = literal(i + 1, 0, false, &mut line);
                strings.push(s);
                i = end;
            }
            '\'' => {
                // A char literal ('x', '\n', '\u{..}') or a lifetime or label ('a).
                if next == Some('\\') {
                    i += 3;
                    while i < c.len() && c[i] != '\'' {
                        i += 1;
                    }
                    i += 1;
                } else if c.get(i + 2) == Some(&'\'') {
                    i += 3;
                } else {
                    i += 1;
                }
            }
            ch if ident(ch) => {
                let start = i;
                while i < c.len() && ident(c[i]) {
                    i += 1;
                }
                let word: String = c[start..i].iter().collect();
                // Raw and byte strings: r"..", r#".."#, b"..", br"..".
                if matches!(word.as_str(), "r" | "br" | "b") {
                    let hashes = c[i..].iter().take_while(|&&h| h == '#').count();
                    if c.get(i + hashes) == Some(&'"') && (word != "b" || hashes == 0) {
                        let (s, end) = literal(i + hashes + 1, hashes, word != "b", &mut line);
                        strings.push(s);
                        i = end;
                    }
                }
            }
            _ => i += 1,
        }
    }
    (comments, strings)
}

/// The comment lines of a file that is not Rust, by its extension, with their numbers.
fn other_comments(text: &str, ext: &str) -> Vec<(usize, String)> {
    let lines = text.lines().enumerate().map(|(k, l)| (k + 1, l.to_string()));
    match ext {
        "md" => lines.collect(),
        "mjs" | "js" => lines.filter(|(_, l)| l.trim_start().starts_with("//")).collect(),
        "lmp" | "in" | "sh" => lines.filter(|(_, l)| l.trim_start().starts_with('#')).collect(),
        "py" => {
            let mut docstring = false;
            lines
                .filter(|(_, l)| {
                    let t = l.trim_start();
                    let in_doc = docstring || t.starts_with("\"\"\"");
                    if t.matches("\"\"\"").count() % 2 == 1 {
                        docstring = !docstring;
                    }
                    in_doc || t.starts_with('#')
                })
                .collect()
        }
        _ => Vec::new(),
    }
}

/// Every file under `root` outside [`SKIP_DIRS`], as `/`-separated relative paths.
fn walk(root: &Path, dir: &Path, out: &mut BTreeSet<String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_str().unwrap();
        if path.is_dir() {
            if !SKIP_DIRS.contains(&name) && !SKIP_DIR_ENDINGS.iter().any(|e| name.ends_with(e)) {
                walk(root, &path, out);
            }
        } else if name != ".git" {
            let rel: Vec<&str> = path.strip_prefix(root).unwrap().iter().map(|s| s.to_str().unwrap()).collect();
            out.insert(rel.join("/"));
        }
    }
}

#[test]
fn every_file_a_comment_names_is_in_the_repository() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = BTreeSet::new();
    walk(&root, &root, &mut files);
    let scanned: Vec<&String> = files
        .iter()
        .filter(|f| {
            f.starts_with("src/")
                || f.starts_with("tests/")
                || (f.starts_with("docs/") && f.ends_with(".md"))
                || *f == "README.md"
        })
        .collect();
    let mut comments: Vec<(String, usize, String)> = Vec::new();
    let mut written = BTreeSet::new();
    for file in &scanned {
        let ext = file.rsplit_once('.').map_or("", |(_, e)| e);
        if !["rs", "md", "mjs", "js", "lmp", "in", "sh", "py"].contains(&ext) {
            continue;
        }
        let text = std::fs::read_to_string(root.join(file)).unwrap();
        if ext == "rs" {
            let (found, strings) = rust_comments(&text);
            if file.starts_with("src/") {
                written.extend(strings);
            }
            comments.extend(found.into_iter().map(|(n, c)| (file.to_string(), n, c)));
        } else {
            comments.extend(other_comments(&text, ext).into_iter().map(|(n, c)| (file.to_string(), n, c)));
        }
    }
    let repo = Repo::new(files, written);
    assert!(comments.len() > 1000, "only {} comments found: the scan is broken", comments.len());
    let missing: Vec<String> = comments
        .iter()
        .flat_map(|(file, line, text)| {
            repo.unresolved(text, file).into_iter().map(move |name| format!("{file}:{line}: `{name}`"))
        })
        .collect();
    assert!(
        missing.is_empty(),
        "comments name files that are not in the repository (cite a file of the repo, e.g. docs/):\n{}",
        missing.join("\n")
    );
}

#[test]
fn the_scan_reads_comments_only_and_reports_what_is_missing() {
    let files: BTreeSet<String> =
        ["docs/lammps.md", "src/model/kernel.rs", "web/run.html"].iter().map(|s| s.to_string()).collect();
    let repo = Repo::new(files, ["report.json".to_string()].into());
    let source = "//! Kernels (`docs/lammps.md` §1) and `kernel.rs`; see `docs/gone.md`.\n\
                  let s = \"// in a string, not a comment: lost.md\";\n\
                  let c = '\"'; let l: &'static str = r#\"x\"#; /* and `src/model/nowhere.rs` */\n\
                  /// Writes report.json; the page /run.html?id=3; http://example.org/a.md; {site}/b.md; \
                  ~/notes.md; ../../docs/lammps.md, but ../docs/lammps.md";
    let (comments, strings) = rust_comments(source);
    assert_eq!(comments.len(), 3, "{comments:?}");
    assert!(strings.iter().any(|s| s.contains("lost.md")) && strings.contains(&"x".to_string()), "{strings:?}");
    let missing: Vec<String> = comments.iter().flat_map(|(_, c)| repo.unresolved(c, "src/model/kernel.rs")).collect();
    assert_eq!(missing, ["docs/gone.md", "src/model/nowhere.rs", "~/notes.md", "../docs/lammps.md"]);
    assert_eq!(comments[2].0, 4, "line numbers count the lines of literals and comments");
    // A Python docstring and `#` lines are comments; the code between them is not.
    let py = "\"\"\"Docs: see a.md\nand b.md\n\"\"\"\nx = \"c.md\"\n# d.md\n";
    let lines: Vec<usize> = other_comments(py, "py").iter().map(|(n, _)| *n).collect();
    assert_eq!(lines, [1, 2, 3, 5]);
}

/// The anchors GitHub gives the headings of a Markdown page: the heading's text (a link's
/// label for the link) in lower case, everything but letters, digits, spaces, `-` and `_`
/// dropped, spaces as `-`; a repeated one gets `-1`, `-2`, ….
fn heading_anchors(markdown: &str) -> BTreeSet<String> {
    let mut anchors = BTreeSet::new();
    let mut fenced = false;
    for line in markdown.lines() {
        if line.starts_with("```") {
            fenced = !fenced;
        }
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if fenced || hashes == 0 || !line[hashes..].starts_with(' ') {
            continue;
        }
        let mut text = line[hashes..].trim().to_string();
        while let Some((at, end)) = markdown_link(&text, 0) {
            let label = text[at + 1..].split_once("](").map_or("", |(l, _)| l).to_string();
            text.replace_range(at..end, &label);
        }
        let slug: String = text
            .to_lowercase()
            .chars()
            .filter(|&c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
            .map(|c| if c == ' ' { '-' } else { c })
            .collect();
        let mut anchor = slug.clone();
        for k in 1.. {
            if !anchors.contains(&anchor) {
                break;
            }
            anchor = format!("{slug}-{k}");
        }
        anchors.insert(anchor);
    }
    anchors
}

/// The first Markdown link `[label](target)` in `text` from byte `from`: its start and end.
fn markdown_link(text: &str, from: usize) -> Option<(usize, usize)> {
    let open = from + text[from..].find("](")?;
    let start = text[..open].rfind('[')?;
    let close = open + 2 + text[open + 2..].find(')')?;
    Some((start, close + 1))
}

/// The link targets of a Markdown page outside code blocks and code spans, with their lines.
fn markdown_targets(markdown: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut fenced = false;
    for (n, line) in markdown.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        // Code spans hide their brackets: only the text between them is read.
        for (k, part) in line.split('`').enumerate() {
            if k % 2 == 1 {
                continue;
            }
            let mut at = 0;
            while let Some(open) = part[at..].find("](").map(|i| at + i) {
                let Some(close) = part[open + 2..].find(')').map(|i| open + 2 + i) else { break };
                out.push((n + 1, part[open + 2..close].to_string()));
                at = close;
            }
        }
    }
    out
}

#[test]
fn every_link_of_the_markdown_pages_leads_to_a_file_and_heading() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = BTreeSet::new();
    walk(&root, &root, &mut files);
    let pages: Vec<&String> = files.iter().filter(|f| f.ends_with(".md")).collect();
    assert!(pages.iter().any(|p| *p == "README.md") && pages.len() > 8, "{pages:?}");
    let mut broken = Vec::new();
    let mut checked = 0;
    for page in &pages {
        let text = std::fs::read_to_string(root.join(page)).unwrap();
        let dir = Path::new(page.as_str()).parent().unwrap_or(Path::new(""));
        for (line, target) in markdown_targets(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            checked += 1;
            let (path, anchor) = target.split_once('#').map_or((target.as_str(), None), |(p, a)| (p, Some(a)));
            let file = if path.is_empty() { Some(page.to_string()) } else { normalise(&dir.join(path)) };
            let Some(file) = file.filter(|f| root.join(f).exists()) else {
                broken.push(format!("{page}:{line}: `{target}`: no such file"));
                continue;
            };
            if let Some(anchor) = anchor.filter(|_| file.ends_with(".md")) {
                let target_text = std::fs::read_to_string(root.join(&file)).unwrap();
                if !heading_anchors(&target_text).contains(anchor) {
                    broken.push(format!("{page}:{line}: `{target}`: no heading of {file} has that anchor"));
                }
            }
        }
    }
    assert!(checked > 100, "only {checked} links found: the scan is broken");
    assert!(broken.is_empty(), "Markdown links that lead nowhere:\n{}", broken.join("\n"));
}

#[test]
fn heading_anchors_are_githubs() {
    let page = "# Eq. 6–12: kernel interpolation\n## §7.4 No-slip walls (rheolab's default)\n\
                ```\n# not a heading\n```\n### What `rheolab validate` shows\n## [Eq. 32](x.md): π1\n## Eq. 32: π1\n";
    let anchors: Vec<String> = heading_anchors(page).into_iter().collect();
    assert_eq!(
        anchors,
        [
            "74-no-slip-walls-rheolabs-default",
            "eq-32-π1",
            "eq-32-π1-1",
            "eq-612-kernel-interpolation",
            "what-rheolab-validate-shows"
        ]
    );
    let targets: Vec<String> =
        markdown_targets("[a](b.md#c) `[no](d.md)` [e](f/)\n```\n[g](h)\n```\n").into_iter().map(|t| t.1).collect();
    assert_eq!(targets, ["b.md#c", "f/"]);
}

/// Whether the README's `path::name` exists: the Rust file of the longest module prefix that
/// exists (`src/<prefix>.rs` or `src/<prefix>/mod.rs`) defines every segment after it.
fn item_exists(root: &Path, path: &str) -> bool {
    let segments: Vec<&str> = path.split("::").collect();
    let defines = |text: &str, name: &str| {
        ["fn", "struct", "enum", "trait", "const", "type", "mod"].iter().any(|kind| {
            let head = format!("{kind} {name}");
            text.match_indices(&head).any(|(at, _)| {
                matches!(text[at + head.len()..].chars().next(), Some('(' | ' ' | '<' | ':' | ';' | '{'))
            })
        })
    };
    (1..segments.len()).rev().any(|k| {
        let module = segments[..k].join("/");
        [format!("src/{module}.rs"), format!("src/{module}/mod.rs")].iter().any(|file| {
            std::fs::read_to_string(root.join(file)).is_ok_and(|text| segments[k..].iter().all(|s| defines(&text, s)))
        })
    })
}

#[test]
fn the_readme_equation_table_names_functions_that_exist() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    // The check itself can fail: a missing method, a missing type, a missing module.
    assert!(item_exists(&root, "model::kernel::Kernel::lucy_wfd"));
    for absent in ["model::kernel::Kernel::lucy_gradient", "model::kernel::Quintic::lucy", "model::quintic::lucy"] {
        assert!(!item_exists(&root, absent), "{absent} was found");
    }
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let table = readme.split("## The paper's equations in the code").nth(1).expect("the README has the table");
    // The table's rows after its header and separator.
    let rows: Vec<&str> =
        table.lines().take_while(|l| !l.starts_with("## ")).filter(|l| l.starts_with("| ")).skip(1).collect();
    assert!(rows.len() >= 15, "only {} equation rows", rows.len());
    let mut missing = Vec::new();
    for row in rows {
        for path in row.split('`').skip(1).step_by(2).filter(|p| p.contains("::")) {
            if !item_exists(&root, path) {
                missing.push(path.to_string());
            }
        }
    }
    assert!(missing.is_empty(), "the README's equation table names items that do not exist: {missing:?}");
}
