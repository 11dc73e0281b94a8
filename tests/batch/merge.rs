//! merge: contradictions between results files are refused.

use super::batch;
use crate::util::stderr;
use std::path::Path;

#[test]
fn merge_refuses_contradictions() {
    let dir = tempfile::tempdir().unwrap();
    let header = mapf_sat::batch::row::HEADER;
    let row = |solver: &str, cost: u64| {
        format!(",s.scen,5,optimal,,standard,{solver},,solved,,{cost},{cost},,9,0.1,1,0.0,0.0,1,1,3.0,\n")
    };
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    std::fs::write(&a, format!("{header}\n{}", row("embedded", 50))).unwrap();
    std::fs::write(&b, format!("{header}\n{}", row("kissat", 51))).unwrap();
    let out = dir.path().join("all.csv");
    let o = batch(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("optimal rows disagree on the optimum: 50"), "{}", stderr(&o));
    assert!(stderr(&o).contains("is below the proven lower bound 51"), "{}", stderr(&o));
    assert!(!out.exists());
    // Two runs of the same row (same key) that disagree are refused too, not taken for a
    // duplicate of which the first is kept.
    std::fs::write(&b, format!("{header}\n{}", row("embedded", 51))).unwrap();
    let o = batch(&["merge", a.to_str().unwrap(), b.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let at = |f: &Path| format!("s.scen K=5 optimal embedded at {}:2", f.display());
    assert!(
        stderr(&o).contains(&format!(
            "optimal rows disagree on the optimum: 50 ({}); 51 ({})",
            at(&a),
            at(&b)
        )),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    // A malformed row is named with its file and line.
    std::fs::write(&b, format!("{header}\n{}", row("kissat", 50).replace("solved", "done"))).unwrap();
    let o = batch(&["merge", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("b.csv:2: status: expected solved"), "{}", stderr(&o));
}
