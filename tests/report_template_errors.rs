//! `soller report --template`: an error in a user's template is one line that names the
//! file, the line and the undefined variable (issue 19), exit code 2.

use std::path::Path;
use std::process::Command;

fn report(template: &Path, out: &Path) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(["report", "examples/prototype.json", "--out"])
        .arg(out)
        .arg("--template")
        .arg(template)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn an_undefined_variable_is_named_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for (file, text, line, var) in [
        (
            "a.md.j2",
            "# {{ name }}\n\n{{ no_such_var }}\n",
            3,
            "no_such_var",
        ),
        (
            "b.md.j2",
            "{{ headline }}\n{{ headline.colour }}\n",
            2,
            "headline.colour",
        ),
        // Strict, not lenient: an undefined test in `if` is an error, not false.
        (
            "c.html.j2",
            "<p>{{ name }}</p>\n{% if shiny %}x{% endif %}\n",
            2,
            "shiny",
        ),
        (
            "d.md.j2",
            "{% for r in rows_that_are_not_there %}{% endfor %}\n",
            1,
            "rows_that_are_not_there",
        ),
    ] {
        let t = dir.path().join(file);
        std::fs::write(&t, text).unwrap();
        let (code, err) = report(&t, &out);
        assert_eq!(code, 2, "{file}: {err}");
        let want = format!(
            "error: template {}: line {line}: undefined value: `{var}` is undefined\n",
            t.display()
        );
        assert_eq!(err, want, "{file}");
    }
}

#[test]
fn other_template_errors_name_the_line_once() {
    let dir = tempfile::tempdir().unwrap();
    let t = dir.path().join("report.md.j2");
    std::fs::write(&t, "{{ name }}\n{{ name|no_such_filter }}\n").unwrap();
    let (code, err) = report(&t, &dir.path().join("out"));
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(": line 2: unknown filter"), "{err}");
    assert!(err.contains("no_such_filter"), "{err}");
    assert_eq!(
        err.matches("line 2").count() + err.matches(":2)").count(),
        1,
        "{err}"
    );
}
