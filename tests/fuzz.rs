//! fuzz: every parser on mutated fixtures, with a bounded budget: no panic, no hang, no
//! runaway allocation, and every rejection names its file.
//!
//! One test per parser (MovingAI map and scen, JSON instance, DIMACS, CNF header, plan
//! JSON, EECBS paths, LaCAM results, MAPF Tracker CSV, batch lists, batch results). Each first replays its files in `fixtures/fuzz/`
//! (`<parser>-<defect>.<ext>`: every input that ever failed, kept after the fix), then
//! runs its share of the budget: inputs made from the fixtures by stacking one to four
//! mutations (truncation, byte flips, inserted bytes and UTF-8 garbage, duplicated,
//! deleted and swapped lines, numbers replaced by huge, negative, zero and boundary
//! values, CRLF and lone CR, tab/space swaps, dropped and doubled fields, changed
//! header counts, splices of two fixtures, repeated lines, deep nesting, empty input).
//!
//! Every input runs under `catch_unwind` on a worker thread with a watchdog, and must
//! - not panic, and take less than [`SLOW`] (a watchdog fails the test after [`HANG`]);
//! - allocate less than [`MEMORY`] plus 64 bytes per input byte beyond what it had (the
//!   test binary's allocator counts per thread, and aborts with the input saved if one
//!   input asks for more than [`MEMORY_CAP`], so a runaway never takes the machine down);
//! - if rejected, give an error whose one-line `Display` starts with the path it was
//!   given, with a line within the file (unless the defect is the whole file's);
//! - if accepted, keep the parser's documented guarantees (a DIMACS formula writes back
//!   to the same formula, a JSON plan round-trips, plan paths hold only vertices).
//!
//! A failing input is saved under `target/fuzz-failures/` and printed with its case
//! seed (a case seed makes the same input as long as the fixtures stay the same). To
//! keep it: copy it to `fixtures/fuzz/<parser>-<defect>.<ext>`, fix the parser, and
//! accept the new row of the `fuzz-regressions` snapshot.
//!
//! Environment: `MAPF_SAT_FUZZ_INPUTS` (total over all parsers, default [`DEFAULT_INPUTS`]),
//! `MAPF_SAT_FUZZ_SEED` (base seed, a number or `random`; fixed by default so CI runs
//! the same inputs), `MAPF_SAT_FUZZ_CASE` (run only the case with this seed, as printed).
//!
//! This file holds the parsers and their properties; `fuzz/driver.rs` runs them,
//! `fuzz/mutate.rs` makes the inputs, `fuzz/memory.rs` is the counting allocator.

use crate::util::fixture;
use mapf_sat::algorithm::Algorithm;
use mapf_sat::amo::Amo;
use mapf_sat::cardinality::Cardinality;
use mapf_sat::cnf;
use mapf_sat::distances::Distances;
use mapf_sat::encode::{self, Params};
use mapf_sat::header;
use mapf_sat::instance::{json, movingai, InputError, InputErrorKind, Instance, Origin};
use mapf_sat::plan::file::PlanFile;
use mapf_sat::plan::{self, Format, Plan};
use mapf_sat::{validate, Model};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

mod driver;
mod memory;
mod mutate;

use driver::run;

/// Inputs over all parser tests when `MAPF_SAT_FUZZ_INPUTS` is unset.
const DEFAULT_INPUTS: usize = 104_000;
// CI runs the default: at least 100,000 inputs in all.
const _: () = assert!(DEFAULT_INPUTS >= 100_000);
/// The number of parser tests the budget is shared by.
const PARSERS: usize = 11;
/// The longest one input may take.
const SLOW: Duration = Duration::from_secs(1);
/// The time after which the watchdog calls an input a hang.
const HANG: Duration = Duration::from_secs(10);
/// Bytes one input may allocate beyond 64 per input byte.
const MEMORY: usize = 64 << 20;
/// Bytes one input may hold at once before the allocator aborts the run.
const MEMORY_CAP: usize = 1 << 30;
/// The longest input made (bytes): five times the largest fixture.
const MAX_INPUT: usize = 128 << 10;
/// Failures after which a parser test stops (they are likely all the same defect).
const MAX_FAILURES: usize = 10;

/// What a check says about one input: what the parser answered (for the regression
/// snapshot), or which property it broke.
type Check = dyn Fn(&str) -> Result<String, String> + Send + Sync;

/// One parser under test.
struct Target {
    /// The test's name and the prefix of its regression files.
    name: &'static str,
    /// The extension failures are saved with.
    ext: &'static str,
    /// The inputs mutations start from.
    seeds: Vec<String>,
    /// Runs the parser(s) on an input.
    check: Box<Check>,
}

#[test]
fn map() {
    run(map_target());
}

#[test]
fn scen() {
    run(scen_target());
}

#[test]
fn json_instance() {
    run(json_target());
}

#[test]
fn dimacs() {
    run(dimacs_target());
}

#[test]
fn cnf_header() {
    run(header_target());
}

#[test]
fn plan_json() {
    run(plan_target("plan_json", "json", &[Format::Json, Format::Auto]));
}

#[test]
fn eecbs() {
    run(plan_target("eecbs", "txt", &[Format::Eecbs, Format::Auto]));
}

#[test]
fn lacam() {
    run(plan_target("lacam", "txt", &[Format::Lacam, Format::Auto]));
}

#[test]
fn tracker() {
    run(plan_target("tracker", "csv", &[Format::Tracker, Format::Auto]));
}

/// The tracker reader at scale: 10^5 rows (a whole-run file, a MAPF Tracker export),
/// whole and cut or garbled at a few places, each read within [`SLOW`] (a reader that
/// rescans the file for every row takes minutes here).
#[test]
fn tracker_at_100000_rows() {
    let inst = movingai::load(Some(&fixture("empty-8-8.map")), &fixture("empty-8-8-random-1.scen"), Some(3))
        .expect("instance");
    let mut text = format!("{}\n", plan::format::tracker::HEADER);
    for i in 0..100_000u32 {
        // Rows of other instances, with the quoted multi-line plans the format has.
        text.push_str(&format!("other-{},even,{},{},10,12,\"3r\nrrd\"\n", i % 97, i % 25 + 1, i % 40 + 1));
    }
    text.push_str("empty-8-8,random,1,3,16,16,\"3r3d\nrrdd\n5rd\"\n");
    let mut seed = 0x2545_f491_u32;
    let mut inputs = vec![text.clone()];
    for _ in 0..8 {
        seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12_345);
        let at = (seed as usize) % text.len();
        let at = (at..text.len()).find(|&i| text.is_char_boundary(i)).unwrap_or(text.len());
        let mut garbled = text.clone().into_bytes();
        garbled[at] = b"\",\n9x"[(seed >> 28) as usize % 5];
        inputs.push(String::from_utf8(garbled).unwrap_or_default());
        inputs.push(text[..at].to_owned());
    }
    for (i, input) in inputs.iter().enumerate() {
        let t0 = std::time::Instant::now();
        let read = plan::read(input, "t.csv", &inst, Format::Tracker);
        let took = t0.elapsed();
        assert!(took < SLOW, "input {i} ({} bytes): {took:?}", input.len());
        if let Err(e) = &read {
            assert!(e.to_string().starts_with("t.csv"), "input {i}: {e}");
        }
    }
}

#[test]
fn batch_list() {
    run(list_target());
}

#[test]
fn batch_results() {
    run(results_target());
}

/// Every regression input and what its parser now says about it.
#[test]
fn regressions_keep_their_messages() {
    let targets = [
        map_target(),
        scen_target(),
        json_target(),
        dimacs_target(),
        header_target(),
        plan_target("plan_json", "json", &[Format::Json, Format::Auto]),
        plan_target("eecbs", "txt", &[Format::Eecbs, Format::Auto]),
        plan_target("lacam", "txt", &[Format::Lacam, Format::Auto]),
        plan_target("tracker", "csv", &[Format::Tracker, Format::Auto]),
        list_target(),
        results_target(),
    ];
    let mut report = String::new();
    for (file, text) in regressions("") {
        let target = targets
            .iter()
            .find(|t| file.strip_prefix(t.name).is_some_and(|rest| rest.starts_with('-')))
            .unwrap_or_else(|| panic!("fixtures/fuzz/{file}: name does not start with a parser's name"));
        let said = (target.check)(&text).unwrap_or_else(|e| panic!("fixtures/fuzz/{file}: {e}"));
        report.push_str(&format!("{file}\n  {said}\n"));
    }
    insta::assert_snapshot!("fuzz-regressions", report);
}

// ---- the parsers and what each must keep ----

fn map_target() -> Target {
    let seeds = texts(&["*.map", "tiny/*.map", "bad/*.map"]);
    let check = |text: &str| match movingai::parse_map(text, "m.map") {
        Ok(m) => {
            let cells = m.width as usize * m.height as usize;
            ensure(m.passable.len() == cells, || {
                format!("{} cells for a {}x{} map", cells, m.width, m.height)
            })?;
            Ok(format!("ok: {}x{} map", m.width, m.height))
        }
        Err(e) => rejected(&e, text, "m.map"),
    };
    Target { name: "map", ext: "map", seeds, check: Box::new(check) }
}

fn scen_target() -> Target {
    // The map is the fixture the scen names (as `load` finds it), else empty-8-8; it is
    // never mutated, so every error must name the scen.
    let maps: BTreeMap<String, String> = ["*.map", "tiny/*.map", "bad/*.map"]
        .iter()
        .flat_map(|p| files(p))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), read(&p)))
        .collect();
    let seeds = texts(&["*.scen", "tiny/*.scen", "bad/*.scen"]);
    let check = move |text: &str| {
        let named = text.lines().nth(1).and_then(|l| l.split('\t').nth(1)).map(str::trim);
        let map = named.and_then(|n| maps.get(n)).unwrap_or(&maps["empty-8-8.map"]);
        let mut said = None;
        for agents in [None, Some(2)] {
            let s = match movingai::from_text(map, "m.map", text, "s.scen", agents) {
                Ok(inst) => {
                    let k = agents.unwrap_or(inst.agents.len());
                    ensure(inst.agents.len() == k, || {
                        format!("{} agents, asked for {k}", inst.agents.len())
                    })?;
                    format!("ok: {} agents", inst.agents.len())
                }
                Err(e) => rejected(&e, text, "s.scen")?,
            };
            said.get_or_insert(s);
        }
        Ok(said.unwrap_or_default())
    };
    Target { name: "scen", ext: "scen", seeds, check: Box::new(check) }
}

fn json_target() -> Target {
    let seeds = texts(&["*.json", "tiny/*.json", "bad/*.json"]);
    let check = |text: &str| {
        let mut said = None;
        for agents in [None, Some(2)] {
            let s = match json::parse(text, "g.json", agents) {
                Ok(inst) => {
                    format!("ok: {} vertices, {} agents", inst.graph.num_vertices(), inst.agents.len())
                }
                Err(e) => rejected(&e, text, "g.json")?,
            };
            said.get_or_insert(s);
        }
        Ok(said.unwrap_or_default())
    };
    Target { name: "json_instance", ext: "json", seeds, check: Box::new(check) }
}

fn dimacs_target() -> Target {
    let mut seeds = formulas();
    seeds.push("p cnf 0 0\n".into());
    seeds.push("c\np cnf 3 2\n1 -3\n 2 0 -1 2 3 0\n".into());
    let check = |text: &str| match cnf::parse_dimacs(text, "f.cnf") {
        Ok(f) => {
            let mut out = Vec::new();
            f.write_dimacs(&[], &mut out).map_err(|e| e.to_string())?;
            let back = cnf::parse_dimacs(&String::from_utf8_lossy(&out), "back.cnf");
            ensure(back.as_ref().ok() == Some(&f), || format!("written back, it reads as {back:?}"))?;
            Ok(format!("ok: {} variables, {} clauses", f.num_vars(), f.num_clauses()))
        }
        Err(e) => rejected(&e, text, "f.cnf"),
    };
    Target { name: "dimacs", ext: "cnf", seeds, check: Box::new(check) }
}

fn header_target() -> Target {
    // The header parser stops at the p-line: mutate the comments, not the clauses.
    let seeds = formulas()
        .iter()
        .map(|f| f.lines().take_while(|l| !l.starts_with("p ")).map(|l| format!("{l}\n")).collect::<String>())
        .map(|h| h + "p cnf 1 1\n1 0\n")
        .collect();
    let check = |text: &str| match header::parse(text, "f.cnf") {
        Ok(h) => {
            ensure(h.var_map.layers.len() == h.agents, || {
                format!("{} agents but layers for {}", h.agents, h.var_map.layers.len())
            })?;
            Ok(format!("ok: {} agents, variables up to {}", h.agents, h.var_map.max_var()))
        }
        Err(e) => rejected(&e, text, "f.cnf"),
    };
    Target { name: "cnf_header", ext: "cnf", seeds, check: Box::new(check) }
}

/// A plan reader, through `plan::read` with each of `formats` (and `Plan::from_json`
/// for JSON), on a grid instance, a grid with a blocked cell and a JSON graph (tracker
/// files only on the first: the others have no tracker name, an error about the instance).
fn plan_target(name: &'static str, ext: &'static str, formats: &'static [Format]) -> Target {
    let prefix = if ext == "json" { "" } else { name };
    let seeds = ["valid", "invalid", "malformed"]
        .iter()
        .flat_map(|d| files(&format!("plans/{d}/{prefix}*.{ext}")))
        .chain(files("plans/malformed/unknown-format.txt"))
        .map(|p| read(&p))
        .collect();
    let instances = [
        movingai::load(Some(&fixture("empty-8-8.map")), &fixture("empty-8-8-random-1.scen"), Some(3)),
        movingai::load(None, &fixture("pillar-4-3.scen"), None),
        json::load(&fixture("square-graph.json"), None),
    ]
    .map(|i| i.expect("plan fixture instance"));
    let path = format!("p.{ext}");
    let check = move |text: &str| {
        let path = path.as_str();
        let mut said = None;
        for inst in &instances {
            if ext == "csv" && plan::format::tracker::key(inst).is_err() {
                continue;
            }
            for &format in formats {
                let s = match plan::read(text, path, inst, format) {
                    Ok(contents) => {
                        let mut verdicts = Vec::new();
                        for file in &contents.plans {
                            verdicts.push(plan_file_ok(file, inst)?);
                        }
                        ensure(!verdicts.is_empty(), || "read gave no plan".into())?;
                        verdicts.join("; ")
                    }
                    Err(e) => rejected(&e, text, path)?,
                };
                said.get_or_insert(s);
            }
            if ext == "json" {
                match Plan::from_json(text, path, inst) {
                    Ok(p) => round_trips(&p, inst)?,
                    Err(e) => drop(rejected(&e, text, path)?),
                }
            }
        }
        Ok(said.unwrap_or_default())
    };
    Target { name, ext, seeds, check: Box::new(check) }
}

/// Checks what [`PlanFile`] guarantees, and that the validator has a verdict on it.
fn plan_file_ok(file: &PlanFile, inst: &Instance) -> Result<String, String> {
    let n = inst.graph.num_vertices();
    ensure(file.plan.paths.iter().flatten().all(|&v| (v as usize) < n), || "a path leaves the graph".into())?;
    if let Some(off) = &file.off_graph {
        ensure(file.plan.paths.iter().all(|p| p.len() <= off.time), || {
            format!("a path runs past the off-graph position at t={}", off.time)
        })?;
    }
    let verdict = match validate::check_file(inst, file, Model::Standard) {
        Ok(r) => format!("valid, sum of costs {}", r.sum_of_costs),
        Err(v) => v.to_string(),
    };
    Ok(format!("ok: {} agents, {verdict}", file.plan.num_agents()))
}

/// Checks that a plan read by `Plan::from_json` reads back from `to_json` unchanged
/// (but for the two cost claims, which `to_json` computes).
fn round_trips(p: &Plan, inst: &Instance) -> Result<(), String> {
    let text = p.to_json(inst);
    let back =
        Plan::from_json(&text, "back.json", inst).map_err(|e| format!("to_json text rejected: {e}"))?;
    let mut want = p.clone();
    want.claims.sum_of_costs = Some(p.sum_of_costs());
    want.claims.makespan = Some(p.makespan());
    ensure(back == want, || format!("to_json text reads back as {back:?}, not {want:?}"))
}

/// Checks a rejection: one line, starting with `path:`, with a line within the file
/// unless the defect is the whole file's (no agents, too few, the wrong kind of file).
fn rejected(e: &InputError, text: &str, path: &str) -> Result<String, String> {
    let shown = e.to_string();
    ensure(shown.starts_with(&format!("{path}:")), || {
        format!("error does not start with `{path}:`: {shown}")
    })?;
    ensure(!shown.contains('\n'), || format!("error is not one line: {shown:?}"))?;
    match e.line {
        Some(line) => {
            let lines = text.lines().count();
            ensure((1..=lines + 1).contains(&line), || {
                format!("line {line} of a {lines}-line file: {shown}")
            })?;
        }
        None => {
            let whole_file = matches!(
                e.kind,
                InputErrorKind::NoAgents | InputErrorKind::TooFewAgents { .. } | InputErrorKind::Message(_)
            );
            ensure(whole_file, || format!("no line: {shown}"))?;
            ensure(e.column.is_none(), || format!("a column without a line: {e:?}"))?;
        }
    }
    Ok(shown)
}

/// A `mapf-batch` list, read as from `fixtures/fuzz-list.csv` (so its relative scen
/// paths are the fixtures): refused with the list's name, or every rung has its K.
fn list_target() -> Target {
    let scen = "empty-8-8-random-1.scen";
    let seeds = vec![
        format!("map,scen,agents\n,{scen},2:6:2\n,tiny/pocket.scen,1\n"),
        format!("scen,agents,algorithm,eps,model,solver,args\n{scen},3,bounded,0.1,pebble,embedded,--jobs 1\n# a comment\n\n{scen},1:3,unbounded,,,,\n"),
        format!("map,scen,agents,args\nempty-8-8.map,{scen},2,\"--cardinality totalizer\"\n"),
    ];
    let path = fixture("fuzz-list.csv");
    let check = move |text: &str| match mapf_sat::batch::list::parse(text, &path, false) {
        Ok(ladders) => {
            for l in &ladders {
                ensure(!l.rungs.is_empty(), || "a ladder without rungs".into())?;
            }
            Ok(format!("ok: {} ladder(s)", ladders.len()))
        }
        Err(e) => {
            let shown = e.to_string();
            let name = path.display().to_string();
            ensure(shown.starts_with(&format!("{name}:")), || {
                format!("error does not start with `{name}:`: {shown}")
            })?;
            // Relative to the machine's checkout, for the regression snapshot.
            let dir = format!("{}/", fixture("").display().to_string().trim_end_matches('/'));
            Ok(shown.replace(&name, "l.csv").replace(&dir, "fixtures/"))
        }
    };
    Target { name: "batch_list", ext: "csv", seeds, check: Box::new(check) }
}

/// A `mapf-batch` results file: refused with its name, or every row writes back as read.
fn results_target() -> Target {
    let header = mapf_sat::batch::row::HEADER;
    let seeds = vec![
        format!("{header}\n,s.scen,5,optimal,,standard,embedded,,solved,,50,50,,9,0.100,1,0.000,0.000,1,1,3.0,\n"),
        format!("{header}\nm.map,s.scen,5,bounded,0.1,pebble,kissat,--jobs 1,limit,time,,40,true,,12.500,3,1.000,2.000,100,2000,30.5,\"a, message\"\n,s.scen,6,optimal,,standard,embedded,,error,,,,,,0.1,0,0.0,0.0,,,1.0,mapf-drive exit 3: boom\n"),
    ];
    let check = |text: &str| match mapf_sat::batch::results::parse(text, "r.csv") {
        Ok(rows) => {
            let again = mapf_sat::batch::results::text(&rows);
            let back = mapf_sat::batch::results::parse(&again, "r.csv")
                .map_err(|e| format!("written rows do not read back: {e}"))?;
            ensure(back.len() == rows.len(), || "rows lost writing back".into())?;
            Ok(format!("ok: {} row(s)", rows.len()))
        }
        Err(e) => {
            let shown = e.to_string();
            ensure(shown.starts_with("r.csv:"), || format!("error does not start with `r.csv:`: {shown}"))?;
            ensure(!shown.contains('\n'), || format!("error is not one line: {shown:?}"))?;
            Ok(shown)
        }
    };
    Target { name: "batch_results", ext: "csv", seeds, check: Box::new(check) }
}

fn ensure(ok: bool, why: impl FnOnce() -> String) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(why())
    }
}

// ---- seeds ----

/// Returns the fixtures matching each pattern (`dir/*.ext`, `dir/prefix*.ext`, or a file).
fn files(pattern: &str) -> Vec<PathBuf> {
    let full = fixture(pattern);
    let name = full.file_name().unwrap().to_string_lossy().into_owned();
    let Some((before, after)) = name.split_once('*') else {
        return vec![full];
    };
    let dir = full.parent().unwrap();
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            p.is_file() && n.starts_with(before) && n.ends_with(after)
        })
        .collect();
    found.sort();
    assert!(!found.is_empty(), "no fixture matches {pattern}");
    found
}

fn texts(patterns: &[&str]) -> Vec<String> {
    patterns.iter().flat_map(|p| files(p)).map(|p| read(&p)).collect()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Returns the regression inputs whose names start with `prefix`, by file name.
fn regressions(prefix: &str) -> Vec<(String, String)> {
    let dir = fixture("fuzz");
    let mut found: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter_map(|p| {
            let name = p.file_name()?.to_string_lossy().into_owned();
            let bytes = std::fs::read(&p).ok()?;
            name.starts_with(prefix).then(|| (name, String::from_utf8_lossy(&bytes).into_owned()))
        })
        .collect();
    found.sort();
    found
}

/// Two formulas as mapf-encode writes them: ring optimal, pocket bounded.
fn formulas() -> Vec<String> {
    let mut out = Vec::new();
    for (scen, algorithm, delta_prime) in
        [("tiny/ring.scen", Algorithm::Optimal, None), ("tiny/pocket.scen", Algorithm::Bounded, Some(1))]
    {
        let mut instance = movingai::load(None, &fixture(scen), None).expect("fixture instance");
        // Paths as from the crate root, so seeds (and saved failures) are the same anywhere.
        let map = scen.replace(".scen", ".map");
        instance.origin =
            Origin::MovingAi { map: Path::new("fixtures").join(map), scen: Path::new("fixtures").join(scen) };
        let dist = Distances::new(&instance).expect("distances");
        let params = Params {
            model: Model::Standard,
            algorithm,
            mu: dist.mu0() + 1,
            delta: 1,
            delta_prime,
            amo: Amo::BySize,
            one_position: false,
            cardinality: Cardinality::Seqcounter,
        };
        let enc = encode::encode(&instance, &dist, &params).expect("encode");
        let args = ["mapf-encode".to_owned(), "--scen".into(), scen.into()];
        let comments = header::comments("mapf-encode", &args, &instance, &dist, &enc);
        let mut text = Vec::new();
        enc.cnf.write_dimacs(&comments, &mut text).expect("write");
        out.push(String::from_utf8(text).expect("utf-8"));
    }
    out
}
