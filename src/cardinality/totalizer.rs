//! # Totalizer (at most k), over unary inputs
//!
//! A binary tree of unary counters: a node's outputs o_1..o_m mean "at least j of the
//! inputs below are true", with m = min(inputs below, k + 1) (counts above k + 1 need no
//! name). Merging children a (p outputs) and b (q outputs): a_i & b_j -> o_{i+j} for
//! 0 <= i <= p, 0 <= j <= q, 1 <= i + j, capped at m; the root gets -o_{k+1}.
//!
//! The leaves are the agents' cost variables, which already form unary numbers (c(a, t+1)
//! implies c(a, t)), so no tree is built below an agent. The tree grows ([`Tree`]):
//! a merged group's subtree joins under a new root, and a node's outputs and clauses
//! extend as its inputs and the bound grow.
//!
//! ## References
//! - O. Bailleux, Y. Boufkhad, "Efficient CNF Encoding of Boolean Cardinality
//!   Constraints", CP 2003.

use crate::cnf::Cnf;

/// Adds sum(all of `groups`) <= `k`; each group is a unary number (its j-th literal
/// implies the (j-1)-th). Requires `k <` the total number of literals. The clauses are
/// those of a [`Tree`] over the non-empty groups, balanced, with its bound as a unit.
pub fn encode(groups: &[Vec<i32>], k: usize, cnf: &mut Cnf) {
    let mut tree = Tree::default();
    let leaves: Vec<usize> = (0..groups.len()).filter(|&g| !groups[g].is_empty()).collect();
    tree.add_leaves(&leaves);
    if let Some(lit) = tree.bound(groups, k + 1, cnf) {
        cnf.add(&[lit]);
    }
}

/// A totalizer node: a leaf (an agent) or the union of two nodes.
enum Kind {
    Leaf(usize),
    Inner(usize, usize),
}

struct TNode {
    kind: Kind,
    /// `out[i]`: at least i + 1 of the node's inputs are true.
    out: Vec<i32>,
    /// The children's lengths and own length up to which clauses are written.
    seen: (usize, usize, usize),
}

/// The totalizer's nodes, children before parents.
#[derive(Default)]
pub struct Tree {
    nodes: Vec<TNode>,
    root: Option<usize>,
}

impl Tree {
    pub(super) fn add_leaves(&mut self, locals: &[usize]) {
        let Some(sub) = self.subtree(locals) else { return };
        self.root = Some(match self.root {
            None => sub,
            Some(root) => self.push(Kind::Inner(root, sub)),
        });
    }

    /// Returns a balanced subtree over `locals`.
    fn subtree(&mut self, locals: &[usize]) -> Option<usize> {
        match locals {
            [] => None,
            [a] => Some(self.push(Kind::Leaf(*a))),
            _ => {
                let (l, r) = locals.split_at(locals.len() / 2);
                let l = self.subtree(l)?;
                let r = self.subtree(r)?;
                Some(self.push(Kind::Inner(l, r)))
            }
        }
    }

    fn push(&mut self, kind: Kind) -> usize {
        self.nodes.push(TNode { kind, out: Vec::new(), seen: (0, 0, 0) });
        self.nodes.len() - 1
    }

    pub(super) fn bound(&mut self, leaves: &[Vec<i32>], cap: usize, cnf: &mut Cnf) -> Option<i32> {
        for i in 0..self.nodes.len() {
            match self.nodes[i].kind {
                Kind::Leaf(a) => {
                    let node = &mut self.nodes[i];
                    let inputs = leaves.get(a).map_or(&[][..], Vec::as_slice);
                    if inputs.len() > node.out.len() {
                        node.out = inputs.to_vec();
                    }
                }
                Kind::Inner(l, r) => {
                    let (a, b) = (self.nodes[l].out.clone(), self.nodes[r].out.clone());
                    unite(&mut self.nodes[i], &a, &b, cap, cnf);
                }
            }
        }
        let out = &self.nodes[self.root?].out;
        out.get(cap - 1).map(|&o| -o)
    }
}

/// Extends `node`'s counts over children counts `a` and `b`, truncated at `cap`:
/// a[i - 1] & b[j - 1] -> out[i + j - 1] for the pairs not written before.
fn unite(node: &mut TNode, a: &[i32], b: &[i32], cap: usize, cnf: &mut Cnf) {
    let (p, q) = (a.len(), b.len());
    let n = (p + q).min(cap).max(node.out.len());
    while node.out.len() < n {
        node.out.push(cnf.fresh());
    }
    let (sp, sq, sn) = node.seen;
    let mut clause = Vec::with_capacity(3);
    for i in 0..=p {
        for j in 0..=q {
            let s = i + j;
            if s == 0 || s > n || (i <= sp && j <= sq && s <= sn) {
                continue;
            }
            clause.clear();
            if i > 0 {
                clause.push(-a[i - 1]);
            }
            if j > 0 {
                clause.push(-b[j - 1]);
            }
            clause.push(node.out[s - 1]);
            cnf.add(&clause);
        }
    }
    node.seen = (p, q, n);
}
