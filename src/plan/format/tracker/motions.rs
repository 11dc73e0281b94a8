//! A tracker row's `solution_plan`: one motion string per agent (`u d l r w`, each with
//! an optional run-length count), replayed from the scen's starts in both conventions of
//! `u` and `d`; the one that reaches every goal on free cells is taken, and a note says
//! which.

use crate::graph::Shape;
use crate::instance::{expected, InputError, InputErrorKind, Instance};
use crate::plan::file::{OffGraphWhy, PlanFile};
use crate::plan::format::{assemble, place_of_cell, Place};
use crate::plan::{Claims, Meta};

/// Longest plan [`read_motions`] reads, in positions over all agents (a run-length count
/// could otherwise ask for any amount of memory).
const MAX_POSITIONS: usize = 1 << 24;

/// The two readings of `u` and `d`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Convention {
    /// (0,0) top left, `d` is y + 1: the tracker's current docs, the `.map` files.
    Current,
    /// `d` is y - 1: older exports.
    Flipped,
}

/// Reads one row's motion strings (the `solution_plan` field, starting on line
/// `first_line`) into a plan; returns it with a note on the convention it took.
pub(super) fn read_motions(
    text: &str,
    path: &str,
    first_line: usize,
    instance: &Instance,
) -> Result<(PlanFile, String), InputError> {
    let k = instance.agents.len();
    let mut strings: Vec<&str> = text.split('\n').map(|l| l.strip_suffix('\r').unwrap_or(l)).collect();
    if strings.len() == k + 1 && strings.last().is_some_and(|l| l.trim().is_empty()) {
        strings.pop();
    }
    // Another number of motion strings than agents is a plan with the wrong number of
    // agents (mapf-validate's `invalid: agent count`, exit 1, as in every other format),
    // not a file that cannot be read: the strings are read for the agents there are.
    let count_note =
        (strings.len() != k).then(|| format!("{} motion string(s) for {k} agent(s)", strings.len()));
    let mut motions = Vec::with_capacity(k);
    let mut total = 0usize;
    for (agent, s) in strings.iter().enumerate() {
        let steps = parse_motions(s.trim()).map_err(|found| InputError {
            path: path.to_owned(),
            line: Some(first_line + agent),
            column: None,
            kind: InputErrorKind::Invalid {
                field: "solution_plan".into(),
                message: format!(
                    "agent {agent}: {}",
                    expected("motions u, d, l, r or w, each with an optional count (`5w`)", &found)
                ),
            },
        })?;
        total = total.saturating_add(steps.iter().map(|&(n, _)| n).fold(1usize, usize::saturating_add));
        if total > MAX_POSITIONS {
            return Err(InputError::at(
                path,
                first_line + agent,
                InputErrorKind::Message(format!(
                    "the plan has more than {MAX_POSITIONS} positions in all; mapf-sat reads at most that"
                )),
            ));
        }
        motions.push(steps);
    }
    let extra = motions.len().saturating_sub(k);
    let current = replay(&motions, instance, Convention::Current);
    let flipped = replay(&motions, instance, Convention::Flipped);
    if let Some(note) = count_note {
        // An agent the instance does not have has no start to replay its motions from.
        let mut places = current;
        places.extend((0..extra).map(|_| Vec::new()));
        return Ok((assemble(places, Claims::default(), Meta::default()), note));
    }
    let fits = |places: &[Vec<Place>]| {
        places.iter().zip(&instance.agents).all(|(p, a)| {
            p.iter().all(|x| matches!(x, Place::Vertex(_)))
                && matches!(p.last(), Some(Place::Vertex(v)) if *v == a.goal)
        })
    };
    let has_vertical = motions.iter().flatten().any(|&(_, c)| c == 'u' || c == 'd');
    let (places, note) = match (fits(&current), fits(&flipped)) {
        (true, _) if !has_vertical => (current, "no u or d moves: both conventions read the same".to_owned()),
        (true, false) => (current, "motions read in the current convention ((0,0) top left, d is y+1)".to_owned()),
        (true, true) => (
            current,
            "motions read in the current convention ((0,0) top left, d is y+1); the flipped one reaches every goal too".to_owned(),
        ),
        (false, true) => (
            flipped,
            "motions read in the flipped convention of older exports (d is y-1): only it reaches every goal".to_owned(),
        ),
        (false, false) => (current, "neither convention reaches every goal; motions read in the current one (d is y+1)".to_owned()),
    };
    Ok((assemble(places, Claims::default(), Meta::default()), note))
}

/// Parses one motion string into (count, letter) runs; `Err` holds the rest from the
/// first token that is not a motion.
fn parse_motions(s: &str) -> Result<Vec<(usize, char)>, String> {
    let mut runs = Vec::new();
    let mut rest = s;
    while !rest.is_empty() {
        let digits = rest.len() - rest.trim_start_matches(|c: char| c.is_ascii_digit()).len();
        let (count, after) = rest.split_at(digits);
        let n = if count.is_empty() { Some(1) } else { count.parse::<usize>().ok().filter(|&n| n > 0) };
        let letter = after.chars().next().filter(|c| matches!(c, 'u' | 'd' | 'l' | 'r' | 'w'));
        let (Some(n), Some(letter)) = (n, letter) else { return Err(rest.to_owned()) };
        runs.push((n, letter));
        rest = &after[1..];
    }
    Ok(runs)
}

/// Replays motion runs from the agents' starts; each path stops at its first position
/// off the graph (the rest cannot matter: the plan is cut there).
fn replay(motions: &[Vec<(usize, char)>], instance: &Instance, convention: Convention) -> Vec<Vec<Place>> {
    let graph = &instance.graph;
    let (width, height) = match graph.shape() {
        Shape::Grid { width, height, .. } => (*width, *height),
        Shape::Explicit { .. } => (0, 0),
    };
    let down = if convention == Convention::Current { 1 } else { -1 };
    motions
        .iter()
        .zip(&instance.agents)
        .map(|(runs, agent)| {
            let (x, y) = graph.cell(agent.start).unwrap_or_default();
            let (mut x, mut y) = (i64::from(x), i64::from(y));
            let mut path = vec![Place::Vertex(agent.start)];
            'runs: for &(n, letter) in runs {
                let (dx, dy) = match letter {
                    'u' => (0, -down),
                    'd' => (0, down),
                    'l' => (-1, 0),
                    'r' => (1, 0),
                    _ => (0, 0),
                };
                for _ in 0..n {
                    x += dx;
                    y += dy;
                    let place = match (u64::try_from(x), u64::try_from(y)) {
                        (Ok(cx), Ok(cy)) => place_of_cell(graph, cx, cy),
                        _ => Place::Off(format!("({x},{y})"), OffGraphWhy::Outside { width, height }),
                    };
                    let off = matches!(place, Place::Off(..));
                    path.push(place);
                    if off {
                        break 'runs;
                    }
                }
            }
            path
        })
        .collect()
}
