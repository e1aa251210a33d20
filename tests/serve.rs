//! The studio's server (`soller serve`), spawned as the README says and driven over HTTP:
//! every endpoint against the library's own commands, every refusal of docs/studio.md, jobs
//! with progress events, cancel and interrupt (no `.part` left), and a load of 400
//! evaluations from 16 clients.

#[path = "support/studio.rs"]
mod studio;

use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use studio::{Server, part_files, prototype, raw, root, wait_job};

/// A plate large enough that its build runs for many seconds (≈ 10⁵ holes, 10⁸ bytes of
/// STL): what the cancel and interrupt tests stop half-way.
fn slow_design() -> Value {
    json!({
        "name": "slow",
        "collimator": {
            "height": "2 mm", "pitch": "0.3 mm", "wall": "0.1 mm",
            "outline": {"rectangle": {"width": "100 mm", "depth": "100 mm"}}
        }
    })
}

fn start_job(s: &Server, body: Value) -> String {
    let r = s.post_json("/api/jobs", &body);
    assert_eq!(r.status, 201, "{}", r.text());
    r.json()["id"].as_str().unwrap().to_string()
}

/// Waits until the job's command is writing: it has announced a stage and a `.part` file
/// exists in its folder.
fn wait_for_stage(s: &Server, id: &str) {
    let t = Instant::now();
    let dir = s.out_dir().join(format!("job-{id}"));
    loop {
        let st = s.request("GET", &format!("/api/jobs/{id}"), None).json();
        if !st["stages"].as_array().unwrap().is_empty() && !part_files(&dir).is_empty() {
            return;
        }
        assert_eq!(st["state"], "running", "{st}");
        assert!(t.elapsed() < Duration::from_secs(120), "no stage: {st}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn evaluate_preview_psf_answer_as_the_commands_do() {
    let s = Server::start(&[]);
    let h = s.request("GET", "/api/health", None);
    assert_eq!((h.status, h.json()["status"].clone()), (200, json!("ok")));

    let ev = s.post_json("/api/evaluate", &json!({"design": prototype()}));
    assert_eq!(ev.status, 200, "{}", ev.text());
    let ev = ev.json();
    // The optics are `soller optics --design F --json`, value for value.
    let cli = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(["optics", "--json", "--design"])
        .arg(root().join("examples/prototype.json"))
        .output()
        .unwrap();
    let cli: Value = serde_json::from_slice(&cli.stdout).unwrap();
    assert_eq!(ev["optics"], cli);
    // Eq. 1, derived here: α = 2·atan(a/H), a = 1.6 − 0.8 mm, H = 6 mm.
    let alpha = 2.0 * (0.8f64 / 6.0).atan().to_degrees();
    assert!((ev["optics"]["alpha_deg"].as_f64().unwrap() - alpha).abs() < 1e-9);
    assert!(ev["sentence"].as_str().unwrap().starts_with("PASS: "));

    // Preview: a GLB of the whole plate, its triangle count as its index accessor says.
    let p = s.post_json("/api/preview", &json!({"design": prototype()}));
    assert_eq!(p.status, 200, "{}", p.text());
    assert_eq!(&p.body[..4], b"glTF");
    assert_eq!(p.header("x-soller-preview"), Some("whole"));
    let json_len = u32::from_le_bytes(p.body[12..16].try_into().unwrap()) as usize;
    let gltf: Value = serde_json::from_slice(&p.body[20..20 + json_len]).unwrap();
    let prim = &gltf["meshes"][0]["primitives"][0];
    let idx = gltf["accessors"][prim["indices"].as_u64().unwrap() as usize]["count"]
        .as_u64()
        .unwrap();
    let tri: u64 = p.header("x-soller-triangles").unwrap().parse().unwrap();
    assert_eq!(idx, 3 * tri);
    // 35 × 35 holes of the 60 mm plate: (60 − 2·2 − 0.8)/1.6 + 1 = 35 per axis.
    assert!(p.header("x-soller-note").unwrap().contains("1225 holes"));
    // A plate over the triangle budget: a region, which says so.
    let big = json!({"design": {"name": "big", "collimator": {
        "height": "1 mm", "pitch": "0.2 mm", "wall": "0.1 mm",
        "outline": {"rectangle": {"width": "300 mm", "depth": "300 mm"}}}}});
    let r = s.post_json("/api/preview", &big);
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(r.header("x-soller-preview"), Some("region"));
    assert!(
        r.header("x-soller-note")
            .unwrap()
            .starts_with("representative region")
    );

    // PSF: a PNG of the asked size and the stats of `soller psf`.
    let r = s.post_json("/api/psf", &json!({"design": prototype(), "pixels": 65}));
    assert_eq!(r.status, 200, "{}", r.text());
    let v = r.json();
    use base64::Engine;
    let png = base64::engine::general_purpose::STANDARD
        .decode(v["png_base64"].as_str().unwrap())
        .unwrap();
    assert_eq!(&png[1..4], b"PNG");
    assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 65);
    assert_eq!(v["stats"]["distance_mm"], 30.0);
    assert!((v["stats"]["alpha_deg"].as_f64().unwrap() - alpha).abs() < 1e-9);
}

#[test]
fn a_build_job_streams_progress_and_serves_only_its_manifest() {
    let s = Server::start(&[]);
    let id = start_job(
        &s,
        json!({"kind": "build", "design": prototype(), "options": {"formats": "stl", "report": false}}),
    );
    let events = wait_job(&s, &id);
    assert!(events.contains("event: status"), "{events}");
    assert!(events.contains("writing collimator.stl"), "{events}");
    let end = events
        .split("event: end\ndata: ")
        .nth(1)
        .unwrap_or_else(|| panic!("{events}"));
    let end: Value = serde_json::from_str(end.lines().next().unwrap()).unwrap();
    assert_eq!(end["state"], "done", "{end}");
    let files: Vec<&str> = end["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert_eq!(files, ["collimator.stl", "design.json", "summary.json"]);
    let st = s.request("GET", &format!("/api/jobs/{id}"), None).json();
    assert_eq!(st, end);

    // The STL is the file on disk; the verdicts are the evaluation's.
    let stl = s.request("GET", &format!("/api/jobs/{id}/files/collimator.stl"), None);
    assert_eq!(stl.status, 200);
    let on_disk = std::fs::read(s.out_dir().join(format!("job-{id}/collimator.stl"))).unwrap();
    assert!(stl.body == on_disk);
    // Binary STL: 80-byte header, u32 count, 50 bytes per triangle.
    let n = u32::from_le_bytes(stl.body[80..84].try_into().unwrap()) as usize;
    assert_eq!(stl.body.len(), 84 + 50 * n);
    let summary = s
        .request("GET", &format!("/api/jobs/{id}/files/summary.json"), None)
        .json();
    let ev = s
        .post_json("/api/evaluate", &json!({"design": prototype()}))
        .json();
    assert_eq!(summary["verdicts"], ev["verdicts"]);
    assert_eq!(summary["triangles"].as_u64().unwrap() as usize, n);

    // Anything not in the manifest is a 404, traversal or not.
    for bad in [
        "collimator.glb",
        "../job-1.design.json",
        "..%2Fjob-1.design.json",
        "%2e%2e/%2e%2e/Cargo.toml",
        "/etc/passwd",
        "./summary.json",
    ] {
        let r = s.request("GET", &format!("/api/jobs/{id}/files/{bad}"), None);
        assert_eq!(r.status, 404, "{bad}: {}", r.text());
    }
    for bad in [
        "/api/jobs/999",
        "/api/jobs/x/events",
        "/api/jobs/../jobs/1",
        "/assets/../Cargo.toml",
        "/assets/vendor/three/../../../Cargo.toml",
        "/assets/nothing.js",
        "/etc/passwd",
    ] {
        let r = s.request("GET", bad, None);
        assert_eq!(r.status, 404, "{bad}: {}", r.text());
    }
}

#[test]
fn refusals() {
    let s = Server::start(&[]);
    let host = format!("127.0.0.1:{}", s.port);
    let hdr = |pairs: &[(&str, &str)]| -> Vec<(String, String)> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    };
    let body = json!({"design": prototype()}).to_string();
    let post = |h: &[(&str, &str)], b: &[u8]| raw(s.port, "POST", "/api/evaluate", &hdr(h), b);
    let json_ct = ("Content-Type", "application/json");
    // DNS rebinding: a Host that is not ours.
    for bad in ["evil.example", "evil.example:80", "127.0.0.1:1", ""] {
        let r = raw(s.port, "GET", "/api/health", &hdr(&[("Host", bad)]), b"");
        assert_eq!(r.status, 421, "{bad}");
    }
    let ok = raw(
        s.port,
        "GET",
        "/",
        &hdr(&[("Host", &format!("localhost:{}", s.port))]),
        b"",
    );
    assert_eq!(ok.status, 200);
    assert!(ok.text().contains("<title>soller studio</title>"));
    // Cross-origin POST.
    let r = post(
        &[("Host", &host), json_ct, ("Origin", "http://evil.example")],
        body.as_bytes(),
    );
    assert_eq!(r.status, 403, "{}", r.text());
    let own = format!("http://{host}");
    let r = post(
        &[("Host", &host), json_ct, ("Origin", &own)],
        body.as_bytes(),
    );
    assert_eq!(r.status, 200, "{}", r.text());
    // Not JSON by its Content-Type.
    for ct in [
        "text/plain",
        "application/x-www-form-urlencoded",
        "multipart/form-data",
    ] {
        let r = post(&[("Host", &host), ("Content-Type", ct)], body.as_bytes());
        assert_eq!(r.status, 415, "{ct}");
    }
    let r = post(&[("Host", &host)], body.as_bytes());
    assert_eq!(r.status, 415);
    // Over 1 MiB.
    let huge = format!(r#"{{"design": {{"name": "{}"}}}}"#, "x".repeat(1 << 20));
    let r = post(&[("Host", &host), json_ct], huge.as_bytes());
    assert_eq!(r.status, 413);
    // Malformed JSON: 400, and the server keeps serving.
    for bad in [
        "{bad",
        "",
        "[]",
        "{\"design\": 3}",
        "{\"design\": {}, \"x\": 1}",
    ] {
        let r = post(&[("Host", &host), json_ct], bad.as_bytes());
        assert_eq!(r.status, 400, "{bad}: {}", r.text());
        assert!(r.json()["error"].as_str().unwrap().lines().count() == 1);
    }
    assert_eq!(s.request("GET", "/api/health", None).status, 200);
    // Bad input: the CLI's one line, naming the field, value and limit.
    let mut d = prototype();
    d["collimator"]["wall"] = json!("1.6 mm");
    d["collimator"]["alpha"] = Value::Null;
    let r = s.post_json("/api/evaluate", &json!({"design": d}));
    assert_eq!(r.status, 400);
    let e = r.json()["error"].as_str().unwrap().to_string();
    assert!(e.contains("collimator.wall") && e.contains("1.6 mm"), "{e}");
    let mut d = prototype();
    d["collimator"]["height"] = json!("6 parsecs");
    let e = s.post_json("/api/psf", &json!({"design": d})).json()["error"].clone();
    assert!(e.as_str().unwrap().contains("collimator.height"), "{e}");
    let r = s.post_json(
        "/api/jobs",
        &json!({"kind": "build", "design": prototype(), "options": {"formats": "stl,obj"}}),
    );
    assert_eq!(r.status, 400);
    assert!(
        r.json()["error"].as_str().unwrap().contains("--format"),
        "{}",
        r.text()
    );
    let r = s.post_json("/api/jobs", &json!({"kind": "bake", "design": prototype()}));
    assert_eq!(r.status, 400, "{}", r.text());
    let r = s.post_json(
        "/api/jobs",
        &json!({"kind": "explore", "design": prototype()}),
    );
    assert_eq!(r.status, 400);
    assert!(r.json()["error"].as_str().unwrap().contains("options.vary"));
    assert_eq!(s.request("GET", "/api/health", None).status, 200);
}

#[test]
fn two_jobs_at_once_then_429_and_cancel_leaves_no_part_file() {
    let s = Server::start(&[]);
    let job = json!({"kind": "build", "design": slow_design(), "options": {"formats": "stl", "report": false}});
    let a = start_job(&s, job.clone());
    let b = start_job(&s, job.clone());
    let r = s.post_json("/api/jobs", &job);
    assert_eq!(r.status, 429, "{}", r.text());
    assert_eq!(r.header("retry-after"), Some("5"));
    wait_for_stage(&s, &a);
    for id in [&a, &b] {
        let r = s.request("DELETE", &format!("/api/jobs/{id}"), None);
        assert_eq!(r.status, 200, "{}", r.text());
        assert_eq!(r.json()["state"], "cancelled", "{}", r.text());
        let ev = wait_job(&s, id);
        assert!(ev.contains("\"state\":\"cancelled\""), "{ev}");
    }
    assert_eq!(part_files(s.out_dir()), Vec::<std::path::PathBuf>::new());
    assert!(!s.out_dir().join(format!("job-{a}/collimator.stl")).exists());
    // The slots are free again.
    let c = start_job(
        &s,
        json!({"kind": "build", "design": prototype(), "options": {"formats": "stl", "report": false}}),
    );
    assert!(wait_job(&s, &c).contains("\"state\":\"done\""));
}

#[test]
fn sigint_and_sigterm_stop_the_server_and_its_jobs_without_part_files() {
    for (signal, code) in [(libc::SIGTERM, 143), (libc::SIGINT, 130)] {
        let mut s = Server::start(&[]);
        let id = start_job(
            &s,
            json!({"kind": "build", "design": slow_design(), "options": {"formats": "stl", "report": false}}),
        );
        wait_for_stage(&s, &id);
        let t = Instant::now();
        s.signal(signal);
        let status = loop {
            if let Some(st) = s.child.try_wait().unwrap() {
                break st;
            }
            assert!(t.elapsed() < Duration::from_secs(8), "still running");
            std::thread::sleep(Duration::from_millis(20));
        };
        assert_eq!(status.code(), Some(code));
        assert_eq!(part_files(s.out_dir()), Vec::<std::path::PathBuf>::new());
        assert!(
            !s.out_dir()
                .join(format!("job-{id}/collimator.stl"))
                .exists()
        );
    }
}

#[test]
fn a_token_is_required_off_loopback_and_checked_on() {
    let out = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(["serve", "--host", "0.0.0.0", "--port", "0"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--host") && err.contains("--token"), "{err}");

    // A design that does not resolve is refused before listening, as any command refuses it.
    let bad = tempfile::NamedTempFile::new().unwrap();
    let mut d = prototype();
    d["collimator"]["wall"] = json!("2 mm");
    std::fs::write(bad.path(), d.to_string()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(["serve", "--port", "0"])
        .arg(bad.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("collimator.wall"), "{err}");
    assert!(out.stdout.is_empty());

    let s = Server::start(&["--token", "s3cret"]);
    let host = ("Host".to_string(), format!("127.0.0.1:{}", s.port));
    let r = raw(
        s.port,
        "GET",
        "/api/health",
        std::slice::from_ref(&host),
        b"",
    );
    assert_eq!(r.status, 401);
    let wrong = ("Authorization".to_string(), "Bearer s3cre".to_string());
    assert_eq!(
        raw(s.port, "GET", "/api/health", &[host.clone(), wrong], b"").status,
        401
    );
    let right = ("Authorization".to_string(), "Bearer s3cret".to_string());
    assert_eq!(
        raw(s.port, "GET", "/api/health", &[host.clone(), right], b"").status,
        200
    );
    // The page itself is public: it reads the token from its #token= fragment.
    assert_eq!(raw(s.port, "GET", "/", &[host], b"").status, 200);
}

#[test]
fn load_400_evaluations_from_16_clients() {
    let s = Server::start(&[]);
    let port = s.port;
    let body = json!({"design": prototype()}).to_string();
    let want = s
        .post_json("/api/evaluate", &json!({"design": prototype()}))
        .body;
    let t = Instant::now();
    let threads: Vec<_> = (0..16)
        .map(|_| {
            let body = body.clone();
            let want = want.clone();
            std::thread::spawn(move || {
                let h = [
                    ("Host".to_string(), format!("127.0.0.1:{port}")),
                    ("Content-Type".to_string(), "application/json".to_string()),
                ];
                (0..25)
                    .map(|_| {
                        let t = Instant::now();
                        let r = raw(port, "POST", "/api/evaluate", &h, body.as_bytes());
                        (r.status == 200 && r.body == want, t.elapsed())
                    })
                    .collect::<Vec<_>>()
            })
        })
        .collect();
    let mut all: Vec<(bool, Duration)> = threads
        .into_iter()
        .flat_map(|t| t.join().unwrap())
        .collect();
    let wall = t.elapsed();
    let errors = all.iter().filter(|(ok, _)| !ok).count();
    assert_eq!((all.len(), errors), (400, 0));
    all.sort_by_key(|(_, d)| *d);
    let ms = |i: usize| all[i].1.as_secs_f64() * 1e3;
    // What a script would otherwise run, in the same run: one `soller optics --json` process
    // per evaluation, one at a time.
    let mut cli: Vec<Duration> = (0..20)
        .map(|_| {
            let t = Instant::now();
            let o = Command::new(env!("CARGO_BIN_EXE_soller"))
                .args(["optics", "--json", "--design"])
                .arg(root().join("examples/prototype.json"))
                .output()
                .unwrap();
            assert!(o.status.success());
            t.elapsed()
        })
        .collect();
    cli.sort();
    let mut one: Vec<Duration> = (0..20)
        .map(|_| {
            let t = Instant::now();
            assert_eq!(
                s.request("POST", "/api/evaluate", Some(body.as_bytes()))
                    .status,
                200
            );
            t.elapsed()
        })
        .collect();
    one.sort();
    let build = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    println!(
        "studio load: 400 evaluations from 16 clients in {:.2} s, 0 errors; latency p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms; one client alone: median {:.2} ms; `soller optics --json` per process: median {:.2} ms ({build} build)",
        wall.as_secs_f64(),
        ms(199),
        ms(395),
        ms(399),
        one[10].as_secs_f64() * 1e3,
        cli[10].as_secs_f64() * 1e3,
    );
}

#[test]
fn camera_and_explore_jobs_write_what_their_commands_write() {
    let s = Server::start(&[]);
    let lc: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("examples/lc-camera.json")).unwrap(),
    )
    .unwrap();
    let cam = start_job(
        &s,
        json!({"kind": "camera", "design": lc, "options": {"train": 200, "pixels": 12}}),
    );
    let ex = start_job(
        &s,
        json!({"kind": "explore", "design": prototype(), "options": {"vary": ["height=3 mm:9 mm:4"]}}),
    );
    // The same commands, run here.
    let tmp = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_soller"))
            .args(args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let out = tmp.path().display().to_string();
    run(&[
        "camera",
        &root().join("examples/lc-camera.json").display().to_string(),
        &format!("--out={out}/cam"),
        "--train=200",
        "--pixels=12",
    ]);
    run(&[
        "explore",
        &root().join("examples/prototype.json").display().to_string(),
        &format!("--out={out}/ex"),
        "--vary=height=3 mm:9 mm:4",
    ]);
    for (id, file, mine) in [
        (
            &cam,
            "camera/camera.json",
            tmp.path().join("cam/camera/camera.json"),
        ),
        (&ex, "explore.json", tmp.path().join("ex/explore.json")),
    ] {
        let ev = wait_job(&s, id);
        assert!(ev.contains("\"state\":\"done\""), "{ev}");
        let r = s.request("GET", &format!("/api/jobs/{id}/files/{file}"), None);
        assert_eq!(r.status, 200, "{file}: {}", r.text());
        assert!(
            r.body == std::fs::read(&mine).unwrap(),
            "{file} differs from the command's"
        );
    }
    // A camera job on a design without an `lc` section fails with the command's message.
    let bad = start_job(&s, json!({"kind": "camera", "design": prototype()}));
    let ev = wait_job(&s, &bad);
    assert!(ev.contains("\"state\":\"failed\""), "{ev}");
    assert!(ev.contains("lc"), "{ev}");
}

#[test]
fn open_hands_the_url_to_the_desktop_opener() {
    use std::os::unix::fs::PermissionsExt;
    let bin = tempfile::tempdir().unwrap();
    let seen = bin.path().join("opened");
    let opener = bin.path().join(if cfg!(target_os = "macos") {
        "open"
    } else {
        "xdg-open"
    });
    std::fs::write(
        &opener,
        format!("#!/bin/sh\necho \"$1\" > {}\n", seen.display()),
    )
    .unwrap();
    std::fs::set_permissions(&opener, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!(
        "{}:{}",
        bin.path().display(),
        std::env::var("PATH").unwrap()
    );
    let s = Server::start_env(&["--open"], &[("PATH", path)]);
    let t = Instant::now();
    while !seen.exists() || std::fs::read_to_string(&seen).unwrap().is_empty() {
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "the opener was not run"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(std::fs::read_to_string(&seen).unwrap().trim(), s.url);
}
