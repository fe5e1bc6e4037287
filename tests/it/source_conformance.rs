//! Message-level MCAP conformance: for every `.mcap`/`.json` pair of the official suite (copied
//! to `tests/data/mcap-conformance`, MIT, foxglove/mcap), the raw-message layer used by
//! `read_recording` must produce exactly the expected `Message` records: in file order when
//! reading linearly, and stably sorted by log time when the reader chose indexed reading.

#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use metrovib::source::mcap_raw::{raw_messages, raw_messages_linear, ReadMode};
use std::path::{Path, PathBuf};

type Msg = (u16, u32, u64, u64, Vec<u8>);

fn expected(json: &Path) -> Vec<Msg> {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    let mut out = vec![];
    for rec in v["records"].as_array().unwrap() {
        if rec["type"] != "Message" {
            continue;
        }
        let mut m: Msg = (0, 0, 0, 0, vec![]);
        for f in rec["fields"].as_array().unwrap() {
            let (k, val) = (f[0].as_str().unwrap(), &f[1]);
            match k {
                "channel_id" => m.0 = val.as_str().unwrap().parse().unwrap(),
                "sequence" => m.1 = val.as_str().unwrap().parse().unwrap(),
                "log_time" => m.2 = val.as_str().unwrap().parse().unwrap(),
                "publish_time" => m.3 = val.as_str().unwrap().parse().unwrap(),
                "data" => {
                    m.4 = val
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|b| b.as_str().unwrap().parse().unwrap())
                        .collect()
                }
                other => panic!("unexpected Message field {other} in {}", json.display()),
            }
        }
        out.push(m);
    }
    out
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v = vec![];
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(files(&p));
        } else if p.extension().is_some_and(|x| x == "mcap") {
            v.push(p);
        }
    }
    v.sort();
    v
}

#[test]
fn conformance_messages() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/mcap-conformance");
    let all = files(&dir);
    assert!(all.len() >= 400, "expected the 416 conformance files, found {}", all.len());
    let (mut passed, mut failed, mut indexed) = (0, 0, 0);
    for mcap in &all {
        let bytes = std::fs::read(mcap).unwrap();
        let want = expected(&mcap.with_extension("json"));
        let got = |r: &metrovib::source::mcap_raw::RawRead| -> Vec<Msg> {
            r.messages
                .iter()
                .map(|m| (m.channel_id, m.sequence, m.log_time, m.publish_time, m.data.clone()))
                .collect()
        };
        let lin = raw_messages_linear(&bytes);
        let auto = raw_messages(&bytes);
        let mut want_sorted = want.clone();
        let auto_want = if auto.mode == ReadMode::Indexed {
            indexed += 1;
            want_sorted.sort_by_key(|m| m.2);
            &want_sorted
        } else {
            &want
        };
        let name = mcap.file_name().unwrap().to_string_lossy();
        let mut ok = true;
        if got(&lin) != want || !lin.errors.is_empty() {
            eprintln!("FAIL linear {name}: errors {:?}", lin.errors);
            ok = false;
        }
        if got(&auto) != *auto_want || !auto.errors.is_empty() {
            eprintln!("FAIL auto ({:?}) {name}: errors {:?}", auto.mode, auto.errors);
            ok = false;
        }
        // Files whose name says the summary has chunk indexes and channels must be read indexed.
        let has = |f: &str| name.trim_end_matches(".mcap").split('-').any(|p| p == f);
        if has("chx")
            && has("rch")
            && has("rsh")
            && !want.is_empty()
            && auto.mode != ReadMode::Indexed
        {
            eprintln!("FAIL {name}: expected indexed reading, got {:?}", auto.mode);
            ok = false;
        }
        if ok {
            passed += 1;
        } else {
            failed += 1;
        }
    }
    eprintln!("indexed reading used on {indexed} files");
    println!("{passed} passed, {failed} failed");
    assert_eq!(failed, 0);
    assert!(indexed > 0);
}
