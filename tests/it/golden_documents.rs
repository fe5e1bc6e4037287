//! The JSON documents of the README's first command (`metrovib replay` of the bundled
//! recording) and of the default `metrovib predict ground` against the ones the program wrote
//! before its modules were reorganised (`tests/data/golden/`, written by the binary of commit
//! d22af32 with exactly these commands). The layout may change; the numbers may not: every
//! string and count must be equal, every number equal within 1e-9 relative (a moved
//! floating-point evaluation may change the last bits), and only `metrovib_version` may differ.
//! One deliberate change since: the default site is found wherever the command runs, so paths
//! inside the site are written absolute; they are compared relative to the checkout.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// Relative tolerance of a number (1e-9: far below any printed or assessed digit, far above a
/// reordered sum's rounding).
const REL_TOL: f64 = 1e-9;

fn golden(name: &str) -> Value {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/golden").join(name);
    serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap()
}

/// Runs the binary in the checkout (as the README does) and returns the JSON it wrote.
fn run_json(args: &[&str], out: &Path) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .arg("--json")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "metrovib {args:?}: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

/// A path written absolute into the checkout, as the golden documents wrote it (relative).
fn relative(s: &str) -> &str {
    s.strip_prefix(concat!(env!("CARGO_MANIFEST_DIR"), "/")).unwrap_or(s)
}

/// Every difference between `a` (now) and `b` (golden), with its JSON path.
fn diff(path: &str, a: &Value, b: &Value, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                if k == "metrovib_version" {
                    continue;
                }
                match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => diff(&format!("{path}.{k}"), u, v, out),
                    (u, v) => out.push(format!("{path}.{k}: {u:?} against {v:?}")),
                }
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                out.push(format!("{path}: {} elements against {}", x.len(), y.len()));
            }
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                diff(&format!("{path}[{i}]"), u, v, out);
            }
        }
        (Value::Number(x), Value::Number(y)) => {
            let (u, v) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if (u - v).abs() > REL_TOL * u.abs().max(v.abs()) {
                out.push(format!("{path}: {u:e} against {v:e}"));
            }
        }
        (Value::String(x), Value::String(y)) if relative(x) == y.as_str() => {}
        _ if a == b => {}
        _ => out.push(format!("{path}: {a} against {b}")),
    }
}

fn assert_same(now: &Value, golden: &Value) {
    let mut d = Vec::new();
    diff("$", now, golden, &mut d);
    assert!(d.is_empty(), "{} differences, first: {:#?}", d.len(), &d[..d.len().min(20)]);
}

#[test]
fn readme_replay_document_is_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let now = run_json(
        &["replay", "recordings/tianjin-line3-synthetic.mcap", "--no-progress"],
        &dir.path().join("replay.json"),
    );
    assert_eq!(now["sensors"][0]["events"].as_array().unwrap().len(), 16);
    assert_same(&now, &golden("replay.json"));
}

#[test]
fn default_predict_ground_document_is_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    let now = run_json(&["predict", "ground"], &dir.path().join("ground.json"));
    assert_eq!(now["scenarios"].as_array().unwrap().len(), 3);
    assert_same(&now, &golden("predict-ground.json"));
}

#[test]
fn the_comparison_sees_a_changed_number_and_a_missing_field() {
    let g: Value = serde_json::json!({"a": [1.0, 2.0], "b": "x", "metrovib_version": "0"});
    let mut d = Vec::new();
    diff(
        "$",
        &serde_json::json!({"a": [1.0, 2.0 + 1e-12], "b": "x", "metrovib_version": "1"}),
        &g,
        &mut d,
    );
    assert!(d.is_empty(), "{d:?}");
    diff("$", &serde_json::json!({"a": [1.0, 2.0001]}), &g, &mut d);
    assert_eq!(d.len(), 2, "{d:?}");
}
