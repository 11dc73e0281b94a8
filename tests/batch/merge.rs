//! merge: contradictions between results files are refused, an output a running batch
//! holds too; one file under two spellings is one file, and a solved row beats a limit
//! row.

use super::batch;
use crate::util::{bin, fixture, output, stderr};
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

#[test]
fn merge_refuses_an_output_a_running_batch_holds() {
    let dir = tempfile::tempdir().unwrap();
    let header = mapf_sat::batch::row::HEADER;
    let a = dir.path().join("a.csv");
    std::fs::write(&a, format!("{header}\n")).unwrap();
    let held = dir.path().join("held.csv");
    std::fs::write(&held, format!("{header}\n")).unwrap();
    let file = std::fs::File::open(&held).unwrap();
    let _lock = mapf_sat::lock::Lock::try_exclusive(file, &held).unwrap().unwrap();
    let o = output(bin("mapf-batch").arg("merge").arg(&a).arg("-o").arg(&held));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("in use by another mapf-batch run (locked)"), "{}", stderr(&o));
}

#[test]
fn merge_knows_one_file_by_any_spelling_and_keeps_the_solved_row() {
    let dir = tempfile::tempdir().unwrap();
    let header = mapf_sat::batch::row::HEADER;
    let scen = fixture("empty-8-8-random-1.scen");
    let row = |scen: &str, status: &str, cost: &str| {
        format!(",{scen},5,optimal,,standard,embedded,,{status},,{cost},{cost},,9,0.1,1,0.0,0.0,1,1,3.0,\n")
    };
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    let abs = scen.display().to_string();
    let dotted = format!("{}/./{}", scen.parent().unwrap().display(), "empty-8-8-random-1.scen");
    std::fs::write(&a, format!("{header}\n{}", row(&abs, "solved", "50"))).unwrap();
    std::fs::write(&b, format!("{header}\n{}", row(&dotted, "solved", "51"))).unwrap();
    let o = output(bin("mapf-batch").arg("merge").arg(&a).arg(&b));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("optimal rows disagree on the optimum"), "{}", stderr(&o));
    // A limit row first, the solved one later: the solved one is kept.
    let limit = format!(",{abs},5,optimal,,standard,embedded,,limit,time,,40,,,0.1,1,0.0,0.0,1,1,3.0,\n");
    std::fs::write(&a, format!("{header}\n{limit}")).unwrap();
    let out = dir.path().join("all.csv");
    let o = output(bin("mapf-batch").arg("merge").arg(&a).arg(&b).arg("-o").arg(&out));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let merged = std::fs::read_to_string(&out).unwrap();
    assert!(merged.contains(",solved,"), "{merged}");
    assert_eq!(merged.lines().count(), 2, "{merged}");
}
