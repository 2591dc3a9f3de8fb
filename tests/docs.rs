//! The documentation stays true to the program: README.md and the book in docs/src.
//!
//! - Command examples: every line `$ trackdyn ...` of a ```console block runs against the
//!   built binary and exits 0, in the order of the files and their lines (a `run` before
//!   the `inspect` of its log), each distinct command once, in a scratch folder that
//!   links `models`, `roads`, `scenarios` and `viewer`, so outputs land there. A block
//!   after an `<!-- long -->` line (rides of tens of seconds, sweeps) is listed and runs
//!   only with `TRACKDYN_DOCS_LONG=1`.
//! - Links: every relative link of README.md and docs/src/**/*.md names an existing file
//!   (and heading, for `#anchor`), and every chapter is in SUMMARY.md.
//! - The CLI reference names each subcommand and each flag `--help` lists, and no flag the
//!   program lacks.
//! - The outputs chapter documents each MCAP channel of `smoke_short`'s log (schema and
//!   fields) and no other, and the run summary's fields.
//! - No tracked file names a document outside the repository.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn trackdyn_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trackdyn"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("docs")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// README.md and every Markdown file of the book, relative to the repository.
fn doc_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|e| e == "md") {
                out.push(p);
            }
        }
    }
    let mut files = vec![repo().join("README.md")];
    walk(&repo().join("docs/src"), &mut files);
    files
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A fenced code block: its info string, its lines, and whether an `<!-- long -->` line
/// comes right before it.
struct Block {
    lang: String,
    lines: Vec<String>,
    long: bool,
}

fn blocks(text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut current: Option<Block> = None;
    let mut last_text_line = "";
    for line in text.lines() {
        let fence = line.trim_start().strip_prefix("```");
        match (&mut current, fence) {
            (None, Some(info)) => {
                current = Some(Block {
                    lang: info.trim().to_string(),
                    lines: Vec::new(),
                    long: last_text_line.trim() == "<!-- long -->",
                });
            }
            (Some(_), Some(_)) => out.push(current.take().unwrap()),
            (Some(b), None) => b.lines.push(line.to_string()),
            (None, None) => {
                if !line.trim().is_empty() {
                    last_text_line = line;
                }
            }
        }
    }
    out
}

/// The `trackdyn` commands of a file's console blocks: (arguments, long).
fn commands(text: &str) -> Vec<(Vec<String>, bool)> {
    blocks(text)
        .into_iter()
        .filter(|b| b.lang == "console")
        .flat_map(|b| {
            let long = b.long;
            b.lines
                .into_iter()
                .filter_map(|l| {
                    let cmd = l.strip_prefix("$ trackdyn ")?;
                    let cmd = cmd.split(" #").next().unwrap();
                    Some(cmd.split_whitespace().map(String::from).collect())
                })
                .map(move |args| (args, long))
                .collect::<Vec<_>>()
        })
        .collect()
}

fn rel(p: &Path) -> String {
    p.strip_prefix(repo()).unwrap_or(p).display().to_string()
}

#[test]
fn command_examples_run() {
    let run_long = std::env::var_os("TRACKDYN_DOCS_LONG").is_some_and(|v| v == "1");
    // One folder for all files, in order, and each distinct command once: README.md and
    // the chapters repeat the workflow's commands, and the outputs one writes are what
    // the next reads.
    let dir = scratch("examples");
    for link in ["models", "roads", "scenarios", "viewer"] {
        std::os::unix::fs::symlink(repo().join(link), dir.join(link)).unwrap();
    }
    let mut done = BTreeSet::new();
    let (mut total, mut failed, mut skipped) = (0, Vec::new(), Vec::new());
    for file in doc_files() {
        for (args, long) in commands(&read(&file)) {
            total += 1;
            let line = format!("{}: trackdyn {}", rel(&file), args.join(" "));
            if long && !run_long {
                skipped.push(line);
                continue;
            }
            if !done.insert(args.clone()) {
                continue;
            }
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let o = trackdyn_in(&dir, &args);
            if !o.status.success() {
                failed.push(format!(
                    "{line}: exit {:?}\n{}",
                    o.status.code(),
                    String::from_utf8_lossy(&o.stderr)
                ));
            }
        }
    }
    assert!(total >= 10, "only {total} command examples found");
    if !skipped.is_empty() {
        eprintln!(
            "long examples not run (TRACKDYN_DOCS_LONG=1 runs them):\n  {}",
            skipped.join("\n  ")
        );
    }
    assert!(
        failed.is_empty(),
        "{} of {total} command examples failed:\n{}",
        failed.len(),
        failed.join("\n")
    );
}

/// The text outside code: fenced blocks and inline code spans removed.
fn prose(text: &str) -> String {
    let mut out = String::new();
    let mut in_fence = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
            continue;
        }
        if in_fence {
            continue;
        }
        let mut in_code = false;
        for c in line.chars() {
            if c == '`' {
                in_code = !in_code;
            } else if !in_code {
                out.push(c);
            }
        }
        out.push('\n');
    }
    out
}

/// The targets of the Markdown links `[text](target)` of a text.
fn link_targets(text: &str) -> Vec<String> {
    let prose = prose(text);
    let mut out = Vec::new();
    let mut rest = prose.as_str();
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(j) = rest.find(')') {
            out.push(rest[..j].trim().to_string());
            rest = &rest[j..];
        }
    }
    out
}

/// The anchors of a Markdown file's headings, as mdBook (and GitHub) make them.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut in_fence = false;
    let mut out = BTreeSet::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
        }
        if in_fence || !line.starts_with('#') {
            continue;
        }
        let heading = line.trim_start_matches('#').trim();
        let id: String = heading
            .chars()
            .filter_map(|c| {
                if c.is_alphanumeric() || c == '_' || c == '-' {
                    Some(c.to_lowercase().next().unwrap())
                } else if c.is_whitespace() {
                    Some('-')
                } else {
                    None
                }
            })
            .collect();
        out.insert(id);
    }
    out
}

#[test]
fn links_resolve_and_every_chapter_is_in_the_summary() {
    let mut broken = Vec::new();
    for file in doc_files() {
        let text = read(&file);
        for target in link_targets(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (target.as_str(), None),
            };
            let dest = if path.is_empty() {
                file.clone()
            } else {
                file.parent().unwrap().join(path)
            };
            if !dest.exists() {
                broken.push(format!("{}: ({target}): no such file", rel(&file)));
                continue;
            }
            if let Some(a) = anchor
                && !anchors(&read(&dest)).contains(a)
            {
                broken.push(format!("{}: ({target}): no such heading", rel(&file)));
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));

    let src = repo().join("docs/src");
    let summary = read(&src.join("SUMMARY.md"));
    let listed: BTreeSet<PathBuf> = link_targets(&summary).iter().map(|t| src.join(t)).collect();
    let missing: Vec<_> = doc_files()
        .into_iter()
        .filter(|p| p.starts_with(&src) && !p.ends_with("SUMMARY.md") && !listed.contains(p))
        .map(|p| rel(&p))
        .collect();
    assert!(
        missing.is_empty(),
        "chapters not in SUMMARY.md: {missing:?}"
    );
}

/// The `--flags` named in a text.
fn flags(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let bytes = text.as_bytes();
    let mut i = 0;
    while let Some(k) = text[i..].find("--") {
        let start = i + k;
        let mut end = start + 2;
        while end < bytes.len() && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'-') {
            end += 1;
        }
        let before_ok = start == 0 || !bytes[start - 1].is_ascii_alphanumeric();
        if before_ok && end > start + 2 && bytes[start + 2].is_ascii_alphabetic() {
            out.insert(text[start..end].to_string());
        }
        i = end;
    }
    out.remove("--help");
    out.remove("--version");
    out
}

fn help(args: &[&str]) -> String {
    let o = trackdyn_in(repo(), args);
    assert!(o.status.success(), "trackdyn {args:?} failed");
    String::from_utf8(o.stdout).unwrap()
}

/// The flags of a `--help` page's Options section.
fn help_flags(page: &str) -> BTreeSet<String> {
    let options = page.split("Options:").nth(1).unwrap_or("");
    let heads: String = options
        .lines()
        .filter(|l| l.trim_start().starts_with('-'))
        .map(|l| l.trim_start().split("  ").next().unwrap().to_string() + "\n")
        .collect();
    flags(&heads)
}

#[test]
fn cli_reference_matches_help() {
    let page = help(&["--help"]);
    let commands: Vec<String> = page
        .split("Commands:")
        .nth(1)
        .unwrap()
        .lines()
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next().map(String::from))
        .filter(|c| c != "help")
        .collect();
    assert!(commands.len() >= 10, "{commands:?}");

    let reference = read(&repo().join("docs/src/reference/cli.md"));
    let sections: BTreeMap<String, String> = reference
        .split("\n## ")
        .skip(1)
        .filter_map(|s| {
            let (head, body) = s.split_once('\n')?;
            let cmd = head.strip_prefix("`trackdyn ")?.strip_suffix('`')?;
            Some((cmd.to_string(), body.to_string()))
        })
        .collect();
    let mut problems = Vec::new();
    let mut all_flags = BTreeSet::new();
    for cmd in &commands {
        let known = help_flags(&help(&[cmd, "--help"]));
        all_flags.extend(known.iter().cloned());
        let Some(body) = sections.get(cmd) else {
            problems.push(format!("no section `trackdyn {cmd}`"));
            continue;
        };
        let named = flags(body);
        for f in known.difference(&named) {
            problems.push(format!("`trackdyn {cmd}`: {f} is not documented"));
        }
        for f in named.difference(&known) {
            problems.push(format!("`trackdyn {cmd}`: documents {f}, which it lacks"));
        }
    }
    for cmd in sections.keys() {
        if !commands.contains(cmd) {
            problems.push(format!(
                "a section for `trackdyn {cmd}`, which does not exist"
            ));
        }
    }
    for f in flags(&reference).difference(&all_flags) {
        problems.push(format!("the reference names {f}, which no command has"));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The keys of a JSON value, recursively through objects and the first element of arrays.
fn keys(v: &serde_json::Value, out: &mut BTreeSet<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, v) in m {
                out.insert(k.clone());
                keys(v, out);
            }
        }
        serde_json::Value::Array(a) => {
            if let Some(first) = a.first() {
                keys(first, out);
            }
        }
        _ => {}
    }
}

#[test]
fn outputs_chapter_matches_the_log() {
    let dir = scratch("outputs_contract");
    let scenario = repo().join("scenarios/smoke_short.ron");
    let o = trackdyn_in(
        &dir,
        &["run", scenario.to_str().unwrap(), "--out", ".", "--quiet"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = trackdyn_in(&dir, &["inspect", "smoke_short.mcap", "--format", "json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let inspect: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let topics = inspect["topics"].as_object().unwrap();

    let chapter = read(&repo().join("docs/src/reference/outputs.md"));
    let rows: BTreeMap<String, String> = chapter
        .lines()
        .filter_map(|l| {
            let topic = l.strip_prefix("| `")?.split('`').next()?;
            topic
                .starts_with('/')
                .then(|| (topic.to_string(), l.to_string()))
        })
        .collect();
    let mut problems = Vec::new();
    for (topic, info) in topics {
        let Some(row) = rows.get(topic) else {
            problems.push(format!("{topic} is logged but not documented"));
            continue;
        };
        let schema = info["schema"].as_str().unwrap();
        if !row.contains(&format!("`{schema}`")) {
            problems.push(format!("{topic}: schema {schema} not in its row"));
        }
        if let Some(sample) = info["sample"].as_str() {
            let mut k = BTreeSet::new();
            keys(&serde_json::from_str(sample).unwrap(), &mut k);
            for key in k.iter().filter(|key| !row.contains(key.as_str())) {
                problems.push(format!("{topic}: field `{key}` not in its row"));
            }
        }
    }
    for topic in rows.keys() {
        if !topics.contains_key(topic) {
            problems.push(format!(
                "{topic} is documented but not in smoke_short's log"
            ));
        }
    }

    // The run summary's fields, nested ones too (those of the settle and the modal
    // instants have their own sections of the chapter).
    let summary: serde_json::Value =
        serde_json::from_str(&read(&dir.join("smoke_short.summary.json"))).unwrap();
    let mut k = BTreeSet::new();
    for (key, v) in summary.as_object().unwrap() {
        k.insert(key.clone());
        if !matches!(key.as_str(), "settle" | "modal" | "modal_tracks") {
            keys(v, &mut k);
        }
    }
    keys(&summary["modal"][0], &mut k);
    // A tank on the ground is linearized with its anchors released, as documented.
    assert_eq!(summary["modal"][0]["ground"], "released");
    for key in k
        .iter()
        .filter(|key| !chapter.contains(&format!("\"{key}\"")))
    {
        problems.push(format!("summary field \"{key}\" is not documented"));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Documents that live outside the repository; no tracked file may name them.
#[test]
fn no_file_names_a_document_outside_the_repository() {
    let names: Vec<String> = ["CLI", "REFERENCE", "DESIGN", "ECOSYSTEM", "STYLE"]
        .iter()
        .map(|n| format!("{n}.md"))
        .collect();
    let listed = Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(repo())
        .output()
        .ok()
        .filter(|o| o.status.success());
    let files: Vec<PathBuf> = match listed {
        Some(o) => o
            .stdout
            .split(|&b| b == 0)
            .filter(|p| !p.is_empty())
            .map(|p| repo().join(String::from_utf8_lossy(p).as_ref()))
            .collect(),
        // Not a git checkout: every file but the build's and git's own.
        None => {
            fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
                for e in std::fs::read_dir(dir).unwrap() {
                    let p = e.unwrap().path();
                    let name = p.file_name().unwrap().to_string_lossy().to_string();
                    if p.is_dir() {
                        if name != "target" && name != ".git" {
                            walk(&p, out);
                        }
                    } else {
                        out.push(p);
                    }
                }
            }
            let mut out = Vec::new();
            walk(repo(), &mut out);
            out
        }
    };
    assert!(files.len() > 50, "only {} files found", files.len());
    let mut hits = Vec::new();
    for f in &files {
        let Ok(bytes) = std::fs::read(f) else {
            continue;
        };
        let text = String::from_utf8_lossy(&bytes);
        for (n, line) in text.lines().enumerate() {
            for name in names.iter().filter(|name| line.contains(name.as_str())) {
                hits.push(format!("{}:{}: names {name}", rel(f), n + 1));
            }
        }
    }
    assert!(hits.is_empty(), "{}", hits.join("\n"));
}
