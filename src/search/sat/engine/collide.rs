//! Collisions between paths: where two agents' paths break the conflict model. The
//! engine's own check of the plans it builds (lazy conflicts, independence
//! detection). mapf-drive does not validate the final plan again; the tests judge
//! every plan with [`crate::validate`], which shares nothing with this, and so does
//! `mapf-validate`.

use super::formula::Location;
use super::FastMap;
use crate::graph::Vertex;
use crate::model::Model;

/// A path and what happens after its end: a finished agent stays on its last vertex
/// forever; one that left the formula (an escape) is nowhere.
#[derive(Debug, Clone, Copy)]
pub(super) struct Track<'p> {
    /// Vertex at t = 0, 1, ...
    pub path: &'p [Vertex],
    /// Whether the agent stays at its last vertex after the path.
    pub parks: bool,
}

impl Track<'_> {
    fn at(&self, t: usize) -> Option<Vertex> {
        match self.path.get(t) {
            Some(&v) => Some(v),
            None if self.parks => self.path.last().copied(),
            None => None,
        }
    }
}

/// A collision: its time, place and the two agents (indices into the tracks).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Collision {
    /// Where, as the location whose clauses rule it out.
    pub location: Location,
    /// The two agents.
    pub agents: (usize, usize),
}

/// Returns the collisions among `tracks` in time order, stopping after the first
/// step that has one if `first` (each vertex, swap and following once per step, named
/// by its lowest pair of agents); `relevant(i, j)` picks the pairs that count.
pub(super) fn collisions(
    tracks: &[Track<'_>],
    model: Model,
    first: bool,
    relevant: &dyn Fn(usize, usize) -> bool,
) -> Vec<Collision> {
    let horizon = tracks.iter().map(|t| t.path.len()).max().unwrap_or(0);
    let mut found = Vec::new();
    let mut here: FastMap<Vertex, usize> = FastMap::default();
    let mut before: FastMap<Vertex, usize> = FastMap::default();
    // Beyond the horizon nobody moves: the parked agents sit on distinct goals.
    for t in 0..horizon {
        here.clear();
        for (i, track) in tracks.iter().enumerate() {
            let Some(v) = track.at(t) else { continue };
            match here.get(&v) {
                Some(&j) if relevant(j, i) => {
                    found.push(Collision { location: Location::Vertex(t as u32, v), agents: (j, i) });
                }
                Some(_) => {}
                None => {
                    here.insert(v, i);
                }
            }
        }
        if t > 0 {
            let s = t as u32 - 1;
            for (i, track) in tracks.iter().enumerate() {
                let (Some(u), Some(v)) = (track.at(t - 1), track.at(t)) else { continue };
                if u == v {
                    continue;
                }
                match (model, before.get(&v)) {
                    (Model::Standard, Some(&j))
                        if j != i && u < v && tracks[j].at(t) == Some(u) && relevant(i, j) =>
                    {
                        found.push(Collision {
                            location: Location::Swap(s, u, v),
                            agents: (i.min(j), i.max(j)),
                        });
                    }
                    (Model::Pebble, Some(&j)) if j != i && relevant(i, j) => {
                        found.push(Collision {
                            location: Location::Follow(s, v),
                            agents: (i.min(j), i.max(j)),
                        });
                    }
                    _ => {}
                }
            }
        }
        if first && !found.is_empty() {
            break;
        }
        std::mem::swap(&mut here, &mut before);
    }
    found
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn tracks(paths: &[&'static [Vertex]]) -> Vec<Track<'static>> {
        paths.iter().map(|&path| Track { path, parks: true }).collect()
    }

    #[test]
    fn finds_each_kind_in_time_order() {
        let all = |_: usize, _: usize| true;
        // 0 - 1 - 2: a swap between 0 and 1 at t 0 -> 1.
        let swap = collisions(&tracks(&[&[0, 1], &[1, 0]]), Model::Standard, false, &all);
        assert_eq!(swap, vec![Collision { location: Location::Swap(0, 0, 1), agents: (0, 1) }]);
        // Following is fine in the standard model and a collision in the pebble model.
        let follow: &[&[Vertex]] = &[&[1, 2], &[0, 1]];
        assert!(collisions(&tracks(follow), Model::Standard, false, &all).is_empty());
        let pebble = collisions(&tracks(follow), Model::Pebble, false, &all);
        assert_eq!(pebble, vec![Collision { location: Location::Follow(0, 1), agents: (0, 1) }]);
        // Passing a parked agent's goal later; an agent that escaped is nowhere.
        let parked = collisions(&tracks(&[&[2], &[0, 1, 2, 3]]), Model::Standard, true, &all);
        assert_eq!(parked, vec![Collision { location: Location::Vertex(2, 2), agents: (0, 1) }]);
        let gone = [Track { path: &[2], parks: false }, Track { path: &[0, 1, 2, 3], parks: true }];
        assert!(collisions(&gone, Model::Standard, false, &all).is_empty());
        // Only the pairs asked for.
        let none = collisions(&tracks(&[&[0, 1], &[1, 0]]), Model::Standard, false, &|_, _| false);
        assert!(none.is_empty());
    }
}
