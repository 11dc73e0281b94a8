//! Random tiny instances: small grids and graphs with 2 to 4 agents, the same for the
//! same seed.

use super::tiny::{check_tiny, grid_tiny, Tiny};

/// Largest `(n + 1)^agents` the generator emits, so every search stays fast.
pub const MAX_JOINT_STATES: usize = 20_000;

/// splitmix64 (Steele, Lea, Flood 2014): tiny, deterministic, good enough here.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform-ish in `0..n` (`n > 0`).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    /// True with probability `percent / 100`.
    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }

    fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            items.swap(i, self.below(i + 1));
        }
    }
}

/// `count` random tiny instances, the same for the same `seed`: about half small
/// grids (2..=4 by 2..=4, 0-30% blocked cells), half small graphs (4..=8 vertices:
/// paths, cycles, stars, trees, random and two-component graphs), each with 2..=4
/// agents whose starts and goals are random distinct vertices. Some are unsolvable.
pub fn random_instances(seed: u64, count: usize) -> Vec<Tiny> {
    let mut rng = SplitMix64(seed);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let t = if rng.chance(50) { random_grid(&mut rng) } else { random_graph(&mut rng) };
        let wanted = random_agent_count(&mut rng);
        if let Some(t) = with_agents(&mut rng, t, wanted) {
            out.push(t);
        }
    }
    out
}

/// 2 agents half the time, 3 a third of the time, otherwise 4.
fn random_agent_count(rng: &mut SplitMix64) -> usize {
    match rng.below(20) {
        0..=9 => 2,
        10..=16 => 3,
        _ => 4,
    }
}

/// Places up to `wanted` agents (fewer if the state space would exceed
/// [`MAX_JOINT_STATES`]); `None` if fewer than 2 fit or no vertex would stay free.
fn with_agents(rng: &mut SplitMix64, mut t: Tiny, wanted: usize) -> Option<Tiny> {
    let mut k = wanted;
    while k >= 2 && (t.n + 1).checked_pow(k as u32).map_or(true, |s| s > MAX_JOINT_STATES) {
        k -= 1;
    }
    if k < 2 || t.n < k + 1 {
        return None;
    }
    let mut starts: Vec<usize> = (0..t.n).collect();
    let mut goals: Vec<usize> = (0..t.n).collect();
    rng.shuffle(&mut starts);
    rng.shuffle(&mut goals);
    t.starts = starts[..k].to_vec();
    t.goals = goals[..k].to_vec();
    check_tiny(&t);
    Some(t)
}

fn random_grid(rng: &mut SplitMix64) -> Tiny {
    let width = 2 + rng.below(3);
    let height = 2 + rng.below(3);
    let blocked = [0, 10, 20, 30][rng.below(4)];
    let passable = (0..width * height).map(|_| !rng.chance(blocked)).collect();
    grid_tiny(width, height, passable)
}

fn random_graph(rng: &mut SplitMix64) -> Tiny {
    let n = 4 + rng.below(5);
    let mut edges = Vec::new();
    match rng.below(10) {
        0 => path_edges(0, n, &mut edges),
        1 | 2 => cycle_edges(0, n, &mut edges),
        3 => (1..n).for_each(|v| edges.push((0, v))), // star
        4 | 5 => (1..n).for_each(|v| edges.push((rng.below(v), v))), // random tree
        6..=8 => {
            let density = [30, 50][rng.below(2)];
            for u in 0..n {
                for v in u + 1..n {
                    if rng.chance(density) {
                        edges.push((u, v));
                    }
                }
            }
        }
        _ => {
            // Two components: a cycle (or path) and a path.
            let split = 2 + rng.below(n - 3);
            if rng.chance(50) {
                cycle_edges(0, split, &mut edges);
            } else {
                path_edges(0, split, &mut edges);
            }
            path_edges(split, n, &mut edges);
        }
    }
    for _ in 0..rng.below(3) {
        let (u, v) = (rng.below(n), rng.below(n));
        if u != v {
            edges.push((u, v)); // a chord
        }
    }
    // Random vertex names, each edge once with the smaller end first.
    let mut name: Vec<usize> = (0..n).collect();
    rng.shuffle(&mut name);
    let mut edges: Vec<(usize, usize)> =
        edges.iter().map(|&(u, v)| (name[u].min(name[v]), name[u].max(name[v]))).collect();
    edges.sort_unstable();
    edges.dedup();
    Tiny { n, edges, starts: Vec::new(), goals: Vec::new(), grid: None }
}

/// A path through vertices `from..to`.
fn path_edges(from: usize, to: usize, edges: &mut Vec<(usize, usize)>) {
    edges.extend((from + 1..to).map(|v| (v - 1, v)));
}

/// A cycle through vertices `from..to` (a path if fewer than 3 vertices).
fn cycle_edges(from: usize, to: usize, edges: &mut Vec<(usize, usize)>) {
    path_edges(from, to, edges);
    if to - from >= 3 {
        edges.push((from, to - 1));
    }
}
