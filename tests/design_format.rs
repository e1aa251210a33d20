//! The design-file format: examples, validation rules, resolution, the resolved form and the
//! JSON Schema.

use std::path::Path;

use serde_json::{Value, json};
use soller::design::{self, Lattice, Outline};

fn examples() -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v
}

fn example(name: &str) -> design::Design {
    design::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(name),
    )
    .unwrap()
}

#[test]
fn paper_examples_resolve() {
    let p = example("prototype.json");
    assert_eq!(p.name, "prototype-6mm");
    assert_eq!(
        (p.collimator.height, p.collimator.pitch, p.collimator.wall),
        (6.0, 1.6, 0.8)
    );
    // 2·atan(0.8/6) = 15.18929°; the file says 15.19° (within the 0.01° tolerance).
    assert!((p.collimator.alpha_deg - 15.189286737).abs() < 1e-8);
    assert_eq!(p.collimator.border, 2.0);
    assert_eq!(
        p.collimator.outline,
        Outline::Rectangle {
            width: 60.0,
            depth: 60.0
        }
    );
    assert_eq!(p.mesh.chord_tolerance, 0.01);

    let l = example("lithography-7p5um.json");
    assert!((l.collimator.height - 0.0075).abs() < 1e-15);
    assert!((l.collimator.alpha_deg - 15.19).abs() < 0.01);
    assert_eq!(l.collimator.border, 0.02);

    let t = example("thin-300um.json");
    assert!((t.collimator.pitch - 0.041).abs() < 1e-12);
    assert!((t.collimator.alpha_deg - 15.19).abs() < 0.01);

    let h = example("honeycomb-disc.json");
    assert_eq!(h.collimator.lattice, Lattice::Hexagonal);
    assert!(matches!(h.collimator.outline, Outline::Circle { .. }));
    assert_eq!(h.collimator.bend_radius, Some(150.0));
    // Defaults: wavelengths from the CLI, chord tolerance 10 µm.
    assert_eq!(h.optics.wavelengths, vec![450e-6, 550e-6, 650e-6]);
    assert_eq!(h.mesh.chord_tolerance, 0.01);
}

#[test]
fn resolved_json_round_trips() {
    for p in examples() {
        let d = design::load(&p).unwrap();
        let v = d.resolved_json().unwrap();
        let c = &v["collimator"];
        for k in [
            "alpha", "height", "pitch", "wall", "lattice", "border", "outline",
        ] {
            assert!(!c[k].is_null(), "{p:?}: collimator.{k} missing");
        }
        assert!(v["mesh"]["chord_tolerance"].is_string());
        assert!(v["derived"]["hole"].is_string());
        let again = design::parse_str(&v.to_string()).unwrap();
        assert_eq!(again, d, "{p:?}");
    }
    // A solved dimension (pitch from α, H, g) also round-trips bit for bit.
    let d = design::parse_str(
        r#"{"name": "s", "collimator": {"alpha": "15.19 deg", "height": "300 um", "wall": "1 um",
            "outline": {"circle": {"diameter": "3 mm"}}, "bend_radius": "-40 mm"}}"#,
    )
    .unwrap();
    let again = design::parse_str(&d.resolved_json().unwrap().to_string()).unwrap();
    assert_eq!(again, d);
    // Concave r = −40 mm shrinks α by about H·κ/2 = 0.375 %, so the hole must grow by as much
    // over the flat a = 300 µm · tan(7.595°) = 40.0019 µm.
    let a_flat = 0.3 * (15.19f64.to_radians() / 2.0).tan();
    let grow = (d.collimator.pitch - 0.001) / a_flat - 1.0;
    assert!((grow - 0.3 / 40.0 / 2.0).abs() < 2e-4, "{grow}");
    assert!(
        (d.collimator.alpha_deg - 15.19).abs() < 1e-9,
        "{}",
        d.collimator.alpha_deg
    );
}

#[test]
fn report_for_design_uses_outline_width() {
    let d = example("honeycomb-disc.json");
    let r = d.optics_report().unwrap();
    // β = W·κ = 20 mm / 150 mm rad = 7.639°.
    assert!((r.beta_deg - (20.0f64 / 150.0).to_degrees()).abs() < 1e-9);
    assert_eq!(r.inputs.width_mm, Some(20.0));
    assert_eq!(
        serde_json::to_value(&r).unwrap()["inputs"]["hole_shape"],
        json!("hexagon")
    );
}

fn base() -> Value {
    json!({
        "name": "t",
        "collimator": {
            "height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
            "outline": {"rectangle": {"width": "50 mm", "depth": "40 mm"}}
        }
    })
}

fn err(v: &Value) -> String {
    let e = design::parse_str(&v.to_string()).unwrap_err();
    assert_eq!(e.exit_code(), 2, "{e}");
    let s = e.to_string();
    assert!(!s.contains('\n'), "one line: {s}");
    s
}

#[test]
fn defaults() {
    let d = design::parse_str(&base().to_string()).unwrap();
    assert_eq!(d.collimator.lattice, Lattice::Square);
    assert_eq!(d.collimator.border, 1.0, "min(1 mm, 40 mm / 10)");
    assert_eq!(d.optics.distances, vec![30.0, 130.0]);
    let mut v = base();
    v["collimator"]["outline"] = json!({"circle": {"diameter": "5 mm"}});
    let d = design::parse_str(&v.to_string()).unwrap();
    assert_eq!(d.collimator.border, 0.5, "min(1 mm, 5 mm / 10)");
}

#[test]
fn validation_errors_name_the_field() {
    type Edit = Box<dyn Fn(&mut Value)>;
    let cases: Vec<(Edit, &[&str])> = vec![
        (
            Box::new(|v| v["colour"] = json!("red")),
            &["colour", "unknown field"],
        ),
        (
            Box::new(|v| v["collimator"]["hieght"] = json!("6 mm")),
            &["collimator.hieght"],
        ),
        (
            Box::new(|v| v["collimator"]["wall"] = json!("1.6 mm")),
            &["collimator.wall", "1.6 mm", "pitch"],
        ),
        (
            Box::new(|v| v["collimator"]["wall"] = json!("0 mm")),
            &["collimator.wall", "positive"],
        ),
        (
            Box::new(|v| v["collimator"]["height"] = json!("-6 mm")),
            &["collimator.height", "-6 mm"],
        ),
        (
            Box::new(|v| v["collimator"]["height"] = json!("6")),
            &["collimator.height", "no unit", "6 mm"],
        ),
        (
            Box::new(|v| v["collimator"]["height"] = json!(6)),
            &["collimator.height", "no unit"],
        ),
        (
            Box::new(|v| v["collimator"]["height"] = json!("6 inch")),
            &["collimator.height", "inch", "mm"],
        ),
        (
            Box::new(|v| v["collimator"]["height"] = json!("NaN mm")),
            &["collimator.height", "finite"],
        ),
        (
            Box::new(|v| v["collimator"]["pitch"] = json!("1e999 mm")),
            &["collimator.pitch", "finite"],
        ),
        (
            Box::new(|v| v["collimator"]["border"] = json!("20 mm")),
            &["collimator.border", "half"],
        ),
        (
            Box::new(|v| v["collimator"]["bend_radius"] = json!("0.3 mm")),
            &["collimator.bend_radius", "0.3 mm", "a·κ/2"],
        ),
        (
            Box::new(|v| v["collimator"]["bend_radius"] = json!("-5 mm")),
            &["collimator.bend_radius", "-5 mm"],
        ),
        (
            Box::new(|v| v["collimator"]["bend_radius"] = json!("0 mm")),
            &["collimator.bend_radius", "nonzero"],
        ),
        (
            Box::new(|v| v["collimator"]["bend_radius"] = json!("7 mm")),
            &["collimator.bend_radius", "full turn"],
        ),
        (
            Box::new(|v| v["collimator"]["alpha"] = json!("20 deg")),
            &["collimator.alpha", "15.189"],
        ),
        (
            Box::new(|v| v["collimator"]["alpha"] = json!("200 deg")),
            &["collimator.alpha", "180"],
        ),
        (
            Box::new(|v| {
                v["collimator"].as_object_mut().unwrap().remove("wall");
            }),
            &["three of alpha"],
        ),
        (
            Box::new(|v| v["collimator"]["lattice"] = json!("triangular")),
            &["collimator.lattice", "triangular"],
        ),
        (
            Box::new(|v| v["name"] = json!("../evil")),
            &["name", "../evil"],
        ),
        (Box::new(|v| v["name"] = json!("")), &["name", "empty"]),
        (Box::new(|v| v["name"] = json!("a/b")), &["name", "/"]),
        (Box::new(|v| v["name"] = json!("..")), &["name", ".."]),
        (
            Box::new(|v| v["optics"] = json!({"distances": ["5 mm"]})),
            &["optics.distances[0]", "5 mm", "height"],
        ),
        (
            Box::new(|v| v["optics"] = json!({"wavelengths": []})),
            &["optics.wavelengths"],
        ),
        (
            Box::new(|v| v["mesh"] = json!({"chord_tolerance": "0 um"})),
            &["mesh.chord_tolerance"],
        ),
        (
            Box::new(|v| v["collimator"]["outline"] = json!({"square": {"side": "1 mm"}})),
            &["collimator.outline"],
        ),
    ];
    for (edit, needles) in cases {
        let mut v = base();
        edit(&mut v);
        let e = err(&v);
        for n in needles {
            assert!(e.contains(n), "expected {n:?} in: {e}");
        }
    }
}

#[test]
fn json_syntax_error_has_line_and_column() {
    let e = design::parse_str(
        "{\n  \"name\": \"x\",\n  \"collimator\": {\"height\": \"6 mm\" \"pitch\": 1}\n}",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("line 3") && e.contains("column"), "{e}");
}

#[test]
fn all_four_given_uses_tolerance() {
    let mut v = base();
    v["collimator"]["alpha"] = json!("15.19 deg");
    assert!(design::parse_str(&v.to_string()).is_ok());
    v["collimator"]["alpha"] = json!("15.2 deg"); // 0.0107° off: refused
    assert!(design::parse_str(&v.to_string()).is_err());
    v["collimator"]["alpha"] = json!("0.26510 rad"); // 15.1891°
    assert!(design::parse_str(&v.to_string()).is_ok());
}

// --- JSON Schema -------------------------------------------------------------------------

/// A small validator for the subset of JSON Schema that `soller schema` uses.
fn validate(v: &Value, s: &Value, root: &Value) -> Result<(), String> {
    if let Some(r) = s.get("$ref").and_then(Value::as_str) {
        let name = r.strip_prefix("#/$defs/").ok_or(format!("ref {r}"))?;
        validate(v, &root["$defs"][name], root)?;
    }
    if let Some(t) = s.get("type") {
        let types: Vec<&str> = match t {
            Value::String(t) => vec![t.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => return Err("bad type".into()),
        };
        let ok = types.iter().any(|t| match *t {
            "object" => v.is_object(),
            "string" => v.is_string(),
            "array" => v.is_array(),
            "null" => v.is_null(),
            "number" => v.is_number(),
            "integer" => v.is_i64() || v.is_u64(),
            "boolean" => v.is_boolean(),
            _ => false,
        });
        if !ok {
            return Err(format!("{v} is not {types:?}"));
        }
    }
    if let (Some(min), Some(x)) = (s.get("minimum").and_then(Value::as_f64), v.as_f64())
        && x < min
    {
        return Err(format!("{x} < minimum {min}"));
    }
    if let Some(c) = s.get("const")
        && v != c
    {
        return Err(format!("{v} != {c}"));
    }
    if let (Some(p), Some(txt)) = (s.get("pattern").and_then(Value::as_str), v.as_str())
        && !regex::Regex::new(p).unwrap().is_match(txt)
    {
        return Err(format!("{txt:?} does not match {p}"));
    }
    if let Some(o) = v.as_object() {
        let props = s.get("properties").and_then(Value::as_object);
        if let Some(req) = s.get("required").and_then(Value::as_array) {
            for k in req.iter().filter_map(Value::as_str) {
                if !o.contains_key(k) {
                    return Err(format!("missing {k}"));
                }
            }
        }
        for (k, val) in o {
            match props.and_then(|p| p.get(k)) {
                Some(ps) => validate(val, ps, root).map_err(|e| format!("{k}: {e}"))?,
                None if s.get("additionalProperties") == Some(&Value::Bool(false)) => {
                    return Err(format!("unknown key {k}"));
                }
                None => {}
            }
        }
    }
    if let (Some(items), Some(a)) = (s.get("items"), v.as_array()) {
        for x in a {
            validate(x, items, root)?;
        }
    }
    if let Some(any) = s.get("anyOf").and_then(Value::as_array)
        && !any.iter().any(|x| validate(v, x, root).is_ok())
    {
        return Err(format!("{v} matches none of anyOf"));
    }
    if let Some(one) = s.get("oneOf").and_then(Value::as_array) {
        let n = one.iter().filter(|x| validate(v, x, root).is_ok()).count();
        if n != 1 {
            return Err(format!("{v} matches {n} of oneOf"));
        }
    }
    Ok(())
}

#[test]
fn schema_describes_the_format() {
    let s = design::schema().unwrap();
    // Valid JSON that re-parses, with the required keys and closed objects.
    let s: Value = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
    assert_eq!(s["required"], json!(["name", "collimator"]));
    assert_eq!(s["additionalProperties"], json!(false));
    assert_eq!(s["$defs"]["CollimatorFile"]["required"], json!(["outline"]));
    assert_eq!(
        s["$defs"]["CollimatorFile"]["additionalProperties"],
        json!(false)
    );
    assert!(
        s["$defs"]["PositiveLength"]["pattern"]
            .as_str()
            .unwrap()
            .contains("mm")
    );
    for p in examples() {
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        validate(&v, &s, &s).unwrap_or_else(|e| panic!("{p:?}: {e}"));
        // And the resolved form too.
        let r = design::load(&p).unwrap().resolved_json().unwrap();
        validate(&r, &s, &s).unwrap_or_else(|e| panic!("{p:?} resolved: {e}"));
    }
    // The schema refuses what the parser refuses.
    let mut v = base();
    v["collimator"]["colour"] = json!("red");
    assert!(validate(&v, &s, &s).is_err());
    let mut v = base();
    v["collimator"]["height"] = json!("6");
    assert!(validate(&v, &s, &s).is_err());
    let mut v = base();
    v["collimator"]["height"] = json!("800 µm");
    validate(&v, &s, &s).unwrap();
}
