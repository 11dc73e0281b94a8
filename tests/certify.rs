//! `mapf-drive --certify`: certified runs with kissat and cadical checked by rate,
//! tampered proofs caught, the embedded solver and a missing checker reported, and
//! the checker's verdicts on good and damaged proofs directly.

use crate::util::{bin, require_solver, run};
use mapf_sat::certify::{Checker, Verdict};
use mapf_sat::Limits;
use serde_json::Value;
use std::path::Path;

/// random-32-32-10-random-1 with 50 agents: Delta 0..4 are UNSAT, Delta 5 SAT.
const SCEN: &str = "fixtures/random-32-32-10-random-1.scen";

struct Drive {
    code: i32,
    stderr: String,
    plan: Option<Value>,
}

/// Runs mapf-drive --certify on `agents` agents of SCEN with `solver` and `extra` flags.
fn certify(solver: &str, agents: &str, extra: &[&str]) -> Drive {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.json");
    let mut cmd = bin("mapf-drive");
    cmd.args(["--scen", SCEN, "--agents", agents, "--solver", solver, "--certify", "-o"])
        .arg(&plan)
        .args(extra);
    let out = run(&mut cmd, b"");
    let plan = std::fs::read_to_string(&plan).ok().map(|t| serde_json::from_str(&t).expect("plan JSON"));
    Drive {
        code: out.status.code().unwrap_or(-1),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        plan,
    }
}

/// Returns the UNSAT iterations of a plan.
fn unsat(plan: &Value) -> Vec<&Value> {
    plan["iterations"].as_array().unwrap().iter().filter(|it| it["answer"] == "UNSAT").collect()
}

/// Returns the iterations of a plan whose refutation was to be checked.
fn checked(plan: &Value) -> Vec<&Value> {
    plan["iterations"].as_array().unwrap().iter().filter(|it| it.get("certified").is_some()).collect()
}

/// Runs mapf-validate on `plan` (written back to a file): the certificate fields read.
fn validates(plan: &Value, agents: &str) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("plan.json");
    std::fs::write(&path, serde_json::to_string_pretty(plan).unwrap()).unwrap();
    let out = run(bin("mapf-validate").args(["--scen", SCEN, "--agents", agents]).arg(&path), b"");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// Certifies K = 50 (optimum at Delta 5) with `solver` and `--jobs jobs` in the classic
/// loop: all five UNSAT iterations, one at a time or side by side.
fn certified_with(solver: &str, jobs: &str) {
    if !require_solver(solver) || !require_solver("rate") {
        return;
    }
    let d = certify(solver, "50", &["--jobs", jobs, "--engine", "classic"]);
    assert_eq!(d.code, 0, "{}", d.stderr);
    let plan = d.plan.unwrap();
    assert_eq!(plan["certified"], true);
    let unsat = unsat(&plan);
    assert_eq!(unsat, checked(&plan));
    let deltas: Vec<u64> = unsat.iter().map(|it| it["delta"].as_u64().unwrap()).collect();
    assert_eq!(deltas, [0, 1, 2, 3, 4], "--jobs {jobs}");
    for it in &unsat {
        assert_eq!(it["certified"], true, "{it}");
        assert_eq!(it["certificate"]["verdict"], "s VERIFIED", "{it}");
        assert!(it["certificate"]["checker"].as_str().unwrap().starts_with("rate"), "{it}");
        assert!(it["certificate"]["proof_bytes"].as_u64().unwrap() > 0, "{it}");
    }
    let sat = plan["iterations"].as_array().unwrap().last().unwrap();
    assert_eq!(sat["answer"], "SAT");
    assert!(sat.get("certified").is_none(), "a SAT iteration needs no refutation: {sat}");
    let line = format!("lower bound 1118 certified: {} UNSAT iteration(s)", unsat.len());
    assert!(d.stderr.contains(&line), "{}", d.stderr);
    validates(&plan, "50");
}

#[test]
fn certified_with_kissat() {
    certified_with("kissat", "1");
    certified_with("kissat", "2");
}

#[test]
fn certified_with_cadical() {
    certified_with("cadical", "1");
    certified_with("cadical", "2");
}

/// The default engine runs in process only, so its one refutation comes from the one
/// embedded solver that writes proofs.
#[cfg(feature = "cadical")]
#[test]
fn the_default_engine_certifies_one_refutation() {
    if !require_solver("rate") {
        return;
    }
    let d = certify("embedded-cadical", "50", &[]);
    assert_eq!(d.code, 0, "{}", d.stderr);
    let plan = d.plan.unwrap();
    assert_eq!((plan["certified"].clone(), plan["lower_bound"].clone()), (true.into(), 1118.into()));
    let its = plan["iterations"].as_array().unwrap();
    let last = its.last().unwrap();
    assert_eq!(checked(&plan), [last], "only the refutation is checked");
    assert_eq!((last["answer"].as_str(), last["delta"].as_u64()), (Some("UNSAT"), Some(4)), "{last}");
    assert_eq!(last["certificate"]["verdict"], "s VERIFIED", "{last}");
    assert!(its.iter().any(|it| it.get("agents").is_some()), "the engine's iterations come first");
    assert!(d.stderr.contains("lower bound 1118 certified: 1 UNSAT iteration(s)"), "{}", d.stderr);
    validates(&plan, "50");
}

/// A solver process gets the classic loop under `--engine default` too: every UNSAT
/// answer is certified, none of the engine's iterations appear.
#[test]
fn a_solver_process_certifies_every_unsat_iteration_of_the_classic_loop() {
    if !require_solver("kissat") || !require_solver("rate") {
        return;
    }
    let d = certify("kissat", "50", &["--engine", "default"]);
    assert_eq!(d.code, 0, "{}", d.stderr);
    let plan = d.plan.unwrap();
    assert_eq!((plan["certified"].clone(), plan["lower_bound"].clone()), (true.into(), 1118.into()));
    assert_eq!(checked(&plan).len(), 5, "Delta 0..4");
    assert!(plan["iterations"].as_array().unwrap().iter().all(|it| it.get("agents").is_none()), "{plan}");
}

/// A solver that reaches its time limit on every call.
struct TimesOut;

impl mapf_sat::Solve for TimesOut {
    fn name(&self) -> String {
        "times-out".into()
    }

    fn solve(
        &mut self,
        _: &mapf_sat::cnf::Cnf,
        _: &[String],
        _: &Limits,
    ) -> Result<mapf_sat::Answer, mapf_sat::SolverError> {
        Err(mapf_sat::SolverError::Timeout { solver: self.name(), limit: std::time::Duration::from_secs(1) })
    }
}

/// A bound the refutation has no time for is said to be unproved, with the reason (the
/// engine searches with the embedded solver; the refutation's solver times out).
#[test]
fn a_refutation_out_of_time_is_not_certified() {
    let map = std::fs::read_to_string(crate::util::fixture("random-32-32-10.map")).unwrap();
    let scen = std::fs::read_to_string(crate::util::root().join(SCEN)).unwrap();
    let instance = mapf_sat::instance::movingai::from_text(&map, "m.map", &scen, SCEN, Some(20)).unwrap();
    let config = mapf_sat::search::Config {
        jobs: 1,
        refute: true,
        engine: mapf_sat::search::Engine::Default,
        ..crate::drive::config(mapf_sat::algorithm::Algorithm::Optimal, mapf_sat::Model::Standard, None)
    };
    let outcome = mapf_sat::search::run(&instance, &config, &mut TimesOut, |_| {}).unwrap();
    assert_eq!((outcome.sum_of_costs, outcome.lower_bound), (474, 474));
    match outcome.proof {
        mapf_sat::search::Proof::Missing(why) => {
            assert!(why.starts_with("no refutation of a cost below 474: "), "{why}");
            assert!(why.contains("times-out"), "{why}");
        }
        p => panic!("{p:?}"),
    }
}

/// A solver double that damages its proofs after a correct UNSAT answer.
fn tampered(script: &str, verdict_starts: &str) {
    if !require_solver("kissat") || !require_solver("rate") {
        return;
    }
    let d = certify(&format!("sh fixtures/certify/{script} {{}} {{proof}}"), "20", &[]);
    assert_eq!(d.code, 5, "exit 5: plan written, bound not certified\n{}", d.stderr);
    let plan = d.plan.expect("the plan is still written");
    assert_eq!(plan["certified"], false);
    assert_eq!(plan["lower_bound"], 474);
    let checked = checked(&plan);
    assert_eq!(checked.len(), 1);
    assert_eq!(checked[0]["certified"], false);
    let verdict = checked[0]["certificate"]["verdict"].as_str().unwrap();
    assert!(verdict.starts_with(verdict_starts), "{verdict}");
    assert!(d.stderr.contains("lower bound 474 NOT certified:\n  Delta 0: "), "{}", d.stderr);
    validates(&plan, "20");
}

#[test]
fn truncated_proof_is_caught() {
    tampered("truncate.sh", "rejected: ");
}

#[test]
fn forged_proof_is_caught() {
    tampered("forge.sh", "rejected: ");
}

#[test]
fn embedded_solver_is_not_certified() {
    if !require_solver("rate") {
        return;
    }
    let d = certify("embedded", "20", &[]);
    assert_eq!(d.code, 5, "{}", d.stderr);
    assert!(d.stderr.contains("warning: --certify: solver `embedded` writes no DRAT proof"), "{}", d.stderr);
    let plan = d.plan.unwrap();
    assert_eq!(plan["certified"], false);
    assert_eq!(
        checked(&plan)[0]["certificate"]["verdict"],
        "not checked: solver `embedded` writes no DRAT proof"
    );
}

#[test]
fn a_missing_checker_fails_before_the_search() {
    let d = certify("embedded", "20", &["--certify-checker", "/no/such/rate"]);
    assert_eq!(d.code, 2, "{}", d.stderr);
    assert!(d.stderr.contains("proof checker `/no/such/rate` not found"), "{}", d.stderr);
    assert!(d.plan.is_none());
    let d = certify("embedded", "20", &["--certify-checker", "lrat-check"]);
    assert_eq!(d.code, 2, "{}", d.stderr);
    assert!(d.stderr.contains("unknown proof checker"), "{}", d.stderr);
}

#[test]
fn without_certify_the_plan_has_no_certificate_fields() {
    let dir = tempfile::tempdir().unwrap();
    let plan = dir.path().join("plan.json");
    let out = run(bin("mapf-drive").args(["--scen", SCEN, "--agents", "20", "-o"]).arg(&plan), b"");
    assert!(out.status.success());
    let text = std::fs::read_to_string(&plan).unwrap();
    assert!(!text.contains("certif"), "{text}");
}

/// Writes an UNSAT formula and kissat's binary DRAT proof of it into `dir`.
fn unsat_with_proof(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let cnf = dir.join("f.cnf");
    let out =
        run(bin("mapf-encode").args(["--scen", SCEN, "--agents", "50", "--delta", "3", "-o"]).arg(&cnf), b"");
    assert!(out.status.success());
    let proof = dir.join("f.drat");
    let status = std::process::Command::new("kissat").arg("-q").arg(&cnf).arg(&proof).status().unwrap();
    assert_eq!(status.code(), Some(20));
    (cnf, proof)
}

#[test]
fn checker_verdicts_on_good_and_damaged_proofs() {
    if !require_solver("kissat") || !require_solver("rate") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (cnf, proof) = unsat_with_proof(dir.path());
    let rate = Checker::new("rate").unwrap();
    assert!(rate.label().starts_with("rate "), "{}", rate.label());
    assert_eq!(rate.check(&cnf, &proof, &Limits::default()).unwrap(), Verdict::Verified);

    let bytes = std::fs::read(&proof).unwrap();
    let cut = dir.path().join("cut.drat");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    assert!(
        matches!(rate.check(&cnf, &cut, &Limits::default()).unwrap(), Verdict::Rejected(why) if why.contains("NOT VERIFIED"))
    );
    let empty = dir.path().join("empty.drat");
    std::fs::write(&empty, b"").unwrap();
    assert!(matches!(rate.check(&cnf, &empty, &Limits::default()).unwrap(), Verdict::Rejected(_)));
    // A proof that does not exist is no verdict at all.
    assert!(rate.check(&cnf, &dir.path().join("none.drat"), &Limits::default()).is_err());
}

#[test]
fn exported_unsat_formulas_carry_their_certificate() {
    if !require_solver("kissat") || !require_solver("rate") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let fam = dir.path().join("fam");
    let d = certify("kissat", "20", &["--export", fam.to_str().unwrap()]);
    assert_eq!(d.code, 0, "{}", d.stderr);
    let manifest = mapf_sat::export::Manifest::read(&fam).unwrap();
    let flags: Vec<(mapf_sat::plan::Answer, Option<bool>)> =
        manifest.entries.iter().map(|e| (e.status, e.certified)).collect();
    assert_eq!(flags, [(mapf_sat::plan::Answer::Unsat, Some(true)), (mapf_sat::plan::Answer::Sat, None)]);
    let csv = std::fs::read_to_string(fam.join("manifest.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().ends_with(",true"), "{csv}");
    let description = std::fs::read_to_string(fam.join("DESCRIPTION.md")).unwrap();
    assert!(
        description.contains("1 of the 1 UNSAT formulas have a DRAT refutation checked"),
        "{description}"
    );
}

#[cfg(feature = "cadical")]
#[test]
fn certified_with_embedded_cadical() {
    if !require_solver("rate") {
        return;
    }
    let d = certify("embedded-cadical", "50", &[]);
    assert_eq!(d.code, 0, "{}", d.stderr);
    let plan = d.plan.unwrap();
    assert_eq!(plan["certified"], true);
    assert_eq!(plan["solver"], "embedded-cadical");
    assert!(checked(&plan).iter().all(|it| it["certificate"]["verdict"] == "s VERIFIED"), "{plan}");
    assert_eq!(checked(&plan).len(), 1, "the default engine's one refutation: {plan}");
    validates(&plan, "50");
}

#[cfg(not(feature = "cadical"))]
#[test]
fn embedded_cadical_needs_its_feature() {
    let out =
        run(bin("mapf-drive").args(["--scen", SCEN, "--agents", "20", "--solver", "embedded-cadical"]), b"");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    assert!(
        stderr
            .contains("solver `embedded-cadical` is not built in: build mapf-sat with `--features cadical`"),
        "{stderr}"
    );
}
