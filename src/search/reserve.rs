//! Where planned paths put their agents, by vertex and time, kept up to date as plans
//! change: the table both sides of a run read when one agent or group is replanned
//! around everyone else. The SAT engine's independence detection selects the other
//! groups' positions from it for a formula's avoidance clauses; the planner's
//! safe-interval A* reads its safe intervals and its point queries.

use crate::graph::Vertex;

/// One visit of a planned path to a vertex.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Visit {
    t: u32,
    owner: usize,
    /// Where the agent came from if it moved in at `t` (it was elsewhere at `t - 1`).
    from: Option<Vertex>,
}

/// Every owner's planned positions (an owner is a group, or one agent), by vertex.
/// Indexed by vertex (grown on demand), not hashed: a safe-interval search asks for a
/// vertex's visits once per successor it makes, millions of times per second.
#[derive(Debug, Default)]
pub(crate) struct Reservations {
    /// Per vertex, every visit before the visiting agent parks, in order of time.
    visits: Vec<Vec<Visit>>,
    /// Per vertex, when an agent arrives there for good, and its group.
    parked: Vec<Option<(u32, usize)>>,
}

impl Reservations {
    /// Adds the plan `paths` of group `owner`.
    pub fn add(&mut self, owner: usize, paths: &[Vec<Vertex>]) {
        for path in paths {
            let Some(&end) = path.last() else { continue };
            for (t, &v) in path.iter().enumerate() {
                let from = t.checked_sub(1).map(|s| path[s]).filter(|&u| u != v);
                let list = self.list_mut(v);
                let at = list.partition_point(|x| x.t <= t as u32);
                list.insert(at, Visit { t: t as u32, owner, from });
            }
            let i = end as usize;
            if self.parked.len() <= i {
                self.parked.resize(i + 1, None);
            }
            self.parked[i] = Some((path.len() as u32 - 1, owner));
        }
    }

    fn list_mut(&mut self, v: Vertex) -> &mut Vec<Visit> {
        let i = v as usize;
        if self.visits.len() <= i {
            self.visits.resize_with(i + 1, Vec::new);
        }
        &mut self.visits[i]
    }

    fn list(&self, v: Vertex) -> &[Visit] {
        self.visits.get(v as usize).map_or(&[], Vec::as_slice)
    }

    /// Removes the plan `paths` of group `owner` (as added).
    pub fn remove(&mut self, owner: usize, paths: &[Vec<Vertex>]) {
        for path in paths {
            let Some(&end) = path.last() else { continue };
            for (t, &v) in path.iter().enumerate() {
                let list = self.list_mut(v);
                // Among the visits at `t` (one, unless plans collide), the owner's.
                let from = list.partition_point(|x| x.t < t as u32);
                if let Some(k) =
                    list[from..].iter().take_while(|x| x.t == t as u32).position(|x| x.owner == owner)
                {
                    list.remove(from + k);
                }
            }
            if let Some(p) = self.parked.get_mut(end as usize).filter(|p| p.is_some_and(|p| p.1 == owner)) {
                *p = None;
            }
        }
    }

    /// Returns the visits of plans to `v` before their agents park, in time order: the
    /// time, the owner, and where it moved in from if it did at that time.
    pub fn visits(&self, v: Vertex) -> impl Iterator<Item = (u32, usize, Option<Vertex>)> + '_ {
        self.list(v).iter().map(|x| (x.t, x.owner, x.from))
    }

    /// Returns when an agent parks at `v` for good, and its owner, if one does.
    pub fn parked(&self, v: Vertex) -> Option<(u32, usize)> {
        self.parked.get(v as usize).copied().flatten()
    }

    /// Returns the group at `v` at `t`, on its way or parked there.
    pub fn at(&self, t: u32, v: Vertex) -> Option<usize> {
        let list = self.list(v);
        let after = list.partition_point(|x| x.t <= t);
        let on_the_way = after.checked_sub(1).map(|i| list[i]).filter(|x| x.t == t).map(|x| x.owner);
        on_the_way.or_else(|| self.parked(v).filter(|p| p.0 <= t).map(|p| p.1))
    }

    /// Writes into `out` the safe intervals of `v` (the times nobody is there, as
    /// `[first, last]`, `u32::MAX` for no end) that meet `[from, to]`, in order.
    pub fn free(&self, v: Vertex, from: u32, to: u32, out: &mut Vec<(u32, u32)>) {
        out.clear();
        let list = self.list(v);
        // Taken from `end` on: whoever parks there.
        let end = self.parked(v).map_or(u32::MAX, |p| p.0);
        let first = list.partition_point(|x| x.t < from);
        let mut start = first.checked_sub(1).map_or(0, |i| list[i].t + 1);
        for x in &list[first..] {
            if start > to || start >= end {
                return;
            }
            // [start, x.t - 1], if it reaches `from`.
            if x.t > start && x.t > from {
                out.push((start, (x.t - 1).min(end - 1)));
            }
            start = start.max(x.t + 1);
        }
        if start <= to && start < end {
            out.push((start, if end == u32::MAX { u32::MAX } else { end - 1 }));
        }
    }

    /// Returns the groups whose plans visit `v`.
    pub fn visitors(&self, v: Vertex) -> impl Iterator<Item = usize> + '_ {
        self.list(v).iter().map(|x| x.owner)
    }

    /// Returns the last time any plan is at `v` on its way, and whether one parks there.
    pub fn last_at(&self, v: Vertex) -> (Option<u32>, bool) {
        (self.list(v).last().map(|x| x.t), self.parked(v).is_some())
    }
}

#[cfg(test)]
mod tests {
    use super::Reservations;

    #[test]
    fn free_lists_the_safe_intervals_that_meet_the_window() {
        let mut r = Reservations::default();
        // Agent 0 is at 5 at t = 1 and 2 and parks at 6 from t = 3; agent 1 passes 5 at
        // t = 5 and parks at 2 from t = 6.
        r.add(0, &[vec![4, 5, 5, 6]]);
        r.add(1, &[vec![9, 9, 9, 9, 9, 5, 2]]);
        let free = |v, from, to| {
            let mut out = Vec::new();
            r.free(v, from, to, &mut out);
            out
        };
        assert_eq!(free(5, 0, 10), [(0, 0), (3, 4), (6, u32::MAX)]);
        assert_eq!(free(5, 3, 3), [(3, 4)]);
        assert_eq!(free(5, 5, 5), []);
        assert_eq!(free(5, 4, 6), [(3, 4), (6, u32::MAX)]);
        assert_eq!(free(6, 0, 10), [(0, 2)]);
        assert_eq!(free(6, 3, 10), []);
        assert_eq!(free(2, 0, 9), [(0, 5)]);
        assert_eq!(free(8, 7, 9), [(0, u32::MAX)]);
    }
}
