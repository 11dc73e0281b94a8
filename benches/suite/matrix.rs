//! The matrices: which configurations run on which instances.
//!
//! A [`Config`] is everything `mapf-drive` is told besides the instance (algorithm, eps,
//! solver, encoding flags, `--jobs`, the engine and a technique switched off). A
//! [`Ladder`] is one configuration on one scen file with an increasing list of agent
//! counts K; the runner stops a ladder at its first unsolved rung and marks the rest
//! skipped, as the paper's success-rate experiments do (more agents on the same map and
//! scen are not easier). Matrices are plain functions of the number of scens per map, so
//! every row of a report can be traced to one line here.

use std::fmt;

/// The paper's dense set: small maps where agents interact a lot.
pub const DENSE: [&str; 6] =
    ["empty-8-8", "empty-16-16", "random-32-32-10", "random-32-32-20", "room-32-32-4", "maze-32-32-2"];

/// The paper's large game maps.
pub const LARGE: [&str; 3] = ["den520d", "brc202d", "ost003d"];

/// The suboptimality factors of the bounded (eMDD-SAT) rows.
pub const EPS: [&str; 4] = ["0.01", "0.02", "0.05", "0.1"];

/// The solvers every matrix compares.
pub const SOLVERS: [&str; 3] = ["embedded", "kissat", "cadical"];

/// `mapf-drive --engine`: the new search (independence detection, incremental solving,
/// lazy conflicts and widening, a lower bound first) and the paper's loop, the baseline.
pub const ENGINES: [&str; 2] = ["default", "classic"];

/// The default engine's technique switches (`mapf-drive --no-...`, `--lazy-conflicts`).
pub const TECHNIQUES: [&str; 6] = [
    "no-incremental",
    "no-independence",
    "lazy-conflicts",
    "no-lazy-conflicts",
    "no-lazy-widening",
    "no-lower-bound",
];

/// The switches away from the optimal default, one per technique: lazy conflicts are
/// off there by default, so their switch turns them on.
pub const OPTIMAL_SWITCHES: [&str; 5] =
    ["no-incremental", "no-independence", "lazy-conflicts", "no-lazy-widening", "no-lower-bound"];

/// The hard rows: map and K (the first K agents of `<map>-random-S.scen`).
pub const HARD: [(&str, usize); 8] = [
    ("empty-8-8", 28),
    ("empty-8-8", 32),
    ("random-32-32-20", 50),
    ("random-32-32-10", 100),
    ("room-32-32-4", 40),
    ("maze-32-32-2", 30),
    ("den520d", 100),
    ("warehouse-10-20-10-2-1", 100),
];

/// The scens of each hard row: `-random-1` (the one the targets name) to `-random-5`.
pub const HARD_SCENS: usize = 5;

/// The algorithm of a row, with its eps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Algo {
    /// MDD-SAT: sum-of-costs optimal.
    Optimal,
    /// eMDD-SAT with this eps (one of [`EPS`] or any decimal).
    Bounded(&'static str),
    /// uMDD-SAT: no cost bound.
    Unbounded,
}

impl Algo {
    /// Returns the name `mapf-drive --algorithm` takes.
    pub fn name(self) -> &'static str {
        match self {
            Algo::Optimal => "optimal",
            Algo::Bounded(_) => "bounded",
            Algo::Unbounded => "unbounded",
        }
    }

    /// Returns the label used in tables: `optimal`, `bounded 1.05`, `unbounded`.
    pub fn label(self) -> String {
        match self {
            Algo::Bounded(e) => {
                let w = 1.0 + e.parse::<f64>().unwrap_or(f64::NAN);
                format!("bounded {}", (w * 1e6).round() / 1e6)
            }
            a => a.name().to_owned(),
        }
    }
}

/// The `--jobs` of the default configuration (`mapf-drive`'s default on 2 cores).
pub const DEFAULT_JOBS: u8 = 2;

/// Everything a row passes to `mapf-drive` besides the instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Config {
    /// Algorithm and eps.
    pub algo: Algo,
    /// `--solver`.
    pub solver: &'static str,
    /// `--cardinality`; `None` passes none, so `mapf-drive` picks its engine's default.
    pub cardinality: Option<&'static str>,
    /// `--amo`.
    pub amo: &'static str,
    /// `--one-position`.
    pub one_position: bool,
    /// `--jobs`: how many Deltas `mapf-drive` solves at once (1: one at a time).
    pub jobs: u8,
    /// `--model`.
    pub model: &'static str,
    /// `--engine`: one of [`ENGINES`].
    pub engine: &'static str,
    /// The default engine's technique switch: one of [`TECHNIQUES`], or none.
    pub technique: Option<&'static str>,
    /// `mapf-drive --anytime` (with the optimal algorithm: improve the incumbent until the
    /// timeout or a proven optimum); for the LaCAM3 peer, its anytime refinement.
    pub anytime: bool,
    /// A peer solver instead of `mapf-drive`: one of [`PEERS`] (the other fields but the
    /// algorithm, eps and `anytime` are then unused).
    pub peer: Option<&'static str>,
    /// The cores the row may use: 1 pins it (`mapf-drive` or the peer) to core 0, as
    /// `taskset -c 0` does; 0 leaves it every core the suite has.
    pub cores: u8,
}

/// Returns the `--cardinality` the suite passes by default with `engine`: none with the
/// default engine (it picks its own), and the paper's sequential counter, written out,
/// with the classic loop, so its rows mean what they meant before `--engine` existed.
fn base_cardinality(engine: &str) -> Option<&'static str> {
    (engine == "classic").then_some("seqcounter")
}

impl Config {
    /// Returns `algo` with `solver`, the engine `mapf-drive` runs it with by default (the
    /// default engine for the embedded solver, the classic loop for a solver process) and
    /// the default encoding flags.
    pub fn new(algo: Algo, solver: &'static str) -> Config {
        let engine = if solver == "embedded" { "default" } else { "classic" };
        Config {
            algo,
            solver,
            cardinality: base_cardinality(engine),
            amo: "by-size",
            one_position: false,
            jobs: DEFAULT_JOBS,
            model: "standard",
            engine,
            technique: None,
            anytime: false,
            peer: None,
            cores: 0,
        }
    }

    /// Returns this configuration pinned to one core.
    pub fn one_core(self) -> Config {
        Config { cores: 1, ..self }
    }

    /// Returns the row of a peer solver (`algo`: what it computes; `anytime`: LaCAM3's
    /// refinement until the time limit instead of its first plan). Its CSV row names the
    /// peer as the solver and `peer` as the engine.
    pub fn peer(name: &'static str, algo: Algo, anytime: bool) -> Config {
        Config { anytime, peer: Some(name), solver: name, engine: "peer", ..Config::new(algo, "embedded") }
    }

    /// Returns this configuration with `engine` and that engine's default cardinality.
    pub fn on(self, engine: &'static str) -> Config {
        Config { engine, cardinality: base_cardinality(engine), ..self }
    }

    /// Returns whether the encoding flags are the defaults (whatever the solver, engine
    /// and `--jobs`), with no technique switched off.
    pub fn default_flags(&self) -> bool {
        Config { jobs: DEFAULT_JOBS, ..*self } == Config::new(self.algo, self.solver).on(self.engine)
    }

    /// Returns the flags that differ from the defaults, as a short suffix (empty if none):
    /// the engine if classic, then the technique off, the encoding flags and `--jobs`.
    pub fn mods(&self) -> String {
        let mut m = Vec::new();
        if self.engine != "default" {
            m.push(self.engine.to_owned());
        }
        m.extend(self.technique.map(str::to_owned));
        if self.cardinality != base_cardinality(self.engine) {
            m.push(self.cardinality.unwrap_or("cardinality-unset").to_owned());
        }
        if self.amo != "by-size" {
            m.push(format!("amo-{}", self.amo));
        }
        if self.one_position {
            m.push("one-position".to_owned());
        }
        if self.model != "standard" {
            m.push(self.model.to_owned());
        }
        if self.jobs != DEFAULT_JOBS {
            m.push(format!("jobs-{}", self.jobs));
        }
        if self.cores == 1 {
            m.push("one-core".to_owned());
        }
        m.join(" ")
    }

    /// Returns the eps of a bounded configuration (empty otherwise).
    pub fn eps(&self) -> String {
        match self.algo {
            Algo::Bounded(e) => e.to_owned(),
            _ => String::new(),
        }
    }

    /// Returns the `mapf-drive` flags of this configuration besides algorithm, eps,
    /// model and solver (mapf-batch's `args` column). `--engine` is always written, as
    /// `--jobs` is, so that a change of `mapf-drive`'s default does not change a row.
    pub fn extra_args(&self) -> Vec<String> {
        let mut a = vec!["--engine".to_owned(), self.engine.to_owned()];
        a.extend(self.technique.map(|t| format!("--{t}")));
        if let Some(c) = self.cardinality {
            a.extend(["--cardinality".to_owned(), c.to_owned()]);
        }
        a.extend(["--amo".to_owned(), self.amo.to_owned()]);
        a.extend(["--jobs".to_owned(), self.jobs.to_string()]);
        if self.one_position {
            a.push("--one-position".to_owned());
        }
        if self.anytime {
            a.push("--anytime".to_owned());
        }
        a
    }
}

impl fmt::Display for Config {
    /// `optimal embedded`, `bounded 1.1 kissat totalizer`, `optimal embedded classic jobs-1`,
    /// `optimal embedded no-independence`.
    /// An anytime row reads `anytime embedded`; a peer's, `cbsh2rtc`, `eecbs 1.05`,
    /// `lacam3`, `lacam3 anytime`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(peer) = self.peer {
            write!(f, "{peer}")?;
            if let Algo::Bounded(_) = self.algo {
                write!(f, " {}", self.algo.label().trim_start_matches("bounded "))?;
            }
            write!(f, "{}", if self.anytime { " anytime" } else { "" })?;
            return write!(f, "{}", if self.cores == 1 { " one-core" } else { "" });
        }
        let algo = if self.anytime { "anytime".to_owned() } else { self.algo.label() };
        write!(f, "{algo} {}", self.solver)?;
        let m = self.mods();
        if !m.is_empty() {
            write!(f, " {m}")?;
        }
        Ok(())
    }
}

/// One configuration on one scen with increasing agent counts.
#[derive(Debug, Clone)]
pub struct Ladder {
    /// The configuration.
    pub config: Config,
    /// The map's name (`random-32-32-10`).
    pub map: &'static str,
    /// The scen's file stem (`random-32-32-10-random-1`).
    pub scen: String,
    /// Agent counts, increasing.
    pub ks: Vec<usize>,
    /// Run every rung even after a failure (the ablation rows are independent).
    pub keep_going: bool,
    /// Which report the rows belong to: `dense`, `large`, `targets`, `ablation`, `hard`,
    /// `engine-ablation`, `lazy-conflicts`, `frontier-bounded` or `frontier-unbounded`.
    /// The pictures use `dense`, `large` and `hard`; the frontier report, the frontier sets.
    pub set: &'static str,
}

/// Returns the K ladder of `map` in the full matrix: small steps for few agents, steps of
/// 16 for hundreds.
pub fn full_ladder(map: &str) -> Vec<usize> {
    let steps = |from: usize, to: usize, by: usize| (from..=to).step_by(by).collect::<Vec<_>>();
    match map {
        "empty-8-8" => steps(4, 32, 4),
        "empty-16-16" => [steps(8, 64, 8), steps(80, 128, 16)].concat(),
        "random-32-32-10" | "random-32-32-20" => [steps(10, 60, 10), steps(64, 160, 16)].concat(),
        "room-32-32-4" | "maze-32-32-2" => [steps(4, 32, 4), steps(48, 96, 16)].concat(),
        _ => steps(16, 400, 16),
    }
}

fn configs_all() -> Vec<Config> {
    let mut out = Vec::new();
    for solver in SOLVERS {
        out.push(Config::new(Algo::Optimal, solver));
        for e in EPS {
            out.push(Config::new(Algo::Bounded(e), solver));
        }
        out.push(Config::new(Algo::Unbounded, solver));
    }
    out
}

fn ladder(config: Config, map: &'static str, scen: usize, ks: Vec<usize>) -> Ladder {
    let set = if LARGE.contains(&map) { "large" } else { "dense" };
    Ladder { config, map, scen: format!("{map}-random-{scen}"), ks, keep_going: false, set }
}

/// Returns a ladder of `set` whose rungs all run (each is a row of its own, not a step
/// towards the next).
fn fixed(config: Config, map: &'static str, scen: usize, ks: Vec<usize>, set: &'static str) -> Ladder {
    Ladder { keep_going: true, set, ..ladder(config, map, scen, ks) }
}

/// The default matrix (15 minutes here, one run): the dense set's first scen
/// with ladders that stop short of the 60 s wall, the six algorithms with the embedded solver and
/// optimal, 1.1-bounded and unbounded with kissat and cadical (the classic loop, which
/// solver processes run); the large maps' first scen with few agents (embedded); and the
/// rows the targets name. Every embedded
/// ladder of the dense and large sets also runs with `--engine classic`, the paper's
/// loop this matrix measured before the default engine: the no-regression check compares
/// the two in one run.
pub fn default_matrix() -> Vec<Ladder> {
    let dense: [(&'static str, Vec<usize>); 6] = [
        ("empty-8-8", vec![8, 16, 20, 24, 28, 32]),
        ("empty-16-16", vec![16, 32, 48, 56]),
        ("random-32-32-10", vec![20, 30, 40, 50, 60]),
        ("random-32-32-20", vec![10, 20, 30, 40]),
        ("room-32-32-4", vec![8, 16, 24, 28]),
        ("maze-32-32-2", vec![4, 8, 12, 16, 20]),
    ];
    let large: [(&'static str, Vec<usize>); 3] =
        [("den520d", vec![16, 32, 48, 64]), ("brc202d", vec![16]), ("ost003d", vec![16, 32, 48, 64])];
    let mut out = Vec::new();
    for config in configs_all() {
        let three = matches!(config.algo, Algo::Optimal | Algo::Bounded("0.1") | Algo::Unbounded);
        if config.solver != "embedded" && !three {
            continue;
        }
        // A solver process runs the classic loop under either engine: one row of it.
        let engines: &[&'static str] = if config.solver == "embedded" { &ENGINES } else { &ENGINES[1..] };
        for &engine in engines {
            let config = config.on(engine);
            for (map, ks) in &dense {
                out.push(ladder(config, map, 1, ks.clone()));
            }
            if config.solver == "embedded" && three {
                for (map, ks) in &large {
                    out.push(ladder(config, map, 1, ks.clone()));
                }
            }
        }
    }
    out.extend(target_ladders());
    out
}

/// The rows the targets are measured on: random-32-32-10-random-1 K = 20, 30, 50, 60
/// optimal, and empty-8-8-random-1 K = 32 bounded 1.1, with every solver; the optimal
/// ones also with `--jobs 1` (one at a time), the baseline of `--jobs`.
pub fn target_ladders() -> Vec<Ladder> {
    let mut out = Vec::new();
    for solver in SOLVERS {
        let optimal = Config::new(Algo::Optimal, solver);
        for config in [optimal, Config { jobs: 1, ..optimal }] {
            out.push(fixed(config, "random-32-32-10", 1, vec![20, 30, 50, 60], "targets"));
        }
        out.push(fixed(Config::new(Algo::Bounded("0.1"), solver), "empty-8-8", 1, vec![32], "targets"));
    }
    out
}

/// The paper's sets: every algorithm and solver on the dense set (scens 1..=scens) and
/// the large maps, with [`full_ladder`].
pub fn full_matrix(scens: usize) -> Vec<Ladder> {
    let mut out = Vec::new();
    for config in configs_all() {
        for map in DENSE.iter().chain(&LARGE) {
            for s in 1..=scens {
                out.push(ladder(config, map, s, full_ladder(map)));
            }
        }
    }
    out.extend(target_ladders());
    out
}

/// The encoding choices and solvers, one at a time against the default and in the
/// promising combinations, and the default with `--jobs 1` (one Delta at a time, the
/// baseline of `--jobs`), with the paper's loop (`--engine classic`: the formulas are the
/// whole search there, and these rows are those measured before the default engine
/// existed), on the hard rows: random-32-32-10-random-1 K = 50, 60 optimal,
/// empty-8-8-random-1 K = 24 optimal and K = 24, 32 bounded 1.1, and the largest K of
/// each other dense map that the default matrix solves optimally.
pub fn ablation_matrix() -> Vec<Ladder> {
    let base = |algo| Config::new(algo, "embedded").on("classic");
    let variants = |algo: Algo| {
        vec![
            base(algo),
            Config { cardinality: Some("totalizer"), ..base(algo) },
            Config { amo: "pairwise", ..base(algo) },
            Config { amo: "ladder", ..base(algo) },
            Config { one_position: true, ..base(algo) },
            Config { cardinality: Some("totalizer"), amo: "ladder", ..base(algo) },
            Config { solver: "kissat", ..base(algo) },
            Config { solver: "kissat", cardinality: Some("totalizer"), ..base(algo) },
            Config { solver: "kissat", cardinality: Some("totalizer"), amo: "ladder", ..base(algo) },
            Config { solver: "cadical", ..base(algo) },
            Config { jobs: 1, ..base(algo) },
        ]
    };
    let rows: [(Algo, &str, Vec<usize>); 8] = [
        (Algo::Optimal, "random-32-32-10", vec![50, 60]),
        (Algo::Optimal, "empty-8-8", vec![24, 28]),
        (Algo::Bounded("0.1"), "empty-8-8", vec![24, 32]),
        (Algo::Optimal, "empty-16-16", vec![56]),
        (Algo::Optimal, "random-32-32-20", vec![40]),
        (Algo::Optimal, "room-32-32-4", vec![28]),
        (Algo::Optimal, "maze-32-32-2", vec![20]),
        (Algo::Bounded("0.01"), "random-32-32-20", vec![40]),
    ];
    let mut out = Vec::new();
    for (algo, map, ks) in rows {
        for config in variants(algo) {
            out.push(fixed(config, map, 1, ks.clone(), "ablation"));
        }
    }
    out
}

/// The encoding flags (not the solvers) and `--jobs 1`, with the paper's loop, on more
/// instances than [`ablation_matrix`]: the top rung of each dense map's default ladder, optimal, on
/// scens 2..=scens + 1. The solvers are deterministic, so repeating a row measures only
/// the machine's noise; other instances say whether a flag's effect is more than one
/// instance's luck.
pub fn ablation_wide_matrix(scens: usize) -> Vec<Ladder> {
    let base = Config::new(Algo::Optimal, "embedded").on("classic");
    let variants = [
        base,
        Config { cardinality: Some("totalizer"), ..base },
        Config { amo: "pairwise", ..base },
        Config { amo: "ladder", ..base },
        Config { cardinality: Some("totalizer"), amo: "ladder", ..base },
        Config { jobs: 1, ..base },
    ];
    let tops: [(&'static str, usize); 6] = [
        ("empty-8-8", 28),
        ("empty-16-16", 56),
        ("random-32-32-10", 60),
        ("random-32-32-20", 40),
        ("room-32-32-4", 28),
        ("maze-32-32-2", 20),
    ];
    let mut out = Vec::new();
    for s in 2..=scens + 1 {
        for (map, k) in tops {
            for config in variants {
                out.push(fixed(config, map, s, vec![k], "ablation"));
            }
        }
    }
    out
}

/// The hard matrix: the [`HARD`] rows on scens 1..=[`HARD_SCENS`], optimal, bounded
/// eps 0.05 and unbounded, embedded, with the default engine and `--engine classic` side
/// by side, each with every core and pinned to one; every rung runs (the rows are
/// different instances, not a ladder).
pub fn hard_matrix() -> Vec<Ladder> {
    let mut out = Vec::new();
    for s in 1..=HARD_SCENS {
        for (map, k) in HARD {
            for algo in [Algo::Optimal, Algo::Bounded("0.05"), Algo::Unbounded] {
                for engine in ENGINES {
                    let config = Config::new(algo, "embedded").on(engine);
                    for config in [config, config.one_core()] {
                        out.push(fixed(config, map, s, vec![k], "hard"));
                    }
                }
            }
        }
    }
    out
}

/// The scens of each hard row in the lazy-conflicts matrix: `-random-1` to `-random-3`.
pub const LAZY_SCENS: usize = 3;

/// Bounded 1.05 and unbounded, the default engine with `--lazy-conflicts` and with
/// `--no-lazy-conflicts`, embedded, on the [`HARD`] rows' first [`LAZY_SCENS`] scens:
/// the rows that chose lazy conflicts' default for those two algorithms.
pub fn lazy_conflicts_matrix() -> Vec<Ladder> {
    let mut out = Vec::new();
    for algo in [Algo::Bounded("0.05"), Algo::Unbounded] {
        let base = Config::new(algo, "embedded");
        for technique in ["lazy-conflicts", "no-lazy-conflicts"] {
            let config = Config { technique: Some(technique), ..base };
            for s in 1..=LAZY_SCENS {
                for (map, k) in HARD {
                    out.push(fixed(config, map, s, vec![k], "lazy-conflicts"));
                }
            }
        }
    }
    out
}

/// The default engine with each of [`OPTIMAL_SWITCHES`], one at a time, and with none,
/// optimal, embedded, on the [`HARD`] rows' first scen.
pub fn engine_ablation_matrix() -> Vec<Ladder> {
    let base = Config::new(Algo::Optimal, "embedded");
    let variants =
        std::iter::once(base).chain(OPTIMAL_SWITCHES.map(|t| Config { technique: Some(t), ..base }));
    let mut out = Vec::new();
    for config in variants {
        for (map, k) in HARD {
            out.push(fixed(config, map, 1, vec![k], "engine-ablation"));
        }
    }
    out
}

/// The peer solvers the frontier suite can run beside `mapf-drive` (built outside the
/// repository; their paths come from the command line).
pub const PEERS: [&str; 3] = ["cbsh2rtc", "eecbs", "lacam3"];

/// The frontier's bounded maps: those whose `-even-1` scen the `frontier-bounded` set climbs.
pub const FRONTIER_BOUNDED: [&str; 6] =
    ["warehouse-10-20-10-2-2", "Berlin_1_256", "den312d", "random-32-32-20", "room-64-64-8", "empty-32-32"];

/// The frontier's unbounded maps: those whose `-random-1` scen the `frontier-unbounded` set
/// climbs.
pub const FRONTIER_UNBOUNDED: [&str; 5] =
    ["den520d", "warehouse-20-40-10-2-1", "random-32-32-10", "room-64-64-8", "maze-32-32-4"];

/// The crowded rows of `frontier-crowded`: each map at its scens' largest K (all of a
/// scen's agents, 1000 at most), where a first plan's detours cost most.
pub const CROWDED: [(&str, usize); 12] = [
    ("room-64-64-8", 1000),
    ("maze-32-32-2", 333),
    ("empty-16-16", 128),
    ("ht_mansion_n", 1000),
    ("lt_gallowstemplar_n", 1000),
    ("den312d", 1000),
    ("random-32-32-10", 461),
    ("lak303d", 1000),
    ("empty-32-32", 512),
    ("empty-48-48", 1000),
    ("random-64-64-20", 1000),
    ("room-64-64-16", 1000),
];

/// The crowded suite: each row of [`CROWDED`] on its held-out `-random-2` scen, with our
/// first plan (unbounded) and anytime, and LaCAM3's first plan and anytime if `lacam`,
/// each with every core and pinned to one. Its report sets the anytime rows' cost at
/// half the timeout and at the end beside LaCAM3's (module `frontier`).
pub fn crowded_matrix(lacam: bool) -> Vec<Ladder> {
    let ours = [
        Config::new(Algo::Unbounded, "embedded"),
        Config { anytime: true, ..Config::new(Algo::Optimal, "embedded") },
    ];
    let theirs =
        [Config::peer("lacam3", Algo::Unbounded, false), Config::peer("lacam3", Algo::Unbounded, true)];
    let configs: Vec<Config> = ours
        .into_iter()
        .chain(theirs.into_iter().filter(|_| lacam))
        .flat_map(|c| [c, c.one_core()])
        .collect();
    let mut out = Vec::new();
    for (map, k) in CROWDED {
        for &config in &configs {
            let scen = format!("{map}-random-2");
            out.push(Ladder { config, map, scen, ks: vec![k], keep_going: false, set: "frontier-crowded" });
        }
    }
    out
}

/// The frontier's K ladder: steps of 10 up to 100, of 25 up to 300, of 50 up to 1000
/// (cut at the scen's number of agents by the runner).
pub fn frontier_ladder() -> Vec<usize> {
    let steps = |from: usize, to: usize, by: usize| (from..=to).step_by(by).collect::<Vec<_>>();
    [steps(10, 100, 10), steps(125, 300, 25), steps(350, 1000, 50)].concat()
}

/// The frontier suite: on each map of [`FRONTIER_BOUNDED`] (`-even-1`) and
/// [`FRONTIER_UNBOUNDED`] (`-random-1`), one ladder per algorithm (optimal, bounded
/// eps 0.05, unbounded, anytime; embedded, the default engine) and per peer given
/// (`peers`: names of [`PEERS`]: CBSH2-RTC optimal, EECBS w = 1.05, LaCAM3 first plan and
/// anytime), each with every core and pinned to one, each stopping at its first
/// unanswered rung: the largest K each answers.
pub fn frontier_matrix(peers: &[&'static str]) -> Vec<Ladder> {
    let ours = [
        Config::new(Algo::Optimal, "embedded"),
        Config::new(Algo::Bounded("0.05"), "embedded"),
        Config::new(Algo::Unbounded, "embedded"),
        Config { anytime: true, ..Config::new(Algo::Optimal, "embedded") },
    ];
    let theirs = peers.iter().flat_map(|&p| match p {
        "cbsh2rtc" => vec![Config::peer(p, Algo::Optimal, false)],
        "eecbs" => vec![Config::peer(p, Algo::Bounded("0.05"), false)],
        _ => vec![Config::peer(p, Algo::Unbounded, false), Config::peer(p, Algo::Unbounded, true)],
    });
    // Each ladder twice: with every core and pinned to one (as one job per core runs).
    let configs: Vec<Config> = ours.into_iter().chain(theirs).flat_map(|c| [c, c.one_core()]).collect();
    let sets = [
        ("frontier-bounded", &FRONTIER_BOUNDED[..], "even-1"),
        ("frontier-unbounded", &FRONTIER_UNBOUNDED[..], "random-1"),
    ];
    let mut out = Vec::new();
    for (set, maps, scen) in sets {
        for &map in maps {
            for &config in &configs {
                let scen = format!("{map}-{scen}");
                out.push(Ladder { config, map, scen, ks: frontier_ladder(), keep_going: false, set });
            }
        }
    }
    out
}
