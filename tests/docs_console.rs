//! The console samples of README.md and docs/*.md, run against the built `soller` binary with
//! `trycmd`, so that they cannot drift from what the program prints (issue 19); and the
//! `--help` texts that list formats, presets and exit codes, checked against the code.
//!
//! Every ```` ```console ```` block is a trycmd case: `$ ` lines are commands (run from the
//! repository root, as a reader would), the lines after them the expected stdout + stderr,
//! `? N` the exit code when not 0; `...` on its own line stands for any lines and `[..]` for
//! any text within a line (timings, byte counts). A block that builds must build in the same
//! block what it then reads. Other blocks (`sh`, `text`, `json`, bare usage synopses) are not
//! run: each Markdown file is copied to `target/docs-console/` with every line outside its
//! console blocks blanked, so that trycmd's line numbers are the source's. (`TRYCMD=overwrite`
//! would therefore rewrite those copies, not the docs.)

use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The Markdown files whose console samples are tested.
fn markdown_files() -> Vec<PathBuf> {
    let mut v = vec![Path::new(ROOT).join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    v.extend(docs);
    v
}

/// `text` with every line outside its ```` ```console ```` blocks blank (line numbers kept),
/// and the number of console blocks. trycmd drops the newline before a closing fence (a
/// sample ends without one unless a blank line precedes the fence), so each closing fence
/// moves one line down, onto the line after it, which is outside the block and blank here.
fn console_only(text: &str) -> (String, usize) {
    let mut out = String::new();
    let mut fence: Option<(String, bool)> = None; // (fence, is console)
    let mut blocks = 0;
    let mut pending_close: Option<String> = None;
    for line in text.lines() {
        if let Some(f) = pending_close.take() {
            let opens = line.trim_start().starts_with("```");
            if opens {
                // No free line: close here (the sample then needs its own blank line).
                out += &f;
                out.push('\n');
            } else {
                out += &f;
                out.push('\n');
                continue;
            }
        }
        let trimmed = line.trim_start();
        let ticks = trimmed.chars().take_while(|&c| c == '`').count();
        let keep = match &fence {
            None if ticks >= 3 => {
                let info = trimmed[ticks..].trim();
                let console = info.split(',').next() == Some("console")
                    && !info.split(',').any(|i| i == "ignore");
                blocks += usize::from(console);
                fence = Some((trimmed[..ticks].to_string(), console));
                console
            }
            None => false,
            Some((f, console)) => {
                let console = *console;
                if trimmed.starts_with(f.as_str()) && trimmed[f.len()..].trim().is_empty() {
                    if console {
                        pending_close = Some(f.clone());
                        fence = None;
                        out.push('\n');
                        continue;
                    }
                    fence = None;
                }
                console
            }
        };
        if keep {
            out += line;
        }
        out.push('\n');
    }
    if let Some(f) = pending_close {
        out += &f;
        out.push('\n');
    }
    (out, blocks)
}

/// Writes the console-only copies under `target/docs-console/`; returns them and the block
/// count.
fn console_copies() -> (Vec<PathBuf>, usize) {
    let dir = Path::new(ROOT).join("target/docs-console");
    let mut copies = Vec::new();
    let mut total = 0;
    for md in markdown_files() {
        let text = std::fs::read_to_string(&md).unwrap();
        let (only, blocks) = console_only(&text);
        if blocks == 0 {
            continue;
        }
        total += blocks;
        let rel = md.strip_prefix(ROOT).unwrap();
        let copy = dir.join(rel);
        std::fs::create_dir_all(copy.parent().unwrap()).unwrap();
        std::fs::write(&copy, only).unwrap();
        copies.push(copy);
    }
    (copies, total)
}

#[test]
fn console_samples_match_the_binary() {
    let (copies, blocks) = console_copies();
    // README: the session and the bad-input sample; docs/optics-session.md: the override.
    assert!(blocks >= 3, "only {blocks} console blocks found");
    assert!(
        copies.iter().any(|c| c.ends_with("README.md")),
        "{copies:?}"
    );
    // The harness can fail: a sample that differs from the output by one digit.
    let canary = Path::new(ROOT).join("target/docs-console/canary/drifted.md");
    std::fs::create_dir_all(canary.parent().unwrap()).unwrap();
    std::fs::write(
        &canary,
        "```console\n$ soller optics --height \"6 mm\" --pitch \"1.6 mm\" --wall \"0.8 mm\"\n\
         H = 6 mm, w = 1.6 mm, g = 800 µm, a = w − g = 801 µm; flat; square holes, square lattice\n\
         ...\n```\n",
    )
    .unwrap();
    println!("docs_console: the canary drifted.md below is meant to fail");
    let drifted = std::panic::catch_unwind(|| {
        trycmd::TestCases::new()
            .register_bin("soller", PathBuf::from(env!("CARGO_BIN_EXE_soller")))
            .case(&canary)
            .run();
    });
    assert!(drifted.is_err(), "a drifted sample passed");

    let cases = trycmd::TestCases::new();
    cases
        .register_bin("soller", PathBuf::from(env!("CARGO_BIN_EXE_soller")))
        .timeout(std::time::Duration::from_secs(300));
    for c in &copies {
        cases.case(c);
    }
    cases.run();
}

#[test]
fn console_only_keeps_console_blocks_and_line_numbers() {
    let text = "# t\n```\nsoller x\n```\n```console\n$ soller a\nout\n```\n\n```sh\n$ b\n```\n\
                ````console,ignore\n$ c\n````\n```console\n$ soller d\n```";
    let (only, blocks) = console_only(text);
    assert_eq!(blocks, 2);
    assert_eq!(
        only,
        "\n\n\n\n```console\n$ soller a\nout\n\n```\n\n\n\n\n\n\n```console\n$ soller d\n\n```\n"
    );
    assert_eq!(only.lines().count(), text.lines().count() + 1);
}

fn help(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .env("COLUMNS", "400")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{args:?}");
    // Join clap's wrapped lines.
    String::from_utf8(o.stdout)
        .unwrap()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

#[test]
fn help_lists_what_the_code_accepts() {
    let top = help(&["--help"]);
    assert!(top.contains("STL, GLB, 3MF, STEP, GDSII, GWL"), "{top}");
    assert!(top.contains("(STL, GLB, 3MF, OBJ or PLY)"), "{top}");
    for code in [
        "Exit codes:",
        "0 success",
        "1 a check failed",
        "2 bad input",
        "130 interrupted",
    ] {
        assert!(top.contains(code), "{code}: {top}");
    }

    let check = help(&["check", "--help"]);
    assert!(check.contains("3MF, OBJ or PLY"), "{check}");

    // Every format `--format` accepts, as its error message lists them.
    let o = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args([
            "build",
            "examples/prototype.json",
            "--format",
            "nope",
            "--dry-run",
        ])
        .current_dir(ROOT)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    let list = err.split("list of: ").nth(1).unwrap().trim();
    let build = help(&["build", "--help"]);
    let format = build.split("--format <FORMAT>").nth(1).unwrap();
    for f in list.split(", ") {
        assert!(format.contains(&format!(" {f}")), "{f} missing: {format}");
    }

    let solve = help(&["solve", "--help"]);
    let process = solve.split("--process <NAME>").nth(1).unwrap();
    let listed = process
        .split('(')
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap();
    assert_eq!(listed, soller::fab::PRESET_NAMES, "{process}");
}
