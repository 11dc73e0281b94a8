//! # Totalizer (at most k), over unary inputs
//!
//! A binary tree of unary counters: a node's outputs o_1..o_m mean "at least j of the
//! inputs below are true", with m = min(inputs below, k + 1) (counts above k + 1 need no
//! name). Merging children a (p outputs) and b (q outputs): a_i & b_j -> o_{i+j} for
//! 0 <= i <= p, 0 <= j <= q, 1 <= i + j, capped at m; the root gets -o_{k+1}.
//!
//! The leaves are the agents' cost variables, which already form unary numbers (c(a, t+1)
//! implies c(a, t)), so no tree is built below an agent.
//!
//! ## References
//! - O. Bailleux, Y. Boufkhad, "Efficient CNF Encoding of Boolean Cardinality
//!   Constraints", CP 2003.

use crate::cnf::Cnf;

/// Adds sum(all of `groups`) <= `k`; each group is a unary number (its j-th literal
/// implies the (j-1)-th). Requires `k <` the total number of literals.
pub fn encode(groups: &[Vec<i32>], k: usize, cnf: &mut Cnf) {
    let leaves: Vec<Vec<i32>> = groups.iter().filter(|g| !g.is_empty()).map(|g| cap(g, k)).collect();
    let Some(root) = build(&leaves, k, cnf) else { return };
    if let Some(&over) = root.get(k) {
        cnf.add(&[-over]);
    }
}

/// A unary number's first k + 1 literals are all a bound of k looks at.
fn cap(g: &[i32], k: usize) -> Vec<i32> {
    g[..g.len().min(k + 1)].to_vec()
}

fn build(leaves: &[Vec<i32>], k: usize, cnf: &mut Cnf) -> Option<Vec<i32>> {
    match leaves {
        [] => None,
        [one] => Some(one.clone()),
        _ => {
            let (l, r) = leaves.split_at(leaves.len() / 2);
            let a = build(l, k, cnf)?;
            let b = build(r, k, cnf)?;
            Some(merge(&a, &b, k, cnf))
        }
    }
}

fn merge(a: &[i32], b: &[i32], k: usize, cnf: &mut Cnf) -> Vec<i32> {
    let m = (a.len() + b.len()).min(k + 1);
    let first = cnf.fresh_block(m as u32);
    let o = |s: usize| first + s as i32 - 1; // o_s, s = 1..=m
    for i in 0..=a.len() {
        for j in 0..=b.len() {
            let s = i + j;
            if s == 0 || s > m {
                continue;
            }
            match (i, j) {
                (0, j) => cnf.add(&[-b[j - 1], o(s)]),
                (i, 0) => cnf.add(&[-a[i - 1], o(s)]),
                (i, j) => cnf.add(&[-a[i - 1], -b[j - 1], o(s)]),
            }
        }
    }
    (1..=m).map(o).collect()
}
