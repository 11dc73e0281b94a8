//! Plan readers at scale: each format's reader on files of 10^3 to 10^6 positions (the
//! tracker also on 10^3 to 10^6 rows of other instances), best of 3, and the slope of
//! log(time) against log(size): 1 is linear, 2 quadratic. Prints a Markdown table.
//!
//! `cargo bench --bench readers`

use mapf_sat::instance::{movingai, Instance};
use mapf_sat::plan::{self, format::tracker, Format, OutputFormat, Plan};
use std::path::Path;
use std::time::Instant;

const SIZES: [usize; 4] = [1_000, 10_000, 100_000, 1_000_000];

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    let inst =
        movingai::load(Some(&root.join("empty-8-8.map")), &root.join("empty-8-8-random-1.scen"), Some(3))
            .expect("the fixture instance");
    println!("| reader | size | {} | slope |", SIZES.map(|n| format!("{n}")).join(" | "));
    println!("|---|---|{}---:|", "---:|".repeat(SIZES.len()));
    for (name, format) in [
        ("json", OutputFormat::Json),
        ("tracker", OutputFormat::Tracker),
        ("eecbs", OutputFormat::Eecbs),
        ("lacam", OutputFormat::Lacam),
    ] {
        let seconds: Vec<f64> = SIZES
            .iter()
            .map(|&n| {
                let text = plan::write(&long_plan(&inst, n), &inst, format).expect("write");
                best_of_3(&text, &inst, Format::from(format))
            })
            .collect();
        row(name, "positions", &seconds);
    }
    let seconds: Vec<f64> = SIZES
        .iter()
        .map(|&n| {
            let mut text = format!("{}\n", tracker::HEADER);
            for i in 0..n {
                text.push_str(&format!(
                    "other-{},even,{},{},10,12,\"3r\nrrd\"\n",
                    i % 97,
                    i % 25 + 1,
                    i % 40 + 1
                ));
            }
            text.push_str("empty-8-8,random,1,3,16,16,\"3r3d\nrrdd\n5rd\"\n");
            best_of_3(&text, &inst, Format::Tracker)
        })
        .collect();
    row("tracker", "rows", &seconds);
}

/// Returns a plan of `inst`'s 3 agents with `n` positions in all: each walks from its
/// start to a neighbour and back, then ends at the start (the readers do not validate).
fn long_plan(inst: &Instance, n: usize) -> Plan {
    let paths = inst
        .agents
        .iter()
        .map(|a| {
            let next = inst.graph.neighbors(a.start).first().copied().unwrap_or(a.start);
            (0..n / inst.agents.len()).map(|t| if t % 2 == 0 { a.start } else { next }).collect()
        })
        .collect();
    Plan::new(paths)
}

/// Returns the fastest of 3 reads of `text`, in seconds.
fn best_of_3(text: &str, inst: &Instance, format: Format) -> f64 {
    (0..3)
        .map(|_| {
            let t0 = Instant::now();
            let read = plan::read(text, "bench", inst, format);
            let seconds = t0.elapsed().as_secs_f64();
            assert!(read.is_ok(), "{format:?}: {:?}", read.err());
            seconds
        })
        .fold(f64::MAX, f64::min)
}

/// Prints a reader's times and their slope over the sizes.
fn row(name: &str, unit: &str, seconds: &[f64]) {
    let (first, last) = (seconds[0].max(1e-9), seconds[seconds.len() - 1].max(1e-9));
    let slope = (last / first).log10() / (SIZES[SIZES.len() - 1] as f64 / SIZES[0] as f64).log10();
    let cells: Vec<String> = seconds.iter().map(|s| format!("{s:.4} s")).collect();
    println!("| {name} | {unit} | {} | {slope:.2} |", cells.join(" | "));
}
