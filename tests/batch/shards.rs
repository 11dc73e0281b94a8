//! Shards under GNU parallel and a Slurm job array, merged into the unsharded rows.

use super::{answers, batch, write_list};
use crate::util::{require_tool, stderr};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The shards' files merged equal the unsharded run's, and merge names missing rows.
fn check_merge(dir: &Path, list: &Path, shards: &[PathBuf]) {
    let whole = dir.join("whole.csv");
    let o = batch(&[list.to_str().unwrap(), "-o", whole.to_str().unwrap(), "-q"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let merged = dir.join("all.csv");
    let mut args: Vec<&str> = vec!["merge", "--list", list.to_str().unwrap(), "-o", merged.to_str().unwrap()];
    args.extend(shards.iter().map(|s| s.to_str().unwrap()));
    let o = batch(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(answers(&merged), answers(&whole));
    // Without the last shard, its rows are named missing (exit 1).
    let o = batch(&args[..args.len() - 1]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("missing: ") && stderr(&o).contains("list.csv:"), "{}", stderr(&o));
}

#[test]
fn three_shards_under_gnu_parallel_merge_into_the_unsharded_rows() {
    if !require_tool("parallel") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let list = write_list(dir.path());
    let o = Command::new("parallel")
        .args(["--will-cite", "--halt", "now,fail=1"])
        .arg(format!(
            "{} {} --shard {{}}/3 -o {}/shard-{{}}.csv -q",
            env!("CARGO_BIN_EXE_mapf-batch"),
            list.display(),
            dir.path().display()
        ))
        .args([":::", "1", "2", "3"])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert!(o.status.success(), "parallel: {}", stderr(&o));
    let shards: Vec<PathBuf> = (1..=3).map(|i| dir.path().join(format!("shard-{i}.csv"))).collect();
    let sizes: Vec<usize> = shards.iter().map(|s| answers(s).len()).collect();
    assert!(sizes.iter().all(|&n| n > 0), "{sizes:?}");
    check_merge(dir.path(), &list, &shards);
}

#[test]
fn a_slurm_job_array_runs_the_shards_and_a_dependent_job_merges_them() {
    // scripts/test.sh starts a one-node Slurm (scripts/slurm-local.sh) and sets
    // MAPF_SAT_SLURM=1; elsewhere the test needs a running Slurm of its own.
    if std::env::var("MAPF_SAT_SLURM").as_deref() != Ok("1") {
        assert!(std::env::var("CI").as_deref() != Ok("true"), "no Slurm: scripts/test.sh starts one");
        eprintln!("note: MAPF_SAT_SLURM is not 1 (no Slurm started by scripts/test.sh); test skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let list = write_list(dir.path());
    let d = dir.path().display();
    let batch_bin = env!("CARGO_BIN_EXE_mapf-batch");
    let sbatch = |args: &[String]| {
        let o = Command::new("sbatch").arg("--parsable").args(args).output().unwrap();
        assert!(o.status.success(), "sbatch: {}", stderr(&o));
        String::from_utf8_lossy(&o.stdout).trim().to_owned()
    };
    let array = sbatch(&[
        "--array=1-3".into(),
        format!("--output={d}/task-%a.log"),
        format!(
            "--wrap={batch_bin} {} --shard $SLURM_ARRAY_TASK_ID/3 -o {d}/shard-$SLURM_ARRAY_TASK_ID.csv",
            list.display()
        ),
    ]);
    let merged = dir.path().join("slurm-all.csv");
    let merge_job = sbatch(&[
        format!("--dependency=afterok:{array}"),
        format!("--output={d}/merge.log"),
        format!(
            "--wrap={batch_bin} merge --list {} -o {} {d}/shard-1.csv {d}/shard-2.csv {d}/shard-3.csv",
            list.display(),
            merged.display()
        ),
    ]);
    let t0 = Instant::now();
    loop {
        let q = Command::new("squeue").args(["-h", "-j", &format!("{array},{merge_job}")]).output().unwrap();
        if q.status.success() && q.stdout.is_empty() {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "Slurm jobs still queued: {}",
            String::from_utf8_lossy(&q.stdout)
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    let log = std::fs::read_to_string(dir.path().join("merge.log")).unwrap_or_default();
    assert!(merged.exists(), "the merge job wrote nothing: {log}");
    assert!(log.contains("12 rows, 0 missing"), "{log}");
    let shards: Vec<PathBuf> = (1..=3).map(|i| dir.path().join(format!("shard-{i}.csv"))).collect();
    check_merge(dir.path(), &list, &shards);
    let whole = dir.path().join("whole.csv");
    assert_eq!(answers(&merged), answers(&whole));
}
